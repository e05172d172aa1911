"""``fikm soak``: a long live run, recorded and split (fikm_ros/bench/soak.py)."""
import argparse
import os
import sys

from fikm_ros.cli.table import dumps, table


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register soak."""
    s = sub.add_parser('soak', help='a long live run at 50 Hz, recorded and split',
                       description='Run sim_arm_node and fikm_node for MINUTES with recording '
                                   'split every SPLIT_S, a moving target at 50 Hz; check the '
                                   'rate (0.5 %%), the memory (10 MB after the first minute) '
                                   'and that every split is readable.')
    s.add_argument('--minutes', type=float, default=20.0, help='how long (default 20)')
    s.add_argument('--split-s', type=float, default=60.0, help='record_split_s (default 60)')
    s.add_argument('--json', action='store_true', help='print JSON')
    s.set_defaults(run=run_soak)


def run_soak(args: argparse.Namespace) -> int:
    """Run the soak; exit 1 when a target is missed."""
    from fikm_ros.bench.soak import soak
    out = soak(args.minutes, args.split_s, 1 + os.getpid() % 100,
               lambda text: print(text, file=sys.stderr, flush=True))
    summary = (f'soak of {out["minutes"]:g} min: {out["rate_hz"]:.3f} Hz, fikm_node '
               f'{out["rss_first_min_mb"]:.1f} -> {out["rss_end_mb"]:.1f} MB, '
               f'{out["splits"]} splits in {out["folder"]}')
    print(summary, file=sys.stderr)  # whatever happens to the rest
    if args.json:
        print(dumps(out))
    else:
        print(f'soak of {out["minutes"]:g} min: {out["rate_hz"]:.3f} Hz, fikm_node '
              f'{out["rss_first_min_mb"]:.1f} -> {out["rss_end_mb"]:.1f} MB, '
              f'{out["splits"]} splits in {out["folder"]}')
        print(table(['target', 'met'], [[k, 'yes' if v else 'NO'] for k, v in
                                        out['met'].items()]))
        for line in out['unreadable']:
            print(f'unreadable: {line}')
    return 0 if all(out['met'].values()) else 1
