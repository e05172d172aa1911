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
from fikm_ros.small_linalg import matvec


def _prime() -> None:
    """Make one fixed query, so that every process starts coal from the same state.

    coal 3.0.3's GJK answers the same query differently in the last bits (1e-13 m) after a
    first query of another kind: some state is set by the first call of a process. Without
    this, a replay in a process that measured something else first (a test, a judge) would
    not reproduce a live run bit for bit; with it, every process's first query is this one.
    """
    box = coal.Box(0.1, 0.1, 0.1)
    coal.distance(box, coal.Transform3s(), box,
                  coal.Transform3s(np.eye(3), np.array([0.3, 0.0, 0.0])),
                  coal.DistanceRequest(), coal.DistanceResult())


_prime()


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
        p = p + matvec(r, pos[j])
        r = _mul3(r, rot[j])
        origins[j] = p
        axes[j] = matvec(r, axis[j])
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


@kernel
def rate_rows(points_a: Array, points_b: Array, normals: Array, ka: Array, kb: Array,
              origins: Array, axes: Array, prismatic: Array) -> Array:
    """Return the rows g (P, n) of P pairs: d' = g q' (kb < 0: b is fixed, a scene object).

    points_a, points_b, normals (P, 3): the witness points and the normal from a to b.
    """
    rows = np.zeros((points_a.shape[0], origins.shape[0]))
    for p in range(points_a.shape[0]):
        point_rate(points_a[p], ka[p], origins, axes, prismatic, normals[p], -1.0, rows[p])
        if kb[p] >= 0:
            point_rate(points_b[p], kb[p], origins, axes, prismatic, normals[p], 1.0, rows[p])
    return rows


class Hits(NamedTuple):
    """The pairs measured in one cycle, as arrays.

    a, b (P,), distance (P,) [m], and the witness points and normal (a toward b) (P, 3) in
    the base frame.
    """

    a: Array
    b: Array
    distance: Array
    point_a: Array
    point_b: Array
    normal: Array


class Near(NamedTuple):
    """One pair measured: a the arm's shape, b the other (a shape of the arm or of the scene)."""

    distance: float  # signed [m]: < 0 when they overlap
    a: int  # index of a's shape
    b: int  # index of b (a shape, or len(shapes) + the scene object's index)
    point_a: Array  # (3,) nearest point on a, base frame
    point_b: Array  # (3,) on b
    normal: Array  # (3,) unit, from a toward b


def box_gaps(centers: Array, transform: Array, half: Array) -> Array:
    """Return the distances [m] from points (s, 3) to a box of half sides (3,) at transform."""
    local = (centers - transform[:3, 3]) @ transform[:3, :3]
    out = np.maximum(np.abs(local) - half, 0.0)
    return np.sqrt((out * out).sum(axis=1))


def transform3s(t: Array) -> coal.Transform3s:
    """Return coal's transform of a 4x4 one."""
    return coal.Transform3s(t[:3, :3], t[:3, 3])


