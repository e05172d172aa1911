"""``fikm compare``: two runs side by side, and whether the candidate got worse."""
from typing import Any, NamedTuple

import numpy as np

from fikm_ros.record.runs import RunSeries, timing

#: Metrics compared, their labels, and whether larger is worse.
ROWS = (('e_max_cm', 'e_max [cm]'), ('e_avg_cm', 'ē [cm]'), ('e_ss_cm', 'e_ss [cm]'),
        ('converge_1mm_s', 'to 1 mm [s]'), ('rate_hz', 'command rate [Hz]'),
        ('jitter_p99_ms', 'jitter p99 [ms]'), ('joint_speed_peak', 'peak joint speed [/s]'))


def summary(s: RunSeries) -> dict[str, Any]:
    """Return the comparable figures of one run."""
    m = s.metrics
    rate, jitter = timing(s)
    return {'e_max_cm': m.e_max * 100, 'e_avg_cm': m.e_avg * 100, 'e_ss_cm': m.e_ss * 100,
            'converge_1mm_s': m.converge_1mm, 'rate_hz': rate, 'jitter_p99_ms': jitter,
            'joint_speed_peak': float(np.max(np.abs(s.velocities))) if s.velocities.size
            else 0.0}


class Comparison(NamedTuple):
    """The result of a comparison."""

    base: dict[str, Any]
    candidate: dict[str, Any]
    command_diff_max: float  # largest |joint command difference| over the aligned cycles
    worse: list[str]  # what got worse, in words (empty: within tolerance)


def compare(base: RunSeries, cand: RunSeries, tolerance_cm: float = 0.05,
            converge_tolerance_s: float = 0.2, rate_tolerance: float = 0.02) -> Comparison:
    """Compare cand with base; the runs are aligned at the first cycle the target moved."""
    b, c = summary(base), summary(cand)
    worse = []
    for key, label in ROWS[:3]:
        if c[key] > b[key] + tolerance_cm:
            worse.append(f'{label} {c[key]:.4f} > {b[key]:.4f} + {tolerance_cm:g}')
    bc, cc = b['converge_1mm_s'], c['converge_1mm_s']
    if bc is not None and (cc is None or cc > bc + converge_tolerance_s):
        worse.append(f'to 1 mm {"never" if cc is None else f"{cc:.3f} s"} vs {bc:.3f} s')
    if c['rate_hz'] < b['rate_hz'] * (1 - rate_tolerance):
        worse.append(f'command rate {c["rate_hz"]:.2f} Hz < {b["rate_hz"]:.2f} Hz')
    return Comparison(b, c, _command_diff(base, cand), worse)


def _command_diff(base: RunSeries, cand: RunSeries) -> float:
    """Return the largest joint-command difference, cycles aligned at the motion start."""
    def from_start(s: RunSeries) -> np.ndarray:
        return s.commands[int(np.searchsorted(s.command_ns, s.motion_start_ns)):]
    a, b = from_start(base), from_start(cand)
    n = min(len(a), len(b))
    if n == 0 or a.shape[1] != b.shape[1]:
        return float('nan')
    return float(np.max(np.abs(a[:n] - b[:n])))
