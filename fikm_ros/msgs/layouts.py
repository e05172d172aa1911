"""Reading a stream of messages of one layout with one unpack each (issue 25).

A topic's messages nearly always share one layout: the same frame, the same joint names,
the same sequence lengths; only the stamps and the floats change. The first message of a
layout is read by :mod:`fikm_ros.msgs.plain`'s cursor, and its layout is kept: one
:class:`struct.Struct` over the whole message (alignment as pad bytes), the values that
fixed it (every length and string) and the decoded strings. A later message of the same
type, size and byte order whose fixed values are those is read by that one unpack; any
other is read by the cursor again, and its layout kept instead.

Equal lengths put every field at the offsets the cursor would read it from, and equal
string bytes decode to equal strings, so the message read is the one the cursor reads
(``test_layouts.py`` checks it on every bag and on random messages).

The message read is built of the layout's values (:data:`MESSAGES`), as are a cycle's
command and poses (whose CDR :func:`fikm_ros.msgs.cdr.pack` writes of the same values), and
replay compares them.
"""
from collections.abc import Callable
from operator import itemgetter
import struct
from typing import Any, NamedTuple

from fikm_ros.msgs import plain

#: Layouts kept at most (a stream whose frames keep changing does not grow it without end).
MAX_LAYOUTS = 64
JOINT_STATE, POSE_STAMPED = 'sensor_msgs/msg/JointState', 'geometry_msgs/msg/PoseStamped'


class Aligned:
    """A struct format built field by field, as CDR lays a message out.

    Each primitive is aligned to its size from the end of the 4-byte encapsulation, and the
    padding becomes pad bytes: the layout a reader unpacks (:class:`_Format`) and a writer
    packs (:mod:`fikm_ros.msgs.cdr`).
    """

    def __init__(self, encapsulation: str) -> None:
        """Start after the encapsulation: '4x' skips it, '<4s' takes it as bytes."""
        self.parts = [encapsulation]
        self.pos = 4

    def add(self, code: str, size: int, count: int = 1) -> None:
        """Add count primitives of struct code (size bytes each), aligned."""
        pad = -(self.pos - 4) % size
        self.parts.append(f'{pad}x{count}{code}' if pad else f'{count}{code}')
        self.pos += pad + size * count

    def add_bytes(self, n: int) -> None:
        """Add n bytes as they are (a string's, its NUL included)."""
        self.parts.append(f'{n}s')
        self.pos += n


class _Format(Aligned):
    """A struct format built by walking one message's CDR: what the cursor reads, in order."""

    def __init__(self, data: bytes) -> None:
        super().__init__('4x')
        self.data = data
        self.end = '<' if data[1] == 1 else '>'
        self.count = 0  # values the struct gives so far
        self.fixed: list[int] = []  # indices of the lengths and strings

    def values(self, code: str, size: int, count: int = 1) -> int:
        """Add count primitives (aligned); return the index of the first."""
        self.add(code, size, count)
        first, self.count = self.count, self.count + count
        return first

    def length(self) -> int:
        """Add a uint32 length (fixed); return its value in this message."""
        pad = -(self.pos - 4) % 4
        n = int(struct.unpack_from(self.end + 'I', self.data, self.pos + pad)[0])
        self.fixed.append(self.values('I', 4))
        return n

    def string(self) -> str:
        """Add a CDR string (length and bytes, fixed); return it decoded."""
        n = self.length()
        text = self.data[self.pos:self.pos + n - 1].decode()
        self.add_bytes(n)
        self.fixed.append(self.count)
        self.count += 1
        return text

    def doubles(self) -> tuple[int, int]:
        """Add a sequence<float64>; return the range of its values."""
        n = self.length()
        first = self.values('d', 8, n) if n else self.count
        return first, first + n


class Layout(NamedTuple):
    """One message layout: its unpack and its fixed values.

    ``numbers_of`` gives the values that are not fixed (the stamp and the floats, in
    order), ``shape`` what the fixed ones mean: the strings, then the sequence lengths.
    """

    unpack: Callable[[bytes], tuple[Any, ...]]
    fixed_of: Callable[[tuple[Any, ...]], Any]
    fixed: Any
    numbers_of: Callable[[tuple[Any, ...]], tuple[Any, ...]]
    shape: tuple[Any, ...]


def _layout(f: _Format, shape: tuple[Any, ...]) -> Layout:
    """Return the layout f describes, its fixed values those of f's message."""
    if f.pos > len(f.data):
        raise ValueError('truncated')
    unpack = struct.Struct(f.end + ''.join(f.parts)).unpack_from
    fixed_of = itemgetter(*f.fixed)
    fixed = set(f.fixed)
    numbers_of = itemgetter(*[i for i in range(f.count) if i not in fixed])  # 2 or more
    return Layout(unpack, fixed_of, fixed_of(unpack(f.data)), numbers_of, shape)


def _joint_state(data: bytes) -> Layout:
    f = _Format(data)
    f.values('i', 4)  # the stamp
    f.values('I', 4)
    frame = f.string()
    names = [f.string() for _ in range(f.length())]
    (a, b), (c, d), (e, g) = f.doubles(), f.doubles(), f.doubles()
    return _layout(f, (frame, *names, b - a, d - c, g - e))


