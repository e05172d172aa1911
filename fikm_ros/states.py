"""The states a cycle reports, and where a target comes from: one enum each.

They are :class:`enum.StrEnum`, so a state is its name as ``~/status`` carries it (and
compares equal to that string).
"""
from enum import StrEnum


class State(StrEnum):
    """What a cycle did; the message of ``~/status``."""

    # A step of the controller (fikm_ros.controller).
    TRACKING = 'TRACKING'
    CONVERGED = 'CONVERGED'
    UNREACHABLE = 'UNREACHABLE'
    JOINT_LIMIT = 'JOINT_LIMIT'
    OBSTACLE = 'OBSTACLE'  # held (or braking) because the way to the target is through one
    # The teleoperation loop's holds and stops (fikm_ros.teleop.session).
    NO_TARGET = 'NO_TARGET'
    STALE_TARGET = 'STALE_TARGET'
    NO_JOINT_STATES = 'NO_JOINT_STATES'
    STALE_JOINT_STATES = 'STALE_JOINT_STATES'
    INPUT_REJECTED = 'INPUT_REJECTED'
    PAUSED = 'PAUSED'
    NO_ROBOT_DESCRIPTION = 'NO_ROBOT_DESCRIPTION'  # waiting for the URDF on its topic
    ERROR = 'ERROR'  # the cycle failed: nothing commanded, the next cycle tries again

    @property
    def stepped(self) -> bool:
        """Whether the controller stepped in this state (the arm is being driven)."""
        return self in STEPPED


STEPPED = frozenset({State.TRACKING, State.CONVERGED, State.UNREACHABLE, State.JOINT_LIMIT,
                      State.OBSTACLE})


class Source(StrEnum):
    """Where the target comes from."""

    POSE = 'pose'  # target_pose: absolute
    TWIST = 'twist'  # target_twist: integrated
    JOY = 'joy'  # the joystick's twist: integrated
    RESET = 'reset'  # ~/reset: the pose at the reset
    DEVICE = 'device'  # device_pose through the clutch: absolute, scaled

    @property
    def integrated(self) -> bool:
        """Whether the target is a velocity integrated from the end-effector."""
        return self in (Source.TWIST, Source.JOY)
