"""The whole step of the closed-form FIKM in one compiled call, on packed state (issue 25).

Each array handed to a compiled kernel costs about 0.1 µs to pass, more than most of the
arithmetic it feeds: :meth:`Controller.step <fikm_ros.controller.Controller.step>` made
three calls with 40 arguments between them. Here the same kernels run in one call
(:func:`lean_step`), on a few flat buffers that hold everything the step reads and keeps:

- ``kin``: the chain's fixed origins and axes (:class:`fikm_ros.kinematics.fk.Kinematics`),
  ``flags`` its boolean arrays;
- ``state``: the Sec. II-F gain history and filters, the limits, the constants;
- ``counts``: the gain's sign changes and the step's switches;
- ``command``, ``velocity``, ``virtual``: the loop's (:class:`fikm_ros.loop.CommandState`),
  updated in place;
- ``out``: a new buffer each step, which the step's results are views of.

The gain's arrays and the velocity limit are views of ``state``, so that everything else
(:meth:`AdaptiveGain.reset <fikm_ros.gain.AdaptiveGain.reset>`, the speed scale) still works
on them. The arithmetic is that of the kernels :meth:`Controller.step` composes, in the same
order: a replay stays bit for bit what it was.

It covers the steps whose cycle is one mapping: FIKM in closed form, one iteration, no
collision stage, no settling, no stall detector, a position task, and no feed-forward in the
cycle: the paper's loop, and the loop for a lagging arm (``Controller._lean``).
"""
from typing import Any

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.gain import HISTORY, AdaptiveGain
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import Array
from fikm_ros.loop import COMMANDED, CommandState, resync
from fikm_ros.stages import fikm_cycle, fikm_cycle_tracked, position_error

#: out's scalars after its arrays: |dr|, K_applied, oscillating, at a position limit,
#: |J dθ|, braking, resynced, the state's code (:data:`STATE_CODES`).
SCALARS = 8
#: The state codes lean_step returns, in the controller's names.
STATE_CODES = ('TRACKING', 'CONVERGED', 'JOINT_LIMIT', 'UNREACHABLE')
#: counts after the sign changes (n,): code, detect, filters, position, velocity,
#: commanded, tracked, m, whether the loop has a command yet.
SWITCHES = 9
#: state after its arrays: dt, limit margin, max_error, converged tolerance.
CONSTANTS = 4


@kernel
def lean_step(q_measured: Array, goal: Array, kin: Array, flags: Array, state: Array,
              counts: Array, command: Array, velocity: Array, virtual: Array,
              out: Array) -> None:
    """One step: start -> error and J (Eq. 1) -> gain -> Eq. 28-30 -> limits -> command.

    q_measured (n,), goal (3,) [m]; the buffers as the module says. Writes out: command,
    velocity, step, start (n,) each, error (m,), tip position (3,), rotation (9,), then the
    :data:`SCALARS`.
    """
    n = q_measured.shape[0]
    s = counts[n:]
    m = s[7]
    pos, rot = kin[:3 * n].reshape((n, 3)), kin[3 * n:12 * n].reshape((n, 3, 3))
    axis, tip_pos, tip_rot = kin[12 * n:15 * n].reshape((n, 3)), kin[15 * n:15 * n + 3], \
        kin[15 * n + 3:15 * n + 12].reshape((3, 3))
    z_axis, prismatic = flags[:n], flags[n:]
    o = HISTORY
    errors, k_applied = state[:o], state[o:o + 1]
    dr_previous, last_step = state[o + 1:o + 1 + m], state[o + 1 + m:o + 1 + m + n]
    o += 1 + m + n
    peaks = state[o:o + 3]
    o += 3
    lower, upper, vmax, amax = state[o:o + n], state[o + n:o + 2 * n], \
        state[o + 2 * n:o + 3 * n], state[o + 3 * n:o + 4 * n]
    max_lead, ff, jac = state[o + 4 * n:o + 5 * n], state[o + 5 * n:o + 6 * n], \
        state[o + 6 * n:o + 6 * n + m * n].reshape((m, n))
    o += 6 * n + m * n
    dt, margin, max_error, tolerance = state[o], state[o + 1], state[o + 2], state[o + 3]
    changes = counts[:n]
    q = out[3 * n:4 * n]  # the start
    resynced = False
    if s[5] and s[8]:  # commanded, with a command: from it, within max_lead of the arm
        resynced = resync(q_measured, virtual, max_lead, q)
    else:
        q[:] = q_measured
    error = out[4 * n:4 * n + m]
    p_out, r_out = out[4 * n + m:4 * n + m + 3], out[4 * n + m + 3:4 * n + m + 12]
    error_norm = position_error(q, goal, pos, rot, axis, z_axis, prismatic, tip_pos,
                                tip_rot, p_out, r_out.reshape((3, 3)), jac, error)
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
        for j in range(n):
            virtual[j] = q[j] + step[j]
            command[j] = virtual[j]
            velocity[j] = step[j] / dt
    s[8] = 1
    out[:n] = command
    out[n:2 * n] = velocity
    out[2 * n:3 * n] = step
    code = 0
    if error_norm < tolerance:
        code = 1
    elif at_limit or braking:
        code = 2
    elif error_norm > 10 * tolerance and moved < 1e-3 * error_norm:
        code = 3
    t = 4 * n + m + 12
    out[t], out[t + 1], out[t + 2], out[t + 3] = error_norm, k, osc, at_limit
    out[t + 4], out[t + 5], out[t + 6], out[t + 7] = moved, braking, resynced, code


