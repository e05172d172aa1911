"""The lean step's packed state and its result (issue 25): the Python around :mod:`fikm_ros.lean`.

:class:`LeanStep` packs one controller's state into the buffers :func:`fikm_ros.lean.lean_step`
runs on, and calls it; :class:`LeanResult` reads a step's buffer on access. Apart from the
kernels so that mypyc can compile them (:mod:`fikm_ros.native`): numba compiles Python
functions, mypyc's are not.
"""
from typing import Any, Iterator

import numpy as np

from fikm_ros.collision.report import FREE, Report
from fikm_ros.gain import AdaptiveGain
from fikm_ros.kinematics.fk import Kinematics, Pose
from fikm_ros.kinematics.transforms import Array
from fikm_ros.lean import SCALARS, STATES, lean_step, sizes
from fikm_ros.loop import COMMANDED, CommandState
from fikm_ros.states import State


class LeanResult:
    """The controller's StepResult, read off one lean step's buffer on access.

    The same fields: command, velocity, d_theta (n,) and error (m,), views of the buffer made
    when read; error_norm, gain, oscillating, state and pose, made when read; start and
    collision. Iterating gives them in StepResult's order.
    """

    __slots__ = ('_out', '_n', '_m', 'start')

    def __init__(self, out: Array, n: int, m: int, start: Array) -> None:
        """Read out (a lean step's) for n joints and m task rows; start: see StepResult."""
        self._out, self._n, self._m, self.start = out, n, m, start

    @property
    def collision(self) -> Report:
        """The collision stage's report: none, a lean step has no collision stage."""
        return FREE

    @property
    def buffer(self) -> Array:
        """The step's buffer: what the fields are read from (lean_step's out)."""
        return self._out

    @property
    def command(self) -> Array:
        """The joint position command (n,)."""
        return self._out[:self._n]

    @property
    def velocity(self) -> Array:
        """The command's joint velocity (n,) [/s]."""
        return self._out[self._n:2 * self._n]

    @property
    def d_theta(self) -> Array:
        """The applied joint step (n,)."""
        return self._out[2 * self._n:3 * self._n]

    @property
    def error(self) -> Array:
        """The task error before the step (m,)."""
        return self._out[4 * self._n:4 * self._n + self._m]

    def _scalar(self, k: int) -> float:
        return float(self._out[4 * self._n + self._m + 12 + k])

    @property
    def error_norm(self) -> float:
        """|error| [m]."""
        return self._scalar(0)

    @property
    def gain(self) -> float:
        """K_applied."""
        return self._scalar(1)

    @property
    def oscillating(self) -> bool:
        """Whether the gain saw the error oscillate."""
        return bool(self._scalar(2))

    @property
    def state(self) -> State:
        """TRACKING, CONVERGED, JOINT_LIMIT or UNREACHABLE."""
        return STATES[int(self._scalar(7))]

    @property
    def pose(self) -> Pose:
        """The end-effector pose at the joints the step started from."""
        t = 4 * self._n + self._m
        return Pose(self._out[t:t + 3], self._out[t + 3:t + 12].reshape(3, 3))

    def __iter__(self) -> Iterator[Any]:
        """Yield the fields in StepResult's order."""
        yield from (self.command, self.velocity, self.d_theta, self.error, self.error_norm,
                    self.gain, self.oscillating, self.state, self.pose, self.start,
                    self.collision)


class LeanStep:
    """The packed buffers of one controller, and the views its objects keep of them."""

    def __init__(self, kinematics: Kinematics, gain: AdaptiveGain, command: CommandState,
                 limits: tuple[Array, Array, Array], amax: Array, m: int, dt: float,
                 margin: float, max_error: float, tolerance: float, switches: tuple[
                     int, bool, bool, bool, bool, bool]) -> None:
        """Pack; afterwards gain's arrays, limits[2] and command's arrays are views of f.

        switches: the gain's code, oscillation detection, filters, position and velocity
        limits, acceleration limits (tracked).
        """
        floats, kinds = kinematics.packed
        n = kinematics.chain.n
        self.n, self.m = n, m
        g = gain
        parts = [floats, g.errors, g.k_applied, g.dr_previous, g.last_step, g.peaks, *limits, amax,
                 command.max_lead, np.zeros(n), np.zeros(m * n),
                 np.array([dt, margin, max_error, tolerance]), np.zeros(n), command.velocity,
                 np.zeros(n)]
        self.f = np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts])
        views, o = [], 0
        for size in sizes(n, m):
            views.append(self.f[o:o + size])
            o += size
        g.errors, g.k_applied, g.dr_previous, g.last_step, g.peaks = views[1:6]
        self.limits = (views[6], views[7], views[8])
        self.amax = views[9]
        self.loop = (views[14], views[15], views[16])  # command, velocity, virtual
        command.velocity = views[15]
        code, detect, filters, position, velocity, tracked = switches
        self.ints: Any = np.concatenate([kinds, g.changes, [
            code, detect, filters, position, velocity, command.loop == COMMANDED, tracked, m,
            0]]).astype(np.int64)
        g.changes = self.ints[2 * n:3 * n]
        self.size = 4 * n + m + 12 + SCALARS

    def step(self, cs: CommandState, q_measured: Array, goal: Array,
             kernel: Any = lean_step) -> LeanResult:
        """Run lean_step from q_measured (n,) toward goal (3,) [m]; cs: the loop, in place.

        kernel: another of the same arguments (:mod:`fikm_ros.lean_converge`'s start).
        """
        command, velocity, virtual = self.loop
        n, ints = self.n, self.ints
        if cs.command is not command or cs.virtual is not virtual or \
                cs.velocity is not velocity:  # replaced or forgotten: copied in
            velocity[:] = cs.velocity
            has = cs.command is not None and cs.virtual is not None
            if has:
                virtual[:] = cs.virtual
                command[:] = cs.command
            ints[3 * n + 8] = has
            cs.command, cs.velocity, cs.virtual = command, velocity, virtual
        measured = not (ints[3 * n + 5] and ints[3 * n + 8])
        out = np.empty(self.size)
        kernel(q_measured, goal, self.f, ints, out)
        return LeanResult(out, n, self.m, q_measured if measured else out[3 * n:4 * n])
