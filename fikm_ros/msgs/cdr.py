"""Writing a cycle's outputs as CDR straight from plain messages (issue 25).

rclpy turns a message object into CDR field by field: building a JointState and serializing
it costs about 18 µs here, a PoseStamped 23 µs, the eleven values of ``~/status`` more. The
node builds :mod:`fikm_ros.msgs.plain` messages instead (as replay does) and writes them
here, into the bytes it publishes (rclpy takes them as they are) and records.

The layout (XCDR1, little-endian, each primitive aligned to its size from the end of the
4-byte encapsulation) is the one :mod:`fikm_ros.msgs.plain` reads. A JointState or a
PoseStamped of a layout already seen (the same frame, names and lengths) is one
:class:`struct.Struct` pack; a string is its length, its bytes and a NUL, padded to 4, so
that the uint32 after it is aligned. Pad bytes are zero (rclpy's are whatever its buffer
held); a reader, rclpy's or ours, decodes the same message (``test_cdr.py``).
"""
from collections.abc import Callable
import struct
from typing import Any

from fikm_ros.msgs.layouts import Aligned
from fikm_ros.msgs.plain import DiagnosticStatus, Float64MultiArray, JointState, PoseStamped

ENCAPSULATION = b'\x00\x01\x00\x00'  #: CDR, little-endian
_U32 = struct.Struct('<I').pack
#: Layouts kept at most per type (a stream whose frames keep changing does not grow them).
MAX_LAYOUTS = 64


class _Format(Aligned):
    """A layout's struct format, built field by field, that packs the encapsulation too."""

    def __init__(self) -> None:
        super().__init__('<4s')

    def string(self, text: str) -> tuple[int, bytes]:
        """Add a string; return its length (with the NUL) and bytes, as the pack takes them."""
        data = text.encode() + b'\x00'
        self.add('I', 4)
        self.add_bytes(len(data))
        return len(data), data

    def pack(self) -> Callable[..., bytes]:
        """Return the layout's pack."""
        return struct.Struct(''.join(self.parts)).pack


_strings: dict[str, bytes] = {}


def _string(text: str) -> bytes:
    """Return a CDR string at an offset aligned to 4, padded to 4.

    Kept for the next time (most of ``~/status``'s strings are the same every cycle).
    """
    kept = _strings.get(text)
    if kept is None:
        data = text.encode()
        n = len(data) + 1
        if len(_strings) >= 16 * MAX_LAYOUTS:
            _strings.clear()
        kept = _strings[text] = _U32(n) + data + b'\x00' * (1 + -n % 4)
    return kept


_joint_states: dict[tuple[Any, ...], tuple[Callable[..., bytes], tuple[Any, ...]]] = {}


def joint_state(msg: JointState) -> bytes:
    """Return the CDR of a plain sensor_msgs/JointState."""
    key = (msg.header.frame_id, *msg.name, len(msg.name), len(msg.position),
           len(msg.velocity), len(msg.effort))
    kept = _joint_states.get(key)
    if kept is None:
        f = _Format()
        f.add('i', 4)
        f.add('I', 4)
        fixed: list[Any] = [*f.string(msg.header.frame_id)]
        f.add('I', 4)
        fixed.append(len(msg.name))
        for name in msg.name:
            fixed += f.string(name)
        for seq in (msg.position, msg.velocity, msg.effort):
            f.add('I', 4)
            if seq:
                f.add('d', 8, len(seq))
        if len(_joint_states) >= MAX_LAYOUTS:
            _joint_states.clear()
        kept = _joint_states[key] = (f.pack(), tuple(fixed))
    pack, fixed_values = kept
    stamp = msg.header.stamp
    return pack(ENCAPSULATION, stamp.sec, stamp.nanosec, *fixed_values,
                len(msg.position), *msg.position, len(msg.velocity), *msg.velocity,
                len(msg.effort), *msg.effort)


_poses: dict[str, tuple[Callable[..., bytes], tuple[Any, ...]]] = {}


def pose_stamped(msg: PoseStamped) -> bytes:
    """Return the CDR of a plain geometry_msgs/PoseStamped."""
    frame = msg.header.frame_id
    kept = _poses.get(frame)
    if kept is None:
        f = _Format()
        f.add('i', 4)
        f.add('I', 4)
        fixed = f.string(frame)
        f.add('d', 8, 7)
        if len(_poses) >= MAX_LAYOUTS:
            _poses.clear()
        kept = _poses[frame] = (f.pack(), fixed)
    pack, fixed = kept
    stamp, p, o = msg.header.stamp, msg.pose.position, msg.pose.orientation
    return pack(ENCAPSULATION, stamp.sec, stamp.nanosec, *fixed, p.x, p.y, p.z,
                o.x, o.y, o.z, o.w)


def _doubles(pos: int, values: list[float]) -> bytes:
    """Return a sequence<float64> whose length starts at pos (aligned to 4) of the payload."""
    if not values:
        return _U32(0)
    return _U32(len(values)) + b'\x00' * (-(pos + 4) % 8) + struct.pack(
        f'<{len(values)}d', *values)


def float64_multi_array(msg: Float64MultiArray) -> bytes:
    """Return the CDR of a plain std_msgs/Float64MultiArray."""
    dims, offset = msg.layout
    parts = [_U32(len(dims))]
    for label, size, stride in dims:
        parts += (_string(label), _U32(size), _U32(stride))
    parts.append(_U32(offset))
    head = b''.join(parts)
    return ENCAPSULATION + head + _doubles(len(head), msg.data)


def diagnostic_status(msg: DiagnosticStatus) -> bytes:
    """Return the CDR of a plain diagnostic_msgs/DiagnosticStatus."""
    parts = [msg.level + b'\x00\x00\x00', _string(msg.name), _string(msg.message),
             _string(msg.hardware_id), _U32(len(msg.values))]
    for kv in msg.values:
        parts += (_string(kv.key), _string(kv.value))
    return ENCAPSULATION + b''.join(parts)


#: The writers, by schema: the types of a cycle's outputs that are recorded.
WRITERS: dict[str, Callable[[Any], bytes]] = {
    'sensor_msgs/msg/JointState': joint_state,
    'geometry_msgs/msg/PoseStamped': pose_stamped,
    'std_msgs/msg/Float64MultiArray': float64_multi_array,
    'diagnostic_msgs/msg/DiagnosticStatus': diagnostic_status,
}
