"""The random IK set: 24 targets on four manufacturer URDFs, solved by :func:`solve`.

Six targets each on example-robot-data's Panda, UR5, Kinova Jaco2 and Unitree Z1 (a test
dependency), position and pose alternating: the tip's pose at joints drawn at random within
the limits (a fixed draw), so every target is reachable. ``fikm solve --random-set``.
"""
import time
from typing import Any

import numpy as np

from fikm_ros.controller import ControllerConfig
from fikm_ros.errors import NotConverged
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import rotation_vector
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
from fikm_ros.sim.solve import Solution, solve

#: name: (URDF under example-robot-data's robots/, base link, tip link)
ARMS = {'panda': ('panda_description/urdf/panda.urdf', 'panda_link0', 'panda_hand'),
        'ur5': ('ur_description/urdf/ur5_robot.urdf', 'base_link', 'tool0'),
        'kinova': ('kinova_description/robots/kinova.urdf', 'base', 'j2s6s200_end_effector'),
        'z1': ('z1_description/urdf/z1.urdf', 'link00', 'gripperStator')}
PER_ARM = 6


def random_set(seed: int = 21) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """Return the targets: (arm, task, position (3,), rotation (3, 3)); [] without the URDFs."""
    if not EXAMPLE_ROBOTS.exists():
        return []
    rng = np.random.default_rng(seed)
    out = []
    for name, (path, base, tip) in ARMS.items():
        chain = load_urdf(str(EXAMPLE_ROBOTS / path), base, tip, 'pose')
        low = np.where(np.isfinite(chain.lower), chain.lower, -np.pi) + 0.1
        high = np.where(np.isfinite(chain.upper), chain.upper, np.pi) - 0.1
        kin = Kinematics(chain)
        for k in range(PER_ARM):
            pose = kin.fk(rng.uniform(low, high))
            out.append((name, 'pose' if k % 2 else 'xyz', pose.position, pose.rotation))
    return out


def solve_set(iterations: int = 50) -> list[dict[str, Any]]:
    """Solve each target of :func:`random_set` from home; return a row each.

    Each row: the arm, the task, whether it converged, the position error [mm], the
    orientation error [rad] (pose targets), the cycles and the wall time [s].
    """
    rows = []
    for name, task, position, rotation in random_set():
        path, base, tip = ARMS[name]
        chain = load_urdf(str(EXAMPLE_ROBOTS / path), base, tip, task)
        config = ControllerConfig(task=task, iterations=iterations)
        start = time.perf_counter()
        try:
            sol, ok = solve(chain, position, rotation if task == 'pose' else None,
                            config=config, max_cycles=3000), True
        except NotConverged as exc:
            assert isinstance(exc.result, Solution)
            sol, ok = exc.result, False
        wall = time.perf_counter() - start
        reached = Kinematics(chain).fk(sol.q)
        turn = rotation_vector(rotation @ reached.rotation.T) if task == 'pose' else np.zeros(3)
        rows.append({'arm': name, 'task': task, 'converged': ok,
                     'position_mm': float(np.linalg.norm(reached.position - position)) * 1e3,
                     'orientation_rad': float(np.linalg.norm(turn)), 'cycles': sol.cycles,
                     'seconds': wall})
    return rows
