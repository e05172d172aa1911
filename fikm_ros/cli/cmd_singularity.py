"""``fikm singularity``: paths through and near singular configurations (sim/singularity.py)."""
import argparse
import sys
from typing import Any

from fikm_ros.cli.table import dumps, table

HEADERS = ['robot', 'path', 'method', 'e_max off', 'on', 'e_avg off', 'on', 'speed off', 'on',
           'to 1mm off', 'on']


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register singularity."""
    p = sub.add_parser('singularity', help='the paper\'s "robust at or near singular '
                                           'configurations", put to the test',
                       description='Track paths through and near singular configurations '
                                   '(planar_2dof stretched and folded, puma560 wrist and '
                                   'shoulder, arm_7dof near stretch, UR5 wrist where '
                                   'example-robot-data is installed) with fikm (one step a '
                                   "cycle, the paper's), fikm 50 (iterated to convergence "
                                   "within the cycle, fikm_node's default), fikm-direct, "
                                   'dls (λ 0.01, 0.05), pinv and transpose, joint limits off '
                                   'and on.')
    p.add_argument('--quick', action='store_true',
                   help='hold each end 1 s, not 3 s (the same figures but later settling)')
    p.add_argument('--json', action='store_true', help='print JSON rows')
    p.add_argument('--plot', metavar='FILE', help='also write a PNG of e_max and joint speed')
    p.set_defaults(run=run)


def _pairs(rows: list[dict[str, Any]]) -> list[list[Any]]:
    """One table row per robot, path and method: limits off beside on."""
    by = {(r['robot'], r['path'], r['method'], r['limits']): r for r in rows}
    out = []
    for (robot, path, method, limits), r in by.items():
        if limits != 'off':
            continue
        on = by[(robot, path, method, 'on')]
        line: list[Any] = [robot, path, method]
        for key in ('e_max_cm', 'e_avg_cm', 'joint_speed_peak', 'settle_1mm_s'):
            line += ['no' if v is None else v for v in (r[key], on[key])]
        out.append(line)
    return out


def run(args: argparse.Namespace) -> int:
    """Run the study and print it."""
    from fikm_ros.sim.singularity import QUICK_SETTLE_S, SETTLE_S, study
    rows = study(args.quick, progress=lambda s: print(s, file=sys.stderr))
    if args.plot:
        from fikm_ros.sim.singularity_plot import plot_study
        print(f'wrote {plot_study(rows, args.plot)}', file=sys.stderr)
    if args.json:
        print(dumps(rows))
        return 0
    print(table(HEADERS, _pairs(rows)))
    settle = QUICK_SETTLE_S if args.quick else SETTLE_S
    print(f'(errors in cm; speed: peak joint speed [rad/s]; to 1mm: time after the path until '
          f'the error stays below 1 mm, "no": not within the {settle:g} s that follow)')
    return 0
