"""``fikm bag info|recover``, ``fikm replay``, ``fikm play``, ``fikm compare``, ``fikm report``."""
import argparse
from typing import Any

from fikm_ros.cli.table import dumps, table


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Register the bag commands."""
    b = sub.add_parser('bag', help='inspect or recover a recording',
                       description='Inspect an MCAP recording, or rebuild a valid file from '
                                   'one a killed process left unfinished.')
    bsub = b.add_subparsers(dest='bag_command', required=True, metavar='ACTION')
    i = bsub.add_parser('info', help='topics, types, counts, rates, duration, metadata')
    i.add_argument('file')
    i.add_argument('--json', action='store_true', help='print JSON')
    i.set_defaults(run=run_info)
    r = bsub.add_parser('recover', help='copy what is readable into a valid file')
    r.add_argument('input')
    r.add_argument('output')
    r.set_defaults(run=run_recover)

    p = sub.add_parser('replay', help='feed a recording through the core and check it',
                       description='Feed the recorded inputs, cycle by cycle, through the core '
                                   'with the recorded parameters, as fast as it goes; report '
                                   'whether the outputs equal the recorded ones (exit 1 if not).')
    p.add_argument('file')
    p.add_argument('-o', '--output', help='write the replayed run to this MCAP file')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run_replay)

    q = sub.add_parser('play', help='republish recorded inputs over DDS',
                       description='Republish recorded topics (default: target_pose, '
                                   'target_twist, joy) with the recorded timing, like '
                                   '`ros2 bag play` for these topics.')
    q.add_argument('file')
    q.add_argument('--rate', type=float, default=1.0, help='playback speed factor')
    q.add_argument('--topics', nargs='+', help='topics to publish (resolved names)')
    q.add_argument('--wait', type=float, default=10.0,
                   help='wait this long for subscribers before playing [s]')
    q.add_argument('--keep-stamps', action='store_true',
                   help='publish the recorded header stamps (default: shift them to now)')
    q.add_argument('--priority', type=int, default=0, metavar='1-99',
                   help='publish under SCHED_FIFO at this priority, as a device driver '
                        'would (default 0: normal scheduling)')
    q.set_defaults(run=run_play)

    c = sub.add_parser('compare', help='compare a run with a base run',
                       description='Align two runs and print their tracking side by side. Exit '
                                   '0 when the candidate is within tolerance of the base, 1 '
                                   'when it is worse, 2 on bad input.')
    c.add_argument('base')
    c.add_argument('candidate')
    c.add_argument('--tolerance-cm', type=float, default=0.05,
                   help='allowed increase of e_max, ē and e_ss [cm] (default 0.05)')
    c.add_argument('--plot', help='write the paths and errors of both runs to this PNG')
    c.add_argument('--json', action='store_true', help='print JSON')
    c.set_defaults(run=run_compare)

    rp = sub.add_parser('report', help="plot one run like the paper's Fig. 11-15")
    rp.add_argument('file')
    rp.add_argument('-o', '--output', required=True, help='PNG file to write')
    rp.set_defaults(run=run_report)


def run_info(args: argparse.Namespace) -> int:
    """Print what a bag holds."""
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.info import bag_info
    bag = read_bag(args.file, strict=False)  # a cut file: what is there, and that it is cut
    info = bag_info(bag)
    if args.json:
        print(dumps(info))
        return 0
    print(f'{info["file"]}: profile {info["profile"]}, {info["messages"]} messages over '
          f'{info["duration_s"]} s')
    print(table(['topic', 'type', 'count', 'rate [Hz]'],
                [[t['topic'], t['type'], t['count'], t['rate_hz']] for t in info['topics']]))
    for name, data in info['metadata'].items():
        print(f'\nmetadata {name}:')
        for key, value in data.items():
            print(f'  {key}: {value if len(value) < 200 else value[:200] + " ..."}')
    if not bag.complete:
        print(f'\nincomplete: the file is cut after {info["messages"]} messages '
              f'({bag.problem or "no footer"}); fikm bag recover writes a finished copy')
    return 0


def run_recover(args: argparse.Namespace) -> int:
    """Rebuild a valid file."""
    from fikm_ros.record.recover import recover
    kept, problem = recover(args.input, args.output)
    why = f'; reading stopped at: {problem}' if problem else ' (the input was complete)'
    print(f'kept {kept} messages in {args.output}{why}')
    return 0


def run_replay(args: argparse.Namespace) -> int:
    """Replay and report."""
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.replay import replay
    r = replay(read_bag(args.file), args.output)
    out: dict[str, Any] = {'cycles': r.cycles, 'compared': r.compared,
                           'mismatches': r.mismatches, 'matches': r.matches,
                           'first_mismatch': r.first_mismatch or None,
                           'seconds': round(r.seconds, 4),
                           'cycles_per_s': round(r.cycles_per_s, 1)}
    if args.json:
        print(dumps(out))
    else:
        verdict = 'identical to the recording' if r.matches else \
            f'{r.mismatches} DIFFER (first: {r.first_mismatch})'
        print(f'replayed {r.cycles} cycles in {r.seconds:.3f} s ({r.cycles_per_s:.0f} '
              f'cycles/s); {r.compared} outputs compared: {verdict}')
    return 0 if r.matches else 1


def run_play(args: argparse.Namespace) -> int:
    """Republish inputs."""
    import rclpy

    from fikm_ros.nodes.play import play
    from fikm_ros.record.bag import read_bag
    bag = read_bag(args.file)
    rclpy.init()
    try:
        n = play(bag, args.topics, args.rate, not args.keep_stamps, args.wait, args.priority)
    finally:
        rclpy.try_shutdown()
    print(f'published {n} messages')
    return 0


def run_compare(args: argparse.Namespace) -> int:
    """Compare two runs."""
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.compare import ROWS, compare
    from fikm_ros.record.runs import series
    base, cand = series(read_bag(args.base)), series(read_bag(args.candidate))
    c = compare(base, cand, args.tolerance_cm)
    if args.plot:
        from fikm_ros.record.plot import plot_runs
        plot_runs([('base', base), ('candidate', cand)], args.plot, 'base vs candidate')
    if args.json:
        print(dumps({'base': c.base, 'candidate': c.candidate,
                     'command_diff_max': c.command_diff_max, 'worse': c.worse,
                     'within_tolerance': not c.worse}))
    else:
        fmt = (lambda v: '-' if v is None else f'{v:.4f}')
        print(table(['', 'base', 'candidate'],
                    [[label, fmt(c.base[k]), fmt(c.candidate[k])] for k, label in ROWS] +
                    [['largest joint-command difference', '', fmt(c.command_diff_max)]]))
        print('candidate is WORSE: ' + '; '.join(c.worse) if c.worse else
              f'candidate is within tolerance ({args.tolerance_cm:g} cm)')
    return 1 if c.worse else 0


def run_report(args: argparse.Namespace) -> int:
    """Plot one run."""
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.plot import plot_runs
    from fikm_ros.record.runs import series
    s = series(read_bag(args.file))
    out = plot_runs([('run', s)], args.output, args.file)
    m = s.metrics
    print(f'{out}: e_max {m.e_max * 100:.4f} cm, ē {m.e_avg * 100:.4f} cm, '
          f'e_ss {m.e_ss * 100:.4f} cm')
    return 0
