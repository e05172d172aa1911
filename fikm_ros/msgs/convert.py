"""Messages <-> the core's plain values: the only place that knows both."""
from collections.abc import Callable
import math
from typing import Any, NamedTuple

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped
import numpy as np
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from fikm_ros.kinematics.fk import Pose
from fikm_ros.kinematics.transforms import Array, quaternion
from fikm_ros.msgs import layouts
from fikm_ros.msgs.layouts import JOINT_STATE, POSE_STAMPED
from fikm_ros.msgs.plain import PLAIN, Kinds
from fikm_ros.teleop.inputs import (
    ClutchIn,
    CollisionObjectsIn,
    DevicePoseIn,
    DeviceTwistIn,
    JointStateIn,
    JoyIn,
    PoseIn,
    SpeedScaleIn,
    TwistIn,
)
from fikm_ros.teleop.output import CycleOutput

#: The ROS message classes the builders below make by default (replay passes plain.PLAIN).
ROS = Kinds(Time, JointState, PoseStamped, Float64MultiArray, JointTrajectory,
            JointTrajectoryPoint, Duration, DiagnosticStatus, KeyValue)
#: What fikm_node builds: plain messages, which it writes as CDR (fikm_ros.msgs.cdr), and
#: rclpy's trajectory (not recorded, off by default).
WIRE = PLAIN._replace(JointTrajectory=JointTrajectory,
                      JointTrajectoryPoint=JointTrajectoryPoint, Duration=Duration)


def stamp_ns(stamp: Time) -> int:
    """Return a builtin_interfaces/Time as integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def to_stamp(ns: int, kinds: Kinds = ROS) -> Time:
    """Return integer nanoseconds as a builtin_interfaces/Time."""
    return kinds.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def joint_state_in(msg: JointState, ns: int) -> JointStateIn:
    """Return a received JointState as an event at receive time ns."""
    return JointStateIn(ns * 1e-9, tuple(msg.name), tuple(map(float, msg.position)))


def joint_state_in_values(shape: tuple[Any, ...], numbers: tuple[Any, ...],
                          ns: int) -> JointStateIn:
    """joint_state_in of a JointState given as its layout's values (layouts.values).

    shape: the frame, the names, the lengths of position, velocity and effort; numbers:
    sec, nanosec, then the floats in that order.
    """
    return JointStateIn(ns * 1e-9, shape[1:-3], numbers[2:2 + shape[-3]])


def pose_in_values(shape: tuple[Any, ...], numbers: tuple[Any, ...], ns: int) -> PoseIn:
    """pose_in of a PoseStamped given as its layout's values (layouts.values).

    shape: (frame,); numbers: sec, nanosec, the position and the orientation (x, y, z, w).
    """
    sec, nanosec, x, y, z, qx, qy, qz, qw = numbers
    return PoseIn(ns * 1e-9, (int(sec) * 1_000_000_000 + int(nanosec)) * 1e-9, shape[0],
                  (x, y, z), (qx, qy, qz, qw))


def device_pose_in_values(shape: tuple[Any, ...], numbers: tuple[Any, ...],
                          ns: int) -> DevicePoseIn:
    """device_pose_in of a PoseStamped given as its layout's values (layouts.values)."""
    return DevicePoseIn(*pose_in_values(shape, numbers, ns))


def collision_objects_in(msg: Any, ns: int) -> CollisionObjectsIn:
    """Return a received visualization_msgs/MarkerArray as an event of plain markers."""
    markers = []
    for m in msg.markers:
        p, o, s = m.pose.position, m.pose.orientation, m.scale
        markers.append({'ns': m.ns, 'id': int(m.id), 'type': int(m.type),
                        'action': int(m.action), 'frame_id': m.header.frame_id,
                        'position': (p.x, p.y, p.z), 'orientation': (o.x, o.y, o.z, o.w),
                        'scale': (s.x, s.y, s.z)})
    return CollisionObjectsIn(ns * 1e-9, tuple(markers))


def pose_in(msg: PoseStamped, ns: int) -> PoseIn:
    """Return a received PoseStamped as an event."""
    p, o = msg.pose.position, msg.pose.orientation
    return PoseIn(ns * 1e-9, stamp_ns(msg.header.stamp) * 1e-9, msg.header.frame_id,
                  (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))


