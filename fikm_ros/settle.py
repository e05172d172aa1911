"""Beyond the paper: the commanded loop closes on the measured pose once the arm is at rest.

The ``commanded`` loop (:mod:`fikm_ros.loop`) steps from its own command, so an arm that
holds a steady offset from its command (a servo sagging under gravity, a stiction band) is
never corrected: the model of the arm is at the target, the arm is not. Once the loop has
converged on the model and the measured joints are at rest, the measured tip's error is
integrated into a shift of the goal, at ``settle_gain`` [1/s], at most ``MAX_SHIFT_M``: the
tip then settles on the target. While the arm moves (it lags; the error is not an offset)
nothing is integrated, so tracking is unchanged; on an arm that is where it is commanded
the measured error is the model's, and the shift stays zero.
"""
from collections.abc import Callable

import numpy as np

from fikm_ros.kinematics.transforms import Array

MAX_SHIFT_M = 0.05  #: the largest shift [m]
REST_RAD = 1e-4  #: a measured joint moving less than this a cycle is at rest [rad | m]
NEAR_M = 0.05  #: only a measured error under this is an offset [m]


class Settle:
    """The goal's shift (3,) [m] from the measured tip's error at rest."""

    def __init__(self, gain: float, dt: float) -> None:
        """Integrate at gain [1/s] (0: off) once a cycle of dt [s]."""
        self.gain, self.dt = gain, dt
        self.shift = np.zeros(3)
        self._last: Array | None = None

    def update(self, q_measured: Array, tip_of: Callable[[Array], Array], goal: Array,
               converged: bool, dead_band: float) -> None:
        """Integrate the measured tip's error to goal (3,) when converged and at rest.

        tip_of(q) (3,): the tip at joints q, here at the measured q_measured (n,), taken only
        when the arm is at rest. An error within dead_band [m] is not integrated: an arm
        that is where it is commanded is never shifted.
        """
        last, self._last = self._last, q_measured.copy()
        if not self.gain or last is None or not converged:
            return
        if float(np.max(np.abs(q_measured - last))) > REST_RAD:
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
        self._last = None
