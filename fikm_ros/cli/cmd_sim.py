"""``fikm sim`` and ``fikm paper``: the paper's simulations (Sec. IV-C/D)."""
import argparse
import sys
from typing import Any

from fikm_ros.cli.table import dumps, table
from fikm_ros.controller import ControllerConfig
from fikm_ros.fuzzy.robot_rules import rulebases_for
from fikm_ros.gain import GainConfig
from fikm_ros.mapping import METHODS
from fikm_ros.sim.scenario import scenario_names
from fikm_ros.sim.simulate import Prepared, prepare, simulate

#: The rows of ``fikm paper``: label, method, feed-forward.
PAPER_METHODS = (('fikm', 'fikm', False), ('fikm+ff', 'fikm', True), ('dls', 'dls', False))


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Register sim and paper."""
    p = sub.add_parser('sim', help='simulate one scenario closed loop',
                       description='Simulate a scenario of Sec. IV at f_c = 50 Hz with the arm '
                                   'following the commanded joints, and print its metrics.')
    p.add_argument('--scenario', required=True, help=f'one of: {", ".join(scenario_names())}')
    p.add_argument('--method', default='fikm', choices=METHODS,
                   help='fikm (indirect, closed form), fikm-direct / fikm-rules (through the '
                        'direct rule base), or a baseline')
    p.add_argument('--feedforward', action='store_true', help='beyond the paper: feed-forward')
    for name in ('adaptive-gain', 'oscillation', 'filters'):
        p.add_argument(f'--no-{name}', action='store_true', help=f'switch off the {name} '
                       '(Sec. II-F), for the ablation of Sec. V-A')
    p.add_argument('--record', metavar='FILE',
                   help='also write the run as an MCAP bag like fikm_node records')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run_sim)
    q = sub.add_parser('paper', help="reproduce the paper's Sec. IV-C/D and Table III",
                       description='Simulate every bundled scenario with FIKM as in the paper, '
                                   'FIKM with feed-forward and DLS; print ours beside the paper.')
    q.add_argument('--json', action='store_true', help='print JSON')
    q.set_defaults(run=run_paper)


def _config(method: str, feedforward: bool, gain: GainConfig = GainConfig()) -> ControllerConfig:
    """Return the controller options of a simulation."""
    return ControllerConfig(method=method, feedforward=feedforward, gain=gain)


def row(prep: Prepared, label: str, config: ControllerConfig) -> dict[str, Any]:
    """Simulate and return one result row in the JSON form of ``fikm paper``."""
    rbs = rulebases_for(prep.chain, prep.chain.task, config.method)
    m = simulate(prep, config, rbs).metrics
    sc = prep.scenario
    cm = (lambda v: None if v is None else round(v * 100, 4))
    return {
        'scenario': sc.name, 'method': label, 'e_max_cm': cm(m.e_max), 'e_avg_cm': cm(m.e_avg),
        'e_ss_cm': cm(m.e_ss), 'paper_e_max_cm': sc.paper['e_max_cm'],
        'paper_e_avg_cm': sc.paper['e_avg_cm'], 'paper_e_ss_cm': sc.paper['e_ss_cm'],
        'converge_1mm_s': m.converge_1mm, 'converge_0_1mm_s': m.converge_01mm,
        'length_m': round(sc.length, 4), 'duration_s': sc.duration,
        'joint_speed_peak': round(m.joint_speed_peak, 4),
        'joint_accel_peak': round(m.joint_accel_peak, 4),
    }


HEADERS = ['scenario', 'method', 'e_max', 'paper', 'e_avg', 'paper', 'e_ss', 'paper',
           'to 1mm [s]']


def _line(r: dict[str, Any]) -> list[Any]:
    """Return a table row of a result row (errors in cm)."""
    return [r['scenario'], r['method'], r['e_max_cm'], r['paper_e_max_cm'], r['e_avg_cm'],
            r['paper_e_avg_cm'], r['e_ss_cm'], r['paper_e_ss_cm'], r['converge_1mm_s']]


def run_sim(args: argparse.Namespace) -> int:
    """Simulate one scenario."""
    gain = GainConfig(not args.no_adaptive_gain, not args.no_oscillation, not args.no_filters)
    prep = prepare(args.scenario)
    config = _config(args.method, args.feedforward, gain)
    r = row(prep, args.method + ('+ff' if args.feedforward else ''), config)
    if args.record:
        from fikm_ros.record.sim_record import record_scenario
        cycles = record_scenario(prep, config, args.record)
        print(f'recorded {cycles} cycles to {args.record}', file=sys.stderr)
    print(dumps(r) if args.json else table(HEADERS, [_line(r)]) + '\n(errors in cm)')
    return 0


def run_paper(args: argparse.Namespace) -> int:
    """Simulate every scenario with the paper's methods."""
    rows = []
    for name in scenario_names():
        prep = prepare(name)
        for label, method, ff in PAPER_METHODS:
            rows.append(row(prep, label, _config(method, ff)))
    if args.json:
        print(dumps(rows))
    else:
        print(table(HEADERS, [_line(r) for r in rows]))
        print('(errors in cm; "paper" columns from Eq. 33-41 and Table III; - where none)')
    return 0
