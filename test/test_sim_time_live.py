"""fikm_node under ``use_sim_time``: its cycle and its stamps follow /clock, not the wall."""
import numpy as np
import pytest

pytest.importorskip('rclpy')

from geometry_msgs.msg import PoseStamped  # noqa: E402
from live_helpers import DOMAIN_ID  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from fikm_ros.live.session import LiveRun  # noqa: E402
from fikm_ros.msgs.convert import to_stamp  # noqa: E402
from fikm_ros.sim.simulate import prepare  # noqa: E402

T0_NS = 1_000_000_000_000  #: the simulated clock starts at 1000 s, far from the wall's
TICK_NS = 10_000_000  #: /clock moves 10 ms a message


def test_the_cycle_and_its_stamps_follow_clock():
    """Commands are stamped with /clock's time and the arm tracks a target stamped in it."""
    prep = prepare('arm7_line_10s')
    goal = np.array([0.45, -0.45, 0.35])
    with LiveRun(prep, DOMAIN_ID, {'use_sim_time': True}) as run:
        m = run.monitor
        clock = m.publisher(Clock, '/clock')
        target = m.publisher(PoseStamped, 'target_pose')
        sim_ns = T0_NS

        def tick() -> None:
            nonlocal sim_ns
            sim_ns += TICK_NS
            clock.publish(Clock(clock=to_stamp(sim_ns)))
            msg = PoseStamped()
            msg.header.stamp, msg.header.frame_id = to_stamp(sim_ns), 'base_link'
            p = msg.pose.position
            p.x, p.y, p.z = (float(v) for v in goal)
            msg.pose.orientation.w = 1.0
            target.publish(msg)
            m.spin_for(0.01)
        ready = 0
        while ready < 3000 and not (m.commands and m.last_state() in ('TRACKING',
                                                                      'CONVERGED')):
            tick()  # up to 30 s of wall time for the processes to start and meet
            ready += 1
        assert m.commands, f'no command under use_sim_time; state {m.last_state()!r}'
        m.clear()
        started = sim_ns
        for _ in range(300):  # 3 s of simulated time
            tick()
        stamps = [c[1] for c in m.commands]
        assert len(stamps) > 20, len(stamps)
        # The command's stamp is the node's clock: /clock's time, never the wall's.
        assert all(started - 5 * TICK_NS <= s <= sim_ns for s in stamps), \
            (started, sim_ns, stamps[:3])
        assert stamps == sorted(stamps)
        assert m.last_state() in ('TRACKING', 'CONVERGED'), m.status[-1]
        assert np.linalg.norm(m.ee[-1][1] - goal) < 0.01
