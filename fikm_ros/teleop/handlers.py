"""The inputs of the teleoperation loop: one handler per event type.

:class:`InputHandlers` is the half of :class:`fikm_ros.teleop.session.Teleop` that takes
inputs: each handler validates one event (raising InputError to reject it whole) and updates
the loop's state; the cycle (session.py) reads that state. A new input is its event
(inputs.py), its handler here and an entry in :data:`HANDLERS` (and its role in
fikm_ros.msgs.roles).
"""
from collections import deque
from collections.abc import Callable
import math
from typing import Any

import numpy as np

from fikm_ros.controller import Controller, Target
from fikm_ros.errors import InputError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Pose
from fikm_ros.kinematics.frames import Frames
from fikm_ros.kinematics.transforms import Array, quat_to_matrix
from fikm_ros.states import Source
from fikm_ros.teleop.clutch import Clutch
from fikm_ros.teleop.inputs import (
    ClutchIn,
    CollisionObjectsIn,
    DevicePoseIn,
    DeviceTwistIn,
    Event,
    JointStateIn,
    JoyIn,
    PauseIn,
    PoseIn,
    ResetIn,
    SpeedScaleIn,
    TwistIn,
    check_finite,
    check_joint_state,
    stamp_or,
    unit_quaternion,
)
from fikm_ros.teleop.joy import button, joy_to_twist
from fikm_ros.teleop.motion import pose_velocity
from fikm_ros.teleop.output import TeleopConfig

#: How long the joint states are kept to resolve a stamped command in a moving frame [s].
HISTORY_S = 2.0


