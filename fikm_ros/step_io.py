"""What one step of the controller takes and gives: a target, and the step's result."""
from typing import NamedTuple

from fikm_ros.collision.report import FREE, Report
from fikm_ros.kinematics.fk import Pose
from fikm_ros.kinematics.transforms import Array
from fikm_ros.states import State


class Target(NamedTuple):
    """A desired end-effector state in the base frame."""

    position: Array  # (3,) [m]
    rotation: Array | None = None  # (3, 3); used by the ``pose`` task
    velocity: Array | None = None  # (m,) task velocity [m/s | rad/s], for feed-forward


class StepResult(NamedTuple):
    """What one cycle produced."""

    command: Array  # (n,) joint position command
    velocity: Array  # (n,) joint velocity of the command [/s]
    d_theta: Array  # (n,) the applied joint step
    error: Array  # (m,) task error before the step
    error_norm: float  # |error| [m]
    gain: float  # K_applied
    oscillating: bool
    state: State  # TRACKING, CONVERGED, UNREACHABLE or JOINT_LIMIT
    pose: Pose  # end-effector pose at the joints the step started from
    start: Array  # (n,) those joints: the measured ones, or the last command (``loop``)
    collision: Report = FREE  # what the collision stage saw (fikm_ros.collision.guard)