def twist_in(msg: TwistStamped, ns: int) -> TwistIn:
    """Return a received TwistStamped as an event."""
    v, w = msg.twist.linear, msg.twist.angular
    return TwistIn(ns * 1e-9, stamp_ns(msg.header.stamp) * 1e-9, msg.header.frame_id,
                   (v.x, v.y, v.z), (w.x, w.y, w.z))


def device_twist_in(msg: Any, ns: int) -> DeviceTwistIn:
    """Return a received geometry_msgs/Twist (a spacemouse's, unstamped) as an event."""
    v, w = msg.linear, msg.angular
    return DeviceTwistIn(ns * 1e-9, (v.x, v.y, v.z), (w.x, w.y, w.z))


def device_pose_in(msg: PoseStamped, ns: int) -> DevicePoseIn:
    """Return a received PoseStamped of a pose device as an event."""
    p = pose_in(msg, ns)
    return DevicePoseIn(p.t, p.stamp, p.frame, p.position, p.orientation)


def clutch_in(msg: Any, ns: int) -> ClutchIn:
    """Return a received std_msgs/Bool on the clutch topic as an event."""
    return ClutchIn(ns * 1e-9, bool(msg.data))


def speed_scale_in(msg: Any, ns: int) -> SpeedScaleIn:
    """Return the speed_scale parameter, recorded as a std_msgs/Float64, as an event."""
    return SpeedScaleIn(ns * 1e-9, float(msg.data))


def joy_in(msg: Joy, ns: int) -> JoyIn:
    """Return a received Joy as an event."""
    return JoyIn(ns * 1e-9, stamp_ns(msg.header.stamp) * 1e-9,
                 tuple(float(a) for a in msg.axes), tuple(int(b) for b in msg.buttons))


#: A message as its layout's values (:func:`fikm_ros.msgs.layouts.values`): its strings
#: and sequence lengths, then its stamp and floats. fikm_node packs these as CDR
#: (:func:`fikm_ros.msgs.cdr.pack`), replay compares them, and the messages are built of them.
Values = tuple[tuple[Any, ...], tuple[Any, ...]]


def joint_state_values(names: list[str], positions: Array, velocities: Array | None,
                       ns: int) -> Values:
    """Return a JointState stamped ns, without a frame or efforts, as its values."""
    return _joint_state_of(names, _floats(positions),
                           [] if velocities is None else _floats(velocities), ns)


