"""Joint position and velocity limits applied to a joint step."""
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array


class Limited(NamedTuple):
    """A joint step after the limits."""

    d_theta: Array | list[float]  # (n,)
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
    out = limit_floats(chain.lower.tolist(), chain.upper.tolist(), chain.velocity.tolist(),
                       [float(v) for v in q], [float(v) for v in d_theta], dt, position,
                       velocity, margin)
    return Limited(np.array(out.d_theta), out.velocity_scale, out.at_position_limit)


def limit_floats(lower: list[float], upper: list[float], vmax: list[float], q: list[float],
                 d_theta: list[float], dt: float, position: bool = True,
                 velocity: bool = True, margin: float = 0.01) -> Limited:
    """:func:`apply_limits` on plain floats (the controller's fast path); d_theta as a list."""
    step = [v if math.isfinite(v) else 0.0 for v in d_theta]
    scale = 1.0
    if velocity:
        peak = max([abs(s) / (v * dt) for s, v in zip(step, vmax)], default=0.0)
        if peak > 1.0:
            scale = 1.0 / peak
            step = [s * scale for s in step]
    at_limit = False
    if position:
        for j, (qj, s, lo, hi) in enumerate(zip(q, step, lower, upper)):
            lo, hi = min(lo + margin, qj), max(hi - margin, qj)
            goal = qj + s
            clipped = lo if goal < lo else hi if goal > hi else goal
            if clipped != goal:
                if abs(clipped - goal) > 1e-12:
                    at_limit = True
                step[j] = clipped - qj
    return Limited(step, scale, at_limit)
