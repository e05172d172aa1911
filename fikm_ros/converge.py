"""FIKM that converges within a cycle: the mapping of Eq. 28-30 iterated on the arm's model.

Beyond the paper. One FIKM step, dθ = D_c J^T D_r dr (Eq. 28-30 in closed form, D_c =
diag(1/c_j), D_r = diag(1/r_i), Eq. 23-24), moves the tip only part of the way, and the paper
maps what is left again in the next cycle: the tip lags a moving target by centimetres. Here
the cycle itself iterates, up to ``iterations`` times, at the joints each iterate reached
(FK and J again, Eq. 1):

- the direction is FIKM's dθ, conjugated with the previous one (Polak-Ribière), the
  conjugate-gradient method on the error weighted by D_r;
- the gain K of the iterate is the one that minimises |dr - K J s| weighted by D_r along it
  (FIKM's dθ is a descent direction for that norm: D_r J D_c J^T D_r is positive
  semi-definite), a gain schedule in place of Sec. II-F's;
- the joints stay in a box: their position limits less the margin, and what each covers in a
  cycle at its velocity limit. A joint at its bound is left out of the direction, so the
  others carry on (this is what takes the folded arm through its base).

Near a wrist singularity (the pose task) turning the hand exactly takes joint speeds without
bound: on a straight line past one, the exact iterates spin joints 4 and 6 round at their
velocity limits and may end on the wrist's other branch, at a joint limit. With a
``band`` > 0, where the exact step moves a joint faster than ``wrist_speed`` and the position
alone would not, the cycle runs three solves instead (:func:`converge`): the position, with the
orientation anywhere within ``band`` [rad] of the goal's; then the hand turned toward the
goal within ``wrist_speed`` [rad/s] of that; and where a joint needs all of that speed, the
same turn damped, which lets the wrist pass through the singularity instead of round it.
Elsewhere the orientation is exact as before.

No matrix is inverted: each iterate is the chain pass, Eq. 28-30 and a few dot products.
Compiled (fikm_ros.compiled), as the rest of the hot path.
"""
import math

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.fk import chain_jacobian
from fikm_ros.kinematics.transforms import Array
from fikm_ros.mapping import ZERO, fikm_indirect
from fikm_ros.small_linalg import matvec, mul_transposed

#: The iterates stop below this error [m | rad]: far under any tolerance a user sets.
TOLERANCE = 1e-7
#: The orientation rows' weight while the position leads (the first two solves, band > 0).
LEAD_WEIGHT = 0.1
#: The damped hand turn: its orientation rows' weight, and the penalty on joint motion; the
#: damping is about that of DLS with lambda 1 on the orientation rows, so a wrist joint
#: that turns the hand little (near the singularity) is left nearly still.
DAMPED_WEIGHT = 0.003
DAMPING = 1e-3
#: The hand's turn makes a step fast where the position alone would move no joint more than
#: this share of the pose's fastest (a fast jog, say, is exact as ever).
HAND_SHARE = 0.5


@kernel
def rotation_error(goal: Array, rot: Array, out: Array) -> None:
    """Write the rotation vector (3,) [rad] of goal R^T (both (3, 3)) into out (the log map)."""
    e = mul_transposed(goal, rot)
    cos_angle = min(1.0, max(-1.0, (e[0, 0] + e[1, 1] + e[2, 2] - 1.0) / 2.0))
    angle = math.acos(cos_angle)
    wx, wy, wz = e[2, 1] - e[1, 2], e[0, 2] - e[2, 0], e[1, 0] - e[0, 1]
    if angle < 1e-9:
        out[0], out[1], out[2] = wx / 2.0, wy / 2.0, wz / 2.0
    elif math.pi - angle < 1e-6:
        k = 0
        for i in range(1, 3):
            if e[i, i] > e[k, k]:
                k = i
        bkk = (e[k, k] + 1.0) / 2.0
        for i in range(3):
            b = (e[i, k] + (1.0 if i == k else 0.0)) / 2.0
            out[i] = b / math.sqrt(bkk) * angle
    else:
        f = angle / (2.0 * math.sin(angle))
        out[0], out[1], out[2] = wx * f, wy * f, wz * f


