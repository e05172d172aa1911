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

from fikm_ros.compiled import kernel
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import Array

MEASURED = 'measured'
COMMANDED = 'commanded'
LOOPS = (MEASURED, COMMANDED)


@kernel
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
        resynced: Whether the last :meth:`start` brought the loop's joints back to the arm.

    """

    def __init__(self, loop: str, max_lead: Array) -> None:
        """Start with no command; max_lead (n,) [rad | m] bounds the lead over the arm."""
        if loop not in LOOPS:
            raise ConfigError(f'loop {loop!r}: use one of {", ".join(LOOPS)}')
        self.loop = loop
        self.max_lead = np.asarray(max_lead, dtype=float)
        self.virtual: Array | None = None
        self.command: Array | None = None
        self.velocity = np.zeros(len(self.max_lead))
        self.resynced = False

    @property
    def moving(self) -> bool:
        """Whether the last command moved (a hold must brake before it stops)."""
        return bool(np.any(self.velocity != 0.0))

    def start(self, q_measured: Array) -> Array:
        """Return the joints (n,) the next step starts from, given the measured ones (n,)."""
        if self.loop == MEASURED or self.virtual is None:
            self.resynced = False
            return q_measured
        out = np.empty_like(q_measured)
        self.resynced = resync(q_measured, self.virtual, self.max_lead, out)
        return out

    def forget(self) -> None:
        """Drop the command (the joint states were lost): start again from the arm."""
        self.virtual = self.command = None
        self.velocity = np.zeros(len(self.max_lead))
        self.resynced = False


def max_lead(seconds: float, velocity: Array) -> Array:
    """Return the lead bound (n,): what each joint covers at its velocity limit (n,) in seconds.

    ``seconds`` <= 0 or infinite means no bound.
    """
    if not seconds > 0 or math.isinf(seconds):
        return np.full(len(velocity), math.inf)
    return seconds * np.asarray(velocity, dtype=float)
