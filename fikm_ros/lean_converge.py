"""fikm_node's default cycle (FIKM iterated to convergence) in two compiled calls (issue 25).

:meth:`Controller._step <fikm_ros.controller.Controller._step>` runs the iterated cycle as
about ten calls between Python and compiled code (the start, Eq. 1 and the error, the
iterates, |J dθ|, the acceleration-limited command), each passing its arrays one by one:
on arm_7dof, 27 µs a cycle, 9 of them the iterates (hot, 2026-12-18). Here the same kernels
run on the packed buffers of :class:`fikm_ros.lean_io.LeanStep`, in two calls (19 µs):

- :func:`converge_start`: the start (the measured joints, or the last command re-synced to
  them: :mod:`fikm_ros.loop`), the tip, J (Eq. 1) and the error;
- :func:`converge_finish`: :func:`fikm_ros.converge.converge` from there, |J dθ|, the
  command through the acceleration limits (:func:`fikm_ros.smoother.follow`) and the state.

Between them the stall detector may hold the arm instead (it needs the error first), and
after them the settle stage shifts the goal: both stay in Python, as the controller has them.
The arithmetic is the kernels' own, in the same order: a replay stays bit for bit what it was.
It covers the position tasks (m <= 3) without a collision stage or feed-forward.
"""
from collections.abc import Callable

from fikm_ros.compiled import kernel
from fikm_ros.converge import TOLERANCE, converge
from fikm_ros.kinematics.transforms import Array
from fikm_ros.lean import SWITCHES, parts, start_and_error
from fikm_ros.lean_io import LeanResult, LeanStep
from fikm_ros.loop import CommandState
from fikm_ros.smoother import follow
from fikm_ros.stages import send_untracked, state_code, task_motion


@kernel
def converge_start(q_measured: Array, goal: Array, f: Array, ints: Array, out: Array) -> None:
    """Write the start, error, tip position and rotation into out as lean_step does; J into f.

    q_measured (n,), goal (3,) [m]; f, ints and out as :func:`fikm_ros.lean.lean_step` has
    them (:func:`fikm_ros.lean.start_and_error`). Writes |dr| where lean_step does.
    """
    n = q_measured.shape[0]
    t = 4 * n + ints[3 * n + 7] + 12  # the scalars, after the m error rows
    out[t], out[t + 6] = start_and_error(q_measured, goal, f, ints, out)


@kernel
def converge_finish(goal: Array, f: Array, ints: Array, out: Array, iterations: int,
                    band: float, wrist_speed: float) -> None:
    """From converge_start's out: the iterates to goal (3,) [m], the command, the state.

    iterations, band and wrist_speed as :func:`fikm_ros.converge.converge` takes them.
    Writes out's command, velocity and step, and the scalars after them (the gain 1).
    """
    n = (ints.shape[0] - SWITCHES) // 3
    s = ints[3 * n:]
    m = s[7]
    (pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, _errors, _k, _dr, _last, _peaks,
     lower, upper, vmax, amax, _max_lead, _ff, jac, dt, margin, _max_error, tolerance,
     command, velocity, virtual) = parts(f, ints, n)
    q = out[3 * n:4 * n]
    t = 4 * n + m + 12
    error_norm = out[t]
    d_theta, _, held = converge(
        q, goal, out[4 * n + m + 3:4 * n + m + 12].reshape((3, 3)), iterations, TOLERANCE,
        lower, upper, vmax, dt, s[3] != 0, s[4] != 0, margin, pos, rot, axis, z_axis,
        prismatic, tip_pos, tip_rot, m, band, wrist_speed)
    step = out[2 * n:3 * n]
    step[:] = d_theta
    moved = task_motion(jac, step)
    braking = False
    if s[6]:  # tracked: the command follows start + step within the acceleration limits
        if not s[8]:
            command[:] = q
            virtual[:] = q
        previous = virtual.copy()
        for j in range(n):
            virtual[j] = q[j] + step[j]
        braking = follow(command, velocity, virtual, previous, lower, upper, vmax, amax, dt,
                         margin, False)
    else:
        send_untracked(q, step, dt, command, velocity, virtual)
    s[8] = 1
    out[:n] = command
    out[n:2 * n] = velocity
    out[t + 1], out[t + 2], out[t + 3] = 1.0, 0.0, held
    out[t + 4], out[t + 5] = moved, braking
    out[t + 7] = state_code(error_norm, tolerance, held or braking, moved)


def converged_step(lean: LeanStep, cs: CommandState, q_measured: Array, goal: Array,
                   iterations: int, band: float, wrist_speed: float,
                   hold: Callable[[float], bool]) -> tuple[LeanResult, bool]:
    """Run the iterated cycle from q_measured (n,) toward goal (3,) [m]; cs: the loop.

    hold(|dr|): whether to hold instead (the stall detector), asked between the two calls;
    the second: whether it did (the result then has the start, the error and the pose only).
    """
    result = lean.step(cs, q_measured, goal, converge_start)
    if hold(result.error_norm):
        return result, True
    converge_finish(goal, lean.f, lean.ints, result.buffer, iterations, band, wrist_speed)
    return result, False
