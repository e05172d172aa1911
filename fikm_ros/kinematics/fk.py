"""Forward kinematics and the geometric Jacobian J(Θ) of Eq. 1, for the three task spaces."""
from dataclasses import dataclass
import math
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


class Frames(NamedTuple):
    """The chain at q in plain floats (the fast form the controller uses)."""

    position: list[float]  # (3,) tip position [m]
    rotation: list[float]  # (9,) tip rotation, row major
    origins: list[tuple[float, float, float]]  # (n, 3) joint origins [m]
    axes: list[tuple[float, float, float]]  # (n, 3) world joint axes


def _matmul(a: tuple[float, ...] | list[float], b: tuple[float, ...]) -> tuple[float, ...]:
    """Return the 3x3 product a b of row-major 9-tuples."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = b
    return (a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7,
            a0 * b2 + a1 * b5 + a2 * b8, a3 * b0 + a4 * b3 + a5 * b6,
            a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
            a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7,
            a6 * b2 + a7 * b5 + a8 * b8)


@dataclass
class Kinematics:
    """FK and Jacobian of a chain.

    The chain pass runs on Python floats: at 2 to 7 joints, per-call overhead, not
    arithmetic, is what costs, and one numpy call costs about as much as a 3x3 product in
    floats. The numpy API below wraps the same pass.
    """

    chain: Chain

    def __post_init__(self) -> None:
        """Unpack origins and axes into tuples of floats for the pass."""
        self._rot = [tuple(float(v) for v in j.origin[:3, :3].ravel()) for j in self.chain.joints]
        self._pos = [tuple(float(v) for v in j.origin[:3, 3]) for j in self.chain.joints]
        self._axis = [tuple(float(v) for v in j.axis) for j in self.chain.joints]
        self._z_axis = [a == (0.0, 0.0, 1.0) for a in self._axis]
        self._prismatic = [j.kind == PRISMATIC for j in self.chain.joints]
        self._tip_rot = tuple(float(v) for v in self.chain.tip[:3, :3].ravel())
        self._tip_pos = tuple(float(v) for v in self.chain.tip[:3, 3])

    def pass_floats(self, q: list[float]) -> Frames:
        """Return the tip pose, joint origins and world axes at q (n floats).

        Per joint: p += R p_o; R = R R_o; the joint's origin and world axis R a; then the
        joint's motion (along a, or R Rz(q) for a z axis, or Rodrigues about a). The 3x3
        rotation R is kept as nine locals (r0..r8, row major): this loop is the hot path.
        """
        r0, r1, r2, r3, r4, r5, r6, r7, r8 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        px = py = pz = 0.0
        origins, axes = [], []
        for qi, (ox, oy, oz), (b0, b1, b2, b3, b4, b5, b6, b7, b8), (ax, ay, az), z_axis, \
                prismatic in zip(q, self._pos, self._rot, self._axis, self._z_axis,
                                 self._prismatic):
            px += r0 * ox + r1 * oy + r2 * oz
            py += r3 * ox + r4 * oy + r5 * oz
            pz += r6 * ox + r7 * oy + r8 * oz
            r0, r1, r2, r3, r4, r5, r6, r7, r8 = (
                r0 * b0 + r1 * b3 + r2 * b6, r0 * b1 + r1 * b4 + r2 * b7,
                r0 * b2 + r1 * b5 + r2 * b8, r3 * b0 + r4 * b3 + r5 * b6,
                r3 * b1 + r4 * b4 + r5 * b7, r3 * b2 + r4 * b5 + r5 * b8,
                r6 * b0 + r7 * b3 + r8 * b6, r6 * b1 + r7 * b4 + r8 * b7,
                r6 * b2 + r7 * b5 + r8 * b8)
            if z_axis:
                zx, zy, zz = r2, r5, r8
            else:
                zx = r0 * ax + r1 * ay + r2 * az
                zy = r3 * ax + r4 * ay + r5 * az
                zz = r6 * ax + r7 * ay + r8 * az
            origins.append((px, py, pz))
            axes.append((zx, zy, zz))
            if prismatic:
                px += zx * qi
                py += zy * qi
                pz += zz * qi
            elif z_axis:  # R Rz(q): only the first two columns turn
                c, s = math.cos(qi), math.sin(qi)
                r0, r1 = c * r0 + s * r1, c * r1 - s * r0
                r3, r4 = c * r3 + s * r4, c * r4 - s * r3
                r6, r7 = c * r6 + s * r7, c * r7 - s * r6
            else:  # Rodrigues: I + s K + (1 - c) K^2 about the unit axis
                c, s = math.cos(qi), math.sin(qi)
                t = 1.0 - c
                r0, r1, r2, r3, r4, r5, r6, r7, r8 = _matmul(
                    (r0, r1, r2, r3, r4, r5, r6, r7, r8),
                    (c + t * ax * ax, t * ax * ay - s * az, t * ax * az + s * ay,
                     t * ax * ay + s * az, c + t * ay * ay, t * ay * az - s * ax,
                     t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az))
        ox, oy, oz = self._tip_pos
        px += r0 * ox + r1 * oy + r2 * oz
        py += r3 * ox + r4 * oy + r5 * oz
        pz += r6 * ox + r7 * oy + r8 * oz
        rotation = _matmul((r0, r1, r2, r3, r4, r5, r6, r7, r8), self._tip_rot)
        return Frames([px, py, pz], list(rotation), origins, axes)

    def jacobian_floats(self, q: list[float], task: str) -> tuple[Frames, list[list[float]]]:
        """Return the chain pass and the rows of J (Eq. 1) for task, as lists of floats."""
        f = self.pass_floats(q)
        px, py, pz = f.position
        rows = task_rows(task)
        if any(self._prismatic):
            cols = [(zx, zy, zz, 0.0, 0.0, 0.0) if prismatic else
                    (zy * (pz - oz) - zz * (py - oy), zz * (px - ox) - zx * (pz - oz),
                     zx * (py - oy) - zy * (px - ox), zx, zy, zz)
                    for (ox, oy, oz), (zx, zy, zz), prismatic in zip(f.origins, f.axes,
                                                                      self._prismatic)]
            return f, [[c[row] for c in cols] for row in rows]
        pairs = list(zip(f.origins, f.axes))
        out = [[zy * (pz - oz) - zz * (py - oy) for (ox, oy, oz), (zx, zy, zz) in pairs],
               [zz * (px - ox) - zx * (pz - oz) for (ox, oy, oz), (zx, zy, zz) in pairs]]
        if len(rows) > 2:
            out.append([zx * (py - oy) - zy * (px - ox) for (ox, oy, oz), (zx, zy, zz) in pairs])
        if len(rows) > 3:
            out += [[a[k] for a in f.axes] for k in range(3)]
        return f, out

    def frames(self, q: Array) -> tuple[Pose, Array, Array]:
        """Return the tip pose, joint origins (n, 3) and world joint axes (n, 3) at q (n,)."""
        f = self.pass_floats([float(v) for v in q])
        return (Pose(np.array(f.position), np.array(f.rotation).reshape(3, 3)),
                np.array(f.origins).reshape(-1, 3), np.array(f.axes).reshape(-1, 3))

    def fk(self, q: Array) -> Pose:
        """Return the tip pose at joint positions q (n,)."""
        f = self.pass_floats([float(v) for v in q])
        return Pose(np.array(f.position), np.array(f.rotation).reshape(3, 3))

    def jacobian(self, q: Array, task: str = 'pose') -> tuple[Pose, Array]:
        """Return the tip pose and the geometric Jacobian J(Θ) (Eq. 1), rows of the task.

        Column j is [z_j x (p - p_j); z_j] for a revolute joint and [z_j; 0] for a prismatic one,
        so that dr = J dθ with dr = (dx, dy, dz, rotation vector) in the base frame.

        Returns:
            The pose and J, shape (len(task_rows(task)), n).

        """
        f, rows = self.jacobian_floats([float(v) for v in q], task)
        return Pose(np.array(f.position), np.array(f.rotation).reshape(3, 3)), np.array(rows)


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
