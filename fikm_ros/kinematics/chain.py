"""The kinematic chain every robot file is turned into: joints with fixed origins and axes."""
from dataclasses import dataclass, field
from functools import cached_property
import math

import numpy as np

from fikm_ros.kinematics.transforms import Array

REVOLUTE = 'revolute'
PRISMATIC = 'prismatic'


@dataclass(frozen=True)
class Joint:
    """One actuated joint.

    Attributes:
        name: Joint name, as in the robot file and in sensor_msgs/JointState.
        kind: ``'revolute'`` (position in [rad]) or ``'prismatic'`` (position in [m]).
        origin: Fixed 4x4 transform from the previous joint's moved frame to this joint's frame.
        axis: Unit motion axis (3,) in this joint's frame.
        lower: Lower position limit [rad] or [m] (``-inf`` for a continuous joint).
        upper: Upper position limit [rad] or [m] (``+inf`` for a continuous joint).
        velocity: Velocity limit [rad/s] or [m/s].
        acceleration: Acceleration limit [rad/s²] or [m/s²] from the robot file, None where
            the file gives none (the controller's ``acceleration_limits`` apply there).

    """

    name: str
    kind: str
    origin: Array  # (4, 4)
    axis: Array  # (3,)
    lower: float
    upper: float
    velocity: float
    acceleration: float | None = None


@dataclass(frozen=True)
class Chain:
    """A serial chain from ``base_frame`` to ``tip_frame``.

    Attributes:
        name: Robot name.
        base_frame: Frame in which targets and the end-effector pose are expressed.
        tip_frame: The end-effector frame.
        joints: The actuated joints, base to tip.
        tip: Fixed 4x4 transform from the last joint's moved frame to the tip frame.
        home: Home joint positions (n,).
        reach_bound: Eq. 8's sum of |l_p| + max |d_q| over the chain [m].
        task: The robot's default task space (``xy``, ``xyz`` or ``pose``).
        frames: Named frames besides the base and the tip: name -> (k, T), fixed to the
            frame after the k-th joint's motion (0: the base) at the offset T (4, 4)
            (:mod:`fikm_ros.kinematics.frames`).

    """

    name: str
    base_frame: str
    tip_frame: str
    joints: tuple[Joint, ...]
    tip: Array  # (4, 4)
    home: Array  # (n,)
    reach_bound: float
    task: str = 'xyz'
    frames: dict[str, tuple[int, Array]] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of actuated joints."""
        return len(self.joints)

    @cached_property
    def joint_names(self) -> list[str]:
        """Joint names, base to tip (made once: not to be changed)."""
        return [j.name for j in self.joints]

    @property
    def lower(self) -> Array:
        """Lower position limits (n,)."""
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> Array:
        """Upper position limits (n,)."""
        return np.array([j.upper for j in self.joints])

    @property
    def velocity(self) -> Array:
        """Velocity limits (n,) [rad/s] or [m/s]."""
        return np.array([j.velocity for j in self.joints])

    @property
    def acceleration(self) -> Array:
        """Acceleration limits of the robot file (n,) [/s²]; NaN where it gives none."""
        return np.array([math.nan if j.acceleration is None else j.acceleration
                         for j in self.joints])
