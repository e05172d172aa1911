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


#: scalars' places in LatencyEstimator's state: the ring's head, the last cycle's time, the
#: time of the last fresh joint state's cycle, cycles since it, and whether each is known.
HEAD, LAST_T, Q_T, GAP, HAS_Q, HAS_COMMAND, HAS_T, HAS_Q_T = range(8)


@kernel
def observe(q: Array, command: Array, has_command: bool, t: float, has_t: bool,
            last: Array, scalars: Array, history: Array, sums: Array, dt: float) -> None:
    """One cycle of :meth:`LatencyEstimator.update`, in one call, the state updated in place.

    last (3, n): the last joints, the last command and the last measured velocity; scalars
    (8,) at :data:`HEAD` and after. The same arithmetic, in the same order, as it had in
    Python.
    """
    n = q.shape[0]
    v_c = np.zeros(n)
    if has_command and scalars[HAS_COMMAND]:
        for j in range(n):
            v_c[j] = (command[j] - last[1, j]) / dt
    late = has_t and scalars[HAS_T] and t - scalars[LAST_T] > 1.5 * dt
    if has_command:
        last[1, :] = command
    scalars[HAS_COMMAND], scalars[LAST_T], scalars[HAS_T] = has_command, t, has_t
    size = history.shape[0]
    head = int(scalars[HEAD])
    had_q = scalars[HAS_Q]
    same, moving = True, False
    for j in range(n):
        same = same and q[j] == last[0, j]
        moving = moving or last[2, j] != 0.0
    if not had_q:
        last[0, :] = q
        scalars[HAS_Q] = 1.0
        history[head] = v_c
        scalars[GAP], scalars[Q_T], scalars[HAS_Q_T] = 0.0, t, has_t
        return
    if same and (scalars[GAP] != 0.0 or moving):  # no new joint state: the next spans it
        scalars[GAP] += 1.0
        head = (head + 1) % size
        history[head] = v_c
        scalars[HEAD] = head
        return
    span = scalars[GAP] + 1.0
    if has_t and scalars[HAS_Q_T]:
        span = max((t - scalars[Q_T]) / dt, 1.0)
    v_m = np.empty(n)
    for j in range(n):
        v_m[j] = (q[j] - last[0, j]) / (span * dt)
    if late or scalars[GAP] != 0.0:
        head = (head + 1) % size
        history[head] = v_c
    else:
        head = accumulate(history, head, sums, v_m, last[2], v_c, WEIGHT)
    scalars[HEAD] = head
    last[0, :] = q
    last[2, :] = v_m
    scalars[GAP], scalars[Q_T], scalars[HAS_Q_T] = 0.0, t, has_t


class LatencyEstimator:
    """Fits the arm's latency and first-order lag from commanded and measured velocities."""

    def __init__(self, n: int, dt: float) -> None:
        """Estimate for n joints at a cycle of dt [s]."""
        self.dt = dt
        size = max(2, int(math.ceil(MAX_LATENCY_S / dt)))
        self._history = np.zeros((size, n))
        self._sums = np.zeros((4, size + 1))
        self._last = np.zeros((3, n))  # the last joints, command and measured velocity
        self._scalars = np.zeros(8)  # at HEAD ... HAS_Q_T

    def update(self, q: Array | None, command: Array | None, t: float | None = None) -> None:
        """Add a cycle: measured joints q (n,) (None: none), command sent (n,), time t [s].

        t None: one dt after the last. Joint states that stop for a moment (the arm's
        process stalled: the very same q again, where it moved the cycle before) or a cycle
        late by half a period or more (this one's) would read as an arm that stood, then
        jumped: such cycles, and the first fresh one after, only move the ring on. Under a
        2-core load, the machine's stalls had made the fit read 0.66 s of latency for 0.1.
        One compiled call (:func:`observe`); q and command are copied.
        """
        if q is None:
            head = self._scalars[HEAD]
            self._scalars[:] = 0.0
            self._scalars[HEAD] = head
            self._last[2] = 0.0
            return
        observe(q, q if command is None else command, command is not None,
                0.0 if t is None else t, t is not None, self._last, self._scalars,
                self._history, self._sums, self.dt)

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
