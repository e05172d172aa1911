"""Adaptive fuzzy gain and oscillation suppression (Sec. II-F, Fig. 5-6, Table I, Eq. 26-27)."""
from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.compiled import inlined
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import Array

#: Table I: K for error S/M/B (columns) with oscillation OFF/ON (rows).
TABLE_I = np.array([[1.00, 2.60, 0.80],
                    [0.10, 0.40, 0.03]])
HISTORY = 10  #: cycles of error and dθ history (Sec. II-F)
SIGN_CHANGES_ON = 4  #: Fig. 6: oscillation ON at 4 or more sign changes in the last ten dθ_j

#: The readings of Fig. 5, which the paper draws but does not dimension. x is what the S, M
#: and B triangles take; their peaks are ``RELATIVE_PEAKS`` or ``AVERAGE_PEAKS`` on it.
#: d_avg is the mean of the last ten errors (the present one while there are none).
#:
#: - ``average``, paper mode: x = d_avg [m] itself, Fig. 5's caption ("an adaptive gain based
#:   upon the average tracking error over the last 10 sample periods"), on fixed peaks. The
#:   one reading found that reproduces Table III's sublinear trend: a gain on e / d_avg is
#:   scale-free, so ē grows as the speed does.
#: - ``relative``: x = e / d_avg, the present error against the average (the text: "if the
#:   present error is greater than the averaged error ... big"), peaks 0, 1, 2. Scale-free:
#:   the same on a 30 cm arm as on a 1.5 m one; fikm_node's default.
#: - ``relative-present``: as relative, with the present error in the average.
#: - ``above-mean``: as relative with peaks 0, 0.5, 1: B full once the error is above the mean.
READINGS = ('average', 'relative', 'relative-present', 'above-mean')
RELATIVE_PEAKS = np.array([0.0, 1.0, 2.0])  #: S, M, B on x = e / d_avg
ABOVE_MEAN_PEAKS = np.array([0.0, 0.5, 1.0])  #: S, M, B on x = e / d_avg, B above the mean
#: S, M, B on x = d_avg [m]. Chosen by measurement (``fikm readings``): M at 2.5 cm brings
#: Table III's lines nearest the paper's (2 and 3 cm were tried too); B is "very large ... a
#: potentially catastrophic problem" (Sec. II-F), an error of the arm's size: with B at 10 cm
#: the 2-DOF large step of Sec. IV-C no longer converges within 1 mm in 1 s.
AVERAGE_PEAKS = np.array([0.0, 0.025, 2.0])


@dataclass(frozen=True)
class GainConfig:
    """Which of Sec. II-F's modifications are on (each can be switched off, Sec. V-A).

    ``reading`` is one of READINGS, how Fig. 5 is read; ``peaks`` the S, M, B peaks on its x
    (None: the reading's own, ``AVERAGE_PEAKS`` [m] or ``RELATIVE_PEAKS``).
    """

    adaptive_gain: bool = True
    oscillation: bool = True
    filters: bool = True
    reading: str = 'average'
    peaks: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        """Reject an unknown reading or peaks that are not increasing from 0."""
        if self.reading not in READINGS:
            raise ConfigError(f'gain_reading {self.reading!r}: one of {", ".join(READINGS)}')
        p = self.peak_array()
        if not (p.shape == (3,) and p[0] >= 0 and p[0] < p[1] < p[2]):
            raise ConfigError(f'gain peaks {self.peaks}: three increasing values from 0')

    def peak_array(self) -> Array:
        """Return the S, M, B peaks (3,) the kernels take."""
        if self.peaks is not None:
            return np.array(self.peaks, dtype=float)
        return {'average': AVERAGE_PEAKS, 'above-mean': ABOVE_MEAN_PEAKS}.get(
            self.reading, RELATIVE_PEAKS).copy()

    @property
    def code(self) -> int:
        """The kernels' form: 0 without the adaptive gain, else 1 + the reading's index."""
        return 1 + READINGS.index(self.reading) if self.adaptive_gain else 0


class GainOutput(NamedTuple):
    """What the gain stage gives the mapping."""

    dr: Array  # (m,) the amplified, filtered error fed to the mapping
    gain: float  # K_applied
    oscillating: bool


@inlined
def k_fuzzy(errors: Array, error: float, oscillating: bool, code: int, peaks: Array) -> float:
    """Table I's K by the S/M/B memberships of Fig. 5 and oscillation (Fig. 6).

    errors (HISTORY,) holds the last errors [m], NaN where there is none yet; error is the
    present one. ``code`` is :attr:`GainConfig.code` (1 + the index in READINGS), peaks (3,)
    its S, M, B peaks. The S, M, B truth values sum to one.
    """
    total, count = 0.0, 0
    for e in errors:
        if not math.isnan(e):
            total += e
            count += 1
    if code == 3:  # relative-present
        total, count = total + error, count + 1
        if count > HISTORY:
            for e in errors:
                if not math.isnan(e):
                    total -= e  # the oldest leaves the ten
                    count -= 1
                    break
    d_avg = total / count if count else error
    if code == 1:  # average
        x = d_avg
    else:
        x = error / d_avg if d_avg > 0 else 1.0
    s_peak, m_peak, b_peak = peaks[0], peaks[1], peaks[2]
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


@inlined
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


@inlined
def gain_apply(errors: Array, k_applied: Array, dr_previous: Array, changes: Array, dr: Array,
               code: int, peaks: Array, detect: bool,
               filters: bool) -> tuple[Array, float, bool]:
    """Amplify and filter this cycle's error dr (m,) (Table I, Eq. 26-27).

    ``code`` is :attr:`GainConfig.code` (0: K = 1), peaks (3,) its S, M, B peaks. Updates the
    state in place: errors (HISTORY,), k_applied (1,), dr_previous (m,).
    Returns the dr fed to the mapping (m,), K_applied and whether oscillation is ON.
    """
    m = dr.shape[0]
    total = 0.0  # element by element, as np.sum adds: no temporary arrays
    for i in range(m):
        total += dr[i] * dr[i]
    error = math.sqrt(total)
    osc = detect and oscillating(changes)
    k = k_fuzzy(errors, error, osc, code, peaks) if code else 1.0
    for i in range(errors.shape[0] - 1):
        errors[i] = errors[i + 1]
    errors[-1] = error
    out = np.empty(m)
    if filters:
        k_applied[0] = k / 3.0 + 2.0 * k_applied[0] / 3.0  # Eq. 26
        for i in range(m):
            out[i] = k_applied[0] * dr[i] / 3.0 + 2.0 * dr_previous[i] / 3.0  # Eq. 27
    else:
        k_applied[0] = k
        for i in range(m):
            out[i] = k * dr[i]
    dr_previous[:] = out
    return out, k_applied[0], osc


@inlined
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
    peaks: Array = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        """Take the S, M, B peaks of the configured reading."""
        self.peaks = self.config.peak_array()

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
                                 dr, cfg.code, self.peaks, cfg.oscillation, cfg.filters)
        return GainOutput(out, k, osc)

    def record(self, d_theta: Array) -> None:
        """Remember this cycle's joint step dθ (n,) for oscillation detection."""
        d_theta = np.asarray(d_theta, dtype=float)
        self.size(self.dr_previous.shape[0], d_theta.shape[0])
        gain_record(self.last_step, self.changes, d_theta)
