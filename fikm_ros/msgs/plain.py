"""The recorded message types as plain Python objects, and a reader of their CDR.

``fikm replay`` decodes a bag's inputs and compares its outputs cycle by cycle. rclpy's
message classes check every field in Python on construction (deserializing a JointState
costs about 40 µs here), so replay works on these plain classes instead: the same field
names and defaults, so :mod:`fikm_ros.msgs.convert` builds and reads either kind, and
compared field by field (``==``) like the ROS messages. fikm_node builds its status as
these too, and writes it as CDR with :mod:`fikm_ros.msgs.cdr`. The reader handles the CDR
(XCDR1, little- or big-endian) of the types fikm_ros records; :func:`read` returns None
for any other type, for the caller to decode with rclpy.
"""
from dataclasses import dataclass, field
import struct
from typing import Any, Callable, NamedTuple


@dataclass(slots=True)
class Time:
    """builtin_interfaces/Time."""

    sec: int = 0
    nanosec: int = 0


@dataclass(slots=True)
class Header:
    """std_msgs/Header."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ''


@dataclass(slots=True)
class Vector3:
    """geometry_msgs/Point and geometry_msgs/Vector3."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(slots=True)
class Quaternion:
    """geometry_msgs/Quaternion."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    w: float = 1.0


@dataclass(slots=True)
class Pose:
    """geometry_msgs/Pose."""

    position: Vector3 = field(default_factory=Vector3)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass(slots=True)
class PoseStamped:
    """geometry_msgs/PoseStamped."""

    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass(slots=True)
class Twist:
    """geometry_msgs/Twist."""

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass(slots=True)
class TwistStamped:
    """geometry_msgs/TwistStamped."""

    header: Header = field(default_factory=Header)
    twist: Twist = field(default_factory=Twist)


@dataclass(slots=True)
class JointState:
    """sensor_msgs/JointState."""

    header: Header = field(default_factory=Header)
    name: list[str] = field(default_factory=list)
    position: list[float] = field(default_factory=list)
    velocity: list[float] = field(default_factory=list)
    effort: list[float] = field(default_factory=list)


@dataclass(slots=True)
class Joy:
    """sensor_msgs/Joy."""

    header: Header = field(default_factory=Header)
    axes: list[float] = field(default_factory=list)
    buttons: list[int] = field(default_factory=list)


@dataclass(slots=True)
class Float64MultiArray:
    """std_msgs/Float64MultiArray (the layout is kept as raw dimensions and offset)."""

    layout: tuple[tuple[tuple[str, int, int], ...], int] = ((), 0)
    data: list[float] = field(default_factory=list)


@dataclass(slots=True)
class KeyValue:
    """diagnostic_msgs/KeyValue."""

    key: str = ''
    value: str = ''


@dataclass(slots=True)
class DiagnosticStatus:
    """diagnostic_msgs/DiagnosticStatus (level: one byte, as rclpy's)."""

    level: bytes = b'\x00'
    name: str = ''
    message: str = ''
    hardware_id: str = ''
    values: list[KeyValue] = field(default_factory=list)


@dataclass(slots=True)
class Bool:
    """std_msgs/Bool."""

    data: bool = False


@dataclass(slots=True)
class Float64:
    """std_msgs/Float64."""

    data: float = 0.0


_UNPACK: dict[str, Callable[[bytes, int], tuple[Any, ...]]] = {}


def _unpack(fmt: str) -> Callable[[bytes, int], tuple[Any, ...]]:
    """Return the compiled struct unpacker of fmt (cached)."""
    f = _UNPACK.get(fmt)
    if f is None:
        f = _UNPACK[fmt] = struct.Struct(fmt).unpack_from
    return f


class Cursor:
    """A position in one CDR buffer, aligned from the end of the 4-byte encapsulation."""

    __slots__ = ('buf', 'pos', 'end', '_u32')

    def __init__(self, buf: bytes) -> None:
        """Start after the encapsulation header; raise ValueError on an unknown one."""
        if len(buf) < 4 or buf[0] != 0 or buf[1] not in (0, 1):
            raise ValueError('not plain CDR')
        self.buf = buf
        self.pos = 4
        self.end = '<' if buf[1] == 1 else '>'
        self._u32 = _unpack(self.end + 'I')

    def read(self, code: str, size: int, count: int = 1) -> tuple[Any, ...]:
        """Read count primitives of struct code (size bytes each), aligned."""
        pos = self.pos + (-(self.pos - 4) % size)
        out = _unpack(f'{self.end}{count}{code}')(self.buf, pos)
        self.pos = pos + size * count
        return out

    def u32(self) -> int:
        """Read a uint32."""
        pos = self.pos + (-(self.pos - 4) % 4)
        self.pos = pos + 4
        return int(self._u32(self.buf, pos)[0])

    def string(self) -> str:
        """Read a CDR string (length with the NUL, then the bytes)."""
        n = self.u32()
        text = self.buf[self.pos:self.pos + n - 1].decode()
        if len(self.buf) < self.pos + n:
            raise ValueError('truncated string')
        self.pos += n
        return text

    def strings(self) -> list[str]:
        """Read a sequence<string> (inlined: joint names are most of a JointState)."""
        buf, u32, out = self.buf, self._u32, []
        for _ in range(self.u32()):
            pos = self.pos + (-(self.pos - 4) % 4)
            n = u32(buf, pos)[0]
            out.append(buf[pos + 4:pos + 3 + n].decode())
            self.pos = pos + 4 + n
        if self.pos > len(buf):
            raise ValueError('truncated string')
        return out

    def header(self) -> Header:
        """Read a std_msgs/Header."""
        sec = self.read('i', 4)[0]
        return Header(Time(sec, self.u32()), self.string())

    def doubles(self, count: int) -> list[float]:
        """Read count float64."""
        return list(self.read('d', 8, count)) if count else []

    def double_seq(self) -> list[float]:
        """Read a sequence<float64>."""
        return self.doubles(self.u32())


def _joint_state(c: Cursor) -> JointState:
    return JointState(c.header(), c.strings(), c.double_seq(), c.double_seq(), c.double_seq())


def _pose_stamped(c: Cursor) -> PoseStamped:
    header = c.header()
    v = c.doubles(7)
    return PoseStamped(header, Pose(Vector3(v[0], v[1], v[2]), Quaternion(v[3], v[4], v[5], v[6])))


def _twist_stamped(c: Cursor) -> TwistStamped:
    header = c.header()
    v = c.doubles(6)
    return TwistStamped(header, Twist(Vector3(v[0], v[1], v[2]), Vector3(v[3], v[4], v[5])))


def _twist(c: Cursor) -> Twist:
    v = c.doubles(6)
    return Twist(Vector3(v[0], v[1], v[2]), Vector3(v[3], v[4], v[5]))


def _float64(c: Cursor) -> Float64:
    return Float64(float(c.read('d', 8)[0]))


def _joy(c: Cursor) -> Joy:
    header = c.header()
    axes = [float(a) for a in c.read('f', 4, c.u32())]
    return Joy(header, axes, list(c.read('i', 4, c.u32())))


def _float64_multi_array(c: Cursor) -> Float64MultiArray:
    dims = tuple((c.string(), c.u32(), c.u32()) for _ in range(c.u32()))
    offset = c.u32()
    return Float64MultiArray((dims, offset), c.double_seq())


def _bool(c: Cursor) -> Bool:
    return Bool(bool(c.read('B', 1)[0]))


READERS: dict[str, Callable[[Cursor], Any]] = {
    'sensor_msgs/msg/JointState': _joint_state,
    'geometry_msgs/msg/PoseStamped': _pose_stamped,
    'geometry_msgs/msg/TwistStamped': _twist_stamped,
    'geometry_msgs/msg/Twist': _twist,
    'std_msgs/msg/Float64': _float64,
    'sensor_msgs/msg/Joy': _joy,
    'std_msgs/msg/Float64MultiArray': _float64_multi_array,
    'std_msgs/msg/Bool': _bool,
}


def read(schema: str, data: bytes) -> Any:
    """Return the plain message of CDR data of type schema, or None for another type.

    Raises:
        ValueError: the data is not CDR of that type (truncated, say).

    """
    reader = READERS.get(schema)
    if reader is None:
        return None
    try:
        return reader(Cursor(data))
    except (struct.error, UnicodeDecodeError, IndexError) as exc:
        raise ValueError(f'{schema}: {exc}') from None


class Kinds(NamedTuple):
    """The message classes :mod:`fikm_ros.msgs.convert` builds: ROS ones, or these."""

    Time: Any
    JointState: Any
    PoseStamped: Any
    Float64MultiArray: Any
    JointTrajectory: Any = None  # (ROS only: replay does not rebuild trajectories)
    JointTrajectoryPoint: Any = None
    Duration: Any = None
    DiagnosticStatus: Any = DiagnosticStatus
    KeyValue: Any = KeyValue


PLAIN = Kinds(Time, JointState, PoseStamped, Float64MultiArray)
