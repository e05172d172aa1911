"""``fikm payload``: torque saturation on the physics Panda, a payload it does not know."""
import argparse
from typing import Any

from fikm_ros.cli.table import dumps, table
from fikm_ros.errors import ConfigError
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS

MASSES = (0.001, 3.0, 5.0, 10.0, 15.0)  #: [kg] (the Panda is rated for 3)
HEADERS = ['payload [kg]', 'saturated cycles', 'e at line end', 'e_max held', 'e at end',
           'command reversals', 'arm turns']


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register payload."""
    p = sub.add_parser('payload', help='torque saturation: a fast line with a payload on the '
                                       'physics Panda',
                       description='Drive the physics Panda of example-robot-data (MuJoCo, '
                                   'gravity compensation on, the payload not compensated) '
                                   "with fikm_node's defaults along a fast line (36 cm/s) "
                                   'with each payload, then hold; print the saturation, the '
                                   'errors and whether the loop or the arm oscillates '
                                   '(sim/payload.py).')
    p.add_argument('--mass', type=float, action='append',
                   help='payload [kg] (repeatable; default: '
                        + ', '.join(f'{m:g}' for m in MASSES) + ')')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run_payload)


def run_payload(args: argparse.Namespace) -> int:
    """Print one row per payload (errors in mm)."""
    from fikm_ros.sim.payload import payload_run
    if not EXAMPLE_ROBOTS.exists():
        raise ConfigError('payload needs example-robot-data (make setup installs it)')
    masses = args.mass or list(MASSES)
    bad = [m for m in masses if not m > 0]
    if bad:
        raise ConfigError(f'--mass {bad[0]:g}: a payload is > 0 kg')
    runs = [payload_run(m) for m in masses]
    if args.json:
        print(dumps([r._asdict() for r in runs]))
        return 0
    rows: list[list[Any]] = [[r.mass_kg, r.saturated_cycles, r.e_line_end * 1000,
                              r.e_max * 1000, r.e_end * 1000, r.command_reversals,
                              r.arm_turns] for r in runs]
    print(table(HEADERS, rows))
    print('(errors in mm, of the tip; 250 cycles: 1 s of line, 4 s held; command reversals: '
          'sign changes of commanded joint velocities after the line, all joints; arm turns: '
          'the error falling, then rising again by over 1 mm)')
    return 0