class InputHandlers:
    """The inputs' handlers and the state they keep (set up by Teleop.__init__)."""

    chain: Chain
    config: TeleopConfig
    controller: Controller
    frames: Frames
    clutch: Clutch
    speed_scale: float
    _joints: dict[str, tuple[float, float]]
    _newest: tuple[Array, float] | None  # the chain's joints (n,) and the oldest's time [s]
    _history: deque[tuple[float, Array]]  # (receive time [s], joints (n,)), oldest first
    _source: Source | None
    _target: Target | None
    _target_time: float
    _twist: tuple[Array, Array]
    _joy_enabled: bool
    _paused: bool
    _reset_pending: bool
    _rejected: tuple[float, str] | None
    _offset: float

    def handle(self, event: Event) -> str | None:
        """Take one input; return why it was rejected, or None when accepted."""
        try:
            self._handle(event)
        except InputError as exc:
            self._rejected = (event.t, str(exc))
            return str(exc)
        return None

    def _handle(self, event: Event) -> None:
        """Dispatch one event to its handler; a handler raises InputError to reject it whole."""
        handler = HANDLERS.get(type(event))
        if handler is None:
            raise InputError(f'no handler for {type(event).__name__}')
        handler(self, event)

    def _on_joint_state(self, event: JointStateIn) -> None:
        check_joint_state(event)
        for name, p in zip(event.names, event.positions):
            self._joints[name] = (float(p), event.t)
        joints = self._joints
        try:
            entries = [joints[n] for n in self.chain.joint_names]
        except KeyError:
            return
        q = np.array([position for position, _ in entries])
        self._newest = (q, min(received for _, received in entries))
        history = self._history
        history.append((event.t, q))
        while history[0][0] < event.t - HISTORY_S:
            history.popleft()

    def _joints_at(self, what: str, frame: str, t: float) -> Array:
        """Return the joints (n,) measured at time t [s], as tf2 looks a stamp up.

        Interpolated between the joint states received around t; the newest for a t after
        them. A t before the joint states kept (:data:`HISTORY_S`) is an InputError.
        """
        history = self._history
        if not history:
            raise InputError(f'{what} is in frame {frame!r}, which moves with the joints: '
                             'no joint states yet')
        newest = history[-1]
        if t >= newest[0]:
            return newest[1]
        if t < history[0][0]:
            raise InputError(f'{what} is stamped {newest[0] - t:.3f} s before the newest '
                             f'joint states, in frame {frame!r}, which moves with the joints: '
                             f'only the last {newest[0] - history[0][0]:.3f} s of them are kept')
        k = len(history) - 1
        while history[k - 1][0] > t:
            k -= 1
        (t0, q0), (t1, q1) = history[k - 1], history[k]
        return q0 + (q1 - q0) * ((t - t0) / (t1 - t0)) if t1 > t0 else q1

    def _frame_joints(self, what: str, frame: str, at: float | None) -> Array | None:
        """Return the joints a command's frame is taken at (None: it is fixed).

        An unknown frame, or a moving one before any joint states, is an InputError.
        """
        if frame not in self.frames:
            raise InputError(f'{what} is in frame {frame!r}, which the robot model does not '
                             f'have (frames: {", ".join(self.frames.names)})')
        if not self.frames.moving(frame):
            return None
        return self._joints_at(what, frame, math.inf if at is None else at)

    def _in_base(self, what: str, frame: str, at: float | None = None) -> Pose | None:
        """Return the pose of a command's frame in the base frame (None: it is the base).

        A frame that moves with the joints is taken at the joints measured at time ``at``
        [s] (a message's stamp; None: now); an unknown one, or a moving one before any
        joint states, is an InputError that says so.
        """
        if frame in ('', self.config.base_frame):
            return None
        return self.frames.pose(frame, self._frame_joints(what, frame, at))

    def _on_pose(self, event: PoseIn) -> None:
        position = check_finite('target_pose position', event.position)
        quaternion = unit_quaternion(event.orientation)
        stamp = stamp_or(event.t, event.stamp)  # the frame is taken where it was then
        if event.frame not in ('', self.config.base_frame):  # held fixed in the base from now
            position, rotation = self.frames.quaternion_to_base(
                event.frame, self._frame_joints('target_pose', event.frame, stamp), position,
                quaternion)
        else:
            rotation = quat_to_matrix(quaternion)
        previous, since = self._target, self._target_time
        stamp = self._stamp(event.t, event.stamp)
        self._set_source(Source.POSE, stamp)
        velocity = None
        if self.config.controller.feedforward:
            velocity = pose_velocity(previous if self._target else None, position, rotation,
                                     stamp - since, self.config.target_timeout_s,
                                     self.config.controller.task)
        self._target = Target(position, rotation, velocity)

    def _on_twist(self, event: TwistIn) -> None:
        linear = check_finite('target_twist linear', event.linear)
        angular = check_finite('target_twist angular', event.angular)
        frame = self._in_base('target_twist', event.frame)
        if frame is not None:  # the frame's axes; the tip still turns about its own origin
            linear, angular = frame.rotation @ linear, frame.rotation @ angular
        self._set_source(Source.TWIST, self._stamp(event.t, event.stamp))
        self._twist = (linear, angular)

    def _in_joy_frame(self, what: str, linear: Array, angular: Array) -> tuple[Array, Array]:
        """Return a velocity given along ``joy.frame``'s axes in the base frame's."""
        if self.config.joy.frame == 'tip':
            tip = self._in_base(what, self.chain.tip_frame)
            if tip is not None:
                return tip.rotation @ linear, tip.rotation @ angular
        return linear, angular

    def _on_joy(self, event: JoyIn) -> None:
        if self.config.clutch_button >= 0:  # the joystick is the device's clutch, no more
            self._on_clutch(ClutchIn(event.t, button(event, self.config.clutch_button)))
            return
        joy = joy_to_twist(self.config.joy, event)
        if joy.enabled:
            linear, angular = self._in_joy_frame('joy', joy.linear, joy.angular)
            joy = joy._replace(linear=linear, angular=angular)
        if joy.enabled and not self._joy_enabled:
            self._target = None  # start again from the end-effector
        self._joy_enabled = joy.enabled
        self._set_source(Source.JOY, self._stamp(event.t, event.stamp))
        self._twist = (joy.linear, joy.angular)

    def _on_device_twist(self, event: DeviceTwistIn) -> None:
        linear = check_finite('device twist linear', event.linear)
        angular = check_finite('device twist angular', event.angular)
        self._set_source(Source.TWIST, event.t)
        self._twist = self._in_joy_frame('device twist', linear, angular)

    def _on_device_pose(self, event: DevicePoseIn) -> None:
        position = check_finite('device_pose position', event.position)
        rotation = quat_to_matrix(unit_quaternion(event.orientation, 'device_pose'))
        frame = self._in_base('device_pose', event.frame)
        if frame is not None:
            position = frame.rotation @ position + frame.position
            rotation = frame.rotation @ rotation
        self._set_source(Source.DEVICE, self._stamp(event.t, event.stamp))
        self.clutch.device = Pose(position, rotation)

    def _on_collision_objects(self, event: CollisionObjectsIn) -> None:
        """Take the markers into the scene, at the newest measured joints (home before any).

        Refused markers are named (InputError) after the others are taken.
        """
        guard = self.controller.guard
        if guard is None:
            raise InputError('collision_objects: collision checking is off (collision: false, '
                             'or the robot has no collision shapes)')
        q = self._history[-1][1] if self._history else self.chain.home
        refused = guard.apply_markers(list(event.markers), q)
        if refused:
            raise InputError('collision_objects: ' + '; '.join(refused))

    def _on_clutch(self, event: ClutchIn) -> None:
        self.clutch.set(event.engaged, self._target if self._source == Source.DEVICE else None)

    def _on_speed_scale(self, event: SpeedScaleIn) -> None:
        self._set_speed_scale(event.scale)

    def _set_speed_scale(self, scale: float) -> None:
        """Scale the velocity inputs and the joint velocity limits by 0 < scale <= 1."""
        if not (math.isfinite(scale) and 0.0 < scale <= 1.0):
            raise InputError(f'speed_scale {scale} is not in (0, 1]')
        self.speed_scale = float(scale)
        self.controller.set_speed_scale(self.speed_scale)

    def _on_pause(self, event: PauseIn) -> None:
        if self._paused and not event.paused:
            self._resume()
        self._paused = event.paused

    def _on_reset(self, _event: ResetIn) -> None:
        self._reset_pending = True

    def _stamp(self, t: float, stamp: float) -> float:
        """Return the time a target's age counts from, and remember its clock offset.

        Its stamp, or (``stamp_check: receive``, or no stamp) its receive time t [s].
        """
        self._offset = stamp - t if stamp > 0.0 else 0.0
        return t if self.config.stamp_check == 'receive' else stamp_or(t, stamp)

    def _set_source(self, source: Source, stamp: float) -> None:
        """Switch the target's source; a new velocity source starts from the end-effector."""
        if source != self._source:
            self._target = None
            self.clutch.restart()
        self._source = source
        self._target_time = stamp

    def _resume(self) -> None:
        """Leave pause from the measured state: a velocity target restarts at the arm."""
        self.controller.reset()
        if self._source is not None and self._source.integrated:
            self._target = None


#: The handler of each input event: a new input is its event, its handler and an entry here
#: (and its role in fikm_ros.msgs.roles).
_H = InputHandlers
HANDLERS: dict[type, Callable[[InputHandlers, Any], None]] = {
    JointStateIn: _H._on_joint_state, PoseIn: _H._on_pose, TwistIn: _H._on_twist,
    JoyIn: _H._on_joy, DeviceTwistIn: _H._on_device_twist, DevicePoseIn: _H._on_device_pose,
    ClutchIn: _H._on_clutch, SpeedScaleIn: _H._on_speed_scale, PauseIn: _H._on_pause,
    ResetIn: _H._on_reset, CollisionObjectsIn: _H._on_collision_objects,
}
