"""Forward kinematics and the geometric Jacobian J(Θ) of Eq. 1, for the three task spaces."""
from dataclasses import dataclass
import math
from typing import Any, NamedTuple

import numpy as np

from fikm_ros.compiled import inlined, kernel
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


@inlined
def _product(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, ...]:
    """Return the 3x3 product a b, each matrix its 9 entries row by row."""
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8], a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7], a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


@inlined
def _entries(m: Array) -> tuple[float, ...]:
    """Return the 9 entries of the 3x3 matrix m, row by row."""
    return (m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2], m[2, 0], m[2, 1], m[2, 2])


@inlined
def chain_pass_into(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array,
                    prismatic: Array, tip_pos: Array, tip_rot: Array, p_out: Array,
                    r_out: Array, origins: Array, axes: Array) -> None:
    """Write the tip position (3,), rotation (3, 3), joint origins (n, 3) and world axes (n, 3).

    Per joint j: p += R p_o; R = R R_o; the joint's origin p and world axis R a; then the
    joint's motion (p += R a q for a prismatic joint, R = R Rz(q) for a z axis, R = R Rot(a, q)
    by Rodrigues otherwise). pos (n, 3), rot (n, 3, 3) and axis (n, 3) are each joint's fixed
    origin and axis; tip_pos (3,) and tip_rot (3, 3) the fixed tip transform. R and p are
    scalars (no array per joint): the same products, in the same order, as with arrays.
    """
    r: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    p0 = p1 = p2 = 0.0
    for j in range(q.shape[0]):
        x, y, z = pos[j, 0], pos[j, 1], pos[j, 2]
        p0 += r[0] * x + r[1] * y + r[2] * z
        p1 += r[3] * x + r[4] * y + r[5] * z
        p2 += r[6] * x + r[7] * y + r[8] * z
        r = _product(r, _entries(rot[j]))
        origins[j, 0], origins[j, 1], origins[j, 2] = p0, p1, p2
        if z_axis[j]:  # the world axis is R's third column
            a0, a1, a2 = r[2], r[5], r[8]
        else:
            x, y, z = axis[j, 0], axis[j, 1], axis[j, 2]
            a0 = r[0] * x + r[1] * y + r[2] * z
            a1 = r[3] * x + r[4] * y + r[5] * z
            a2 = r[6] * x + r[7] * y + r[8] * z
        axes[j, 0], axes[j, 1], axes[j, 2] = a0, a1, a2
        c, s = math.cos(q[j]), math.sin(q[j])
        if prismatic[j]:
            p0 += a0 * q[j]
            p1 += a1 * q[j]
            p2 += a2 * q[j]
        elif z_axis[j]:  # R Rz(q): only the first two columns turn
            r = (c * r[0] + s * r[1], c * r[1] - s * r[0], r[2],
                 c * r[3] + s * r[4], c * r[4] - s * r[3], r[5],
                 c * r[6] + s * r[7], c * r[7] - s * r[6], r[8])
        else:  # Rodrigues: I + s K + (1 - c) K^2 about the unit axis
            t = 1.0 - c
            ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
            r = _product(r, (c + t * ax * ax, t * ax * ay - s * az, t * ax * az + s * ay,
                             t * ax * ay + s * az, c + t * ay * ay, t * ay * az - s * ax,
                             t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az))
    x, y, z = tip_pos[0], tip_pos[1], tip_pos[2]
    p_out[0] = p0 + (r[0] * x + r[1] * y + r[2] * z)
    p_out[1] = p1 + (r[3] * x + r[4] * y + r[5] * z)
    p_out[2] = p2 + (r[6] * x + r[7] * y + r[8] * z)
    tip = _product(r, _entries(tip_rot))
    for i in range(3):
        for k in range(3):
            r_out[i, k] = tip[3 * i + k]


@kernel
def chain_pass(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array, prismatic: Array,
               tip_pos: Array, tip_rot: Array) -> tuple[Array, Array, Array, Array]:
    """Return the tip position (3,), rotation (3, 3), joint origins (n, 3) and world axes (n, 3).

    See :func:`chain_pass_into`.
    """
    n = q.shape[0]
    p, r, origins, axes = np.empty(3), np.empty((3, 3)), np.empty((n, 3)), np.empty((n, 3))
    chain_pass_into(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, p, r, origins,
                    axes)
    return p, r, origins, axes


