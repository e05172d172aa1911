"""What the teleoperation loop is configured with, and what one cycle gives out."""
from dataclasses import dataclass, field
import math
from typing import NamedTuple

from fikm_ros.controller import ControllerConfig, Target
from fikm_ros.errors import ConfigError, require_positive
from fikm_ros.kinematics.fk import PoseAt
from fikm_ros.kinematics.transforms import Array
from fikm_ros.states import State
from fikm_ros.teleop.joy import JoyConfig

OK, WARN, ERROR = 0, 1, 2  #: diagnostic_msgs/DiagnosticStatus levels
#: The level of each state that is not OK.
LEVELS = {State.NO_JOINT_STATES: ERROR, State.STALE_JOINT_STATES: ERROR, State.ERROR: ERROR,
          State.STALE_TARGET: WARN, State.INPUT_REJECTED: WARN, State.UNREACHABLE: WARN,
          State.JOINT_LIMIT: WARN, State.OBSTACLE: WARN}


@dataclass(frozen=True)
class TeleopConfig:
    """Options of the teleoperation loop around the controller.

    Attributes:
        controller: The FIKM loop options (task, method, gain, limits, rate).
        base_frame: The frame targets must be given in (an empty frame_id means this one).
        target_timeout_s: A target (pose, twist or joystick) older than this holds [s].
        joint_state_timeout_s: Joint states older than this stop the commands [s].
        twist_max_lead_m: An integrated twist target stays within this of the end-effector [m].
        stamp_check: ``stamp``: a target's age counts from its header stamp (a stamp further
            than target_timeout_s from the receive time is held, naming the clock offset);
            ``receive``: from when it arrived (for hosts whose clocks are not synchronised).
        joy: The joystick mapping.
        motion_scale: device_pose: the target moves this many times the device (clutch.py).
        rotation_scale: device_pose: the target turns this many times the device.
        clutch_button: A joystick button that works the clutch (-1: only the clutch topic).
        speed_scale: The velocity inputs and joint velocity limits times this (0, 1]; set
            at run time by the ``speed_scale`` parameter.
        twist_timeout_s: A twist or joystick stream older than this brakes [s], as MoveIt
            Servo's ``incoming_command_timeout`` (0: target_timeout_s, as before it was
            added). Poses keep target_timeout_s.

    """

    controller: ControllerConfig = field(default_factory=ControllerConfig)
    base_frame: str = 'base_link'
    target_timeout_s: float = 0.5
    joint_state_timeout_s: float = 0.5
    twist_max_lead_m: float = 0.05
    joy: JoyConfig = field(default_factory=JoyConfig)
    stamp_check: str = 'stamp'
    motion_scale: float = 1.0
    rotation_scale: float = 1.0
    clutch_button: int = -1
    speed_scale: float = 1.0
    twist_timeout_s: float = 0.1

    def validate(self) -> None:
        """Raise ConfigError naming the first bad value."""
        self.controller.validate()
        self.joy.validate()
        require_positive(self, ('target_timeout_s', 'joint_state_timeout_s', 'twist_max_lead_m',
                                'motion_scale', 'speed_scale'))
        if not 0.0 <= self.twist_timeout_s < math.inf:
            raise ConfigError(f'twist_timeout_s = {self.twist_timeout_s} must be >= 0 '
                              '(0: target_timeout_s)')
        if not 0.0 <= self.rotation_scale < math.inf:
            raise ConfigError(f'rotation_scale = {self.rotation_scale} must be >= 0')
        if not 0.0 < self.speed_scale <= 1.0:
            raise ConfigError(f'speed_scale = {self.speed_scale} must be in (0, 1]')
        if self.stamp_check not in ('stamp', 'receive'):
            raise ConfigError(f'stamp_check {self.stamp_check!r}: use stamp or receive')


class CycleOutput(NamedTuple):
    """What one cycle produced; ``command`` None means publish no command."""

    t: float  # cycle time [s]
    state: State
    level: int  # OK, WARN or ERROR
    detail: str  # why, in words
    command: Array | None  # (n,) joint positions
    velocity: Array | None  # (n,) [/s]
    ee_pose: PoseAt | None  # end-effector at the measured joints (its FK when read)
    target: Target | None
    error_m: float  # |task error| before the step, at the loop's joints (NaN without one)
    gain: float  # K_applied (NaN when not tracking)
    oscillating: bool
    arm_latency_s: float = math.nan  # the arm's latency, both ways (fikm_ros.latency) [s]
    nearest_m: float = math.inf  # the nearest pair the collision stage checks [m]
    nearest_pair: str = ''  # which: 'link - link' or 'link - ns/id'
    arm_lag_s: float = math.nan  # the arm's first-order lag tau (fikm_ros.latency) [s]


_LATENCY = CycleOutput._fields.index('arm_latency_s')
_LAG = CycleOutput._fields.index('arm_lag_s')


def with_arm_delay(out: CycleOutput, latency_s: float, lag_s: float) -> CycleOutput:
    """Return out with the arm's latency and lag [s]: ``out._replace`` at a third of its cost.

    Once a cycle (0.3 µs, not 0.9).
    """
    return tuple.__new__(CycleOutput, (*out[:_LATENCY], latency_s, *out[_LATENCY + 1:_LAG],
                                       lag_s, *out[_LAG + 1:]))
