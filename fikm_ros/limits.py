"""Joint position and velocity limits applied to a joint step."""
from typing import NamedTuple

import numpy as np

from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array


class Limited(NamedTuple):
    """A joint step after the limits."""

    d_theta: Array  # (n,)
    velocity_scale: float  # factor applied to keep every joint under its velocity limit
    at_position_limit: bool  # a joint was stopped at its position limit


def apply_limits(chain: Chain, q: Array, d_theta: Array, dt: float, position: bool = True,
                 velocity: bool = True, margin: float = 0.01) -> Limited:
    """Limit the step d_theta (n,) from q (n,) over dt [s].

    Velocity: the whole step is scaled by one factor so that no joint exceeds its limit and
    the direction of motion is kept. Position: each joint stays in [lower + margin,
    upper - margin]; a joint already beyond that may always move back toward the range.
    A non-finite step is replaced by zero.
    """
    step = np.where(np.isfinite(d_theta), d_theta, 0.0)
    scale = 1.0
    if velocity:
        peak = np.max(np.abs(step) / (chain.velocity * dt)) if step.size else 0.0
        if peak > 1.0:
            scale = 1.0 / float(peak)
            step = step * scale
    at_limit = False
    if position:
        lo = np.minimum(chain.lower + margin, q)
        hi = np.maximum(chain.upper - margin, q)
        target = np.clip(q + step, lo, hi)
        at_limit = bool(np.any(np.abs(target - (q + step)) > 1e-12))
        step = target - q
    return Limited(step, scale, at_limit)
