"""Writing a cycle's outputs as CDR, without rclpy's messages (issue 25).

rclpy turns a message object into CDR field by field: building a JointState and serializing
it costs about 18 µs here, a PoseStamped 23 µs, the eleven values of ``~/status`` more. The
node gives its command and poses as their values (:func:`pack`: the strings and lengths,
then the stamp and floats, as :mod:`fikm_ros.msgs.layouts` reads them) and its other
outputs as :mod:`fikm_ros.msgs.plain` messages, and writes them here, into the bytes it
publishes (rclpy takes them as they are) and records.

The layout (XCDR1, little-endian, each primitive aligned to its size from the end of the
4-byte encapsulation) is the one :mod:`fikm_ros.msgs.plain` reads. A JointState or a
PoseStamped of a shape already seen (the same frame, names and lengths) is one
:class:`struct.Struct` pack; a string is its length, its bytes and a NUL, padded to 4, so
that the uint32 after it is aligned. Pad bytes are zero (rclpy's are whatever its buffer
held); a reader, rclpy's or ours, decodes the same message (``test_cdr.py``).
"""
from collections.abc import Callable
import struct
from typing import Any

from fikm_ros.msgs.layouts import JOINT_STATE, POSE_STAMPED, VALUES, Aligned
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


def _joint_state_pack(shape: tuple[Any, ...]) -> Callable[[tuple[Any, ...]], bytes]:
    """Return the pack of a JointState's numbers, for its shape (frame, names, lengths)."""
    frame, names, (n, m, k) = shape[0], shape[1:-3], shape[-3:]
    f = _Format()
    f.add('i', 4)
    f.add('I', 4)
    head: list[Any] = [*f.string(frame)]
    f.add('I', 4)
    head.append(len(names))
    for name in names:
        head += f.string(name)
    for count in (n, m, k):
        f.add('I', 4)
        if count:
            f.add('d', 8, count)
    struct_pack, fixed, a, b = f.pack(), (*head, n), 2 + n, 2 + n + m

    def pack_numbers(v: tuple[Any, ...]) -> bytes:
        return struct_pack(ENCAPSULATION, v[0], v[1], *fixed, *v[2:a], m, *v[a:b], k, *v[b:])
    return pack_numbers


def _pose_stamped_pack(shape: tuple[Any, ...]) -> Callable[[tuple[Any, ...]], bytes]:
    """Return the pack of a PoseStamped's numbers, for its shape (frame,)."""
    f = _Format()
    f.add('i', 4)
    f.add('I', 4)
    fixed = f.string(shape[0])
    f.add('d', 8, 7)
    struct_pack = f.pack()

    def pack_numbers(v: tuple[Any, ...]) -> bytes:
        return struct_pack(ENCAPSULATION, v[0], v[1], *fixed, *v[2:])
    return pack_numbers


_PACKS = {JOINT_STATE: _joint_state_pack, POSE_STAMPED: _pose_stamped_pack}
_packs: dict[tuple[str, tuple[Any, ...]], Callable[[tuple[Any, ...]], bytes]] = {}


def pack(schema: str, values: tuple[tuple[Any, ...], tuple[Any, ...]]) -> bytes:
    """Return the CDR of a JointState or PoseStamped given as its values (shape, numbers).

    The values are :data:`fikm_ros.msgs.layouts.VALUES`'s; a shape seen before (the same
    frame, names and lengths) is one :class:`struct.Struct` pack.
    """
    shape, numbers = values
    kept = _packs.get((schema, shape))
    if kept is None:
        if len(_packs) >= MAX_LAYOUTS:
            _packs.clear()
        kept = _packs[(schema, shape)] = _PACKS[schema](shape)
    return kept(numbers)


def joint_state(msg: JointState) -> bytes:
    """Return the CDR of a plain sensor_msgs/JointState."""
    return pack(JOINT_STATE, VALUES[JOINT_STATE](msg))


def pose_stamped(msg: PoseStamped) -> bytes:
    """Return the CDR of a plain geometry_msgs/PoseStamped."""
    return pack(POSE_STAMPED, VALUES[POSE_STAMPED](msg))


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
    JOINT_STATE: joint_state,
    POSE_STAMPED: pose_stamped,
    'std_msgs/msg/Float64MultiArray': float64_multi_array,
    'diagnostic_msgs/msg/DiagnosticStatus': diagnostic_status,
}