class Measure:
    """Measures the pairs of the arm's shapes (and the scene) that may be near."""

    def __init__(self, shapes: list[Shape], self_pairs: list[tuple[int, int]]) -> None:
        """Keep the shapes and the self pairs (i, j) to check (the matrix's)."""
        self.shapes = shapes
        self.self_pairs = np.array(self_pairs, dtype=int).reshape(-1, 2)
        self._k = np.array([s.k for s in shapes], dtype=int)
        self._offset = np.array([s.offset for s in shapes]).reshape(-1, 4, 4)
        self._center = np.array([s.center for s in shapes]).reshape(-1, 3)
        self._radius = np.array([s.radius for s in shapes])
        self._geometry = [s.geometry for s in shapes]
        self._tfs = [coal.Transform3s() for _ in shapes]
        self._result = coal.DistanceResult()
        self._points = np.concatenate([s.points for s in shapes]) if shapes else \
            np.zeros((0, 3))
        self._starts = np.cumsum([0] + [len(s.points) for s in shapes])
        self._request = coal.DistanceRequest()

    def place(self, rots: Array, ps: Array) -> Array:
        """Return each shape's transform (s, 4, 4) in the base frame from the frames' poses."""
        frames = np.zeros((len(ps), 4, 4))
        frames[:, :3, :3], frames[:, :3, 3], frames[:, 3, 3] = rots, ps, 1.0
        return frames[self._k] @ self._offset

    def pair(self, geom_a: coal.CollisionGeometry, ta: coal.Transform3s | Array,
             geom_b: coal.CollisionGeometry,
             tb: coal.Transform3s | Array) -> tuple[float, Array, Array, Array]:
        """Return coal's signed distance, the witness points and the normal (a toward b)."""
        res = coal.DistanceResult()
        if isinstance(ta, np.ndarray):
            ta = transform3s(ta)
        if isinstance(tb, np.ndarray):
            tb = transform3s(tb)
        d = coal.distance(geom_a, ta, geom_b, tb, self._request, res)
        pa, pb, normal = res.getNearestPoint1(), res.getNearestPoint2(), res.normal
        length = math.sqrt(float(normal @ normal))
        if not length > 0:
            gap = pb - pa
            length = math.sqrt(float(gap @ gap))
            normal = gap / length if length > 0 else np.array([0.0, 0.0, 1.0])
        elif length != 1.0:
            normal = normal / length
        return float(d), pa, pb, normal

    def centers(self, placed: Array) -> Array:
        """Return the shapes' bounding-sphere centres (s, 3) in the base frame."""
        return np.einsum('sij,sj->si', placed[:, :3, :3], self._center) + placed[:, :3, 3]

    def bounds(self, centers: Array, scene: list[SceneObject]) -> tuple[Array, Array, Array]:
        """Return every pair (a (P,), b (P,)) and a lower bound of its distance (P,) [m].

        The self pairs first, then each shape with each scene object (b = shapes + the
        object's index). A bound: the bounding spheres' gap, or a sphere's exact distance
        to a box.
        """
        radius, count = self._radius, len(self.shapes)
        i, j = self.self_pairs[:, 0], self.self_pairs[:, 1]
        gap = centers[i] - centers[j]
        first = [np.sqrt((gap * gap).sum(axis=1)) - radius[i] - radius[j]]
        a_list, b_list = [i], [j]
        every = np.arange(count)
        for o, body in enumerate(scene):
            if body.half is not None:
                bound = box_gaps(centers, body.transform, body.half) - radius
            else:
                gap = centers - body.transform[:3, 3]
                bound = np.sqrt((gap * gap).sum(axis=1)) - radius - body.radius
            first.append(bound)
            a_list.append(every)
            b_list.append(np.full(count, count + o))
        return np.concatenate(a_list), np.concatenate(b_list), np.concatenate(first)

    def levers(self, centers: Array, origins: Array, prismatic: Array) -> Array:
        """Return w (s, n): a point of shape s moves at most Σ_j w_sj |q'_j| [m/s].

        For a joint j before the shape's frame: the farthest the shape reaches from the
        joint's origin (1 for a prismatic joint); 0 for the joints after it.
        """
        gap = centers[:, None, :] - origins[None, :, :]
        w = np.sqrt((gap * gap).sum(axis=2)) + self._radius[:, None]
        w[:, prismatic] = 1.0
        return np.where(np.arange(len(origins))[None, :] < self._k[:, None], w, 0.0)

    def measure(self, rot: Array, trans: Array, a: Array, b: Array,
                scene: list[SceneObject]) -> Hits:
        """Return the exact distances and witness points of the pairs (a[i], b[i]).

        rot (s, 3, 3), trans (s, 3): the shapes' placement in the base frame (C order).
        """
        count, total = len(self.shapes), len(a)
        block = np.empty((total, 10))
        hits = Hits(a, b, block[:, 0], block[:, 1:4], block[:, 4:7], block[:, 7:])
        geometry, tfs = self._geometry, self._tfs
        a_list, b_list = a.tolist(), b.tolist()
        for s in set(a_list).union(j for j in b_list if j < count):
            tfs[s].setRotation(rot[s])
            tfs[s].setTranslation(trans[s])
        request, distance, res = self._request, coal.distance, self._result
        d, pa, pb, normal = hits.distance, hits.point_a, hits.point_b, hits.normal
        for p in range(total):
            i, j = a_list[p], b_list[p]
            if j < count:
                geom_b, tb = geometry[j], tfs[j]
            else:
                body = scene[j - count]
                geom_b, tb = body.geometry, body.coal
            res.clear()
            d[p] = distance(geometry[i], tfs[i], geom_b, tb, request, res)
            pa[p], pb[p], normal[p] = res.getNearestPoint1(), res.getNearestPoint2(), res.normal
        # (np.add.reduce and nonzero, not .sum and np.flatnonzero: the same, without the
        # Python wrappers, which cost a cycle tens of µs with the caches cold)
        bad = np.add.reduce(normal * normal, axis=1) < 0.25
        for p in bad.nonzero()[0].tolist():  # coal gave no normal: along the witnesses
            gap = pb[p] - pa[p]
            length = math.sqrt(float(gap @ gap))
            normal[p] = gap / length if length > 0 else (0.0, 0.0, 1.0)
        return hits

    def near(self, placed: Array, scene: list[SceneObject], within: float) -> list[Near]:
        """Return every pair nearer than ``within`` [m]."""
        a, b, bound = self.bounds(self.centers(placed), scene)
        keep = bound < within
        h = self.measure(np.ascontiguousarray(placed[:, :3, :3]),
                         np.ascontiguousarray(placed[:, :3, 3]), a[keep], b[keep], scene)
        return [Near(float(h.distance[p]), int(h.a[p]), int(h.b[p]), h.point_a[p],
                     h.point_b[p], h.normal[p])
                for p in range(len(h.a)) if h.distance[p] < within]

    def rate_row(self, pair: Near, origins: Array, axes: Array, prismatic: Array) -> Array:
        """Return g (n,): d' = g q' for the pair (n the rate along the normal, a to b)."""
        g = np.zeros(len(axes))
        point_rate(pair.point_a, int(self._k[pair.a]), origins, axes, prismatic,
                   pair.normal, -1.0, g)
        if pair.b < len(self.shapes):
            point_rate(pair.point_b, int(self._k[pair.b]), origins, axes, prismatic,
                       pair.normal, 1.0, g)
        return g
