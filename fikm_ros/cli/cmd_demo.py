"""``fikm demo``: the live demo (three processes over DDS), or the offline one."""
import argparse
import os
import sys
from typing import Any

from fikm_ros.cli.cmd_sim import HEADERS, PAPER_METHODS, _config, _line, arm_model, row
from fikm_ros.cli.table import table
from fikm_ros.errors import FikmError
from fikm_ros.loop import LOOPS
from fikm_ros.sim.scaled import prepare_any
from fikm_ros.teleop.params import default_parameters, teleop_config


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register demo."""
    d = sub.add_parser('demo', help='run a scenario live over DDS and compare with the paper',
                       description='Start sim_arm_node, fikm_node and target_player as three '
                                   'processes on a private ROS domain, play the scenario, and '
                                   "print the live tracking beside the offline simulator's and "
                                   "the paper's.")
    d.add_argument('--scenario', default='arm7_line_10s', help='scenario name')
    d.add_argument('--robot', help="the scenario scaled to this arm's workspace at its speed "
                   '(sim/scaled.py): panda, ur5 (example-robot-data) or a URDF path; the '
                   'scenario a line or the circle of the 7-DOF arm (default: its own robot)')
    d.add_argument('--base-link', help='with --robot: the base link (a URDF path: base_link)')
    d.add_argument('--tip-link', help='with --robot: the tip link (a URDF path: tool0)')
    d.add_argument('--input', choices=('pose', 'twist', 'joy'), default='pose',
                   help='what target_player sends (default pose)')
    d.add_argument('--domain-id', type=int, help='ROS_DOMAIN_ID (default: from the pid)')
    d.add_argument('--record', metavar='FILE', help="fikm_node's record_path: keep the run")
    d.add_argument('--offline', action='store_true', help='simulate only, no processes')
    d.add_argument('--arm-tau', type=float, default=0.0, metavar='S',
                   help="sim_arm_node's first-order lag [s] (default 0: the ideal arm)")
    d.add_argument('--arm-latency', type=float, default=0.0, metavar='S',
                   help="sim_arm_node's delay of the commands and of the joint states [s]")
    d.add_argument('--arm', choices=('model', 'physics'), default='model',
                   help="model: sim_arm_node's ideal or lagging arm (default); physics: the "
                        'robot in MuJoCo under position servos')
    d.add_argument('--loop', choices=LOOPS, help="fikm_node's loop (default: the node's, "
                   'commanded)')
    d.add_argument('--view', action='store_true',
                   help='also start fikm_view and print its URL: the arm live in the browser')
    d.add_argument('--view-port', type=int, default=8080, help="fikm_view's port (8080)")
    d.add_argument('--view-hold', type=float, default=-1.0, metavar='S',
                   help='with --view: keep everything running this long after the path, to '
                        'drag the gizmo (default -1: until Ctrl-C)')
    d.set_defaults(run=run_demo)


def run_demo(args: argparse.Namespace) -> int:
    """Run the demo; exit 0 when every process ran and ended cleanly."""
    prep = prepare_any(args.scenario, args.robot, args.base_link, args.tip_link)
    sc = prep.scenario
    print(f'{sc.name}: {sc.description}')
    print(f'robot {prep.chain.name}, path {sc.length:.3f} m in {sc.duration:g} s at '
          f'{sc.rate_hz:g} Hz\n')
    arm = arm_model(args)
    if args.offline:
        rows = [_line(row(prep, label, _config(m, ff), arm)) for label, m, ff in PAPER_METHODS]
        print(table(HEADERS, rows) + '\n(errors in cm)')
        return 0
    from fikm_ros.live.session import LiveRun  # imports rclpy
    node = {**default_parameters('fikm_node'), 'robot': sc.robot}
    if prep.urdf is not None:
        node.update(base_link=prep.chain.base_frame, tip_link=prep.chain.tip_frame)
    if args.loop:
        node['loop'] = args.loop
    config = teleop_config(node, prep.chain).controller  # the node's own options
    offline = row(prep, 'fikm (offline)', config, arm)
    domain = args.domain_id if args.domain_id is not None else 1 + os.getpid() % 100
    print(f'starting sim_arm_node, fikm_node, target_player on ROS_DOMAIN_ID={domain} ...',
          flush=True)
    extra = {'pose': [], 'twist': ['--twist'], 'joy': ['--joy']}[args.input]
    params: dict[str, object] = {'record_path': args.record} if args.record else {}
    if args.loop:
        params['loop'] = args.loop
    if not arm.ideal:
        kind = 'physics (MuJoCo)' if arm.physics else f'lag tau {arm.tau_s:g} s'
        print(f'sim_arm_node: {kind}, latency {arm.latency_s:g} s each way; '
              f'fikm_node loop {config.loop}', flush=True)
    view = args.view_port if args.view else None
    with LiveRun(prep, domain, params, arm=arm, view_port=view) as live:
        live.wait_ready()
        if view is not None:
            print(f'fikm_view: open http://127.0.0.1:{view}/ in a browser', flush=True)
        print(f'playing {sc.duration + 1.0 + live.settle_s:g} s of targets ({args.input}) ...',
              flush=True)
        code = live.play(*extra)
        if code != 0:
            raise FikmError(f'target_player exited {code}:\n{live.procs.log("target_player")}')
        m = live.metrics()
        rate = live.command_rate(sc.duration)
        cm = (lambda v: None if v is None else round(v * 100, 4))
        live_row = dict(offline, method=f'fikm (live, {args.input})', e_max_cm=cm(m.e_max),
                        e_avg_cm=cm(m.e_avg), e_ss_cm=cm(m.e_ss), converge_1mm_s=m.converge_1mm)
        seen = [live_row]
        if not arm.ideal:  # the arm read where the simulator reads it (LiveRun.arm_tracking)
            a = live.metrics(live.arm_tracking())
            seen.append(dict(offline, method=f'fikm (live, {args.input}, arm states)',
                             e_max_cm=cm(a.e_max), e_avg_cm=cm(a.e_avg), e_ss_cm=cm(a.e_ss),
                             converge_1mm_s=a.converge_1mm))
        print(table(HEADERS, [_line(r) for r in seen] + [_line(offline)]))
        print(f'(errors in cm; joint_commands at {rate:.2f} Hz; logs in {live.procs.log_dir})',
              flush=True)
        if view is not None and args.view_hold != 0:
            hold = 'until Ctrl-C' if args.view_hold < 0 else f'for {args.view_hold:g} s'
            print(f'the view stays at http://127.0.0.1:{view}/ {hold}: drag the gizmo at the '
                  'tip to move the arm', flush=True)
            _hold(live.monitor, args.view_hold)
    bad = {k: v for k, v in live.codes.items() if v not in (0, -2)}
    if bad:
        print(f'processes did not stop cleanly: {bad}', file=sys.stderr)
        return 1
    return 0


def _hold(monitor: Any, seconds: float) -> None:
    """Keep the run going for seconds (< 0: until Ctrl-C), the monitor listening."""
    try:
        if seconds < 0:
            while True:
                monitor.spin_for(1.0)
        monitor.spin_for(seconds)
    except KeyboardInterrupt:
        print('stopping', flush=True)
