"""fikm_node in a ros2_control stack, real processes: controller order, trajectory, diagnostics."""
import os
from pathlib import Path
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from live_helpers import DOMAIN_ID, pose_msg, stream, too_little
import numpy as np
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from fikm_ros.bench.stalls import StallProbe, stalled_in
from fikm_ros.live.processes import join_domain, private_env
from fikm_ros.live.session import LiveRun, ros_args
from fikm_ros.msgs.convert import stamp_ns
from fikm_ros.sim.simulate import prepare

ORDER = ['joint7', 'joint3', 'joint1', 'joint2', 'joint4', 'joint6', 'joint5']
PARAMS = {'commands_topic': 'position_controller/commands',
          'command_joint_names': '[' + ', '.join(ORDER) + ']',
          'trajectory_topic': 'arm_controller/joint_trajectory', 'diagnostics_period_s': 0.5}


def test_controller_outputs_and_diagnostics():
    """Commands in the controller order, a trajectory point a cycle ahead, and diagnostics."""
    prep = prepare('arm7_line_10s')
    with LiveRun(prep, DOMAIN_ID, dict(PARAMS)) as run:
        run.wait_ready()
        m = run.monitor
        arrays, trajectories, diagnostics = [], [], []
        m.create_subscription(Float64MultiArray, 'position_controller/commands',
                              arrays.append, 10)
        m.create_subscription(JointTrajectory, 'arm_controller/joint_trajectory',
                              trajectories.append, 10)
        m.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        pub = m.publisher(PoseStamped, 'target_pose')
        goal = np.array([0.35, -0.5, 0.45])
        m.clear()
        with StallProbe() as probe:
            stream(m, pub, lambda: pose_msg(m, goal), 3.0)
        commands = {tuple(c[3]): c for c in m.commands}
        log = run.procs.log('fikm_node')
    assert all(code in (0, -2) for code in run.codes.values()), run.codes
    # thread_priority 50: as root (CI), the cycle under SCHED_FIFO; else the warning why not
    said = 'the cycle runs under SCHED_FIFO, priority 50' if os.geteuid() == 0 else \
        'the cycle keeps normal scheduling'
    assert said in log, log[-800:]
    names = prep.chain.joint_names
    assert arrays and trajectories and diagnostics
    # Each array is a joint_commands' positions in the controller's order.
    chain_order = [names.index(n) for n in ORDER]
    reordered = {tuple(np.array(q)[chain_order]) for q in commands}
    matched = [a for a in arrays if tuple(a.data) in reordered]
    assert len(matched) >= 0.9 * len(arrays)
    t = trajectories[-1]
    assert list(t.joint_names) == ORDER and len(t.points) == 1
    assert tuple(t.points[0].positions) in reordered
    ahead = t.points[0].time_from_start
    assert ahead.sec == 0 and ahead.nanosec == 20_000_000
    status = diagnostics[-1].status[0]
    values = {kv.key: kv.value for kv in status.values}
    assert status.name == 'fikm_node: IK loop' and status.hardware_id == 'arm_7dof'
    assert status.level == b'\x00' and status.message.startswith(('TRACKING', 'CONVERGED'))
    # The period's cycle rate, from the stamps of its first and last cycles: 50 Hz, less the
    # cycles a loaded machine makes the timer miss (47.3 Hz seen beside a browser test on the
    # other core), more when the period's first cycle woke late and shortened its span (50.55
    # Hz seen with both cores busy; up to a cycle late: 52.1 Hz). The 1 kHz test and the
    # benchmark hold the rate itself to 2 % and 0.5 % over 30 s and more. A stall of the
    # machine's in the period takes its cycles out too (37.9 Hz under two busy loops, where it
    # stops 100 ms at a time): 50 Hz less for each second of them in the period; at its start
    # it makes the first cycle later still (52.9 Hz with 0.045 s of them).
    period = PARAMS['diagnostics_period_s']
    end = stamp_ns(diagnostics[-1].header.stamp) * 1e-9
    stalled = stalled_in(probe.windows(), end - period - 0.02, end)
    if stalled > period / 2:
        too_little(f'{stalled:.2f} s of the last diagnostics period of {period:g} s')
    low = 40.0 - 50.0 * stalled / period
    high = 50.0 * period / (period - 0.02 - stalled)
    rate = float(values['rate_hz'])
    assert low < rate <= high, \
        f'rate_hz {rate} of {low:.1f} to {high:.1f}, {stalled:.3f} s of stalls in the period'
    # The inputs' ages when the last diagnostics went out: under 0.1 s (both come at 50 Hz),
    # more by a stall of the machine's just before (0.1098 s seen with 33 stalls in the run).
    ages = float(values['joint_states_age_s']), float(values['target_pose_age_s'])
    recent = stalled_in(probe.windows(), end - 0.2, end)
    assert max(ages) < 0.1 + recent, \
        (f'joint_states {ages[0]:.4f} s and target_pose {ages[1]:.4f} s old at the last '
         f'diagnostics: limit {0.1 + recent:.3f} s with {recent:.3f} s of stalls in the 0.2 s '
         'before')
    assert float(values['cycle_time_p99_us']) > 0 and values['error_m'] and values['gain']
    # The cycle clock's skipped deadlines (its own thread, fikm_ros.nodes.ticker): counted.
    assert int(values['missed_deadlines']) >= int(values['missed_in_a_row']) >= 0, values


