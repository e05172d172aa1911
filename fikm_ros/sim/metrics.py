"""Tracking metrics of Sec. IV: e_max, ē, e_ss, convergence times, joint speed/acceleration."""
from typing import NamedTuple

import numpy as np

from fikm_ros.kinematics.transforms import Array


class Metrics(NamedTuple):
    """Metrics of one run; errors in [m], times in [s] (None: never converged)."""

    e_max: float  # largest |desired - actual|
    e_avg: float  # ē over the tracking time t <= t1 (the whole run for a step)
    e_ss: float  # the error at the end of the run (t1 + 0.4 s)
    converge_1mm: float | None  # time after the target stopped until the error stays < 1 mm
    converge_01mm: float | None  # the same for 0.1 mm
    joint_speed_peak: float  # max |dθ/dt| [rad/s]
    joint_accel_peak: float  # max |d²θ/dt²| [rad/s²]


def compute_metrics(t: Array, error: Array, q: Array, motion_end: float) -> Metrics:
    """Compute metrics from cycle times t (K,), errors |e| (K,) [m] and joints q (K, n).

    ``motion_end`` is t1, when the desired path stops changing (0 for a step).
    """
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    tracking = t <= motion_end + 1e-9 if motion_end > 0 else np.ones_like(t, dtype=bool)
    speed = np.diff(q, axis=0) / dt
    accel = np.diff(speed, axis=0) / dt
    return Metrics(
        e_max=float(np.max(error)),
        e_avg=float(np.mean(error[tracking])),
        e_ss=float(error[-1]),
        converge_1mm=_settle_time(t, error, motion_end, 1e-3),
        converge_01mm=_settle_time(t, error, motion_end, 1e-4),
        joint_speed_peak=float(np.max(np.abs(speed))) if speed.size else 0.0,
        joint_accel_peak=float(np.max(np.abs(accel))) if accel.size else 0.0,
    )


def _settle_time(t: Array, error: Array, motion_end: float, tol: float) -> float | None:
    """Return the first time after motion_end from which the error stays below tol."""
    above = np.nonzero(error >= tol)[0]
    if above.size == 0:
        return 0.0
    last = int(above[-1])
    if last == len(t) - 1:
        return None
    return max(float(t[last + 1]) - motion_end, 0.0)


def command_accel_peak(velocity: Array, rate_hz: float) -> float:
    """Return the largest change of a commanded joint velocity (K, n) per cycle, × rate [/s²].

    From rest before the first cycle.
    """
    steps = np.diff(np.vstack([np.zeros(velocity.shape[1]), velocity]), axis=0)
    return float(np.max(np.abs(steps))) * rate_hz
