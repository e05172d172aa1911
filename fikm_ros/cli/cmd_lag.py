"""``fikm lag``: the paper's scenarios on arms that lag and answer late (sim/lag.py)."""
import argparse
from typing import Any

from fikm_ros.cli.table import dumps, table
from fikm_ros.errors import ConfigError
from fikm_ros.loop import LOOPS
from fikm_ros.sim.lag import LATENCIES, SCENARIOS, TAUS, Cell, matrix
from fikm_ros.sim.scaled import SOURCES
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS

HEADERS = ['scenario', 'tau [s]', 'latency [s]', 'e_avg', 'bound', 'e_max', 'to 1mm [s]',
           'bound [s]', 'speed', 'ideal', 'accel', 'limit', 'arm_latency_s', 'arm_lag_s',
           'met']


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register lag."""
    p = sub.add_parser('lag', help="the scenarios on lagging, late arms, with fikm_node's loop",
                       description='Simulate each scenario on the ideal arm and on arms with '
                                   f'a first-order lag tau in {list(TAUS)} s and a latency in '
                                   f"{list(LATENCIES)} s each way, with fikm_node's default "
                                   'loop, and check each against the targets of sim/lag.py.')
    p.add_argument('--scenario', action='append', help='only these (repeatable); default: '
                   + ', '.join(SCENARIOS) + ' (with --robot: ' + ', '.join(SOURCES) + ')')
    p.add_argument('--loop', choices=LOOPS, help="fikm_node's loop parameter (default: the "
                   "node's)")
    p.add_argument('--feedforward', action='store_true',
                   help="fikm_node's feedforward (from the pose stream's motion)")
    p.add_argument('--anticipate', nargs='?', const='fixed', choices=('fixed', 'auto'),
                   help="with --feedforward: anticipate_s = each arm's tau + 2 latency "
                        "(fixed, the default), or auto (the delay measured on line)")
    p.add_argument('--arm', choices=('lag', 'physics'), default='lag',
                   help='lag: the first-order arms (default); physics: the robot in MuJoCo '
                        'under position servos at each latency, tau its effective lag from a '
                        'step response')
    p.add_argument('--robot', choices=('panda', 'ur5'),
                   help="the scenarios scaled to this arm's workspace at Table III's speeds "
                        '(sim/scaled.py; the URDF of example-robot-data, a test dependency): '
                        + ', '.join(SOURCES))
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run_lag)


def _row(c: Cell) -> list[Any]:
    """Return a table row (errors in cm)."""
    failed = [k for k, ok in c.ok.items() if not ok]
    return [c.scenario, c.tau_s, c.latency_s, c.e_avg * 100, c.e_avg_bound * 100,
            c.e_max * 100, c.settle_1mm, c.settle_bound, c.speed_peak, c.speed_peak_ideal,
            c.accel_peak, c.accel_limit, c.arm_latency_s, c.arm_lag_s,
            'yes' if not failed else 'NO: ' + ', '.join(failed)]


def run_lag(args: argparse.Namespace) -> int:
    """Print the matrix; exit 1 when a target is missed."""
    options: dict[str, object] = {'loop': args.loop} if args.loop else {}
    if args.feedforward:
        options['feedforward'] = True
    lead = 'auto' if args.anticipate == 'auto' else bool(args.anticipate)
    if args.robot is not None and not EXAMPLE_ROBOTS.exists():
        raise ConfigError('--robot needs example-robot-data (make setup installs it)')
    cells = matrix(tuple(args.scenario) if args.scenario else None, lead,
                   args.arm == 'physics', args.robot, **options)
    if args.json:
        print(dumps([dict(c._asdict(), ok=c.ok) for c in cells]))
    else:
        print(table(HEADERS, [_row(c) for c in cells]))
        print('(errors in cm; speed: peak joint speed [rad/s]; accel: largest change of a '
              'commanded joint velocity per cycle, x rate [rad/s²]; arm_latency_s, arm_lag_s: '
              "fikm_node's estimates of the arm's latency, both ways, and of its first-order "
              "lag at the end of the run [s]; their sum is anticipate_s: auto's lead)")
    return 0 if all(all(c.ok.values()) for c in cells) else 1
