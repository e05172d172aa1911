"""Adaptive fuzzy gain and oscillation suppression (Sec. II-F, Fig. 5-6, Table I, Eq. 26-27)."""
from collections import deque
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from fikm_ros.fuzzy.membership import membership_matrix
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

    dr: Array  # (m,) the amplified, filtered error fed to the mapping
    gain: float  # K_applied
    oscillating: bool


@dataclass
class AdaptiveGain:
    """The state of Sec. II-F: last ten errors and dθ, and the two low-pass filters."""

    config: GainConfig = field(default_factory=GainConfig)
    errors: deque[float] = field(default_factory=lambda: deque(maxlen=HISTORY))
    steps: deque[Array] = field(default_factory=lambda: deque(maxlen=HISTORY))
    k_applied: float = 1.0
    dr_previous: Array | None = None

    def reset(self) -> None:
        """Forget the history and the filter states."""
        self.errors.clear()
        self.steps.clear()
        self.k_applied = 1.0
        self.dr_previous = None

    def oscillating(self) -> bool:
        """Fig. 6: ON when some dθ_j changed sign 4 or more times in the last ten cycles."""
        if not self.config.oscillation or len(self.steps) < 2:
            return False
        signs = np.sign(np.array(self.steps))  # (<=10, n)
        changes = np.sum(signs[1:] * signs[:-1] < 0, axis=0)
        return bool(np.max(changes) >= SIGN_CHANGES_ON)

    def k_fuzzy(self, error: float, oscillating: bool) -> float:
        """Table I's K by the memberships of error / d_avg (Fig. 5) and oscillation (Fig. 6)."""
        d_avg = float(np.mean(self.errors)) if self.errors else error
        x = error / d_avg if d_avg > 0 else 1.0
        mu = membership_matrix(ERROR_PEAKS, np.array([x]))[0]  # (3,) S, M, B, sums to 1
        return float(mu @ TABLE_I[1 if oscillating else 0])

    def apply(self, dr: Array) -> GainOutput:
        """Amplify and filter the error dr (m,) for this cycle (Eq. 26-27)."""
        error = float(np.linalg.norm(dr))
        osc = self.oscillating()
        if self.config.adaptive_gain:
            k = self.k_fuzzy(error, osc)
        else:
            k = 1.0
        self.errors.append(error)
        if self.config.filters:
            self.k_applied = k / 3.0 + 2.0 * self.k_applied / 3.0  # Eq. 26
            prev = np.zeros_like(dr) if self.dr_previous is None else self.dr_previous
            out = self.k_applied * dr / 3.0 + 2.0 * prev / 3.0  # Eq. 27
        else:
            self.k_applied = k
            out = k * dr
        self.dr_previous = out
        return GainOutput(out, self.k_applied, osc)

    def record(self, d_theta: Array) -> None:
        """Remember this cycle's joint step dθ (n,) for oscillation detection."""
        self.steps.append(np.array(d_theta, dtype=float))
