"""Distances between the arm's shapes and the scene, with witness points, by coal's GJK.

A cheap bound comes first: each shape's bounding sphere (and a box object's exact distance to
it), so only the pairs that may be nearer than the detection distance are measured. For each
pair measured, :func:`rate_rows` gives the row g (n,) with d' = g q' (the rate at which the
joints' motion changes the distance), from the Jacobians of the two witness points.
"""
import math
from typing import NamedTuple

import coal
import numpy as np

from fikm_ros.collision.scene import SceneObject
from fikm_ros.collision.shapes import Shape
from fikm_ros.compiled import kernel
from fikm_ros.kinematics.fk import _mul3
from fikm_ros.kinematics.transforms import Array


@kernel
def frame_poses(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array, prismatic: Array,
                tip_pos: Array, tip_rot: Array) -> tuple[Array, Array, Array, Array]:
    """Return the frames' rotations (n+1, 3, 3), positions (n+1, 3), joint origins and axes.

    Frame k = 0..n is the one after the k-th joint's motion; the joints' origins (n, 3) and
    world axes (n, 3) are :func:`fikm_ros.kinematics.fk.chain_pass`'s, at q (n,).
    """
    n = q.shape[0]
    rots = np.empty((n + 1, 3, 3))
    ps = np.empty((n + 1, 3))
    origins = np.empty((n, 3))
    axes = np.empty((n, 3))
    r = np.eye(3)
    p = np.zeros(3)
    rots[0], ps[0] = r, p
    for j in range(n):
        p = p + r @ pos[j]
        r = _mul3(r, rot[j])
        origins[j] = p
        axes[j] = r @ axis[j]
        if prismatic[j]:
            p = p + axes[j] * q[j]
        else:
            c, s = math.cos(q[j]), math.sin(q[j])
            t = 1.0 - c
            ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
            turn = np.array([[c + t * ax * ax, t * ax * ay - s * az, t * ax * az + s * ay],
                             [t * ax * ay + s * az, c + t * ay * ay, t * ay * az - s * ax],
                             [t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az]])
            r = _mul3(r, turn)
        rots[j + 1], ps[j + 1] = r, p
    return rots, ps, origins, axes


@kernel
def point_rate(point: Array, k: int, origins: Array, axes: Array, prismatic: Array,
               normal: Array, sign: float, out: Array) -> None:
    """Add sign · n^T J_p (n,) to out: J_p is the Jacobian of a point (3,) fixed to frame k."""
    for j in range(k):
        if prismatic[j]:
            v0, v1, v2 = axes[j, 0], axes[j, 1], axes[j, 2]
        else:
            dx = point[0] - origins[j, 0]
            dy = point[1] - origins[j, 1]
            dz = point[2] - origins[j, 2]
            v0 = axes[j, 1] * dz - axes[j, 2] * dy
            v1 = axes[j, 2] * dx - axes[j, 0] * dz
            v2 = axes[j, 0] * dy - axes[j, 1] * dx
        out[j] += sign * (normal[0] * v0 + normal[1] * v1 + normal[2] * v2)


class Near(NamedTuple):
    """One pair measured: a the arm's shape, b the other (a shape of the arm or of the scene)."""

    distance: float  # signed [m]: < 0 when they overlap
    a: int  # index of a's shape
    b: int  # index of b (a shape, or len(shapes) + the scene object's index)
    point_a: Array  # (3,) nearest point on a, base frame
    point_b: Array  # (3,) on b
    normal: Array  # (3,) unit, from a toward b


def box_gap(center: Array, transform: Array, half: Array) -> float:
    """Return the distance [m] from a point (3,) to a box of half sides (3,) at transform."""
    local = transform[:3, :3].T @ (center - transform[:3, 3])
    out = np.maximum(np.abs(local) - half, 0.0)
    return float(math.sqrt(float(out @ out)))


class Measure:
    """Measures the pairs of the arm's shapes (and the scene) that may be near."""

    def __init__(self, shapes: list[Shape], self_pairs: list[tuple[int, int]]) -> None:
        """Keep the shapes and the self pairs (i, j) to check (the matrix's)."""
        self.shapes = shapes
        self.self_pairs = np.array(self_pairs, dtype=int).reshape(-1, 2)
        self._k = np.array([s.k for s in shapes], dtype=int)
        self._offset = np.array([s.offset for s in shapes]).reshape(-1, 4, 4)
        self._radius = np.array([s.radius for s in shapes])
        self._request = coal.DistanceRequest()
        self._result = coal.DistanceResult()

    def place(self, rots: Array, ps: Array) -> Array:
        """Return each shape's transform (s, 4, 4) in the base frame from the frames' poses."""
        frames = np.zeros((len(ps), 4, 4))
        frames[:, :3, :3], frames[:, :3, 3], frames[:, 3, 3] = rots, ps, 1.0
        return frames[self._k] @ self._offset

    def pair(self, geom_a: coal.CollisionGeometry, ta: Array, geom_b: coal.CollisionGeometry,
             tb: Array) -> tuple[float, Array, Array, Array]:
        """Return coal's signed distance, the witness points and the normal (a toward b)."""
        res = self._result
        res.clear()
        d = coal.distance(geom_a, coal.Transform3s(ta[:3, :3], ta[:3, 3]), geom_b,
                          coal.Transform3s(tb[:3, :3], tb[:3, 3]), self._request, res)
        pa, pb = np.array(res.getNearestPoint1()), np.array(res.getNearestPoint2())
        normal = np.array(res.normal)
        length = float(np.linalg.norm(normal))
        if not length > 0:
            gap = pb - pa
            length = float(np.linalg.norm(gap))
            normal = gap / length if length > 0 else np.array([0.0, 0.0, 1.0])
        else:
            normal = normal / length
        return float(d), pa, pb, normal

    def near(self, placed: Array, scene: list[SceneObject], within: float) -> list[Near]:
        """Return the pairs nearer than ``within`` [m]: self pairs, then shape-scene pairs."""
        out = []
        centers = placed[:, :3, 3]
        shapes = self.shapes
        if len(self.self_pairs):
            i, j = self.self_pairs[:, 0], self.self_pairs[:, 1]
            bound = (np.linalg.norm(centers[i] - centers[j], axis=1) - self._radius[i]
                     - self._radius[j])
            for a, b in self.self_pairs[bound < within]:
                d, pa, pb, n = self.pair(shapes[a].geometry, placed[a], shapes[b].geometry,
                                         placed[b])
                if d < within:
                    out.append(Near(d, int(a), int(b), pa, pb, n))
        for o, body in enumerate(scene):
            for a in range(len(shapes)):
                if body.half is not None:
                    bound = box_gap(centers[a], body.transform, body.half) - self._radius[a]
                else:
                    bound = (float(np.linalg.norm(centers[a] - body.transform[:3, 3]))
                             - self._radius[a] - body.radius)
                if bound >= within:
                    continue
                d, pa, pb, n = self.pair(shapes[a].geometry, placed[a], body.geometry,
                                         body.transform)
                if d < within:
                    out.append(Near(d, a, len(shapes) + o, pa, pb, n))
        return out

    def rate_row(self, pair: Near, origins: Array, axes: Array, prismatic: Array) -> Array:
        """Return g (n,): d' = g q' for the pair (n the rate along the normal, a to b)."""
        g = np.zeros(len(axes))
        point_rate(pair.point_a, int(self._k[pair.a]), origins, axes, prismatic,
                   pair.normal, -1.0, g)
        if pair.b < len(self.shapes):
            point_rate(pair.point_b, int(self._k[pair.b]), origins, axes, prismatic,
                       pair.normal, 1.0, g)
        return g
