"""Joint position and velocity limits applied to a joint step."""
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array


class Limited(NamedTuple):
    """A joint step after the limits."""

    d_theta: Array  # (n,)
    velocity_scale: float  # factor applied to keep every joint under its velocity limit
    at_position_limit: bool  # a joint was stopped at its position limit


def apply_limits(chain: Chain, q: Array, d_theta: Array, dt: float, position: bool = True,
                 velocity: bool = True, margin: float = 0.01) -> Limited:
    """Limit the step d_theta (n,) from q (n,) over dt [s] (see :func:`limit_step`)."""
    step, scale, at_limit = limit_step(chain.lower, chain.upper, chain.velocity,
                                       np.asarray(q, dtype=float),
                                       np.asarray(d_theta, dtype=float), dt, position,
                                       velocity, margin)
    return Limited(step, scale, at_limit)


@kernel
def limit_step(lower: Array, upper: Array, vmax: Array, q: Array, d_theta: Array, dt: float,
               position: bool, velocity: bool, margin: float) -> tuple[Array, float, bool]:
    """Return the limited step (n,), the velocity scale and whether a position limit held.

    Velocity: the whole step is scaled by one factor so that no joint exceeds its limit
    vmax (n,) [/s] and the direction of motion is kept. Position: each joint stays in
    [lower + margin, upper - margin]; a joint already beyond that may always move back toward
    the range. A non-finite step is replaced by zero. Compiled: the controller's hot path.
    """
    n = q.shape[0]
    step = np.zeros(n)
    peak = 0.0
    for j in range(n):
        if math.isfinite(d_theta[j]):
            step[j] = d_theta[j]
        peak = max(peak, abs(step[j]) / (vmax[j] * dt))
    scale = 1.0
    if velocity and peak > 1.0:
        scale = 1.0 / peak
        for j in range(n):
            step[j] *= scale
    at_limit = False
    if position:
        for j in range(n):
            lo = min(lower[j] + margin, q[j])
            hi = max(upper[j] - margin, q[j])
            goal = q[j] + step[j]
            clipped = lo if goal < lo else hi if goal > hi else goal
            if clipped != goal:
                if abs(clipped - goal) > 1e-12:
                    at_limit = True
                step[j] = clipped - q[j]
    return step, scale, at_limit
