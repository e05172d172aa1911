"""fikm_node, sim_arm_node and target_player as real processes over DDS."""
import threading
import time

import numpy as np
import pytest

pytest.importorskip('rclpy')

from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402
from live_helpers import (  # noqa: E402
    DOMAIN_ID,
    all_commands_finite,
    ee_now,
    gaps_outside,
    joy_msg,
    judged_rate,
    pose_msg,
    stream,
    twist_msg,
)
from sensor_msgs.msg import JointState, Joy  # noqa: E402
from std_srvs.srv import SetBool  # noqa: E402

from fikm_ros.bench.stalls import StallProbe  # noqa: E402
from fikm_ros.cli.cmd_sim import row  # noqa: E402
from fikm_ros.controller import ControllerConfig  # noqa: E402
from fikm_ros.live.session import LiveRun  # noqa: E402
from fikm_ros.sim.simulate import prepare  # noqa: E402
from fikm_ros.teleop.joy import JoyConfig, twist_to_joy  # noqa: E402

REACHABLE = np.array([0.45, -0.45, 0.35])


@pytest.fixture(scope='module')
def live():
    """sim_arm_node and fikm_node for arm_7dof on this run's private domain."""
    with LiveRun(prepare('arm7_line_10s'), DOMAIN_ID) as run:
        run.wait_ready()
        yield run
    assert all(code in (0, -2) for code in run.codes.values()), run.codes


def test_commands_at_50_hz(live):
    """While tracking, joint_commands come at 50 Hz within 2 % over 5 s.

    Where the machine itself did not stop (StallProbe beside the run): a stall of the
    virtual machine stops every process, and a 50 Hz loop loses its ticks in it. (The probe
    started after a first stream once took over the target's 0.5 s timeout: the node held,
    and a holding node commands nothing.)
    """
    from diagnostic_msgs.msg import DiagnosticArray

    from fikm_ros.msgs.convert import status_values
    m = live.monitor
    missed: list[int] = []  # the node's own count of deadlines skipped, on /diagnostics
    diagnostics = m.create_subscription(DiagnosticArray, '/diagnostics', lambda a: missed.extend(
        int(status_values(s).get('missed_deadlines', -1)) for s in a.status
        if s.name.startswith('fikm_node')), 10)
    pub = m.publisher(PoseStamped, 'target_pose')
    here = ee_now(m) if m.ee else REACHABLE
    with StallProbe() as probe:  # first: its start takes the test's thread (0.5 s loaded)
        stream(m, pub, lambda: pose_msg(m, here), 1.0)
        m.clear()
        cleared = m.get_clock().now().nanoseconds
        stream(m, pub, lambda: pose_msg(m, here), 5.0)
    # Those stamped since (a command taken late from the queue may be older).
    stamps = np.array(sorted(c[1] for c in m.commands if c[1] >= cleared)) * 1e-9
    span = stamps[-1] - stamps[0] if len(stamps) else 0.0
    assert span >= 4.5, f'commands over {span:.2f} s of the 5 s stream; states {m.status[-1:]}'
    rate = judged_rate(stamps, probe)
    states = sorted({s[1] for s in m.status})
    sent_gap, sent_at = m.longest_send_gap()
    m.destroy_subscription(diagnostics)
    assert abs(rate - 50.0) <= 1.0, (
        f"{rate:.2f} Hz outside {len(probe.windows())} stalls, asked 50 +- 1; the commands' "
        f"{gaps_outside(stamps, probe)}; states {states}; the test's longest pause in "
        f"sending {1e3 * sent_gap:.0f} ms at {sent_at - stamps[0]:.2f} s; the node's missed "
        f'deadlines {missed}')


def test_the_monitor_listens_under_sched_fifo(live):
    """As root (CI), the monitor's DDS threads run SCHED_FIFO below the nodes' loops (so a busy
    machine never starves what the tests hear), and only those threads."""
    import os

    from fikm_ros.live.monitor import PRIORITY
    from fikm_ros.nodes.realtime import process_threads, thread_name
    names = {tid: thread_name(tid) for tid in process_threads()}
    dds = [tid for tid, name in names.items() if name.startswith('dds.')]
    assert dds, names
    expected = (os.SCHED_FIFO, PRIORITY) if os.geteuid() == 0 else (os.SCHED_OTHER, 0)
    got = {t: (os.sched_getscheduler(t), os.sched_getparam(t).sched_priority) for t in dds}
    wrong = [f'{names[t]} {policy}/{priority}' for t, (policy, priority) in got.items()
             if (policy, priority) != expected]
    assert not wrong, (f'{len(wrong)} of {len(dds)} DDS threads not at policy/priority '
                       f'{expected[0]}/{expected[1]}: {", ".join(wrong)}')
    main = threading.main_thread().native_id
    assert os.sched_getscheduler(main) == os.SCHED_OTHER  # the test's own work: normal