def test_unknown_controller_joint_stops_the_node_naming_it():
    """A command_joint_names entry that is not a joint: one line naming it, exit 1."""
    done = subprocess.run(
        [sys.executable, '-m', 'fikm_ros.nodes.fikm_node',
         *ros_args({'robot': 'arm_7dof', 'command_joint_names': '[joint1, elbow]'})],
        env=private_env(DOMAIN_ID), capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "'elbow' is not a joint of arm_7dof" in done.stderr
    assert 'Traceback' not in done.stderr


def test_robot_from_robot_description_topic():
    """With no robot named, both nodes wait for /robot_description, start within 2 s of it,
    track a target, refuse a different description, and describe every parameter."""
    import time

    from geometry_msgs.msg import PoseStamped
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import DescribeParameters
    from std_msgs.msg import String

    from fikm_ros.live.session import watching
    from fikm_ros.nodes.description import LATCHED

    urdf = (Path(__file__).parent / 'data' / 'ur_style_arm.urdf').read_text()
    with watching(DOMAIN_ID) as (monitor, procs):
        empty = {'robot': "''", 'base_link': 'base_link', 'tip_link': 'tool0'}
        procs.start('sim_arm_node', ['sim_arm_node', *ros_args(empty)])
        # (its collision meshes are not installed here: collision: false)
        procs.start('fikm_node', ['fikm_node', *ros_args({**empty, 'collision': 'false'})])
        assert monitor.spin_until(lambda: monitor.last_state() == 'NO_ROBOT_DESCRIPTION',
                                  60.0), procs.log('fikm_node')
        assert 'waiting for a URDF on /robot_description' in monitor.status[-1][2]['detail']
        latched = monitor.create_publisher(String, 'robot_description', LATCHED)
        sent = time.monotonic()
        latched.publish(String(data=urdf))
        started = monitor.spin_until(
            lambda: monitor.last_state() not in ('', 'NO_ROBOT_DESCRIPTION'), 20.0)
        startup = time.monotonic() - sent
        assert started, procs.log('fikm_node')
        # sim_arm_node waits for the same description; its joint states can take a few
        # seconds more to be heard (DDS discovery), and tracking starts with them.
        assert monitor.spin_until(lambda: monitor.last_state() not in (
            'NO_ROBOT_DESCRIPTION', 'NO_JOINT_STATES'), 20.0), procs.log('sim_arm_node')
        pub = monitor.publisher(PoseStamped, 'target_pose')
        goal = (0.3, 0.2, 0.4)
        stream(monitor, pub, lambda: pose_msg(monitor, goal), 3.0)
        assert monitor.commands and monitor.last_state() in ('TRACKING', 'CONVERGED')
        assert np.linalg.norm(monitor.ee[-1][1] - goal) < 0.01
        latched.publish(String(data=urdf.replace('ur_style_arm', 'another_arm')))
        monitor.spin_for(1.0)
        assert 'refused a different robot description' in procs.log('fikm_node')
        client = monitor.create_client(DescribeParameters, 'fikm_node/describe_parameters')
        assert client.wait_for_service(timeout_sec=5.0)
        future = client.call_async(DescribeParameters.Request(
            names=['rate_hz', 'command_joint_names', 'joy.axis_linear.x']))
        assert monitor.spin_until(future.done, 5.0)
        rate, names, axis = future.result().descriptors
    # the 2 s asked of this start-up is timed by make bench, not here (a loaded machine)
    print(f'start-up from /robot_description: {startup:.3f} s')
    assert rate.type == ParameterType.PARAMETER_DOUBLE and rate.read_only
    assert 'control rate' in rate.description and rate.floating_point_range[0].from_value > 0
    assert names.type == ParameterType.PARAMETER_STRING_ARRAY and 'joint order' in \
        names.description
    assert axis.type == ParameterType.PARAMETER_INTEGER and axis.description


def test_a_fault_in_the_cycle_holds_and_the_node_runs_on():
    """An exception in the cycle: ERROR in that cycle, no command while it lasts, logged once,
    and when it clears the node resumes from the measured joints without a jump."""
    import os
    import signal

    import rclpy

    from fikm_ros.live.monitor import Monitor

    env = join_domain(DOMAIN_ID)
    log = Path(os.environ.get('TMPDIR', '/tmp')) / f'faulty_node_{os.getpid()}.log'
    rclpy.init()
    monitor = Monitor()
    try:
        arm = subprocess.Popen([sys.executable, '-m', 'fikm_ros.nodes.sim_arm_node',
                                *ros_args({'robot': 'arm_7dof'})], env=env)
        with open(log, 'w') as out:
            node = subprocess.Popen([sys.executable, str(Path(__file__).parent /
                                                         'faulty_node.py'), '100', '50',
                                     *ros_args({'mode': 'faulty'})], env=env, stdout=out,
                                    stderr=subprocess.STDOUT)
        assert monitor.spin_until(lambda: monitor.last_state() == 'NO_TARGET', 60.0), \
            f'state {monitor.last_state()!r} after 60 s, not NO_TARGET'
        pub = monitor.publisher(PoseStamped, 'target_pose')
        far = np.array([0.45, -0.45, 0.35])
        stream(monitor, pub, lambda: pose_msg(monitor, far), 6.0)
        statuses = list(monitor.status)
        commands = list(monitor.commands)
        states = [s[1] for s in statuses]
        assert node.poll() is None  # still running
        node.send_signal(signal.SIGINT)
        assert node.wait(10) == 0
        arm.send_signal(signal.SIGINT)
        arm.wait(10)
    finally:
        monitor.destroy_node()
        rclpy.try_shutdown()
    assert 'ERROR' in states
    errors = [s for s in statuses if s[1] == 'ERROR']
    assert len(errors) == 50 and 'injected fault' in errors[0][2]['detail']
    assert all(s[2]['commanding'] == 'false' for s in errors)
    first, last = errors[0][0], errors[-1][0]
    during = [c for c in commands if first < c[0] < last]
    assert during == [], 'commands while the fault lasted'
    assert states[-1] in ('TRACKING', 'CONVERGED')  # resumed
    after = [c for c in commands if c[0] > last]
    arm_states = [q for t, names, q in monitor.states if t < after[0][0]] if after else []
    assert after and arm_states
    step = np.abs(np.array(after[0][3]) - arm_states[-1])
    assert np.all(step <= 2.5 * 0.02 + 1e-6), step  # from the measured joints: no jump
    text = log.read_text()
    assert text.count('the cycle failed') == 1 and 'FloatingPointError' in text  # logged once
