"""Forward kinematics and the geometric Jacobian J(Θ) of Eq. 1, for the three task spaces."""
from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.compiled import kernel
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


@kernel
def _mul3_into(a: Array, b: Array, out: Array) -> Array:
    """Write the 3x3 product a b into out (not a or b) and return out."""
    for i in range(3):
        for k in range(3):
            out[i, k] = a[i, 0] * b[0, k] + a[i, 1] * b[1, k] + a[i, 2] * b[2, k]
    return out


@kernel
def _mul3(a: Array, b: Array) -> Array:
    """Return the 3x3 product a b."""
    return _mul3_into(a, b, np.empty((3, 3)))


@kernel
def chain_pass(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array, prismatic: Array,
               tip_pos: Array, tip_rot: Array) -> tuple[Array, Array, Array, Array]:
    """Return the tip position (3,), rotation (3, 3), joint origins (n, 3) and world axes (n, 3).

    Per joint j: p += R p_o; R = R R_o; the joint's origin p and world axis R a; then the
    joint's motion (p += R a q for a prismatic joint, R = R Rz(q) for a z axis, R = R Rot(a, q)
    by Rodrigues otherwise). pos (n, 3), rot (n, 3, 3) and axis (n, 3) are each joint's fixed
    origin and axis; tip_pos (3,) and tip_rot (3, 3) the fixed tip transform.
    """
    n = q.shape[0]
    r = np.eye(3)
    spare = np.empty((3, 3))  # R and spare swap at each product: no allocation per joint
    turn = np.empty((3, 3))
    p = np.zeros(3)
    origins = np.empty((n, 3))
    axes = np.empty((n, 3))
    for j in range(n):
        for i in range(3):
            p[i] += r[i, 0] * pos[j, 0] + r[i, 1] * pos[j, 1] + r[i, 2] * pos[j, 2]
        r, spare = _mul3_into(r, rot[j], spare), r
        for i in range(3):
            origins[j, i] = p[i]
            if z_axis[j]:  # the world axis is R's third column
                axes[j, i] = r[i, 2]
            else:
                axes[j, i] = r[i, 0] * axis[j, 0] + r[i, 1] * axis[j, 1] + r[i, 2] * axis[j, 2]
        c, s = math.cos(q[j]), math.sin(q[j])
        if prismatic[j]:
            for i in range(3):
                p[i] += axes[j, i] * q[j]
        elif z_axis[j]:  # R Rz(q): only the first two columns turn
            for i in range(3):
                r0, r1 = r[i, 0], r[i, 1]
                r[i, 0] = c * r0 + s * r1
                r[i, 1] = c * r1 - s * r0
        else:  # Rodrigues: I + s K + (1 - c) K^2 about the unit axis
            t = 1.0 - c
            ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
            turn[0, 0] = c + t * ax * ax
            turn[0, 1] = t * ax * ay - s * az
            turn[0, 2] = t * ax * az + s * ay
            turn[1, 0] = t * ax * ay + s * az
            turn[1, 1] = c + t * ay * ay
            turn[1, 2] = t * ay * az - s * ax
            turn[2, 0] = t * ax * az - s * ay
            turn[2, 1] = t * ay * az + s * ax
            turn[2, 2] = c + t * az * az
            r, spare = _mul3_into(r, turn, spare), r
    for i in range(3):
        p[i] += r[i, 0] * tip_pos[0] + r[i, 1] * tip_pos[1] + r[i, 2] * tip_pos[2]
    return p, _mul3(r, tip_rot), origins, axes


@kernel
def chain_jacobian(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array,
                   prismatic: Array, tip_pos: Array, tip_rot: Array,
                   m: int) -> tuple[Array, Array, Array]:
    """Return the tip position (3,), rotation (3, 3) and the first m rows of J(Θ) (Eq. 1).

    Column j is [z_j x (p - p_j); z_j] for a revolute joint and [z_j; 0] for a prismatic one,
    in rows vx, vy, vz, wx, wy, wz: every task's rows are the first m (TASK_ROWS).
    """
    p, r, origins, axes = chain_pass(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot)
    n = q.shape[0]
    col = np.empty(6)
    jac = np.empty((m, n))
    for j in range(n):
        zx, zy, zz = axes[j, 0], axes[j, 1], axes[j, 2]
        if prismatic[j]:
            col[0], col[1], col[2], col[3], col[4], col[5] = zx, zy, zz, 0.0, 0.0, 0.0
        else:
            dx, dy, dz = p[0] - origins[j, 0], p[1] - origins[j, 1], p[2] - origins[j, 2]
            col[0] = zy * dz - zz * dy
            col[1] = zz * dx - zx * dz
            col[2] = zx * dy - zy * dx
            col[3], col[4], col[5] = zx, zy, zz
        for i in range(m):
            jac[i, j] = col[i]
    return p, r, jac


@dataclass
class Kinematics:
    """FK and Jacobian of a chain, by the compiled kernels above (fikm_ros.compiled)."""

    chain: Chain

    def __post_init__(self) -> None:
        """Stack the joints' fixed origins and axes into arrays for the kernels."""
        joints = self.chain.joints
        n = len(joints)
        self.arrays = (
            np.array([j.origin[:3, 3] for j in joints], dtype=float).reshape(n, 3),
            np.array([j.origin[:3, :3] for j in joints], dtype=float).reshape(n, 3, 3),
            np.array([j.axis for j in joints], dtype=float).reshape(n, 3),
            np.array([tuple(j.axis) == (0.0, 0.0, 1.0) for j in joints], dtype=bool),
            np.array([j.kind == PRISMATIC for j in joints], dtype=bool),
            np.ascontiguousarray(self.chain.tip[:3, 3], dtype=float),
            np.ascontiguousarray(self.chain.tip[:3, :3], dtype=float))

    def frames(self, q: Array) -> tuple[Pose, Array, Array]:
        """Return the tip pose, joint origins (n, 3) and world joint axes (n, 3) at q (n,)."""
        p, r, origins, axes = chain_pass(np.asarray(q, dtype=float), *self.arrays)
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
        m = len(task_rows(task))
        p, r, jac = chain_jacobian(np.asarray(q, dtype=float), *self.arrays, m)
        return Pose(p, r), jac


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