def test_sim_arm_markers_come_to_a_listener(live):
    """sim_arm_node's ~/markers (built only while somebody listens): the arm as a line strip
    from the base through the joints' origins to the tip, at the joints it publishes."""
    from visualization_msgs.msg import Marker, MarkerArray

    from fikm_ros.kinematics.fk import Kinematics
    m = live.monitor
    got = []
    sub = m.create_subscription(MarkerArray, 'sim_arm_node/markers', got.append, 10)
    try:
        assert m.spin_until(lambda: len(got) >= 5, 30.0), f'{len(got)} MarkerArray in 30 s'
    finally:
        m.destroy_subscription(sub)
    strip = got[-1].markers[0]
    assert strip.type == Marker.LINE_STRIP and len(strip.points) == live.prep.chain.n + 2
    tip = Kinematics(live.prep.chain).fk(np.array(m.states[-1][2])).position
    end = strip.points[-1]
    assert np.linalg.norm(np.array([end.x, end.y, end.z]) - tip) < 0.02, (end, tip)


def test_pose_target_reached_within_2_s(live):
    """A reachable pose target is reached within 1 mm in 2 s."""
    m = live.monitor
    pub = m.publisher(PoseStamped, 'target_pose')
    m.clear()
    stream(m, pub, lambda: pose_msg(m, REACHABLE), 2.0)
    assert np.linalg.norm(ee_now(m) - REACHABLE) < 1e-3


def test_target_in_another_frame_is_rejected(live):
    """A target in a frame the model does not have is rejected, naming the ones it has."""
    m = live.monitor
    pub = m.publisher(PoseStamped, 'target_pose')
    m.clear()
    stream(m, pub, lambda: pose_msg(m, REACHABLE + 0.1, frame='world'), 0.5)
    rejected = [s for s in m.status if s[1] == 'INPUT_REJECTED']
    assert rejected and "'world'" in rejected[-1][2]['detail']
    assert 'frames: base_link, link1' in rejected[-1][2]['detail']
    assert np.linalg.norm(ee_now(m) - REACHABLE) < 2e-3  # the arm did not go there


def test_nan_target_is_rejected_and_nothing_nan_published(live):
    """A NaN target is rejected; no NaN ever appears in a command."""
    m = live.monitor
    pub = m.publisher(PoseStamped, 'target_pose')
    m.clear()
    stream(m, pub, lambda: pose_msg(m, (float('nan'), 0.0, 0.4)), 0.5)
    assert any(s[1] == 'INPUT_REJECTED' and 'non-finite' in s[2]['detail'] for s in m.status)
    assert all_commands_finite(m)


def test_stale_target_holds(live):
    """A target that stops coming goes stale after 0.5 s and the commands stop."""
    m = live.monitor
    pub = m.publisher(PoseStamped, 'target_pose')
    stream(m, pub, lambda: pose_msg(m, REACHABLE), 0.5)
    m.clear()
    m.spin_for(1.5)
    assert m.last_state() == 'STALE_TARGET'
    late = [c for c in m.commands if c[0] > m.status[-1][0] - 0.8e9]
    assert late == []


def test_twist_moves_along_it(live):
    """A twist along -y moves the end-effector along -y."""
    m = live.monitor
    pub = m.publisher(TwistStamped, 'target_twist')
    start = ee_now(m)
    stream(m, pub, lambda: twist_msg(m, (0.0, -0.05, 0.0)), 1.5)
    moved = ee_now(m) - start
    assert moved[1] < -0.05 and np.linalg.norm(moved[[0, 2]]) < 0.01, moved


def test_a_twist_stream_that_stops_brakes_after_0_1_s(live):
    """A 2 s jog at 4 cm/s travels 8 cm: when the stream stops, the arm brakes after
    twist_timeout_s (0.1 s), as MoveIt Servo after incoming_command_timeout, not after the
    pose's 0.5 s (which let it travel 10 cm)."""
    m = live.monitor
    pub = m.publisher(TwistStamped, 'target_twist')
    start = ee_now(m)
    stream(m, pub, lambda: twist_msg(m, (0.0, 0.04, 0.0)), 2.0)
    at_stop = ee_now(m)
    assert m.spin_until(lambda: m.last_state() == 'STALE_TARGET', 2.0), m.last_state()
    m.spin_for(0.5)
    after = (ee_now(m) - at_stop)[1]
    travelled = (ee_now(m) - start)[1]
    assert 'twist_timeout_s 0.1' in m.status[-1][2]['detail'], m.status[-1][2]['detail']
    assert after < 0.01 and 0.05 < travelled < 0.088, (after, travelled)  # 0.08 on time