@kernel
def joint_box(q: Array, lower: Array, upper: Array, vmax: Array, dt: float, position: bool,
              velocity: bool, margin: float, lo: Array, hi: Array) -> None:
    """Write the bounds (n,) a cycle's joints may reach from q (n,) into lo and hi.

    Position: [lower + margin, upper - margin], widened to hold a joint already beyond it
    (it may always move back, as in :func:`fikm_ros.limits.limit_step`). Velocity: within
    vmax dt of q.
    """
    for j in range(q.shape[0]):
        lo[j], hi[j] = -math.inf, math.inf
        if position:
            lo[j] = min(lower[j] + margin, q[j])
            hi[j] = max(upper[j] - margin, q[j])
        if velocity:
            lo[j] = max(lo[j], q[j] - vmax[j] * dt)
            hi[j] = min(hi[j], q[j] + vmax[j] * dt)


@kernel
def solve(q0: Array, goal_p: Array, goal_r: Array, iterations: int, tolerance: float,
          lower: Array, upper: Array, position: bool, margin: float, lo: Array, hi: Array,
          pos: Array, rot: Array, axis: Array, z_axis: Array, prismatic: Array,
          tip_pos: Array, tip_rot: Array, m: int, band: float, weight: float,
          damping: float) -> tuple[Array, int, bool]:
    """Return the joints (n,) the iterates reach from q0 (n,) in [lo, hi], their count, a hold.

    The last: whether a position limit held a joint. goal_p (3,) [m] and goal_r (3, 3) the
    goal pose (goal_r used only when m == 6); lower, upper, position and margin the position
    limits as :func:`joint_box` takes them, lo and hi its box; the rows of the task are the
    first m of J; the chain's arrays as :func:`fikm_ros.kinematics.fk.chain_jacobian`
    takes them. The error minimised: the D_r-weighted one, its orientation rows (m == 6)
    shrunk by ``band`` [rad] (0 within it) and weighted by ``weight``, plus ``damping``
    times |q - q0|^2 (0: none). Stops when the error is under tolerance [m | rad], or when
    no iterate can reduce it further.
    """
    n = q0.shape[0]
    q = q0.copy()
    held = False
    e = np.empty(m)
    ew = np.empty(m)
    w = np.empty(m)
    s = np.zeros(n)
    g_prev = np.zeros(n)
    conjugate = False
    done = 0
    for it in range(iterations):
        done = it
        p, r, jac = chain_jacobian(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, m)
        for i in range(min(m, 3)):
            e[i] = goal_p[i] - p[i]
        if m == 6:
            rotation_error(goal_r, r, e[3:])
            if band > 0.0:  # only what is beyond the band counts
                turn = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
                shrink = 1.0 - band / turn if turn > band else 0.0
                for i in range(3, 6):
                    e[i] *= shrink
        if math.sqrt(np.sum(e * e)) < tolerance:
            break
        for i in range(m):
            ew[i] = e[i] * weight if i >= 3 else e[i]
        g = fikm_indirect(ew, jac)  # Eq. 28-30
        if damping > 0.0:  # and the descent of damping |q - q0|^2, scaled as FIKM's (D_c)
            for j in range(n):
                c = 0.0
                for i in range(m):
                    c += abs(jac[i, j])
                if c > ZERO:
                    g[j] -= damping * (q[j] - q0[j]) / c
        for j in range(n):  # a joint at its bound is left out of the direction
            if (q[j] >= hi[j] and g[j] > 0.0) or (q[j] <= lo[j] and g[j] < 0.0):
                g[j] = 0.0
                if position and (q[j] >= upper[j] - margin or q[j] <= lower[j] + margin):
                    held = True
        beta = 0.0
        if conjugate:  # Polak-Ribière, restarted where it would not descend
            gg = np.sum(g_prev * g_prev)
            if gg > 0.0:
                beta = max(0.0, np.sum(g * (g - g_prev)) / gg)
        for i in range(m):
            ri = 0.0
            for j in range(n):
                ri += abs(jac[i, j])
            w[i] = (1.0 / ri if ri > ZERO else 0.0) * (weight if i >= 3 else 1.0)  # D_r
        k, den = 0.0, 0.0
        for _ in range(2):
            for j in range(n):
                s[j] = g[j] + beta * s[j]
                if (q[j] >= hi[j] and s[j] > 0.0) or (q[j] <= lo[j] and s[j] < 0.0):
                    s[j] = 0.0
            js = matvec(jac, s)
            num = np.sum(w * e * js) - damping * np.sum((q - q0) * s)
            den = np.sum(w * js * js) + damping * np.sum(s * s)
            k = num / den if den > 0.0 else 0.0
            if k > 0.0 or beta == 0.0:
                break
            beta = 0.0  # not a descent direction: FIKM's own
            s[:] = 0.0
        if not k > 0.0:
            break
        k_box = math.inf  # the largest gain that stays in the box
        for j in range(n):
            if s[j] > 0.0:
                k_box = min(k_box, (hi[j] - q[j]) / s[j])
            elif s[j] < 0.0:
                k_box = min(k_box, (lo[j] - q[j]) / s[j])
        conjugate = k < k_box  # a bound reached changes the problem: restart
        k = min(k, k_box)
        for j in range(n):
            q[j] = min(hi[j], max(lo[j], q[j] + k * s[j]))
        g_prev[:] = g
        done = it + 1
    return q, done, held


