"""Forward kinematics and the geometric Jacobian J(Θ) of Eq. 1, for the three task spaces."""
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.chain import PRISMATIC, Chain
from fikm_ros.kinematics.transforms import Array, rotation_vector

#: Task spaces and the rows of the 6-row Jacobian (vx, vy, vz, wx, wy, wz) each one uses.
TASK_ROWS = {'xy': (0, 1), 'xyz': (0, 1, 2), 'pose': (0, 1, 2, 3, 4, 5)}


def task_rows(task: str) -> tuple[int, ...]:
    """Return the Jacobian rows of a task space; raise ConfigError naming the valid ones."""
    try:
        return TASK_ROWS[task]
    except KeyError:
        raise ConfigError(f'unknown task {task!r}: use one of {sorted(TASK_ROWS)}') from None


class Pose(NamedTuple):
    """An end-effector pose in the base frame."""

    position: Array  # (3,) [m]
    rotation: Array  # (3, 3)


@dataclass
class Kinematics:
    """FK and Jacobian of a chain, with the per-joint constants unpacked once."""

    chain: Chain

    def __post_init__(self) -> None:
        """Unpack origins and axes into arrays for the loop."""
        self._rot = [j.origin[:3, :3].copy() for j in self.chain.joints]
        self._pos = [j.origin[:3, 3].copy() for j in self.chain.joints]
        self._axis = [j.axis.copy() for j in self.chain.joints]
        self._skew = [_skew(a) for a in self._axis]
        self._skew2 = [k @ k for k in self._skew]
        self._prismatic = [j.kind == PRISMATIC for j in self.chain.joints]
        self._tip_rot = self.chain.tip[:3, :3].copy()
        self._tip_pos = self.chain.tip[:3, 3].copy()

    def frames(self, q: Array) -> tuple[Pose, Array, Array]:
        """Return the tip pose, joint origins (n, 3) and world joint axes (n, 3) at q (n,)."""
        n = self.chain.n
        origins = np.empty((n, 3))
        axes = np.empty((n, 3))
        r = np.eye(3)
        p = np.zeros(3)
        eye = np.eye(3)
        for i in range(n):
            p = p + r @ self._pos[i]
            r = r @ self._rot[i]
            origins[i] = p
            axes[i] = r @ self._axis[i]
            qi = float(q[i])
            if self._prismatic[i]:
                p = p + axes[i] * qi
            else:
                r = r @ (eye + np.sin(qi) * self._skew[i] + (1.0 - np.cos(qi)) * self._skew2[i])
        p = p + r @ self._tip_pos
        r = r @ self._tip_rot
        return Pose(p, r), origins, axes

    def fk(self, q: Array) -> Pose:
        """Return the tip pose at joint positions q (n,)."""
        return self.frames(q)[0]

    def jacobian(self, q: Array, task: str = 'pose') -> tuple[Pose, Array]:
        """Return the tip pose and the geometric Jacobian J(Θ) (Eq. 1), rows of the task.

        Column j is [z_j x (p - p_j); z_j] for a revolute joint and [z_j; 0] for a prismatic one,
        so that dr = J dθ with dr = (dx, dy, dz, rotation vector) in the base frame.

        Returns:
            The pose and J, shape (len(task_rows(task)), n).

        """
        pose, origins, axes = self.frames(q)
        full = np.zeros((6, self.chain.n))
        prismatic = np.array(self._prismatic)
        full[:3] = np.where(prismatic, axes.T, np.cross(axes, pose.position - origins).T)
        full[3:] = np.where(prismatic, 0.0, axes.T)
        return pose, full[list(task_rows(task))]


def task_error(pose: Pose, position: Array, rotation: Array | None, task: str) -> Array:
    """Return the task-space error dr = desired - actual (m,).

    Position rows in [m]; for ``pose`` the orientation rows are the rotation vector [rad] of
    R_desired R_actual^T in the base frame (zero when ``rotation`` is None).
    """
    rows = task_rows(task)
    err = np.zeros(6)
    err[:3] = position - pose.position
    if task == 'pose' and rotation is not None:
        err[3:] = rotation_vector(rotation @ pose.rotation.T)
    return err[list(rows)]


def _skew(a: Array) -> Array:
    """Return the 3x3 cross-product matrix of a (3,)."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
