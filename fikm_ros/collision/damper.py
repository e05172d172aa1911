"""The laws that limit a step near an obstacle: ours (``approach``) and MoveIt Servo's (``scale``).

``approach`` (the default). For each pair nearer than the detection distance, with distance d,
its minimum d_min (``scene_min_distance`` or ``self_min_distance``), gap s = d - d_min and
the rate row g (d' = g q', :mod:`fikm_ros.collision.distances`), the step Δ (n,) of a cycle
dt may close the distance by at most

    c = dt · min(k s, v_stop(s))    (0 when s <= 0)

where k [1/s] (``collision_gain``) is a velocity damper (the gap shrinks at most by the
fraction k dt a cycle, so it approaches d_min and never crosses it) and v_stop the speed from
which a deceleration a (``collision_deceleration``) stops within s
(:func:`fikm_ros.smoother.stopping_speed`). The step sent is the nearest to the wanted Δ0 that
keeps every pair within its bound:

    min (Δ - Δ0)^T W (Δ - Δ0)   subject to   g_i Δ >= -c_i   for every pair i,

in the metric W = J^T J + ε I (:func:`fikm_ros.small_linalg.gram`): nearest in what the
tool does, so the tool keeps the wanted motion along the obstacle and its orientation, and
stops where the wanted motion goes only into it. Hildreth's dual coordinate ascent solves it
(:func:`project`). Only the component of the motion toward an obstacle is removed: motion
along it (g Δ = 0) and away (g Δ > 0) is kept,
and an arm inside d_min may always move out (c = 0 still allows g Δ >= 0). Since Δ = 0 is
always allowed, scaling the result down for the velocity limits keeps it allowed.

``scale`` (MoveIt Servo's collision check): the whole step is scaled by
exp(-ln(1000) (d_thr - d) / d_thr) for the nearest pair inside the threshold d_thr (here the
same ``*_min_distance``: MoveIt's ``*_collision_proximity_threshold`` defaults, 0.02 m and
0.01 m), and by 0 when they overlap.
"""
import math

import numpy as np

from fikm_ros.collision.distances import rate_rows
from fikm_ros.compiled import kernel
from fikm_ros.kinematics.transforms import Array
from fikm_ros.small_linalg import dot, gram, matvec, solve_spd_rows
from fikm_ros.smoother import stopping_speed

SWEEPS = 200  #: of Hildreth's method at most
#: The gap is counted from d_min + MARGIN [m]: the linear model's error on a step
#: (curved surfaces, a turning link) stays inside it, so the distance never goes below d_min.
MARGIN = 1e-3
#: ε of the metric: a joint's motion that moves nothing costs as 1 cm of the tip per rad.
JOINT_WEIGHT = 1e-4
LOG_1000 = math.log(1000.0)


@kernel
def allowed_approach(gap: float, gain: float, deceleration: float, dt: float) -> float:
    """Return c [m]: how much a pair with gap [m] beyond its minimum may close in dt [s]."""
    if gap <= 0.0:
        return 0.0
    return dt * min(gain * gap, stopping_speed(gap, deceleration, dt))


@kernel
def approach_bounds(gaps: Array, gain: float, deceleration: float,
                    dt: float) -> tuple[Array, Array]:
    """Return each pair's allowed approach c (P,) [m] and the braking bound alone (P,) [m]."""
    c = np.empty(gaps.shape[0])
    brake = np.empty(gaps.shape[0])
    for p in range(gaps.shape[0]):
        c[p] = allowed_approach(gaps[p], gain, deceleration, dt)
        brake[p] = stopping_speed(max(gaps[p], 0.0), deceleration, dt) * dt
    return c, brake


@kernel
def project(wanted: Array, rows: Array, dirs: Array, bounds: Array, out: Array) -> int:
    """Write the step nearest to wanted (n,) with rows[i] · step >= -bounds[i] into out (n,).

    Nearest in the metric W (n, n): dirs[i] = W^-1 rows[i]. rows (r, n), bounds (r,) >= 0.
    Hildreth's method: coordinate ascent on the dual multipliers λ_i >= 0 of
    min (Δ - Δ0)^T W (Δ - Δ0), where Δ = Δ0 + Σ λ_i W^-1 g_i. Returns the sweeps run.
    """
    r, n = rows.shape
    lam = np.zeros(r)
    norms = np.empty(r)
    for i in range(r):
        acc = 0.0
        for j in range(n):
            acc += rows[i, j] * dirs[i, j]
        norms[i] = acc
    for j in range(n):
        out[j] = wanted[j]
    for sweep in range(SWEEPS):
        change = 0.0
        for i in range(r):
            if norms[i] < 1e-18:
                continue
            slack = 0.0
            for j in range(n):
                slack += rows[i, j] * out[j]
            new = max(0.0, lam[i] + (-bounds[i] - slack) / norms[i])
            delta = new - lam[i]
            if delta != 0.0:
                lam[i] = new
                for j in range(n):
                    out[j] += delta * dirs[i, j]
                change = max(change, abs(delta) * math.sqrt(norms[i]))
        if change < 1e-13:
            return sweep + 1
    return SWEEPS


