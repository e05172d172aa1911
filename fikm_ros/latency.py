"""The arm's latency and lag, fitted on line from the loop's own signals.

Beyond the paper. Each cycle k gives the velocity of the commands sent, v_c,k = (c_k -
c_(k-1)) / dt, and that of the joint states measured, v_m,k = (q_k - q_(k-1)) / dt. An arm
that answers d cycles late through a first-order lag moves as

    v_m,k = a v_m,(k-1) + (1 - a) v_c,(k-d),   a = exp(-dt / tau),

so for each lag d the one coefficient a is fitted by least squares, exponentially weighted
over cycles with motion: with y = v_m,k - v_c,(k-d) and x = v_m,(k-1) - v_c,(k-d), a =
E[x·y] / E[x·x], and the d that leaves the least residual E|y - a x|² is the arm's. As q_k
is measured before c_k is sent, d >= 1, and an arm at its command by the next cycle (the
paper's) has d = 1, a = 0: latency 0, lag 0. The latency is (d - 1) dt, transport both
ways; the lag is tau; the delay the loop sees, the lead ``anticipate_s: auto`` wants, is
their sum. Both are NaN until every lag has been seen in motion and the fit explains at
least :data:`MIN_FIT` of the measured motion (1 - residual / E|v_m|²).

On the 7-DOF line the fit reads 0.157 and 0.259 s for arms of tau + 2 latency 0.15 and
0.25 s, where the peak of the velocities' cross-correlation (the estimate this replaced)
read 0.131 and 0.212: a lag moves that peak later by less than tau.
"""
import math

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.transforms import Array

MAX_LATENCY_S = 1.0  #: longest latency looked for, and longest lag reported [s]
WEIGHT = 0.05  #: weight of a new cycle in the averages (about 20 cycles with motion)
MIN_FIT = 0.5  #: share of the measured motion the fit explains, below which it is unknown
MOVING = 1e-6  #: [/s] below this in both velocities a cycle is at rest and not counted


@kernel
def accumulate(history: Array, head: int, sums: Array, v_m: Array, v_prev: Array,
               v_c: Array, weight: float) -> int:
    """Add one cycle; return the new head of the ring ``history`` (D + 1, n).

    history[head] holds v_c of the last cycle, history[head - d] that of d cycles before
    (modulo D + 1). v_m (n,): this cycle's measured velocity, v_prev (n,) the last one's.
    sums (4, D + 2): column d, for a lag of d + 1 cycles, holds E[x·x], E[x·y], E[y·y] and
    E|v_c(k - 1 - d)|²; the last column's fourth row E|v_m|².
    """
    size = history.shape[0]
    n = v_m.shape[0]
    moving = False
    for j in range(n):
        if abs(v_m[j]) > MOVING or abs(history[head, j]) > MOVING:
            moving = True
    if moving:
        em = 0.0
        for j in range(n):
            em += v_m[j] * v_m[j]
        sums[3, size] += weight * (em - sums[3, size])
        for d in range(size):
            row = (head - d) % size
            xx = 0.0
            xy = 0.0
            yy = 0.0
            ec = 0.0
            for j in range(n):
                c = history[row, j]
                x = v_prev[j] - c
                y = v_m[j] - c
                xx += x * x
                xy += x * y
                yy += y * y
                ec += c * c
            sums[0, d] += weight * (xx - sums[0, d])
            sums[1, d] += weight * (xy - sums[1, d])
            sums[2, d] += weight * (yy - sums[2, d])
            sums[3, d] += weight * (ec - sums[3, d])
    head = (head + 1) % size
    for j in range(n):
        history[head, j] = v_c[j]
    return head


