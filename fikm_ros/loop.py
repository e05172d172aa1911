"""Where each step starts from: the measured joints (the paper) or the last command.

Beyond the paper. The paper's loop (Fig. 1) steps from the measured joints, which is right
for its ideal arm: one that is at its command by the next cycle. A real arm follows its
command with a lag and answers late; stepping from joints that have not yet caught up
commands the same motion again, and the loop overshoots and oscillates. The ``commanded``
loop steps from its own last command instead (as MoveIt Servo integrates from the
commanded state), so the loop closes around a model of the ideal arm and the real arm only
filters what it is sent. Against drift, and an arm that does not follow at all, the command
is re-synced to the measured joints: it may lead them by at most ``max_lead`` per joint
(bounded), and when the joint states are lost it starts again from them.
"""
import math

import numpy as np

from fikm_ros.compiled import inlined
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import Array
from fikm_ros.smoother import follow

MEASURED = 'measured'
COMMANDED = 'commanded'
LOOPS = (MEASURED, COMMANDED)


@inlined
def resync(q_measured: Array, q_command: Array, max_lead: Array, out: Array) -> bool:
    """Write q_command (n,) brought within max_lead (n,) of q_measured (n,) into out (n,).

    Returns whether a joint was brought back (its command led by more than max_lead).
    """
    moved = False
    for j in range(q_measured.shape[0]):
        lead = q_command[j] - q_measured[j]
        if lead > max_lead[j]:
            out[j] = q_measured[j] + max_lead[j]
            moved = True
        elif lead < -max_lead[j]:
            out[j] = q_measured[j] - max_lead[j]
            moved = True
        else:
            out[j] = q_command[j]
    return moved


class CommandState:
    """The loop's joints, the command sent and its velocity: what the next step starts from.

    Attributes:
        loop: ``measured`` (the paper) or ``commanded``.
        virtual: The loop's joints q_c after the last step (n,); None before the first step
            or after :meth:`forget`.
        command: The last command sent q_s (n,): q_c, or q_c through the acceleration
            limits (:mod:`fikm_ros.smoother`); None like ``virtual``.
        velocity: The velocity of the command (n,) [/s].

    """

    def __init__(self, loop: str, max_lead: Array,
                 limits: tuple[Array, Array, Array, Array] | None = None, dt: float = 0.02,
                 margin: float = 0.01) -> None:
        """Start with no command.

        Args:
            loop: ``measured`` or ``commanded``.
            max_lead: (n,) [rad | m] bounds the lead of the loop's joints over the arm.
            limits: The lower, upper, velocity and acceleration limits (n,) each, for the
                acceleration-limited command; None: the command is the loop's joints.
            dt: The cycle [s].
            margin: Kept inside the position limits [rad | m].

        """
        if loop not in LOOPS:
            raise ConfigError(f'loop {loop!r}: use one of {", ".join(LOOPS)}')
        self.loop = loop
        self.limits, self.dt, self.margin = limits, dt, margin
        self.max_lead = np.asarray(max_lead, dtype=float)
        self.virtual: Array | None = None
        self.command: Array | None = None
        self.velocity = np.zeros(len(self.max_lead))

    @property
    def moving(self) -> bool:
        """Whether the last command moved (a hold must brake before it stops)."""
        return bool(np.any(self.velocity != 0.0))

    def start(self, q_measured: Array) -> Array:
        """Return the joints (n,) the next step starts from, given the measured ones (n,)."""
        if self.loop == MEASURED or self.virtual is None:
            return q_measured
        out = np.empty(len(q_measured))  # not empty_like: its wrapper costs a cold cycle
        resync(q_measured, self.virtual, self.max_lead, out)
        return out

    def send(self, start: Array, step: Array) -> tuple[Array, Array, bool]:
        """Take the loop's step (n,) from start (n,); return the command, velocity, braking.

        Without acceleration limits the command is start + step (the paper's); with them it
        follows that (:func:`fikm_ros.smoother.follow`), and ``braking`` tells whether the
        braking before a position limit held a joint.
        """
        goal = start + step
        previous = self.virtual if self.virtual is not None else start
        self.virtual = goal
        if self.limits is None:
            self.command = goal
            self.velocity = step / self.dt
            return goal, self.velocity, False
        if self.command is None:
            self.command = start.copy()
        braking = follow(self.command, self.velocity, goal, previous, *self.limits, self.dt,
                         self.margin, False)
        return self.command.copy(), self.velocity.copy(), braking

    def brake(self, start: Array) -> tuple[Array, Array]:
        """Return the command (n,) and velocity (n,) [/s] of a hold; start (n,): see start().

        With acceleration limits the command brakes along its path as fast as they allow,
        and the loop's joints stay with it; without, it stops at start.
        """
        if self.limits is None:
            self.command = start.copy()
            self.velocity = np.zeros(len(start))
        else:
            if self.command is None:
                self.command = start.copy()
            follow(self.command, self.velocity, start, start, *self.limits, self.dt,
                   self.margin, True)
        self.virtual = self.command.copy()
        return self.command.copy(), self.velocity.copy()

    def forget(self) -> None:
        """Drop the command (the joint states were lost): start again from the arm."""
        self.virtual = self.command = None
        self.velocity = np.zeros(len(self.max_lead))


def max_lead(seconds: float, velocity: Array) -> Array:
    """Return the lead bound (n,): what each joint covers at its velocity limit (n,) in seconds.

    ``seconds`` <= 0 or infinite means no bound.
    """
    if not seconds > 0 or math.isinf(seconds):
        return np.full(len(velocity), math.inf)
    return seconds * np.asarray(velocity, dtype=float)
