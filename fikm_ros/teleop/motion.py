"""How a target moves: a twist integrated into it, and a pose stream's velocity."""
import numpy as np

from fikm_ros.controller import Target
from fikm_ros.kinematics.fk import Pose
from fikm_ros.kinematics.transforms import Array, axis_angle_matrix, norm, rotation_vector

#: Rows of the task velocity per task.
TASK_SIZE = {'xy': 2, 'xyz': 3, 'pose': 6}


def integrate_twist(target: Target | None, ee: Pose, linear: Array, angular: Array, dt: float,
                    max_lead: float, task: str) -> Target:
    """Move target by the twist (linear (3,) [m/s], angular (3,) [rad/s]) over dt [s].

    A missing target starts at the end-effector ee; the position stays within max_lead [m]
    of it. The result carries the twist as its task velocity (for feed-forward).
    """
    if target is None:
        target = Target(ee.position.copy(), ee.rotation.copy())
    rotation = target.rotation if target.rotation is not None else ee.rotation
    position = target.position + linear * dt
    lead = position - ee.position
    size = norm(lead)
    if size > max_lead:
        position = ee.position + lead * (max_lead / size)
    speed = norm(angular)
    if speed > 0:
        rotation = axis_angle_matrix(angular / speed, speed * dt) @ rotation
    velocity = np.concatenate([linear, angular]) if task == 'pose' else \
        {'xy': linear[:2], 'xyz': linear}[task]
    return Target(position, rotation, velocity)


def pose_velocity(previous: Target | None, position: Array, rotation: Array, dt: float,
                  timeout: float, task: str) -> Array:
    """Return a pose stream's task velocity (m,): its motion since the previous pose target.

    dt [s] is the time between their stamps; zero for the first pose or after more than
    timeout [s]. For the ``pose`` task the angular part is the rotation vector of the turn
    over dt.
    """
    size = TASK_SIZE[task]
    if previous is None or not 0 < dt <= timeout:
        return np.zeros(size)
    linear = (position - previous.position) / dt
    if task != 'pose':
        return linear[:size]
    turn = rotation @ previous.rotation.T if previous.rotation is not None else np.eye(3)
    return np.concatenate([linear, rotation_vector(turn) / dt])
