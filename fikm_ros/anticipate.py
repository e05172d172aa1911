"""Anticipation: aim ahead along a moving target's velocity, by a time fixed or measured.

Beyond the paper. An arm that lags and answers late is where it was commanded a delay ago;
aiming the delay ahead along the target's velocity makes up for it (``anticipate_s``). The
delay is the arm's: about tau + 2 latency for a first-order lag tau and a transport latency
each way. With ``anticipate_s: auto`` it is measured instead of typed in: the arm's latency
(``arm_latency_s``) plus its fitted first-order lag (``arm_lag_s``), both fitted to the
commanded and measured joint velocities (:class:`fikm_ros.latency.LatencyEstimator`), the
delay the loop sees, which is the lead wanted; bounded by :data:`AUTO_MAX_S`, and 0 while
it is unknown (until the arm has moved).
"""
import math

import numpy as np

from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import Array
from fikm_ros.latency import LatencyEstimator

AUTO = 'auto'
AUTO_MAX_S = 0.5  #: the longest lead ``auto`` takes [s]
#: ``auto``'s lead grows over at least this long [s]: the delay becomes known mid-motion
#: (after about 1 s of it), and a lead that came in faster made the arm catch up faster
#: than the ideal arm moves (0.5 s: 4 cells of the lag matrix over its speed bound; 1.0 s:
#: none, and ē lower than over 1.5 s in 4 of the 5 scenarios).
AUTO_RAMP_S = 1.0


def check(setting: float | str) -> None:
    """Raise ConfigError unless setting is a time >= 0 [s] or 'auto'."""
    if setting == AUTO:
        return
    if isinstance(setting, str) or not 0 <= setting < math.inf:
        raise ConfigError(f'anticipate_s = {setting!r} must be >= 0 (0: off) or auto')


class Anticipation:
    """The lead toward where the target will be, and the time it looks ahead.

    Attributes:
        seconds: How far ahead [s] (0: off); with ``auto`` the arm's measured delay.
        latency: The estimator behind ``auto`` (None for a fixed time).

    """

    def __init__(self, setting: float | str, m: int, n: int, dt: float) -> None:
        """Look setting [s] ahead ('auto': the measured delay) for m task rows, n joints."""
        check(setting)
        self.dt, self._n = dt, n
        self.latency = LatencyEstimator(n, dt) if setting == AUTO else None
        self.seconds = 0.0 if setting == AUTO else float(setting)
        self._lead = np.zeros(m)

    def lead(self, velocity: Array) -> Array:
        """Return the lead (m,) toward where the target moving at velocity (m,) will be.

        The lead v·seconds follows the wanted one over ``seconds``, not in one cycle: a
        target that starts to move must not throw the arm ahead, and one that stops must not
        pull the command back in a cycle (with the lead of an arm of tau 0.05 s and latency
        0.05 s as ``auto`` measured it, 0.157 s, that took the 7-DOF line's peak joint speed
        2 % over the lag matrix's bound as the line stopped). ``auto``'s grows over at
        least AUTO_RAMP_S.
        """
        lead, want = self._lead, velocity * self.seconds
        if self.seconds <= 0.0:
            lead[:] = 0.0
            return lead
        over = self.seconds
        if self.latency is not None and float(want @ want) >= float(lead @ lead):
            over = max(self.seconds, AUTO_RAMP_S)
        lead += (want - lead) * min(1.0, self.dt / over)
        return lead

    def forget(self) -> None:
        """Start again: no lead, and with ``auto`` no delay measured yet."""
        self._lead[:] = 0.0
        if self.latency is not None:
            self.latency = LatencyEstimator(self._n, self.dt)
            self.seconds = 0.0

    def observe(self, q_measured: Array | None, command: Array | None) -> None:
        """Take a cycle's measured joints (n,) and command sent (n,) (``auto`` only)."""
        if self.latency is None:
            return
        self.latency.update(q_measured, command)
        delay = self.latency.delay_s
        self.seconds = min(delay, AUTO_MAX_S) if math.isfinite(delay) else 0.0