@kernel
def fit_of(sums: Array, dt: float) -> tuple[float, float]:
    """Return (latency, lag) [s] the averages give (:func:`accumulate`'s); NaN while unknown.

    The lag d of the least residual, and tau from its coefficient a (0 for a <= 0, at most
    MAX_LATENCY_S).
    """
    size = sums.shape[1] - 1
    motion = sums[3, size]
    if not motion > 0:
        return math.nan, math.nan
    best, best_d, best_a = math.inf, 0, 0.0
    for d in range(size):
        if not sums[3, d] > 0:
            return math.nan, math.nan
        a = sums[1, d] / sums[0, d] if sums[0, d] > 0 else 0.0
        residual = sums[2, d] - a * sums[1, d]
        if residual < best:
            best, best_d, best_a = residual, d, a
    if 1.0 - best / motion < MIN_FIT:
        return math.nan, math.nan
    tau = 0.0
    if best_a >= 1.0:
        tau = MAX_LATENCY_S
    elif best_a > 0.0:
        tau = min(-dt / math.log(best_a), MAX_LATENCY_S)
    return best_d * dt, tau


class LatencyEstimator:
    """Fits the arm's latency and first-order lag from commanded and measured velocities."""

    def __init__(self, n: int, dt: float) -> None:
        """Estimate for n joints at a cycle of dt [s]."""
        self.dt = dt
        size = max(2, int(math.ceil(MAX_LATENCY_S / dt)))
        self._history = np.zeros((size, n))
        self._head = 0
        self._sums = np.zeros((4, size + 1))
        self._v_prev = np.zeros(n)
        self._last_q: Array | None = None
        self._last_command: Array | None = None
        self._last_t: float | None = None  # the last cycle's time [s]
        self._q_t: float | None = None  # the time of the last fresh joint state's cycle [s]
        self._gap = 0  # cycles since the last fresh joint state

    def update(self, q: Array | None, command: Array | None, t: float | None = None) -> None:
        """Add a cycle: measured joints q (n,) (None: none), command sent (n,), time t [s].

        t None: one dt after the last. Joint states that stop for a moment (the arm's
        process stalled: the very same q again, where it moved the cycle before) or a cycle
        late by half a period or more (this one's) would read as an arm that stood, then
        jumped: such cycles, and the first fresh one after, only move the ring on. Under a
        2-core load, the machine's stalls had made the fit read 0.66 s of latency for 0.1.
        """
        if q is None:
            self._last_q = self._last_command = self._last_t = self._q_t = None
            self._v_prev[:] = 0.0
            self._gap = 0
            return
        v_c = np.zeros(len(q)) if command is None or self._last_command is None else \
            (command - self._last_command) / self.dt
        late = t is not None and self._last_t is not None and t - self._last_t > 1.5 * self.dt
        self._last_command, self._last_t = command, t
        last_q, self._last_q = self._last_q, q
        if last_q is None:
            self._history[self._head] = v_c
            self._gap, self._q_t = 0, t
            return
        if np.array_equal(q, last_q) and bool(self._gap or np.any(self._v_prev != 0.0)):
            self._gap += 1  # no new joint state: the next velocity spans the gap
            self._push(v_c)
            return
        span = self._gap + 1.0
        if t is not None and self._q_t is not None:
            span = max((t - self._q_t) / self.dt, 1.0)
        v_m = (q - last_q) / (span * self.dt)
        if late or self._gap:
            self._push(v_c)
        else:
            self._head = accumulate(self._history, self._head, self._sums, v_m, self._v_prev,
                                    v_c, WEIGHT)
        self._v_prev = v_m
        self._gap, self._q_t = 0, t

    def _push(self, v_c: Array) -> None:
        """Move the ring on by a cycle that is not fitted: only its command's velocity."""
        self._head = (self._head + 1) % self._history.shape[0]
        self._history[self._head] = v_c

    def fit(self) -> tuple[float, float]:
        """Return the estimated (latency, lag) [s], each NaN while unknown."""
        return fit_of(self._sums, self.dt)

    @property
    def latency_s(self) -> float:
        """Return the estimated latency, transport both ways [s], NaN while unknown."""
        return self.fit()[0]

    @property
    def delay_s(self) -> float:
        """Return the delay the loop sees, latency plus lag [s], NaN while unknown."""
        latency, lag = self.fit()
        return latency + lag
