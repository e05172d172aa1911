"""The whole step of the closed-form FIKM in one compiled call, on packed state (issue 25).

Each array handed to a compiled kernel costs about 0.15 µs to pass, more than most of the
arithmetic it feeds: :meth:`Controller.step <fikm_ros.controller.Controller.step>` made
three calls with 40 arguments between them. Here the same kernels run in one call
(:func:`lean_step`) with five arguments, on two flat buffers that hold everything the step
reads and keeps:

- ``f`` (floats): the chain's fixed origins and axes
  (:class:`fikm_ros.kinematics.fk.Kinematics`); the Sec. II-F gain history and filters, the
  limits, the constants; the loop's command, velocity and joints
  (:class:`fikm_ros.loop.CommandState`), updated in place;
- ``ints``: the chain's joint kinds, the gain's sign changes and the step's switches;
- ``out``: a new buffer each step, which the step's results are read from
  (:class:`fikm_ros.lean_io.LeanResult`, on access: a field nobody reads costs nothing).

The gain's arrays, the velocity limit and the loop's arrays are views of ``f``, so that
everything else (:meth:`AdaptiveGain.reset <fikm_ros.gain.AdaptiveGain.reset>`, the speed
scale, :meth:`CommandState.brake <fikm_ros.loop.CommandState.brake>`) still works on them; an
array they replace is copied in before the next step. The arithmetic is that of the kernels
:meth:`Controller.step` composes, in the same order: a replay stays bit for bit what it was.

It covers the steps whose cycle is one mapping: FIKM in closed form, one iteration, no
collision stage, no settling, no stall detector, a position task, and no feed-forward in the
cycle: the paper's loop, and the loop for a lagging arm (``Controller._lean``).
"""
from typing import Any

from fikm_ros.compiled import inlined, kernel
from fikm_ros.gain import HISTORY
from fikm_ros.kinematics.fk import unpacked
from fikm_ros.kinematics.transforms import Array
from fikm_ros.loop import resync
from fikm_ros.stages import (
    fikm_cycle,
    fikm_cycle_tracked,
    position_error,
    send_untracked,
    state_code,
)
from fikm_ros.states import State

#: out's scalars after its arrays: |dr|, K_applied, oscillating, at a position limit,
#: |J dθ|, braking, resynced, the state's code (:data:`STATES`).
SCALARS = 8
#: The states lean_step returns, by code.
STATES = (State.TRACKING, State.CONVERGED, State.JOINT_LIMIT, State.UNREACHABLE)
#: ints after the joint kinds (2n) and the sign changes (n): code, detect, filters,
#: position, velocity, commanded, tracked, m, whether the loop has a command yet.
SWITCHES = 9
#: f's constants after the state's arrays: dt, limit margin, max_error, converged tolerance.
CONSTANTS = 4


def sizes(n: int, m: int) -> tuple[int, ...]:
    """Return the sizes of f's parts, in order.

    The kinematics, the gain's five arrays, the five limits, ff, J, the constants, and the
    loop's command, velocity and joints.
    """
    return (15 * n + 12, HISTORY, 1, m, n, 3, n, n, n, n, n, n, m * n, CONSTANTS, n, n, n)


@inlined
def parts(f: Array, ints: Array, n: int) -> tuple[Any, ...]:
    """Return the views of f's parts for n joints, in order (26).

    The chain (pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot:
    :func:`fikm_ros.kinematics.fk.unpacked`); the gain's errors, k_applied, dr_previous,
    last_step and peaks; the limits lower, upper, vmax, amax and max_lead; ff, J (m, n);
    dt, margin, max_error and the converged tolerance (floats); the loop's command,
    velocity and virtual joints.
    """
    m = ints[3 * n + 7]
    o = 15 * n + 12
    pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot = unpacked(f[:o], ints[:2 * n])
    errors, k_applied = f[o:o + HISTORY], f[o + HISTORY:o + HISTORY + 1]
    o += HISTORY + 1
    dr_previous, last_step, peaks = f[o:o + m], f[o + m:o + m + n], f[o + m + n:o + m + n + 3]
    o += m + n + 3
    lower, upper, vmax, amax, max_lead = f[o:o + n], f[o + n:o + 2 * n], \
        f[o + 2 * n:o + 3 * n], f[o + 3 * n:o + 4 * n], f[o + 4 * n:o + 5 * n]
    o += 5 * n
    ff, jac = f[o:o + n], f[o + n:o + n + m * n].reshape((m, n))
    o += n + m * n
    dt, margin, max_error, tolerance = f[o], f[o + 1], f[o + 2], f[o + 3]
    o += CONSTANTS
    command, velocity, virtual = f[o:o + n], f[o + n:o + 2 * n], f[o + 2 * n:o + 3 * n]
    return (pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, errors, k_applied,
            dr_previous, last_step, peaks, lower, upper, vmax, amax, max_lead, ff, jac, dt,
            margin, max_error, tolerance, command, velocity, virtual)


