"""Adaptive fuzzy gain and oscillation suppression (Sec. II-F, Fig. 5-6, Table I, Eq. 26-27)."""
from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.transforms import Array

#: Table I: K for error S/M/B (columns) with oscillation OFF/ON (rows).
TABLE_I = np.array([[1.00, 2.60, 0.80],
                    [0.10, 0.40, 0.03]])
#: Fig. 5 (our shapes; the paper gives none): peaks of S, M, B on x = e / d_avg, three evenly
#: spaced triangles summing to one, like the rule generator's (Sec. II-C). B is non-zero exactly
#: when the present error is above its ten-cycle average (the paper's rule) and full at twice it;
#: M is full at the average and S at zero. (S full already at half the average, as before,
#: left a converging error at K = 1 and the 2 s line at e_ss 1.9 mm.)
ERROR_PEAKS = np.array([0.0, 1.0, 2.0])
HISTORY = 10  #: cycles of error and dθ history (Sec. II-F)
SIGN_CHANGES_ON = 4  #: Fig. 6: oscillation ON at 4 or more sign changes in the last ten dθ_j


@dataclass(frozen=True)
class GainConfig:
    """Which of Sec. II-F's modifications are on (each can be switched off, Sec. V-A)."""

    adaptive_gain: bool = True
    oscillation: bool = True
    filters: bool = True


class GainOutput(NamedTuple):
    """What the gain stage gives the mapping."""

    dr: Array  # (m,) the amplified, filtered error fed to the mapping
    gain: float  # K_applied
    oscillating: bool


@kernel
def k_fuzzy(errors: Array, error: float, oscillating: bool) -> float:
    """Table I's K by the memberships of x = error / d_avg (Fig. 5) and oscillation (Fig. 6).

    errors (HISTORY,) holds the last errors, NaN where there is none yet; d_avg is their mean
    (the present error when there is none). The S, M, B truth values of x sum to one.
    """
    total, count = 0.0, 0
    for e in errors:
        if not math.isnan(e):
            total += e
            count += 1
    d_avg = total / count if count else error
    x = error / d_avg if d_avg > 0 else 1.0
    s_peak, m_peak, b_peak = ERROR_PEAKS[0], ERROR_PEAKS[1], ERROR_PEAKS[2]
    if x <= s_peak:
        mu_s, mu_m, mu_b = 1.0, 0.0, 0.0
    elif x <= m_peak:
        t = (x - s_peak) / (m_peak - s_peak)
        mu_s, mu_m, mu_b = 1.0 - t, t, 0.0
    elif x <= b_peak:
        t = (x - m_peak) / (b_peak - m_peak)
        mu_s, mu_m, mu_b = 0.0, 1.0 - t, t
    else:
        mu_s, mu_m, mu_b = 0.0, 0.0, 1.0
    row = 1 if oscillating else 0
    return mu_s * TABLE_I[row, 0] + mu_m * TABLE_I[row, 1] + mu_b * TABLE_I[row, 2]


@kernel
def oscillating(changes: Array) -> bool:
    """Fig. 6: ON when some dθ_j changed sign 4 or more times in the last ten cycles.

    changes (n,) holds per joint a bit mask, bit k set when dθ_j changed sign k+1 cycles ago.
    """
    for mask in changes:
        count = 0
        while mask:
            count += mask & 1
            mask >>= 1
        if count >= SIGN_CHANGES_ON:
            return True
    return False


@kernel
def gain_apply(errors: Array, k_applied: Array, dr_previous: Array, changes: Array, dr: Array,
               adaptive: bool, detect: bool, filters: bool) -> tuple[Array, float, bool]:
    """Amplify and filter this cycle's error dr (m,) (Table I, Eq. 26-27).

    Updates the state in place: errors (HISTORY,), k_applied (1,), dr_previous (m,).
    Returns the dr fed to the mapping (m,), K_applied and whether oscillation is ON.
    """
    error = math.sqrt(np.sum(dr * dr))
    osc = detect and oscillating(changes)
    k = k_fuzzy(errors, error, osc) if adaptive else 1.0
    errors[:-1] = errors[1:].copy()
    errors[-1] = error
    if filters:
        k_applied[0] = k / 3.0 + 2.0 * k_applied[0] / 3.0  # Eq. 26
        out = k_applied[0] * dr / 3.0 + 2.0 * dr_previous / 3.0  # Eq. 27
    else:
        k_applied[0] = k
        out = k * dr
    dr_previous[:] = out
    return out, k_applied[0], osc


@kernel
def gain_record(last_step: Array, changes: Array, d_theta: Array) -> None:
    """Remember this cycle's joint step dθ (n,) for oscillation detection (Fig. 6).

    last_step (n,) is the previous step (NaN before the first); changes (n,) the sign-change
    masks over the last HISTORY - 1 cycles. Both are updated in place.
    """
    keep = (1 << (HISTORY - 1)) - 1
    for j in range(d_theta.shape[0]):
        if not math.isnan(last_step[j]):
            changed = 1 if last_step[j] * d_theta[j] < 0.0 else 0
            changes[j] = ((changes[j] << 1) | changed) & keep
        last_step[j] = d_theta[j]


@dataclass
class AdaptiveGain:
    """The state of Sec. II-F: last ten errors and dθ signs, and the two low-pass filters.

    The arrays are sized on the first cycle (m task rows, n joints); the kernels above
    update them in place.
    """

    config: GainConfig = field(default_factory=GainConfig)
    errors: Array = field(default_factory=lambda: np.full(HISTORY, np.nan))
    k_applied: Array = field(default_factory=lambda: np.ones(1))
    dr_previous: Array = field(default_factory=lambda: np.zeros(0))
    last_step: Array = field(default_factory=lambda: np.zeros(0))
    changes: Array = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def reset(self) -> None:
        """Forget the history and the filter states."""
        self.errors[:] = np.nan
        self.k_applied[0] = 1.0
        self.dr_previous[:] = 0.0
        self.last_step[:] = np.nan
        self.changes[:] = 0

    def size(self, m: int, n: int) -> None:
        """Allocate the per-row and per-joint state for m task rows and n joints."""
        if self.dr_previous.shape != (m,):
            self.dr_previous = np.zeros(m)
        if self.last_step.shape != (n,):
            self.last_step = np.full(n, np.nan)
            self.changes = np.zeros(n, dtype=np.int64)

    def apply(self, dr: Array) -> GainOutput:
        """Amplify and filter the error dr (m,) for this cycle (Eq. 26-27)."""
        dr = np.asarray(dr, dtype=float)
        if self.dr_previous.shape != dr.shape:
            self.dr_previous = np.zeros(dr.shape)
        cfg = self.config
        out, k, osc = gain_apply(self.errors, self.k_applied, self.dr_previous, self.changes,
                                 dr, cfg.adaptive_gain, cfg.oscillation, cfg.filters)
        return GainOutput(out, k, osc)

    def record(self, d_theta: Array) -> None:
        """Remember this cycle's joint step dθ (n,) for oscillation detection."""
        d_theta = np.asarray(d_theta, dtype=float)
        self.size(self.dr_previous.shape[0], d_theta.shape[0])
        gain_record(self.last_step, self.changes, d_theta)
