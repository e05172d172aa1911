"""The compiled stages of :meth:`Controller.step <fikm_ros.controller.Controller.step>`.

Error and Jacobian in one call, the error cap, the task motion of a step, and, for the
closed-form FIKM, everything after the error in one call (:func:`fikm_cycle`).
"""
import math

import numpy as np

from fikm_ros.compiled import inlined
from fikm_ros.gain import gain_apply, gain_record
from fikm_ros.kinematics.fk import chain_jacobian_into
from fikm_ros.kinematics.transforms import Array
from fikm_ros.limits import limit_step
from fikm_ros.mapping import ZERO, fikm_indirect
from fikm_ros.smoother import follow


@inlined
def task_motion(jac: Array, step: Array) -> float:
    """Return |J dθ|, the task-space motion of the joint step dθ (n,) through J (m, n)."""
    total = 0.0
    for i in range(jac.shape[0]):
        row = 0.0
        for j in range(jac.shape[1]):
            row += jac[i, j] * step[j]
        total += row * row
    return math.sqrt(total)


@inlined
def cap_error(dr: Array, max_error: float) -> Array:
    """Return dr (m,) scaled down to norm max_error [m] if longer (max_error <= 0: as is)."""
    total = 0.0
    for i in range(dr.shape[0]):
        total += dr[i] * dr[i]
    norm = math.sqrt(total)
    if max_error > 0.0 and norm > max_error:
        return dr * (max_error / norm)
    return dr


@inlined
def position_error(q: Array, goal: Array, pos: Array, rot: Array, axis: Array, z_axis: Array,
                   prismatic: Array, tip_pos: Array, tip_rot: Array, p_out: Array,
                   r_out: Array, jac_out: Array, error_out: Array) -> float:
    """Write the tip position (3,), rotation (3, 3), J (m, n) and dr = goal - p (m,); return |dr|.

    For the position tasks (m <= 3); goal (3,) [m]. One call for Eq. 1 and the error; the
    results go into the caller's arrays (returning new ones costs more than computing them).
    """
    m, n = error_out.shape[0], q.shape[0]
    chain_jacobian_into(q, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, p_out, r_out,
                        jac_out, np.empty((n, 3)), np.empty((n, 3)))
    total = 0.0
    for i in range(m):
        error_out[i] = goal[i] - p_out[i]
        total += error_out[i] * error_out[i]
    return math.sqrt(total)


@inlined
def fikm_cycle(dr: Array, jac: Array, q: Array, ff: Array, max_error: float, errors: Array,
               k_applied: Array, dr_previous: Array, last_step: Array, changes: Array,
               code: int, peaks: Array, detect: bool, filters: bool, lower: Array, upper: Array,
               vmax: Array, dt: float, position: bool, velocity: bool,
               margin: float) -> tuple[Array, float, bool, bool, float]:
    """The step after the error, for the closed-form FIKM, in one compiled call.

    :func:`cap_error` -> Sec. II-F gain (:func:`gain_apply`) -> Eq. 28-30
    (:func:`fikm_indirect`) -> oscillation history (:func:`gain_record`) -> plus the
    feed-forward step ff (n,) -> limits (:func:`limit_step`): exactly what
    :meth:`Controller.step` composes for the other methods. Returns the limited step (n,),
    K_applied, oscillating, at a position limit, and the step's task motion |J dθ|.
    """
    shaped, k, osc = gain_apply(errors, k_applied, dr_previous, changes,
                                cap_error(dr, max_error), code, peaks, detect, filters)
    d_theta = fikm_indirect(shaped, jac)
    gain_record(last_step, changes, d_theta)
    step, _, at_limit = limit_step(lower, upper, vmax, q, d_theta + ff, dt, position, velocity,
                                   margin)
    return step, k, osc, at_limit, task_motion(jac, step)


@inlined
def fikm_cycle_tracked(dr: Array, jac: Array, q: Array, ff: Array, max_error: float,
                       errors: Array, k_applied: Array, dr_previous: Array, last_step: Array,
                       changes: Array, code: int, peaks: Array, detect: bool, filters: bool,
                       lower: Array, upper: Array, vmax: Array, dt: float, position: bool,
                       velocity: bool, margin: float, amax: Array, q_s: Array, v_s: Array,
                       virtual: Array) -> tuple[Array, float, bool, bool, float, bool]:
    """:func:`fikm_cycle`, then the command through the acceleration limits, in one call.

    The loop's joints go from virtual (n,) to q + step; the command q_s (n,) with velocity
    v_s (n,) follows them (:func:`fikm_ros.smoother.follow`). All three are updated in
    place. Returns what fikm_cycle does, and whether braking before a position limit held.
    """
    step, k, osc, at_limit, moved = fikm_cycle(
        dr, jac, q, ff, max_error, errors, k_applied, dr_previous, last_step, changes,
        code, peaks, detect, filters, lower, upper, vmax, dt, position, velocity, margin)
    goal = q + step
    braking = follow(q_s, v_s, goal, virtual, lower, upper, vmax, amax, dt, margin, False)
    virtual[:] = goal
    return step, k, osc, at_limit, moved, braking


@inlined
def send_untracked(q: Array, step: Array, dt: float, command: Array, velocity: Array,
                   virtual: Array) -> None:
    """Write the command of a loop without acceleration limits: q + step (n,), its velocity."""
    for j in range(q.shape[0]):
        virtual[j] = q[j] + step[j]
        command[j] = virtual[j]
        velocity[j] = step[j] / dt


@inlined
def state_code(error_norm: float, tolerance: float, at_limit: bool, moved: float) -> int:
    """Return the step's state code: 0 TRACKING, 1 CONVERGED, 2 JOINT_LIMIT, 3 UNREACHABLE.

    As the controller decides it (:meth:`fikm_ros.controller.Controller._step`), where there
    is no collision stage; :data:`fikm_ros.lean.STATES` by code.
    """
    if error_norm < tolerance:
        return 1
    if at_limit:
        return 2
    if error_norm > 10 * tolerance and moved < 1e-3 * error_norm:
        return 3
    return 0


def feedforward(dr_ff: Array, jac: Array, damping: float) -> Array:
    """Return the joint step (n,) that realises the target's motion dr_ff (m,) over one cycle.

    Beyond the paper. One FIKM step moves only part of the way (its mapping is a scaled
    transpose, dθ = D_c J^T D_r dr with D_c = diag(1/c_j), D_r = diag(1/r_i), Eq. 29-30),
    and mapping what is left again and again converges, too slowly for a cycle, to
    dθ = D_c J^T (J D_c J^T)^-1 dr: the same column weights, and J dθ = dr. That limit is
    computed here directly (an m x m solve, damped by ``damping`` near singularities). J (m, n).
    """
    c = np.abs(jac).sum(axis=0)
    w = np.divide(1.0, c, out=np.zeros_like(c), where=c > ZERO)  # D_c
    jw = jac * w  # J D_c
    lam2 = damping ** 2
    return jw.T @ np.linalg.solve(jw @ jac.T + lam2 * np.eye(len(dr_ff)), dr_ff)