@inlined
def start_and_error(q_measured: Array, goal: Array, f: Array, ints: Array,
                    out: Array) -> tuple[float, bool]:
    """The step's first stage: the start, then the tip, J (Eq. 1) and the error.

    The start (into out): the measured joints q_measured (n,), or in the commanded loop with
    a command the last one re-synced to them; goal (3,) [m]; the tip, rotation and error into
    out and J into f, as the module says. Returns |dr| and whether the start was re-synced.
    """
    n = q_measured.shape[0]
    s = ints[3 * n:]
    m = s[7]
    (pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, _errors, _k, _dr, _last, _peaks,
     _lower, _upper, _vmax, _amax, max_lead, _ff, jac, _dt, _margin, _max_error, _tolerance,
     _command, _velocity, virtual) = parts(f, ints, n)
    q = out[3 * n:4 * n]
    resynced = False
    if s[5] and s[8]:  # commanded, with a command: from it, within max_lead of the arm
        resynced = resync(q_measured, virtual, max_lead, q)
    else:
        q[:] = q_measured
    error_norm = position_error(q, goal, pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot,
                                out[4 * n + m:4 * n + m + 3],
                                out[4 * n + m + 3:4 * n + m + 12].reshape((3, 3)), jac,
                                out[4 * n:4 * n + m])
    return error_norm, resynced


@kernel
def lean_step(q_measured: Array, goal: Array, f: Array, ints: Array, out: Array) -> None:
    """One step: start -> error and J (Eq. 1) -> gain -> Eq. 28-30 -> limits -> command.

    q_measured (n,), goal (3,) [m]; f, ints as the module says. Writes out: command,
    velocity, step, start (n,) each, error (m,), tip position (3,), rotation (9,), then the
    :data:`SCALARS`.
    """
    n = q_measured.shape[0]
    s = ints[3 * n:]
    m = s[7]
    changes = ints[2 * n:3 * n]
    error_norm, resynced = start_and_error(q_measured, goal, f, ints, out)
    (_pos, _rot, _axis, _z_axis, _prismatic, _tip_pos, _tip_rot, errors, k_applied,
     dr_previous, last_step, peaks, lower, upper, vmax, amax, _max_lead, ff, jac, dt, margin,
     max_error, tolerance, command, velocity, virtual) = parts(f, ints, n)
    q, error = out[3 * n:4 * n], out[4 * n:4 * n + m]
    braking = False
    if s[6]:  # tracked: through the acceleration limits
        if not s[8]:
            command[:] = q
            virtual[:] = q
        step, k, osc, at_limit, moved, braking = fikm_cycle_tracked(
            error, jac, q, ff, max_error, errors, k_applied, dr_previous, last_step, changes,
            s[0], peaks, s[1] != 0, s[2] != 0, lower, upper, vmax, dt, s[3] != 0,
            s[4] != 0, margin, amax, command, velocity, virtual)
    else:
        step, k, osc, at_limit, moved = fikm_cycle(
            error, jac, q, ff, max_error, errors, k_applied, dr_previous, last_step, changes,
            s[0], peaks, s[1] != 0, s[2] != 0, lower, upper, vmax, dt, s[3] != 0,
            s[4] != 0, margin)
        send_untracked(q, step, dt, command, velocity, virtual)
    s[8] = 1
    out[:n] = command
    out[n:2 * n] = velocity
    out[2 * n:3 * n] = step
    t = 4 * n + m + 12
    out[t], out[t + 1], out[t + 2], out[t + 3] = error_norm, k, osc, at_limit
    out[t + 4], out[t + 5], out[t + 6] = moved, braking, resynced
    out[t + 7] = state_code(error_norm, tolerance, at_limit or braking, moved)