class LeanStep:
    """The packed buffers of one controller, and the views its objects keep of them."""

    def __init__(self, kinematics: Kinematics, gain: AdaptiveGain, command: CommandState,
                 limits: tuple[Array, Array, Array], amax: Array, m: int, dt: float,
                 margin: float, max_error: float, tolerance: float, switches: tuple[
                     int, bool, bool, bool, bool, bool]) -> None:
        """Pack; afterwards gain's arrays and limits[2] are views of the state buffer.

        switches: the gain's code, oscillation detection, filters, position and velocity
        limits, acceleration limits (tracked).
        """
        pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot = kinematics.arrays
        n = pos.shape[0]
        self.n, self.m = n, m
        self.kin = np.concatenate([a.ravel() for a in (pos, rot, axis, tip_pos, tip_rot)])
        self.flags: Any = np.concatenate([z_axis, prismatic]).astype(np.bool_)
        g = gain
        parts = [g.errors, g.k_applied, g.dr_previous, g.last_step, g.peaks, *limits, amax,
                 command.max_lead, np.zeros(n), np.zeros(m * n),
                 np.array([dt, margin, max_error, tolerance])]
        self.state = np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts])
        views, o = [], 0
        for size in (HISTORY, 1, m, n, 3, n, n, n):
            views.append(self.state[o:o + size])
            o += size
        g.errors, g.k_applied, g.dr_previous, g.last_step, g.peaks = views[:5]
        self.limits = (views[5], views[6], views[7])
        code, detect, filters, position, velocity, tracked = switches
        self.counts: Any = np.concatenate([g.changes, [code, detect, filters, position, velocity,
                                                  command.loop == COMMANDED, tracked, m, 0]]
                                     ).astype(np.int64)
        g.changes = self.counts[:n]
        self.size = 4 * n + m + 12 + SCALARS

    def step(self, cs: CommandState, q_measured: Array, goal: Array) -> tuple[Any, ...]:
        """Run lean_step; return what it wrote, in the order of the controller's StepResult.

        command, velocity, step (n,) each, error (m,), |dr|, K_applied, oscillating, the
        state's code (:data:`STATE_CODES`), tip position (3,), rotation (3, 3), start (n,: the
        q_measured array itself when the step started from it), resynced; the arrays views
        of one new buffer. cs: the loop's command, updated in place.
        """
        if cs.virtual is None or cs.command is None:  # none yet (or forgotten)
            cs.virtual, cs.command = np.empty(self.n), np.empty(self.n)
            self.counts[self.n + 8] = 0
        else:
            self.counts[self.n + 8] = 1
            if cs.virtual is cs.command:  # one array (a step of CommandState.send): two
                cs.virtual = cs.command.copy()
        measured = not (self.counts[self.n + 5] and self.counts[self.n + 8])
        out = np.empty(self.size)
        lean_step(q_measured, goal, self.kin, self.flags, self.state, self.counts,
                  cs.command, cs.velocity, cs.virtual, out)
        n, m = self.n, self.m
        t = 4 * n + m + 12
        norm, k, osc, _, _, _, resynced, code = out[t:].tolist()
        return (out[:n], out[n:2 * n], out[2 * n:3 * n], out[4 * n:4 * n + m], norm, k,
                bool(osc), int(code), out[4 * n + m:4 * n + m + 3],
                out[4 * n + m + 3:t].reshape(3, 3),
                q_measured if measured else out[3 * n:4 * n], bool(resynced))
