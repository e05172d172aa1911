"""The broad phase, compiled: where the shapes are, and which pairs need coal's distance.

One call places every shape (:func:`placement`), one more bounds every pair's distance from
below and keeps the pairs a step could bring within their bound (:func:`candidates`); only
those go to coal (:mod:`fikm_ros.collision.distances`). Without this, numpy's per-call cost
on arrays of a dozen shapes is most of the stage's time.
"""
import math

import numpy as np

from fikm_ros.collision.distances import frame_poses
from fikm_ros.compiled import kernel
from fikm_ros.kinematics.transforms import Array


@kernel
def placement(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array, prismatic: Array,
              tip_pos: Array, tip_rot: Array, k: Array, offset: Array,
              center: Array) -> tuple[Array, Array, Array, Array, Array]:
    """Return the shapes' rotations (s, 3, 3), positions, centres, joint origins and axes.

    k (s,): each shape's frame; offset (s, 4, 4) its transform in that frame; center (s, 3)
    its bounding sphere's centre in its own frame.
    """
    rots, ps, origins, axes = frame_poses(q, pos, rot, axis, z_axis, prismatic, tip_pos,
                                          tip_rot)
    s = k.shape[0]
    rot_s = np.empty((s, 3, 3))
    trans = np.empty((s, 3))
    centers = np.empty((s, 3))
    for i in range(s):
        f = k[i]
        for r in range(3):
            for c in range(4):
                v = rots[f, r, 0] * offset[i, 0, c] + rots[f, r, 1] * offset[i, 1, c] + \
                    rots[f, r, 2] * offset[i, 2, c]
                if c == 3:
                    trans[i, r] = v + ps[f, r]
                else:
                    rot_s[i, r, c] = v
        for r in range(3):
            centers[i, r] = trans[i, r] + rot_s[i, r, 0] * center[i, 0] + \
                rot_s[i, r, 1] * center[i, 1] + rot_s[i, r, 2] * center[i, 2]
    return rot_s, trans, centers, origins, axes


@kernel
def _allowed(gap: float, gain: float, deceleration: float, dt: float) -> float:
    """Return a lower bound of the approach a pair at gap [m] may make in dt [s]."""
    if gap <= 0.0:
        return 0.0
    return dt * min(gain * gap, max(math.sqrt(2.0 * deceleration * gap)
                                    - 0.5 * deceleration * dt, 0.0))


@kernel
def box_separation(rot: Array, trans: Array, points: Array, t: Array, half: Array) -> float:
    """Return a lower bound [m] of a shape's distance to a box: their projections' gap.

    The largest gap between the projections on one of the box's axes.

    rot (3, 3), trans (3,): the shape's placement; points (p, 3) its points (their hull is
    the shape); t (4, 4) the box's transform, half (3,) its half sides.
    """
    best = 0.0
    for c in range(3):
        ax, ay, az = t[0, c], t[1, c], t[2, c]
        # the axis in the shape's frame, and the shape origin's offset along it
        lx = rot[0, 0] * ax + rot[1, 0] * ay + rot[2, 0] * az
        ly = rot[0, 1] * ax + rot[1, 1] * ay + rot[2, 1] * az
        lz = rot[0, 2] * ax + rot[1, 2] * ay + rot[2, 2] * az
        base = (trans[0] - t[0, 3]) * ax + (trans[1] - t[1, 3]) * ay + (trans[2] - t[2, 3]) * az
        low, high = math.inf, -math.inf
        for i in range(points.shape[0]):
            v = points[i, 0] * lx + points[i, 1] * ly + points[i, 2] * lz
            low = min(low, v)
            high = max(high, v)
        gap = max(base + low - half[c], -half[c] - base - high)
        best = max(best, gap)
    return best


