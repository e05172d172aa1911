"""Beyond the paper: stop at the boundary of reach instead of chattering there.

FIKM normalises each joint's step by its column sum (Eq. 24, 30), so near a singular
(stretched) configuration the steps do not shrink and an out-of-reach target makes the arm
chatter across the singularity. The detector watches the error: when it has not improved
by ``progress`` over ``cycles`` cycles, the controller holds and reports UNREACHABLE until
the target moves (or the loop is reset).
"""
from collections import deque
import math

import numpy as np

from fikm_ros.kinematics.transforms import Array

#: A target that moves by more than this [m] ends a stall.
TARGET_MOVED = 1e-3


class StallDetector:
    """Latches when the error stops falling while the target stands still."""

    def __init__(self, cycles: int, progress: float, floor: float) -> None:
        """Stall after cycles without progress [m] in the best error, above floor [m]."""
        self.cycles = cycles
        self.progress = progress
        self.floor = floor
        self._errors: deque[float] = deque(maxlen=cycles + 1)
        self._target: list[float] | None = None
        self.stalled = False

    def reset(self) -> None:
        """Forget the history (a new target, a resume)."""
        self._errors.clear()
        self.stalled = False

    def update(self, target: Array, error_norm: float) -> bool:
        """Record a cycle's target (its position (3,), or more) and |error|; return if held.

        A target that moves by more than :data:`TARGET_MOVED` (Euclidean, over all its
        entries) starts again: a stall is about a target that stands still.
        """
        goal = target.tolist() if isinstance(target, np.ndarray) else [float(v) for v in target]
        if self._target is None or len(goal) != len(self._target) or \
                math.dist(goal, self._target) > TARGET_MOVED:
            self._target = goal
            self.reset()
        if self.stalled:
            return True
        self._errors.append(error_norm)
        if len(self._errors) > self.cycles and error_norm > self.floor:
            best_before = self._errors[0]
            best_recent = min(list(self._errors)[1:])
            self.stalled = best_before - best_recent < self.progress
        return self.stalled
