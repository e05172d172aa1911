"""The physics arm's speed: simulated seconds per wall second, 1 ms steps (MuJoCo)."""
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
