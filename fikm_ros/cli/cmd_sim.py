"""``fikm sim`` and ``fikm paper``: the paper's simulations (Sec. IV-C/D)."""
import argparse
import sys
from typing import Any

from fikm_ros.cli.table import dumps, table
from fikm_ros.controller import ControllerConfig
from fikm_ros.errors import ConfigError
from fikm_ros.gain import READINGS, GainConfig
from fikm_ros.loop import LOOPS, MEASURED
from fikm_ros.mapping import METHODS, rulebases_for
from fikm_ros.sim.metrics import command_accel_peak
from fikm_ros.sim.scenario import scenario_names
from fikm_ros.sim.simulate import IDEAL, ArmModel, Prepared, prepare, simulate

#: The rows of ``fikm paper``: label, method, feed-forward.
PAPER_METHODS = (('fikm', 'fikm', False), ('fikm+ff', 'fikm', True), ('dls', 'dls', False))


def add_arm_options(p: argparse.ArgumentParser) -> None:
    """Add the options of the simulated arm and of the loop that drives it."""
    p.add_argument('--arm-tau', type=float, default=0.0, metavar='S',
                   help='the arm follows through a first-order lag of this time constant '
                        '[s] (default 0: the ideal arm of the paper)')
    p.add_argument('--arm-latency', type=float, default=0.0, metavar='S',
                   help='transport delay of the commands and of the joint states [s]')
    p.add_argument('--arm', choices=('model', 'physics'), default='model',
                   help='model: the ideal or lagging arm of --arm-tau (default); physics: '
                        'the robot in MuJoCo under position servos, its links solid '
                        'cylinders of 4 cm radius of water')
    p.add_argument('--loop', choices=LOOPS, default=MEASURED,
                   help="step from the measured joints (the paper's, default) or from the "
                        'last command (for an arm that lags)')
    p.add_argument('--anticipate', type=float, default=0.0, metavar='S',
                   help="with --feedforward: aim this far ahead along the target's velocity "
                        "[s], about the arm's tau + 2 latency (default 0: off)")
    p.add_argument('--acceleration', type=float, default=0.0, metavar='A',
                   help='joint acceleration limit [/s²] where the robot file gives none '
                        '(default 0: off, as in the paper)')
    p.add_argument('--iterations', type=int, default=1, metavar='N',
                   help="mapping iterations a cycle (default 1: the paper's one step; "
                        "fikm_node's default is 50)")
    p.add_argument('--gain-reading', choices=READINGS, default=READINGS[0],
                   help="how Fig. 5 is read (default average, paper mode; fikm_node's "
                        'default is relative): see fikm readings')


def arm_model(args: argparse.Namespace) -> ArmModel:
    """Return the simulated arm the options ask for."""
    if not (args.arm_tau >= 0 and args.arm_latency >= 0):
        raise ConfigError(f'--arm-tau {args.arm_tau:g} and --arm-latency '
                          f'{args.arm_latency:g} must be >= 0')
    return ArmModel(args.arm_tau, args.arm_latency, physics=getattr(args, 'arm', '') ==
                    'physics')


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
    add_arm_options(p)
    p.add_argument('--record', metavar='FILE',
                   help='also write the run as an MCAP bag like fikm_node records')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run_sim)
    q = sub.add_parser('paper', help="reproduce the paper's Sec. IV-C/D and Table III",
                       description='Simulate every bundled scenario with FIKM as in the paper, '
                                   'FIKM with feed-forward and DLS; print ours beside the paper.')
    add_arm_options(q)
    q.add_argument('--json', action='store_true', help='print JSON')
    q.set_defaults(run=run_paper)
    r = sub.add_parser('readings', help='Sec. II-F read again: every reading of Fig. 5',
                       description="Simulate the Table III lines and the paper's paths in "
                                   'paper mode under every reading of Fig. 5 tried; print ē, '
                                   'e_max and when e_max happens.')
    r.add_argument('--json', action='store_true', help='print JSON')
    r.set_defaults(run=run_readings)


def _config(method: str, feedforward: bool, gain: GainConfig = GainConfig(),
            args: argparse.Namespace | None = None) -> ControllerConfig:
    """Return the controller options of a simulation (loop and limits from args)."""
    loop = args.loop if args is not None else MEASURED
    accel = args.acceleration if args is not None else 0.0
    anticipate = args.anticipate if args is not None and feedforward else 0.0
    iterations = getattr(args, 'iterations', 1) if args is not None else 1
    return ControllerConfig(method=method, feedforward=feedforward, gain=gain, loop=loop,
                            acceleration=(accel,) if accel else None, anticipate_s=anticipate,
                            iterations=iterations)