@inlined
def chain_jacobian_into(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array,
                        prismatic: Array, tip_pos: Array, tip_rot: Array, p_out: Array,
                        r_out: Array, jac_out: Array, origins: Array, axes: Array) -> None:
    """Write the tip position (3,), rotation (3, 3) and the first m rows of J(Θ) (m, n) (Eq. 1).

    Column j is [z_j x (p - p_j); z_j] for a revolute joint and [z_j; 0] for a prismatic one,
    in rows vx, vy, vz, wx, wy, wz: every task's rows are the first m (TASK_ROWS). origins,
    axes (n, 3): room for the chain pass's.
    """
    chain_pass_into(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, p_out, r_out,
                    origins, axes)
    m = jac_out.shape[0]
    for j in range(q.shape[0]):
        zx, zy, zz = axes[j, 0], axes[j, 1], axes[j, 2]
        if prismatic[j]:
            col = (zx, zy, zz, 0.0, 0.0, 0.0)
        else:
            dx, dy, dz = p_out[0] - origins[j, 0], p_out[1] - origins[j, 1], \
                p_out[2] - origins[j, 2]
            col = (zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx, zx, zy, zz)
        for i in range(m):
            jac_out[i, j] = col[i]


@kernel
def chain_jacobian(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array,
                   prismatic: Array, tip_pos: Array, tip_rot: Array,
                   m: int) -> tuple[Array, Array, Array]:
    """Return the tip position (3,), rotation (3, 3) and the first m rows of J(Θ) (Eq. 1).

    See :func:`chain_jacobian_into`.
    """
    n = q.shape[0]
    p, r, jac = np.empty(3), np.empty((3, 3)), np.empty((m, n))
    chain_jacobian_into(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, p, r, jac,
                        np.empty((n, 3)), np.empty((n, 3)))
    return p, r, jac


@inlined
def unpacked(f: Array, kinds: Array) -> tuple[Array, Array, Array, Array, Array, Array, Array]:
    """Return the views pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot of a packed chain.

    f (15 n + 12,): its floats, kinds (2 n,) its joint kinds (:attr:`Kinematics.packed`).
    """
    n = kinds.shape[0] // 2
    return (f[:3 * n].reshape((n, 3)), f[3 * n:12 * n].reshape((n, 3, 3)),
            f[12 * n:15 * n].reshape((n, 3)), kinds[:n], kinds[n:2 * n],
            f[15 * n:15 * n + 3], f[15 * n + 3:15 * n + 12].reshape((3, 3)))


@kernel
def chain_tip(q: Array, f: Array, kinds: Array) -> tuple[Array, Array]:
    """Return the tip position (3,) and rotation (3, 3) at q (n,) of the chain packed in f, kinds.

    :func:`chain_pass_into` on :func:`unpacked`'s views (:attr:`Kinematics.packed`).
    """
    n = q.shape[0]
    pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot = unpacked(f, kinds)
    p, r = np.empty(3), np.empty((3, 3))
    chain_pass_into(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, p, r,
                    np.empty((n, 3)), np.empty((n, 3)))
    return p, r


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
        pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot = self.arrays
        #: The arrays in two buffers (floats, joint kinds), for kernels that take few
        #: arguments (each costs about 0.15 µs to pass): see :func:`unpacked`.
        floats = np.concatenate([a.ravel() for a in (pos, rot, axis, tip_pos, tip_rot)])
        self.packed: tuple[Array, Any] = (
            floats, np.concatenate([z_axis, prismatic]).astype(np.int64))

    def frames(self, q: Array) -> tuple[Pose, Array, Array]:
        """Return the tip pose, joint origins (n, 3) and world joint axes (n, 3) at q (n,)."""
        p, r, origins, axes = chain_pass(np.asarray(q, dtype=float), *self.arrays)
        return Pose(p, r), origins, axes

    def fk(self, q: Array) -> Pose:
        """Return the tip pose at joint positions q (n,).

        The chain pass of :meth:`frames`, on the packed chain: three arguments to pass, not
        eight (1.4 µs less a call).
        """
        return Pose(*chain_tip(np.asarray(q, dtype=float), *self.packed))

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


class PoseAt:
    """The tip pose at joints q (n,), its FK run when first read (then kept).

    A cycle's measured end-effector (``CycleOutput.ee_pose``): only ~/ee_pose's subscribers
    and recordings read it, and after 20 ms asleep, as at 50 Hz, an FK call costs a cycle
    about 45 µs of cold caches (4 hot). q must not change while this is read.
    """

    __slots__ = ('_kinematics', '_q', '_pose')

    def __init__(self, kinematics: 'Kinematics', q: Array, pose: Pose | None = None) -> None:
        """The pose at q (n,); pose: it, when already known."""
        self._kinematics, self._q, self._pose = kinematics, q, pose

    def get(self) -> Pose:
        """Return the pose (FK at q, the first time)."""
        pose = self._pose
        if pose is None:
            pose = self._pose = self._kinematics.fk(self._q)
        return pose

    @property
    def position(self) -> Array:
        """The tip's position (3,) [m]."""
        return self.get().position

    @property
    def rotation(self) -> Array:
        """The tip's rotation (3, 3)."""
        return self.get().rotation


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
