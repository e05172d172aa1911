"""Joint position and velocity limits applied to a joint step (n,)."""
import math

import numpy as np

from fikm_ros.compiled import inlined
from fikm_ros.kinematics.transforms import Array


@inlined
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