def row(prep: Prepared, label: str, config: ControllerConfig,
        arm: ArmModel = IDEAL) -> dict[str, Any]:
    """Simulate and return one result row in the JSON form of ``fikm paper``."""
    rbs = rulebases_for(prep.chain, prep.chain.task, config.method)
    run = simulate(prep, config, rbs, arm)
    m = run.metrics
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
        'command_accel_peak': round(command_accel_peak(run.velocity, prep.scenario.rate_hz), 4),
        'arm_tau_s': arm.tau_s, 'arm_latency_s': arm.latency_s, 'loop': config.loop,
    }


HEADERS = ['scenario', 'method', 'e_max', 'paper', 'e_avg', 'paper', 'e_ss', 'paper',
           'to 1mm [s]']


def _line(r: dict[str, Any]) -> list[Any]:
    """Return a table row of a result row (errors in cm)."""
    return [r['scenario'], r['method'], r['e_max_cm'], r['paper_e_max_cm'], r['e_avg_cm'],
            r['paper_e_avg_cm'], r['e_ss_cm'], r['paper_e_ss_cm'], r['converge_1mm_s']]


def run_sim(args: argparse.Namespace) -> int:
    """Simulate one scenario."""
    gain = GainConfig(not args.no_adaptive_gain, not args.no_oscillation, not args.no_filters,
                      args.gain_reading)
    prep = prepare(args.scenario)
    config, arm = _config(args.method, args.feedforward, gain, args), arm_model(args)
    r = row(prep, args.method + ('+ff' if args.feedforward else ''), config, arm)
    if args.record:
        from fikm_ros.record.sim_record import record_scenario
        cycles = record_scenario(prep, config, args.record, arm)
        print(f'recorded {cycles} cycles to {args.record}', file=sys.stderr)
    print(dumps(r) if args.json else table(HEADERS, [_line(r)]) + '\n(errors in cm)')
    return 0


def run_paper(args: argparse.Namespace) -> int:
    """Simulate every scenario with the paper's methods."""
    rows, arm = [], arm_model(args)
    for name in scenario_names():
        prep = prepare(name)
        for label, method, ff in PAPER_METHODS:
            gain = GainConfig(reading=args.gain_reading)
            rows.append(row(prep, label, _config(method, ff, gain, args), arm))
    if args.json:
        print(dumps(rows))
    else:
        if not arm.ideal:
            kind = 'physics (MuJoCo)' if arm.physics else f'lag tau {arm.tau_s:g} s'
            print(f'arm: {kind}, latency {arm.latency_s:g} s each way; loop '
                  f'{args.loop}; acceleration {args.acceleration:g} (0: off)')
        print(table(HEADERS, [_line(r) for r in rows]))
        print('(errors in cm; "paper" columns from Eq. 33-41 and Table III; - where none)')
    return 0


def run_readings(args: argparse.Namespace) -> int:
    """Print every reading of Fig. 5 on the Table III lines, beside the paper's."""
    from fikm_ros.sim.readings import PAPER_TABLE_III, TRIED, study
    rows = []
    for i, reading in enumerate(TRIED):
        print(f'[{i + 1}/{len(TRIED)}] {reading.label} ...', file=sys.stderr)
        rows += study((reading,))
    if args.json:
        print(dumps(rows))
        return 0
    paper = ['paper', *[f'{e:.2f} / {m:.2f}' for e, m in PAPER_TABLE_III], '1.78', '',
             '< 1', '< 1']
    lines = [[r['reading'], *[f"{x['e_avg_cm']:.2f} / {x['e_max_cm']:.2f} @ {x['t_e_max_s']:g}"
                              for x in r['lines']], f"{r['e_avg_growth']:.2f}",
              f"{r['worst_vs_paper']:.2f}", _s(r['step2_1mm_s']), _s(r['step4_0_1mm_s'])]
             for r in rows]
    print(table(['reading', '10 s: ē / e_max @ t [cm, s]', '5 s', '2 s', 'ē 2 s / 10 s',
                 'worst ē / paper', '2-DOF step 1 mm [s]', '4-DOF step 0.1 mm [s]'],
                [paper] + lines))
    return 0


def _s(v: float | None) -> str:
    """A settle time, or 'no' for a run that never settled."""
    return 'no' if v is None else f'{v:.2f}'
