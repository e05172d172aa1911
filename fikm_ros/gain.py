"""Adaptive fuzzy gain and oscillation suppression (Sec. II-F, Fig. 5-6, Table I, Eq. 26-27)."""
from collections import deque
from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.kinematics.transforms import Array

#: Table I: K for error S/M/B (columns) with oscillation OFF/ON (rows).
TABLE_I = np.array([[1.00, 2.60, 0.80],
                    [0.10, 0.40, 0.03]])
#: Fig. 5 (our shapes; the paper gives none): peaks of S, M, B on x = e / d_avg, triangles
#: summing to one. B is non-zero exactly when the present error is above its ten-cycle average
#: (the paper's rule) and full at twice it; M is full at the average, S at half of it.
ERROR_PEAKS = np.array([0.5, 1.0, 2.0])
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

    dr: list[float]  # (m,) the amplified, filtered error fed to the mapping
    gain: float  # K_applied
    oscillating: bool


def error_memberships(x: float) -> tuple[float, float, float]:
    """Return the S, M, B truth values of x = e / d_avg (Fig. 5, our triangles; sum to 1)."""
    s_peak, m_peak, b_peak = (float(v) for v in ERROR_PEAKS)
    if x <= s_peak:
        return 1.0, 0.0, 0.0
    if x <= m_peak:
        t = (x - s_peak) / (m_peak - s_peak)
        return 1.0 - t, t, 0.0
    if x <= b_peak:
        t = (x - m_peak) / (b_peak - m_peak)
        return 0.0, 1.0 - t, t
    return 0.0, 0.0, 1.0


#: Table I's rows as plain floats (oscillation OFF, ON).
_TABLE = [tuple(float(v) for v in row) for row in TABLE_I]


@dataclass
class AdaptiveGain:
    """The state of Sec. II-F: last ten errors and dθ, and the two low-pass filters.

    Plain floats: the stage runs every cycle on a handful of numbers.
    """

    config: GainConfig = field(default_factory=GainConfig)
    errors: deque[float] = field(default_factory=lambda: deque(maxlen=HISTORY))
    steps: deque[tuple[float, ...]] = field(default_factory=lambda: deque(maxlen=HISTORY))
    k_applied: float = 1.0
    dr_previous: list[float] | None = None
    #: Per joint, bit k set when dθ_j changed sign k+1 cycles ago (the last HISTORY - 1).
    changes: list[int] = field(default_factory=list)

    def reset(self) -> None:
        """Forget the history and the filter states."""
        self.errors.clear()
        self.steps.clear()
        self.changes = []
        self.k_applied = 1.0
        self.dr_previous = None

    def oscillating(self) -> bool:
        """Fig. 6: ON when some dθ_j changed sign 4 or more times in the last ten cycles."""
        if not self.config.oscillation:
            return False
        return any(mask.bit_count() >= SIGN_CHANGES_ON for mask in self.changes)

    def k_fuzzy(self, error: float, oscillating: bool) -> float:
        """Table I's K by the memberships of error / d_avg (Fig. 5) and oscillation (Fig. 6)."""
        d_avg = sum(self.errors) / len(self.errors) if self.errors else error
        x = error / d_avg if d_avg > 0 else 1.0
        mu_s, mu_m, mu_b = error_memberships(x)
        k_s, k_m, k_b = _TABLE[1 if oscillating else 0]
        return mu_s * k_s + mu_m * k_m + mu_b * k_b

    def apply(self, dr: list[float] | Array) -> GainOutput:
        """Amplify and filter the error dr (m,) for this cycle (Eq. 26-27)."""
        dr = [float(v) for v in dr]
        error = math.sqrt(sum(v * v for v in dr))
        osc = self.oscillating()
        k = self.k_fuzzy(error, osc) if self.config.adaptive_gain else 1.0
        self.errors.append(error)
        if self.config.filters:
            self.k_applied = k / 3.0 + 2.0 * self.k_applied / 3.0  # Eq. 26
            prev = self.dr_previous or [0.0] * len(dr)
            out = [self.k_applied * d / 3.0 + 2.0 * p / 3.0 for d, p in zip(dr, prev)]  # Eq. 27
        else:
            self.k_applied = k
            out = [k * d for d in dr]
        self.dr_previous = out
        return GainOutput(out, self.k_applied, osc)

    def record(self, d_theta: list[float] | Array) -> None:
        """Remember this cycle's joint step dθ (n,) for oscillation detection."""
        step = tuple(float(v) for v in d_theta)
        if self.steps:
            keep = (1 << (HISTORY - 1)) - 1
            last = self.steps[-1]
            masks = self.changes or [0] * len(step)
            self.changes = [((m << 1) | (a * b < 0.0)) & keep
                            for m, a, b in zip(masks, last, step)]
        self.steps.append(step)
