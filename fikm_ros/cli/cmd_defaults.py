"""``fikm defaults``: the study that chose fikm_node's defaults (sim/defaults.py)."""
import argparse
import sys

from fikm_ros.cli.table import dumps, table

HEADERS = ['candidate', 'ē / DLS', 'settled', 'wrist-line speed', 'lag cells', 'jog off-axis',
           'turn: tip moved']


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register defaults."""
    p = sub.add_parser('defaults', help="the study that chose fikm_node's defaults",
                       description="Run candidate loops (fikm_node's parameters with a few "
                                   'changed) through the singularity study (quick form, '
                                   'limits on), the lag matrix and the tool-frame jogs on '
                                   'the UR5, Panda and Kinova; print a row each. About a '
                                   'minute.')
    p.add_argument('--json', action='store_true', help='print JSON rows')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the study and print it."""
    from fikm_ros.sim.defaults import study
    rows = study(progress=lambda s: print(s, file=sys.stderr))
    if args.json:
        print(dumps(rows))
        return 0
    print(table(HEADERS, [[r['candidate'], round(r['e_avg_over_dls'], 3),
                           f'{r["settled"]} of {r["paths"]}', round(r['wrist_line_speed'], 3),
                           f'{r["lag_cells_met"]} of {r["lag_cells"]}',
                           round(r['jog_off_axis_deg'], 3), round(r['turn_tip_mm'], 3)]
                          for r in rows]))
    print("(ē / DLS: the worst ē over DLS λ 0.05's on the paths the arm can follow; settled: "
          'paths within 1 mm 0.3 s after their end; wrist-line speed: the peak joint speed '
          '[rad/s] on the wrist lines; lag cells: those meeting every target; jog off-axis '
          '[deg] and turn: tip moved [mm]: the worst of the three arms)')
    return 0