@kernel
def approach_step(step: Array, rows: Array, gaps: Array, jac: Array, vmax: Array, dt: float,
                  gain: float, deceleration: float,
                  joint_weight: float) -> tuple[Array, bool, bool, bool]:
    """Return the ``approach`` law's step (n,) and whether it limited, blocked, stopped.

    rows (P, n): the pairs' rate rows; gaps (P,): their distance beyond d_min + MARGIN [m];
    jac (m, n) the metric's Jacobian; vmax (n,) [/s]. ``blocked``: under 5 % of the step
    is left; ``stopping``: a pair approached faster than a braking from it allows.
    """
    p, n = rows.shape
    if p == 0:
        return step.copy(), False, False, False
    bounds, brake = approach_bounds(gaps, gain, deceleration, dt)
    wanted = matvec(rows, step)
    free, stopping = True, False
    for i in range(p):
        if wanted[i] < -bounds[i]:
            free = False
        if -wanted[i] > brake[i] + 1e-12:
            stopping = True
    if free:
        return step.copy(), False, False, False
    dirs = solve_spd_rows(gram(jac, joint_weight), rows)  # W^-1 rows[i], W = J^T J + ε I
    out = np.empty(n)
    project(step, np.ascontiguousarray(rows), dirs, bounds, out)
    over = 0.0
    for j in range(n):
        over = max(over, abs(out[j]) / (vmax[j] * dt))
    if over > 1.0:
        out /= over
    blocked = math.sqrt(dot(out, out)) < 0.05 * math.sqrt(dot(step, step))
    return out, True, blocked, stopping


@kernel
def law(step: Array, a: Array, b: Array, distance: Array, least: Array, point_a: Array,
        point_b: Array, normal: Array, k: Array, origins: Array, axes: Array,
        prismatic: Array, jac: Array, vmax: Array, dt: float, gain: float,
        deceleration: float) -> tuple[Array, int, bool, bool, bool]:
    """Return the approach law's step for measured pairs, the nearest one's index and flags.

    a, b (P,): the pairs (b >= len(k): a scene object); distance, least (P,) [m]; the
    witness points and normals (P, 3); k (s,) the shapes' frames. See
    :func:`approach_step` for the flags (limited, blocked, stopping).
    """
    count = k.shape[0]
    p = a.shape[0]
    nearest, best = 0, np.inf
    ka = np.empty(p, dtype=np.int64)
    kb = np.empty(p, dtype=np.int64)
    gaps = np.empty(p)
    for i in range(p):
        if distance[i] - least[i] < best:
            nearest, best = i, distance[i] - least[i]
        ka[i] = k[a[i]]
        kb[i] = k[b[i]] if b[i] < count else -1
        gaps[i] = distance[i] - least[i] - MARGIN
    rows = rate_rows(point_a, point_b, normal, ka, kb, origins, axes,  # type: ignore[arg-type]
                     prismatic)
    out, limited, blocked, stopping = approach_step(step, rows, gaps, jac, vmax, dt, gain,
                                                    deceleration, JOINT_WEIGHT)
    return out, nearest, limited, blocked, stopping


def scale_factor(distances: Array, thresholds: Array) -> float:
    """Return MoveIt Servo's velocity scale (0..1) for the pairs' distances and thresholds."""
    if not len(distances):
        return 1.0
    if float(distances.min()) <= 0.0:
        return 0.0
    inside = distances < thresholds
    if not inside.any():
        return 1.0
    d, t = distances[inside], thresholds[inside]
    return float(np.exp(-LOG_1000 * (t - d) / t).min())


def within_velocity(step: Array, vmax: Array, dt: float) -> Array:
    """Return step (n,) scaled down by one factor so no joint exceeds vmax (n,) [/s]."""
    over = float(np.max(np.abs(step) / (vmax * dt)))
    return step / over if over > 1.0 else step
