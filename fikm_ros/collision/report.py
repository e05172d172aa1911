"""What the collision stage reports each cycle: a value the core passes on without coal.

The controller, the loop and the step's results carry a :class:`Report` whether or not the
stage runs; :mod:`fikm_ros.collision.guard` makes them. Kept apart from it so that a node
without collision checking does not import coal and lxml (60 ms of its start-up).
"""
import math
from typing import NamedTuple


class Report(NamedTuple):
    """What the stage saw and did in one cycle."""

    distance: float  # the nearest pair's distance [m] (inf: none within detection)
    pair: str  # 'link - object' of the nearest pair ('' when none)
    limited: bool  # the step was changed
    blocked: bool  # what is left of the step is under 5 % of it
    stopping: bool  # a pair was nearer than the arm could stop for: braking hard


FREE = Report(math.inf, '', False, False, False)