def _pose_stamped(data: bytes) -> Layout:
    f = _Format(data)
    f.values('i', 4)  # the stamp
    f.values('I', 4)
    frame = f.string()
    f.values('d', 8, 7)
    return _layout(f, (frame,))


#: The types read by layout: those of a stream at the cycle rate (the others by the cursor).
LAYOUTS: dict[str, Callable[[bytes], Layout]] = {
    JOINT_STATE: _joint_state,
    POSE_STAMPED: _pose_stamped,
}



def _joint_state_values(msg: Any) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    s = msg.header.stamp
    position, velocity, effort = msg.position, msg.velocity, msg.effort
    return ((msg.header.frame_id, *msg.name, len(position), len(velocity), len(effort)),
            (s.sec, s.nanosec, *position, *velocity, *effort))


def _pose_stamped_values(msg: Any) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    s, p, o = msg.header.stamp, msg.pose.position, msg.pose.orientation
    return (msg.header.frame_id,), (s.sec, s.nanosec, p.x, p.y, p.z, o.x, o.y, o.z, o.w)


#: A message's (shape, numbers), as its layout's: what :func:`matches` compares.
VALUES: dict[str, Callable[[Any], tuple[tuple[Any, ...], tuple[Any, ...]]]] = {
    JOINT_STATE: _joint_state_values,
    POSE_STAMPED: _pose_stamped_values,
}

_kept: dict[tuple[str, int, bytes], Layout] = {}


def _joint_state_message(shape: tuple[Any, ...], numbers: tuple[Any, ...], kinds: Any) -> Any:
    n, m = shape[-3], shape[-2]
    msg = kinds.JointState()
    msg.header.stamp = kinds.Time(sec=numbers[0], nanosec=numbers[1])
    msg.header.frame_id = shape[0]
    msg.name = list(shape[1:-3])
    msg.position = list(numbers[2:2 + n])
    msg.velocity = list(numbers[2 + n:2 + n + m])
    msg.effort = list(numbers[2 + n + m:])
    return msg


def _pose_stamped_message(shape: tuple[Any, ...], numbers: tuple[Any, ...], kinds: Any) -> Any:
    msg = kinds.PoseStamped()
    msg.header.stamp = kinds.Time(sec=numbers[0], nanosec=numbers[1])
    msg.header.frame_id = shape[0]
    p, o = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = numbers[2:]
    return msg


#: A message of given kinds (plain.Kinds: ROS's classes or plain's) of (shape, numbers): the
#: inverse of :data:`VALUES`.
MESSAGES: dict[str, Callable[[tuple[Any, ...], tuple[Any, ...], Any], Any]] = {
    JOINT_STATE: _joint_state_message,
    POSE_STAMPED: _pose_stamped_message,
}


def message(schema: str, values: tuple[tuple[Any, ...], tuple[Any, ...]] | None,
            kinds: Any) -> Any:
    """Return the message of type schema whose (shape, numbers) are values (None: None)."""
    return None if values is None else MESSAGES[schema](*values, kinds)


def _kept_layout(schema: str, data: bytes) -> tuple[Layout, tuple[Any, ...]] | None:
    """Return the kept layout of data and its values, when data has one."""
    layout = _kept.get((schema, len(data), data[:2]))  # the encapsulation too
    if layout is None:
        return None
    values = layout.unpack(data)
    return (layout, values) if layout.fixed_of(values) == layout.fixed else None


def values(schema: str, data: bytes) -> tuple[tuple[Any, ...], tuple[Any, ...]] | None:
    """Return CDR data's (shape, numbers) by its kept layout, as :data:`VALUES` gives a message's.

    What the message :func:`read` would build holds, without building it: the strings and
    sequence lengths, then the stamp and the floats, in order. None when data has no kept
    layout (read it, which keeps one).
    """
    if schema not in VALUES or len(data) < 4:
        return None
    kept = _kept_layout(schema, data)
    if kept is None:
        return None
    layout, numbers = kept
    return layout.shape, layout.numbers_of(numbers)


def matches(schema: str, data: bytes, msg: Any) -> bool | None:
    """Return whether CDR data of type schema is msg, a message of that type (plain or ROS's).

    What ``read(schema, data) == msg`` gives, without building the message: the layout's
    strings and sequence lengths and then its numbers (:func:`values`) against msg's. None
    when data has no kept layout (read it, which keeps one).
    """
    kept = values(schema, data)
    return None if kept is None else VALUES[schema](msg) == kept


def read(schema: str, data: bytes) -> Any:
    """Return the plain message of CDR data of type schema, or None for a type plain lacks.

    As :func:`fikm_ros.msgs.plain.read`, by the kept layout when the message has it.

    Raises:
        ValueError: the data is not CDR of that type (truncated, say).

    """
    new = LAYOUTS.get(schema)
    if new is None or len(data) < 4:
        return plain.read(schema, data)
    kept = values(schema, data)
    if kept is not None:
        return message(schema, kept, plain.PLAIN)
    key = (schema, len(data), data[:2])
    msg = plain.read(schema, data)  # raises for bad data, before a layout is made of it
    if len(_kept) >= MAX_LAYOUTS:
        _kept.clear()
    try:
        _kept[key] = new(data)
    except (struct.error, UnicodeDecodeError, ValueError):  # read, yet no layout: keep none
        _kept.pop(key, None)
    return msg
