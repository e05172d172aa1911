"""The physics arm's cost: how much faster than real time, and sim_arm_node's rate on it.

Simulated seconds per wall second (1 ms steps, MuJoCo); joint_states per second, live.
"""
import time
from typing import Any

import numpy as np


def bench_physics(seconds: float = 5.0) -> list[dict[str, Any]]:
    """Return, for the Panda and the UR5, how much faster than real time the servos run."""
    from fikm_ros.kinematics.urdf import load_urdf
    from fikm_ros.sim.obstacles import ARMS
    from fikm_ros.sim.physics import PhysicsArm
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    rows = []
    for name in ('panda', 'ur5'):
        path, base, tool, q0, _ = ARMS[name]
        file = EXAMPLE_ROBOTS / path
        chain = load_urdf(file, base, tool)
        body = PhysicsArm(chain, file.read_text(), file.parent, np.array(q0))
        body.set_target(np.array(q0) + 0.1)
        started = time.perf_counter()
        body.step(seconds)
        wall = time.perf_counter() - started
        rows.append({'robot': name, 'simulated_s': seconds, 'wall_s': wall,
                     'real_time_factor': seconds / wall})
    return rows


def bench_physics_node(seconds: float, domain_id: int) -> dict[str, Any]:
    """Return sim_arm_node's joint_states rate on physics (the Panda, 100 Hz asked) [Hz]."""
    from sensor_msgs.msg import JointState

    from fikm_ros.live.session import ros_args, watching
    from fikm_ros.sim.obstacles import ARMS
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    path, base, tool, q0, _ = ARMS['panda']
    params: dict[str, object] = {
        'robot': str(EXAMPLE_ROBOTS / path), 'base_link': base, 'tip_link': tool,
        'initial_positions': '[' + ', '.join(map(str, q0)) + ']',
        'dynamics': 'physics', 'markers': 'false'}
    stamps: list[int] = []

    def on_state(msg: Any) -> None:
        stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
    with watching(domain_id) as (monitor, procs):
        procs.start('sim_arm_node', ['sim_arm_node', *ros_args(params)])
        monitor.create_subscription(JointState, 'joint_states', on_state, 100)
        monitor.spin_until(lambda: len(stamps) > 50, 60.0)
        stamps.clear()
        monitor.spin_for(seconds)
    period = np.diff(np.array(sorted(stamps), dtype=np.int64)) * 1e-9
    rate = 1.0 / float(np.mean(period)) if len(period) else 0.0
    return {'robot': 'panda', 'rate_hz': rate, 'rate_error_pct': (rate - 100.0) / 100.0 * 100}
