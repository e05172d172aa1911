"""The arm's command-to-state latency, estimated on line from the loop's own signals.

Beyond the paper. Each cycle k gives the velocity of the commands sent, v_c,k = (c_k -
c_(k-1)) / dt, and that of the joint states measured, v_m,k = (q_k - q_(k-1)) / dt. An arm
that answers d cycles late moves as it was commanded d cycles before, so the lag d that
maximises the cross-correlation E[v_m,k · v_c,(k-d)] (exponentially weighted over cycles
with motion, and normalised per lag to a correlation coefficient) is the latency. As q_k
is measured before c_k is sent, d >= 1, and an arm that is at its command by the next
cycle (the paper's) has d = 1: latency 0. A parabola through the peak resolves a fraction
of a cycle. A first-order lag of time constant tau moves the peak later by up to tau, so
the figure is the delay the loop sees: transport both ways plus the arm's own lag. It is
NaN until every lag has been seen in motion and the peak coefficient is at least
:data:`MIN_CORRELATION`.
"""
import math

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.transforms import Array

MAX_LATENCY_S = 1.0  #: longest latency looked for [s]
WEIGHT = 0.05  #: weight of a new cycle in the averages (about 20 cycles with motion)
MIN_CORRELATION = 0.5  #: correlation coefficient at the peak below which it is unknown
MOVING = 1e-6  #: [/s] below this in both velocities a cycle is at rest and not counted


@kernel
def correlate(history: Array, head: int, corr: Array, energy: Array, v_m: Array,
              v_c: Array, weight: float) -> int:
    """Add one cycle; return the new head of the ring ``history`` (D + 1, n).

    history[head] holds v_c of the last cycle, history[head - d] that of d cycles before
    (modulo D + 1). corr (D + 1,) is C(d) for a lag of d + 1 cycles; energy (D + 2,) holds
    E|v_c(k - 1 - d)|² for the same lags, then E|v_m|².
    """
    size = history.shape[0]
    n = v_m.shape[0]
    moving = False
    for j in range(n):
        if abs(v_m[j]) > MOVING or abs(history[head, j]) > MOVING:
            moving = True
    if moving:
        for d in range(size):
            row = (head - d) % size
            dot = 0.0
            ec = 0.0
            for j in range(n):
                dot += v_m[j] * history[row, j]
                ec += history[row, j] * history[row, j]
            corr[d] += weight * (dot - corr[d])
            energy[d] += weight * (ec - energy[d])
        em = 0.0
        for j in range(n):
            em += v_m[j] * v_m[j]
        energy[size] += weight * (em - energy[size])
    head = (head + 1) % size
    for j in range(n):
        history[head, j] = v_c[j]
    return head


class LatencyEstimator:
    """Cross-correlates commanded and measured joint velocities, cycle by cycle."""

    def __init__(self, n: int, dt: float) -> None:
        """Estimate for n joints at a cycle of dt [s]."""
        self.dt = dt
        size = max(2, int(math.ceil(MAX_LATENCY_S / dt)))
        self._history = np.zeros((size, n))
        self._head = 0
        self._corr = np.zeros(size)
        self._energy = np.zeros(size + 1)
        self._last_q: Array | None = None
        self._last_command: Array | None = None

    def update(self, q: Array | None, command: Array | None) -> None:
        """Add a cycle: its measured joints q (n,) (None: none) and the command sent (n,)."""
        if q is None:
            self._last_q = self._last_command = None
            return
        v_c = np.zeros(len(q)) if command is None or self._last_command is None else \
            (command - self._last_command) / self.dt
        if self._last_q is not None:
            self._head = correlate(self._history, self._head, self._corr, self._energy,
                                   (q - self._last_q) / self.dt, v_c, WEIGHT)
        else:
            self._history[self._head] = v_c
        self._last_q, self._last_command = q, command

    @property
    def latency_s(self) -> float:
        """Return the estimated latency [s], NaN while unknown."""
        return latency_of(self._corr, self._energy, self.dt)


@kernel
def latency_of(corr: Array, energy: Array, dt: float) -> float:
    """Return the latency [s] the averages give (:func:`correlate`'s), NaN while unknown.

    The lag of the peak correlation coefficient, refined by a parabola through it.
    """
    size = corr.shape[0]
    coefficient = np.empty(size)
    for d in range(size):
        scale = math.sqrt(energy[d] * energy[size])
        if not scale > 0:
            return math.nan
        coefficient[d] = corr[d] / scale
    d = int(np.argmax(coefficient))
    c = coefficient
    if c[d] < MIN_CORRELATION:
        return math.nan
    offset = 0.0
    if 0 < d < size - 1:
        curve = c[d - 1] - 2.0 * c[d] + c[d + 1]
        if curve < 0:
            offset = 0.5 * (c[d - 1] - c[d + 1]) / curve
    return max(d + offset, 0.0) * dt