@kernel
def candidates(centers: Array, radius: Array, k: Array, pairs: Array, scene_t: Array,
               scene_half: Array, scene_radius: Array, origins: Array, prismatic: Array,
               step: Array, within: float, least_self: float, least_scene: float,
               margin: float, gain: float, deceleration: float, dt: float,
               scale: bool, rot: Array, trans: Array, points: Array,
               starts: Array) -> tuple[Array, Array, Array]:
    """Return the pairs (a (P,), b (P,)) to measure exactly and their minima (P,) [m].

    pairs (r, 2): the self pairs; scene_t (o, 4, 4), scene_half (o, 3) (a box's half sides,
    or -1 for a sphere bound of scene_radius (o,)). A pair's lower bound is the bounding
    spheres' gap; with a box, the larger of a sphere's exact distance to it and
    :func:`box_separation` (rot (s, 3, 3), trans (s, 3): the shapes' placement; points
    (N, 3) all shapes' points, shape i's from starts[i] to starts[i + 1]). Kept: a bound
    under ``within``, and (``scale``) under the pair's minimum, or (approach) a step (n,)
    that could bring the pair within its allowed approach (each point moves at most
    Σ_j lever_j |Δ_j|); and always the pair of least bound beyond its minimum.
    """
    s, n = centers.shape[0], origins.shape[0]
    moves = np.zeros(s)
    for i in range(s):
        for j in range(min(k[i], n)):
            if prismatic[j]:
                lever = 1.0
            else:
                dx = centers[i, 0] - origins[j, 0]
                dy = centers[i, 1] - origins[j, 1]
                dz = centers[i, 2] - origins[j, 2]
                lever = math.sqrt(dx * dx + dy * dy + dz * dz) + radius[i]
            moves[i] += lever * abs(step[j])
    r, o = pairs.shape[0], scene_t.shape[0]
    total = r + s * o
    a_out = np.empty(total, dtype=np.int64)
    b_out = np.empty(total, dtype=np.int64)
    least_out = np.empty(total)
    count = 0
    best, best_a, best_b, best_least = math.inf, -1, -1, 0.0
    for p in range(total):
        if p < r:
            a, b = pairs[p, 0], pairs[p, 1]
            dx = centers[a, 0] - centers[b, 0]
            dy = centers[a, 1] - centers[b, 1]
            dz = centers[a, 2] - centers[b, 2]
            bound = math.sqrt(dx * dx + dy * dy + dz * dz) - radius[a] - radius[b]
            least, reach = least_self, moves[a] + moves[b]
        else:
            a, ob = (p - r) % s, (p - r) // s
            b = s + ob
            t = scene_t[ob]
            lx = centers[a, 0] - t[0, 3]
            ly = centers[a, 1] - t[1, 3]
            lz = centers[a, 2] - t[2, 3]
            if scene_half[ob, 0] >= 0.0:
                acc = 0.0
                for c in range(3):
                    local = lx * t[0, c] + ly * t[1, c] + lz * t[2, c]
                    out = max(abs(local) - scene_half[ob, c], 0.0)
                    acc += out * out
                bound = math.sqrt(acc) - radius[a]
                if bound < within:  # tighter: the gap of the projections on the box's axes
                    bound = max(bound, box_separation(
                        rot[a], trans[a], points[starts[a]:starts[a + 1]], t, scene_half[ob]))
            else:
                bound = math.sqrt(lx * lx + ly * ly + lz * lz) - radius[a] - scene_radius[ob]
            least, reach = least_scene, moves[a]
        if bound >= within:
            continue
        if bound - least < best:
            best, best_a, best_b, best_least = bound - least, a, b, least
        if scale:
            keep = bound < least
        else:
            keep = reach >= _allowed(bound - least - margin, gain, deceleration, dt)
        if keep:
            a_out[count], b_out[count], least_out[count] = a, b, least
            count += 1
    if best_a >= 0:
        seen = False
        for p in range(count):
            if a_out[p] == best_a and b_out[p] == best_b:
                seen = True
        if not seen:
            a_out[count], b_out[count], least_out[count] = best_a, best_b, best_least
            count += 1
    return a_out[:count], b_out[:count], least_out[:count]


@kernel
def stage(q: Array, pos: Array, rot: Array, axis: Array, z_axis: Array, prismatic: Array,
          tip_pos: Array, tip_rot: Array, k: Array, offset: Array, center: Array,
          radius: Array, pairs: Array, scene_t: Array, scene_half: Array, scene_radius: Array,
          step: Array, limits: Array, scale: bool, points: Array,
          starts: Array) -> tuple[Array, Array, Array, Array, Array, Array, Array]:
    """Return :func:`placement` and :func:`candidates` in one call (the stage's broad phase).

    limits (7,): within, least_self, least_scene, margin, gain, deceleration, dt. Returns
    the shapes' rotations and positions, the joints' origins and axes, and the pairs a, b
    and minima to measure.
    """
    rot_s, trans, centers, origins, axes = placement(q, pos, rot, axis, z_axis, prismatic,
                                                     tip_pos, tip_rot, k, offset, center)
    a, b, least = candidates(centers, radius, k, pairs, scene_t, scene_half, scene_radius,
                             origins, prismatic, step, limits[0], limits[1], limits[2],
                             limits[3], limits[4], limits[5], limits[6], scale, rot_s, trans,
                             points, starts)
    return rot_s, trans, origins, axes, a, b, least
