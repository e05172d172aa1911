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

from fikm_ros.compiled import inlined
from fikm_ros.kinematics.transforms import Array


@inlined
def stopping_speed(distance: float, a: float, dt: float) -> float:
    """Return the largest speed [/s] from which a joint stops within distance [rad | m].

    Braking at a [/s²], by a·dt each cycle of dt [s], from v = (N + f) a dt (0 <= f < 1) the
    joint travels, this cycle's step included, v²/(2a) + v dt/2 + f(1 - f) a dt²/2, which is
    at most (v + a dt/2)²/(2a): so v = sqrt(2 a distance) - a dt/2 stops in time. Below
    that, a way of at most a dt² is covered in one step and stopped the next; and never
    more than distance / dt, so a short way is not overshot.
    """
    if distance <= 0.0:
        return 0.0
    v = max(math.sqrt(2.0 * a * distance) - 0.5 * a * dt, min(distance / dt, a * dt))
    return min(v, distance / dt)


@inlined
def follow(q_s: Array, v_s: Array, goal: Array, previous: Array, lower: Array,
           upper: Array, vmax: Array, amax: Array, dt: float, margin: float,
           brake: bool) -> bool:
    """Move the command q_s (n,) with velocity v_s (n,) [/s] one cycle of dt [s], in place.

    Toward goal (n,), which was at previous (n,) a cycle before: at the goal's velocity
    plus a correction that could stop at where the goal was; or, with ``brake``, to rest:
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
        reach = False  # the goal is reached this cycle, unconstrained
        if brake:
            v = v_s[j] * keep
        else:
            e = previous[j] - q_s[j]  # from where the goal was
            speed = stopping_speed(abs(e), amax[j], dt)
            want = (goal[j] - previous[j]) / dt + math.copysign(speed, e)
            change = amax[j] * dt
            v = min(max(want, v_s[j] - change), v_s[j] + change)
            reach = v == want and speed == abs(e) / dt
        v = min(max(v, -vmax[j]), vmax[j])
        room = upper[j] - margin - q_s[j] if v > 0.0 else q_s[j] - lower[j] - margin
        cap = stopping_speed(room, amax[j], dt)
        if abs(v) > cap:
            if abs(v) - cap > 1e-12:
                at_limit = True
            v = math.copysign(cap, v)
            reach = False
        v_s[j] = v
        if reach and abs(v) <= vmax[j]:
            q_s[j] = goal[j]  # exactly: on a path within the limits q_s is q_c
        else:
            q_s[j] += v * dt
    return at_limit
