"""Beyond the paper: the commanded loop closes on the measured pose once the arm is at rest.

The ``commanded`` loop (:mod:`fikm_ros.loop`) steps from its own command, so an arm that
holds a steady offset from its command (a servo sagging under gravity, a stiction band) is
never corrected: the model of the arm is at the target, the arm is not. Once the loop has
converged on the model and the measured joints are at rest, the measured tip's error is
integrated into a shift of the goal, at ``settle_gain`` [1/s], at most ``MAX_SHIFT_M``: the
tip then settles on the target. While the arm moves (it lags; the error is not an offset)
nothing is integrated, so tracking is unchanged; on an arm that is where it is commanded
the measured error is the model's, and the shift stays zero.

The goal must have been still for :data:`REST_S` besides: joint states that stop coming for
a moment (a driver's hiccup, a loaded machine's stall of 0.1 s) repeat the last measurement
and look at rest while the arm still lags behind a moving goal. Integrated, that lag left
the tip 14.7 mm off after a simulated line with the joint states stopped for 0.1 s every
second (test_lag.py), and 2.8 mm off live on a loaded machine. The arm's own rest is
judged cycle by cycle: the shift itself moves it.
"""
from collections.abc import Callable
import math

import numpy as np

from fikm_ros.kinematics.transforms import Array

MAX_SHIFT_M = 0.05  #: the largest shift [m]
REST_RAD = 1e-4  #: a measured joint moving less than this a cycle is at rest [rad | m]
NEAR_M = 0.05  #: only a measured error under this is an offset [m]
REST_S = 0.3  #: the goal still this long before an error at rest is an offset [s]
STILL_M = 1e-5  #: a goal moving less than this a cycle is still [m]


def _within(change: Array, bound: float) -> bool:
    """Whether every entry of change (k,) is within bound (a NaN is not): max |change| <= bound."""
    return all(abs(v) <= bound for v in change.tolist())


class Settle:
    """The goal's shift (3,) [m] from the measured tip's error at rest."""

    def __init__(self, gain: float, dt: float) -> None:
        """Integrate at gain [1/s] (0: off) once a cycle of dt [s]."""
        self.gain, self.dt = gain, dt
        self.shift = np.zeros(3)
        self._last: Array | None = None
        self._last_goal: Array | None = None
        self._rest_cycles = max(1, math.ceil(REST_S / dt - 1e-9))
        self._still = 0  # cycles the goal has been still

    def update(self, q_measured: Array, tip_of: Callable[[Array], Array], goal: Array,
               converged: bool, dead_band: float) -> None:
        """Integrate the measured tip's error to goal (3,) when converged and at rest.

        tip_of(q) (3,): the tip at joints q, here at the measured q_measured (n,), taken only
        when the arm is at rest and the goal has been still for REST_S. An error within
        dead_band [m] is not integrated: an arm that is where it is commanded is never shifted.
        """
        last, self._last = self._last, q_measured.copy()
        last_goal, self._last_goal = self._last_goal, goal.copy()
        if not self.gain:
            return
        still = last_goal is not None and _within(goal - last_goal, STILL_M)
        self._still = self._still + 1 if still else 0
        if last is None or not converged or self._still < self._rest_cycles:
            return
        if not _within(q_measured - last, REST_RAD):
            return
        error = goal - tip_of(q_measured)
        if not dead_band < float(np.linalg.norm(error)) <= NEAR_M:
            return
        self.shift += self.gain * self.dt * error
        size = float(np.linalg.norm(self.shift))
        if size > MAX_SHIFT_M:
            self.shift *= MAX_SHIFT_M / size

    def forget(self) -> None:
        """Start again (the joint states were lost)."""
        self.shift[:] = 0.0
        self._last = self._last_goal = None
        self._still = 0