def test_joystick_moves_and_deadman_release_holds(live):
    """The stick with the deadman held moves the arm along z; released, the arm holds."""
    m = live.monitor
    pub = m.publisher(Joy, 'joy')
    axes, buttons = twist_to_joy(JoyConfig(), np.array([0.0, 0.0, 0.1]), np.zeros(3))
    start = ee_now(m)
    stream(m, pub, lambda: joy_msg(m, axes, buttons), 1.0)
    moved = ee_now(m) - start
    assert moved[2] > 0.05 and np.linalg.norm(moved[:2]) < 0.01, moved
    stream(m, pub, lambda: joy_msg(m, axes, [0] * len(buttons)), 0.3)
    held = ee_now(m)
    m.clear()
    stream(m, pub, lambda: joy_msg(m, axes, [0] * len(buttons)), 1.0)
    assert np.linalg.norm(ee_now(m) - held) < 1e-6
    assert m.last_state() == 'NO_TARGET' and 'deadman' in m.status[-1][2]['detail']


def test_pause_and_resume_without_jump(live):
    """Pausing holds the arm; resuming continues from it with no step above the limits."""
    m = live.monitor
    pub = m.publisher(PoseStamped, 'target_pose')
    client = m.create_client(SetBool, 'fikm_node/pause')
    assert client.wait_for_service(timeout_sec=5.0)
    far = REACHABLE + np.array([-0.15, 0.1, 0.1])
    m.clear()
    stream(m, pub, lambda: pose_msg(m, far), 0.3)
    for paused, seconds in ((True, 0.6), (False, 0.6)):
        future = client.call_async(SetBool.Request(data=paused))
        assert m.spin_until(future.done, 5.0), f'pause {paused}: no answer in 5 s'
        assert future.result().success
        stream(m, pub, lambda: pose_msg(m, far), seconds)
        if paused:
            assert m.last_state() == 'PAUSED'
    q = np.array([c[3] for c in m.commands])
    limit = live.prep.chain.velocity * 0.02 * 1.05
    assert np.all(np.abs(np.diff(q, axis=0)) <= limit)
    assert m.last_state() in ('TRACKING', 'CONVERGED')


def test_reordered_and_extra_joints(live):
    """Joint states in another order with extra joints are matched by name."""
    m = live.monitor
    live.procs.start('fikm_node_b', ['fikm_node', '--ros-args', '-r', '__node:=fikm_node_b',
                                     '-r', 'joint_states:=b/joint_states',
                                     '-r', 'joint_commands:=b/joint_commands',
                                     '-r', 'target_pose:=b/target_pose'])
    got = []
    m.create_subscription(JointState, 'b/joint_commands', got.append, 10)
    states = m.publisher(JointState, 'b/joint_states')
    targets = m.publisher(PoseStamped, 'b/target_pose')
    chain = live.prep.chain
    q = np.linspace(-0.3, 0.3, chain.n)
    order = list(range(chain.n))[::-1]

    def reordered():
        msg = JointState(name=['finger'] + [chain.joint_names[k] for k in order],
                         position=[0.5] + [float(q[k]) for k in order])
        msg.header.stamp = pose_msg(m, (0, 0, 0)).header.stamp
        return msg

    # 60 s only stops a wait that would never end: the node's start (3 s idle, over 8 s with
    # both cores busy) is timed by the benchmark, not here
    end = time.monotonic() + 60.0
    while not got and time.monotonic() < end:
        states.publish(reordered())
        targets.publish(pose_msg(m, REACHABLE))
        m.spin_for(0.02)
    assert got, (f'fikm_node_b sent no command in 60 s ({live.procs.alive()}): '
                 + live.procs.log('fikm_node_b')[-1500:])
    # The first command is one cycle from the measured joints; a stall of the machine can
    # bring the next ones in the same spin, each a cycle on from the one before (the
    # commanded loop), so each is judged against its predecessor.
    sent = [dict(zip(c.name, c.position)) for c in got]
    assert all(set(c) == set(chain.joint_names) for c in sent), [list(c) for c in sent]
    before = q
    for k, cmd in enumerate(sent):
        now = np.array([cmd[n] for n in chain.joint_names])
        step = now - before
        assert np.all(np.abs(step) <= chain.velocity * 0.02 + 1e-9), \
            f'command {k + 1} of {len(sent)}: step {np.round(step, 4)} over vmax dt'
        before = now
    live.procs.stop('fikm_node_b')


def test_straight_line_tracked_live_like_offline(live):
    """Table III's 10 s line played live is tracked with ē within 1.5x the simulator's."""
    m = live.monitor
    # Bring the arm back to the line's start, then play the scenario from there.
    pub = m.publisher(PoseStamped, 'target_pose')
    start = live.prep.scenario.points[0]
    stream(m, pub, lambda: pose_msg(m, start), 3.0)
    assert np.linalg.norm(ee_now(m) - start) < 1e-3
    m.clear()
    assert live.play() == 0
    live_avg = live.metrics().e_avg
    offline = row(live.prep, 'fikm', ControllerConfig())['e_avg_cm'] / 100
    assert live_avg <= 1.5 * offline, (live_avg, offline)
    assert all_commands_finite(m)