@kernel
def converge(q0: Array, goal_p: Array, goal_r: Array, iterations: int, tolerance: float,
             lower: Array, upper: Array, vmax: Array, dt: float, position: bool,
             velocity: bool, margin: float, pos: Array, rot: Array, axis: Array,
             z_axis: Array, prismatic: Array, tip_pos: Array, tip_rot: Array,
             m: int, band: float, wrist_speed: float) -> tuple[Array, int, bool]:
    """Return the step (n,) toward the goal from q0 (n,), the iterates run, a limit held.

    The goal, limits and chain as :func:`solve` and :func:`joint_box` take them. The exact
    solve first; for the pose task with band [rad] > 0, where it moves a joint faster than
    wrist_speed [rad/s] and the position alone would not (:data:`HAND_SHARE`), the three
    solves of the module's docstring instead.
    """
    n = q0.shape[0]
    lo, hi = np.empty(n), np.empty(n)
    joint_box(q0, lower, upper, vmax, dt, position, velocity, margin, lo, hi)
    q, done, held = solve(q0, goal_p, goal_r, iterations, tolerance, lower, upper, position,
                          margin, lo, hi, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot,
                          m, 0.0, 1.0, 0.0)
    turn = wrist_speed * dt
    fast = 0.0
    for j in range(n):
        fast = max(fast, abs(q[j] - q0[j]))
    if m < 6 or not band > 0.0 or not fast > turn:  # the exact step
        return q - q0, done, held
    qp, _, _ = solve(q0, goal_p, goal_r, iterations, tolerance, lower, upper, position, margin,
                     lo, hi, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, 3, 0.0, 1.0,
                     0.0)
    reach = 0.0
    for j in range(n):
        reach = max(reach, abs(qp[j] - q0[j]))
    if reach > HAND_SHARE * fast:  # the position's own motion is fast: no wrist to spare
        return q - q0, done, held
    qa, done, held = solve(q0, goal_p, goal_r, iterations, tolerance, lower, upper, position,
                           margin, lo, hi, pos, rot, axis, z_axis, prismatic, tip_pos,
                           tip_rot, m, band, LEAD_WEIGHT, 0.0)
    for j in range(n):  # the hand turn's box, about where the position solve left the joints
        lo[j] = min(qa[j], max(lo[j], qa[j] - turn))
        hi[j] = max(qa[j], min(hi[j], qa[j] + turn))
    qb, more, held_b = solve(qa, goal_p, goal_r, iterations, tolerance, lower, upper,
                             position, margin, lo, hi, pos, rot, axis, z_axis, prismatic,
                             tip_pos, tip_rot, m, 0.0, LEAD_WEIGHT, 0.0)
    saturated = False
    for j in range(n):
        saturated = saturated or abs(qb[j] - qa[j]) >= turn * (1.0 - 1e-9)
    if saturated:  # a joint needs all the speed it has: near a wrist singularity, damped
        qb, more, held_b = solve(qa, goal_p, goal_r, iterations, tolerance, lower, upper,
                                 position, margin, lo, hi, pos, rot, axis, z_axis,
                                 prismatic, tip_pos, tip_rot, m, 0.0, DAMPED_WEIGHT, DAMPING)
    return qb - q0, done + more, held or held_b