def _joint_state_of(names: list[str], p: list[float], v: list[float], ns: int) -> Values:
    """Return joint_state_values's values of positions p and velocities v as floats."""
    return ('', *names, len(p), len(v), 0), (ns // 1_000_000_000, ns % 1_000_000_000, *p, *v)


def joint_state(names: list[str], positions: Array, velocities: Array | None,
                ns: int, kinds: Kinds = ROS) -> JointState:
    """Return a JointState stamped ns."""
    return layouts.message(JOINT_STATE, joint_state_values(names, positions, velocities, ns),
                           kinds)


def _floats(values: Array) -> list[float]:
    """Return values (n,) as a list of Python floats (an array's in one call)."""
    return values.tolist() if isinstance(values, np.ndarray) and values.dtype == float else \
        [float(v) for v in values]


def pose_values(pose: Pose | tuple[Array, Array], frame: str, ns: int) -> Values:
    """Return a pose (position (3,), rotation (3, 3)) as a PoseStamped's values."""
    position, rotation = pose
    return (frame,), (ns // 1_000_000_000, ns % 1_000_000_000, *_floats(position),
                      *quaternion(rotation))


def pose_stamped(pose: Pose | tuple[Array, Array], frame: str, ns: int,
                 kinds: Kinds = ROS) -> PoseStamped:
    """Return a pose (position (3,), rotation (3, 3)) as a PoseStamped."""
    return layouts.message(POSE_STAMPED, pose_values(pose, frame, ns), kinds)


def _fmt(v: float) -> str:
    """Format a status value ('' when not known)."""
    return f'{v:.6g}' if math.isfinite(v) else ''


def status(out: CycleOutput, name: str, hardware_id: str, cycle_time_us: float,
           extra: dict[str, str] | None = None, kinds: Kinds = ROS) -> Any:
    """Return a cycle's outcome as a DiagnosticStatus (message = the state)."""
    values = {'detail': out.detail, 'error_m': _fmt(out.error_m), 'gain': _fmt(out.gain),
              'oscillating': str(out.oscillating).lower(),
              'arm_latency_s': _fmt(out.arm_latency_s), 'arm_lag_s': _fmt(out.arm_lag_s),
              'nearest_m': _fmt(out.nearest_m), 'nearest_pair': out.nearest_pair,
              'cycle_time_us': f'{cycle_time_us:.1f}',
              'commanding': str(out.command is not None).lower(), **(extra or {})}
    key_value = kinds.KeyValue
    return kinds.DiagnosticStatus(level=bytes([out.level]), name=name, message=out.state,
                                  hardware_id=hardware_id,
                                  values=[key_value(key=k, value=v) for k, v in values.items()])


def status_values(msg: DiagnosticStatus) -> dict[str, str]:
    """Return a DiagnosticStatus's values as a dict."""
    return {kv.key: kv.value for kv in msg.values}


class OutputContext(NamedTuple):
    """What a cycle's output messages are built with, besides the cycle's outcome."""

    joint_names: list[str]
    base_frame: str
    ns: int  # the cycle's time, the messages' stamp [ns]
    kinds: Kinds  # ROS messages, or replay's plain ones
    order: tuple[int, ...] = ()  # chain indices of command_joint_names (empty: chain order)
    dt_ns: int = 20_000_000  # the cycle [ns]: a trajectory point's time_from_start


#: An output's values of a cycle's outcome (None: none this cycle).
OutputValues = Callable[[CycleOutput, OutputContext], Values | None]


def command_order(ctx: OutputContext) -> tuple[list[str], list[int]]:
    """Return the joint names and chain indices of the ros2_control outputs, in order."""
    order = list(ctx.order) if ctx.order else list(range(len(ctx.joint_names)))
    return [ctx.joint_names[k] for k in order], order


def _commanded(out: CycleOutput) -> tuple[list[float], list[float]] | None:
    """Return the command's positions and velocities as floats, if the cycle commands the arm.

    None when it does not, and never a non-finite value.
    """
    if out.command is None or out.velocity is None:
        return None
    p, v = _floats(out.command), _floats(out.velocity)
    return (p, v) if all(map(math.isfinite, p)) and all(map(math.isfinite, v)) else None


def _commanding(out: CycleOutput) -> bool:
    """Whether the cycle commands the arm (never from a non-finite value)."""
    return _commanded(out) is not None


def commands_values(out: CycleOutput, ctx: OutputContext) -> Values | None:
    """joint_commands: names, positions and velocities; None when the cycle commands none."""
    commanded = _commanded(out)
    return None if commanded is None else _joint_state_of(ctx.joint_names, *commanded, ctx.ns)


def array_out(out: CycleOutput, ctx: OutputContext) -> Any:
    """commands_topic: the positions, for a forward position controller."""
    if not _commanding(out) or out.command is None:
        return None
    _, order = command_order(ctx)
    return ctx.kinds.Float64MultiArray(data=[float(out.command[k]) for k in order])


def trajectory_out(out: CycleOutput, ctx: OutputContext) -> Any:
    """trajectory_topic: one point, the command, one cycle ahead (joint_trajectory_controller).

    The controller re-plans from its own state on every message, interpolating to the point
    over time_from_start; one point a cycle ahead reaches the command when the next one
    comes. A lookahead of several extrapolated points would have it follow our
    extrapolation whenever a message is late. The stamp is zero: start at once.
    """
    k = ctx.kinds
    if not _commanding(out) or out.command is None or out.velocity is None or \
            k.JointTrajectory is None:
        return None
    names, order = command_order(ctx)
    point = k.JointTrajectoryPoint()
    point.positions = [float(out.command[j]) for j in order]
    point.velocities = [float(out.velocity[j]) for j in order]
    point.time_from_start = k.Duration(sec=ctx.dt_ns // 1_000_000_000,
                                       nanosec=ctx.dt_ns % 1_000_000_000)
    msg = k.JointTrajectory()
    msg.joint_names = names
    msg.points = [point]
    return msg


def ee_pose_values(out: CycleOutput, ctx: OutputContext) -> Values | None:
    """~/ee_pose: the end-effector at the measured joints."""
    if out.ee_pose is None:
        return None
    return pose_values(out.ee_pose.get(), ctx.base_frame, ctx.ns)


def target_values(out: CycleOutput, ctx: OutputContext) -> Values | None:
    """~/target: the target of a cycle that stepped."""
    if out.target is None or not math.isfinite(out.error_m):
        return None
    rotation = out.target.rotation if out.target.rotation is not None else np.eye(3)
    return pose_values((out.target.position, rotation), ctx.base_frame, ctx.ns)
