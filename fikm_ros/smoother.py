"""Acceleration limits: the command sent follows the loop's within a·dt per cycle.

Beyond the paper. Limiting the acceleration inside the loop makes FIKM's proportional step
overshoot: its velocity demand falls faster than the arm may brake, and the arm swings
about a large step's goal for good. So the loop (:class:`~fikm_ros.controller.Controller`)
steps as the paper does, on its own joints q_c, and the command sent, q_s, follows q_c per
joint as a time-optimal tracker would: at the velocity of q_c plus a correction toward it
that can always stop there (the speed of :func:`stopping_speed`, a square-root law), the
velocity changed by at most a·dt per cycle, under the velocity limit, and braking in time
before each position limit. The tracker does not feed back into the loop, so it cannot
make it oscillate; on paths the arm can follow within its limits, q_s is q_c.
"""
import math

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.transforms import Array


@kernel
def stopping_speed(distance: float, a: float, dt: float) -> float:
    """Return the largest speed [/s] from which a joint stops within distance [rad | m].

    Braking at a [/s²], by a·dt each cycle of dt [s], from v = N a dt the joint travels
    v dt + Σ_{i<N} (v - i a dt) dt = v²/(2a) + v dt/2, this cycle's step included. Setting
    that to the distance gives v = a (sqrt(dt²/4 + 2 distance / a) - dt/2); no more than
    distance / dt either, so a short way is covered in one step without overshoot.
    """
    if distance <= 0.0:
        return 0.0
    v = a * (math.sqrt(0.25 * dt * dt + 2.0 * distance / a) - 0.5 * dt)
    return min(v, distance / dt)


@kernel
def follow(q_s: Array, v_s: Array, goal: Array, goal_velocity: Array, lower: Array,
           upper: Array, vmax: Array, amax: Array, dt: float, margin: float,
           brake: bool) -> bool:
    """Move the command q_s (n,) with velocity v_s (n,) [/s] one cycle of dt [s], in place.

    Toward goal (n,), which moves at goal_velocity (n,) [/s]; or, with ``brake``, to rest:
    the whole velocity is scaled down by one factor, so the arm stops along its path. Per
    joint the velocity changes by at most amax·dt (amax (n,) [/s²]), stays within vmax (n,),
    and slows in time before [lower + margin, upper - margin] (a joint beyond that may only
    move back). Returns whether the braking before a position limit held a joint.
    """
    n = q_s.shape[0]
    keep = 0.0  # braking: the least factor on v_s that no joint's limit forbids
    if brake:
        for j in range(n):
            if abs(v_s[j]) > amax[j] * dt:
                keep = max(keep, 1.0 - amax[j] * dt / abs(v_s[j]))
    at_limit = False
    for j in range(n):
        if brake:
            v = v_s[j] * keep
        else:
            e = goal[j] - q_s[j]
            v = goal_velocity[j] + math.copysign(stopping_speed(abs(e), amax[j], dt), e)
            change = amax[j] * dt
            v = min(max(v, v_s[j] - change), v_s[j] + change)
        v = min(max(v, -vmax[j]), vmax[j])
        room = upper[j] - margin - q_s[j] if v > 0.0 else q_s[j] - lower[j] - margin
        cap = stopping_speed(room, amax[j], dt)
        if abs(v) > cap:
            if abs(v) - cap > 1e-12:
                at_limit = True
            v = math.copysign(cap, v)
        v_s[j] = v
        q_s[j] += v * dt
    return at_limit
