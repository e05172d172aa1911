"""Faults and load with real processes: the arm simulator restarted, 1 kHz inputs for 30 s."""
from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import PoseStamped
from live_helpers import DOMAIN_ID, ee_now, judged_rate, pose_msg, stream
import numpy as np
import pytest
import rclpy

from fikm_ros.bench.stalls import StallProbe, outside
from fikm_ros.live.monitor import Monitor
from fikm_ros.live.processes import Processes, join_domain
from fikm_ros.live.session import LiveRun, ros_args
from fikm_ros.msgs.convert import stamp_ns
from fikm_ros.record.bag import decode_plain, read_bag
from fikm_ros.sim.simulate import prepare

HERE = Path(__file__).parent


def rss_kib(pid):
    """Return the resident memory of a process [KiB]."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    raise AssertionError('no VmRSS')


#: How long the restarted arm may take to bring the first command [s].
RESTART_S = 30.0


def test_sim_arm_restart_holds_then_resumes_without_jump():
    """With the arm's joint states gone the node commands nothing; it resumes without a jump."""
    prep = prepare('arm7_line_10s')
    with LiveRun(prep, DOMAIN_ID) as run:
        run.wait_ready()
        m = run.monitor
        pub = m.publisher(PoseStamped, 'target_pose')
        goal = np.array([0.35, -0.5, 0.45])
        stream(m, pub, lambda: pose_msg(m, goal), 1.0)
        run.procs.stop('sim_arm_node')
        last_q = dict(zip(m.states[-1][1], m.states[-1][2]))
        far = goal + np.array([0.1, 0.1, -0.1])  # a new target while the arm is gone
        stream(m, pub, lambda: pose_msg(m, far), 1.0)
        assert m.last_state() == 'STALE_JOINT_STATES'
        stale_from = next(s[0] for s in m.status if s[1] == 'STALE_JOINT_STATES')
        assert not [c for c in m.commands if c[0] > stale_from + 0.05e9]
        q0 = '[' + ', '.join(repr(float(last_q[n])) for n in prep.chain.joint_names) + ']'
        m.clear()
        restarted = time.monotonic()
        run.procs.start('sim_arm_node', ['sim_arm_node', *ros_args(
            {'robot': 'arm_7dof', 'initial_positions': q0})])
        # The new process starts and is discovered within a few seconds; on a loaded machine
        # more than 13 s was seen once (no command by then), so 30 s are allowed.
        while not m.commands and time.monotonic() - restarted < RESTART_S:
            stream(m, pub, lambda: pose_msg(m, far), 0.2)
        last = m.status[-1] if m.status else (0, 'no status', {})
        assert m.commands, (
            f'no joint_commands {time.monotonic() - restarted:.1f} s after sim_arm_node '
            f'restarted: the monitor got {len(m.states)} joint_states from it; fikm_node '
            f'last said {last[1]}: {last[2].get("detail", "")}')
        stream(m, pub, lambda: pose_msg(m, far), 3.0)
        first = m.commands[0]
        assert np.all(np.abs(first[3] - np.array([last_q[n] for n in first[2]]))
                      <= prep.chain.velocity * 0.02 + 1e-9)
        q = np.array([c[3] for c in m.commands])
        assert np.all(np.abs(np.diff(q, axis=0)) <= prep.chain.velocity * 0.02 * 1.05)
        assert np.linalg.norm(ee_now(m) - far) < 1e-3


def test_1khz_inputs_for_30_s(tmp_path):
    """1 kHz target_pose and joint_states for 30 s: 50 Hz within 2 %, flat memory, all recorded."""
    env = join_domain(DOMAIN_ID)
    path = tmp_path / 'load.mcap'
    rclpy.init()
    monitor = Monitor()
    try:
        with Processes(env) as procs:
            node = procs.start('fikm_node', ['fikm_node', '--ros-args', '-p',
                                             f'record_path:={path}'])
            with StallProbe() as probe:  # the readers: the node's; the node's and the monitor's
                load = subprocess.Popen([sys.executable, str(HERE / 'load_publisher.py'), '1000',
                                         '30', '1', '2'], env=env, stdout=subprocess.PIPE,
                                        text=True)
                assert monitor.spin_until(lambda: len(monitor.commands) > 50, 60.0), \
                    f'{len(monitor.commands)} commands in 60 s'
                monitor.destroy_subscription(monitor.state_subscription)  # keep this one light
                monitor.spin_for(4.0)
                memory = [rss_kib(node.pid)]
                monitor.spin_for(24.0)
                memory.append(rss_kib(node.pid))
                out, _ = load.communicate(timeout=60)
                # The node takes its inputs at its cycle, every 20 ms: what was delivered
                # after its last cycle would still wait in its queue at SIGTERM (the last 2
                # of 30,000 poses once, in a fresh clone's make test). Ten cycles more.
                monitor.spin_for(0.2)
            code = procs.stop('fikm_node', signal.SIGTERM)
            assert code == 0, f'exit {code}: ' + procs.log('fikm_node')[-3000:]
    finally:
        monitor.destroy_node()
        rclpy.try_shutdown()
    assert memory[1] - memory[0] < 20_000, memory  # KiB
    sent_poses, sent_states, first_ns, last_ns = (int(v) for v in out.split()[1:5])
    assert sent_poses > 25_000
    bag = read_bag(path)  # SIGTERM left a finished file
    poses = np.array([m.log_time for m in bag.on('/target_pose')]) * 1e-9
    commands = np.array([m.log_time for m in bag.on('/joint_commands')]) * 1e-9
    loaded = commands[(commands > poses[0] + 1.0) & (commands < poses[-1] - 1.0)]
    # Under load, from the node's own publish times, where the machine itself did not stop.
    rate = judged_rate(loaded, probe)
    assert abs(rate - 50.0) <= 1.0, (rate, probe.windows())
    gaps = np.diff(loaded)[outside(loaded, probe.windows(), 0.02)]
    assert np.max(gaps) < 0.1, (np.max(gaps), probe.windows())
    for topic, sent in (('/target_pose', sent_poses), ('/joint_states', sent_states)):
        got = bag.on(topic)
        if len(got) != sent:  # where they went missing: at the start, the end, or between
            stamps = [stamp_ns(decode_plain(m).header.stamp) for m in (got[0], got[-1])]
            pytest.fail(f'{topic}: {sent - len(got)} of {sent} sent not recorded; the recorded '
                        f'stamped from {(stamps[0] - first_ns) * 1e-9:.3f} s after the first '
                        f'sent to {(last_ns - stamps[1]) * 1e-9:.3f} s before the last; '
                        f'{len(probe.windows())} stalls')
