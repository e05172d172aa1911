"""Reading bags: every record in file order, strictly or (for recovery) as far as it goes."""
from collections.abc import Iterable, Iterator
import dataclasses
from dataclasses import dataclass, field
import importlib
from pathlib import Path
import struct
from typing import Any, BinaryIO, NamedTuple

from mcap.exceptions import McapError
from mcap.records import Channel, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from fikm_ros.errors import FikmError
from fikm_ros.msgs import layouts
from fikm_ros.record.recorder import METADATA_NAME

MAGIC = b'\x89MCAP0\r\n'
#: What reading a file cut anywhere (a kill, a full disk, a power cut) can raise: mcap's
#: stream reader unpacks a record's fields without checking that they are all there.
CUT = (McapError, ValueError, EOFError, OSError, struct.error, KeyError, IndexError)


class BagError(FikmError):
    """A file is not an MCAP bag, is truncated, or lacks what a command needs."""


class Raw(NamedTuple):
    """One message as stored."""

    topic: str
    schema: str  # pkg/msg/Type
    log_time: int  # [ns]
    sequence: int
    data: bytes  # CDR


@dataclass
class Bag:
    """Everything read from a file."""

    path: Path
    profile: str = ''
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Raw] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    complete: bool = False  # the file ends with its footer
    problem: str = ''  # why reading stopped early

    @property
    def run(self) -> dict[str, str]:
        """Return the run's metadata record (robot, parameters, version...)."""
        return self.metadata.get(METADATA_NAME, {})

    def topics(self) -> dict[str, str]:
        """Return {topic: schema name} of the channels."""
        return {c.topic: self.schemas[c.schema_id].name if c.schema_id in self.schemas else ''
                for c in self.channels.values()}

    def on(self, *topics: str) -> list[Raw]:
        """Return the messages on any of topics, in the order written."""
        return [m for m in self.messages if m.topic in topics]


def read_bag(path: str | Path, strict: bool = True) -> Bag:
    """Read every record of an MCAP file, or of a folder of a run's splits as one run.

    The splits (``*.mcap``, in name order) are joined: their messages in order, renumbered
    in sequence; the metadata and the channels are the first split's and theirs.

    Raises:
        BagError: not an MCAP file; or (strict) truncated or corrupt, naming where it stops.

    """
    if Path(path).is_dir():
        return _read_splits(Path(path), strict)
    bag = Bag(Path(path))
    with _open(bag.path) as stream:
        try:
            for record in _records(stream):
                _take(bag, record)
        except CUT as exc:
            bag.problem = f'{type(exc).__name__}: {exc}' if str(exc) else type(exc).__name__
        if bag.complete:  # the footer was read: the closing magic must follow it
            stream.seek(-len(MAGIC), 2)
            if stream.read(len(MAGIC)) != MAGIC:
                bag.complete, bag.problem = False, 'no MCAP magic at the end'
    if strict and not bag.complete:
        why = bag.problem or 'no footer'
        raise BagError(f'{path}: truncated or corrupt after {len(bag.messages)} messages '
                       f'({why}); fikm bag recover can save what was written')
    return bag


def _open(path: Path) -> BinaryIO:
    """Return path opened for reading at its start; BagError if it is not an MCAP file."""
    try:
        stream = open(path, 'rb')  # noqa: SIM115 - the caller closes it
    except OSError as exc:
        raise BagError(f'{path}: cannot open ({exc.strerror})') from None
    if stream.read(len(MAGIC)) != MAGIC:
        stream.close()
        raise BagError(f'{path}: not an MCAP file (no MCAP magic at the start)')
    stream.seek(0)
    return stream


def _read_splits(folder: Path, strict: bool) -> Bag:
    """Read a folder of splits as one bag."""
    files = sorted(folder.glob('*.mcap'))
    if not files:
        raise BagError(f'{folder}: a folder with no .mcap file in it')
    joined = Bag(folder)
    for k, file in enumerate(files):
        part = read_bag(file, strict)
        if k == 0:
            joined.profile, joined.metadata = part.profile, part.metadata
        offset = 1_000_000 * k  # ids are per file: keep every file's apart
        joined.schemas.update({offset + i: sch for i, sch in part.schemas.items()})
        joined.channels.update({offset + i: dataclasses.replace(c, schema_id=offset + c.schema_id)
                                for i, c in part.channels.items()})
        for m in sorted(part.messages, key=lambda m: m.sequence):
            joined.messages.append(m._replace(sequence=len(joined.messages) + 1))
        joined.complete = part.complete if k == 0 else joined.complete and part.complete
        joined.problem = joined.problem or part.problem
    return joined


def _records(stream: Any) -> Iterator[Any]:
    """Yield the records of the stream, chunks broken up."""
    yield from StreamReader(stream, validate_crcs=True).records


def _take(bag: Bag, record: Any) -> None:
    """Store one record in bag."""
    if isinstance(record, Header):
        bag.profile = record.profile
    elif isinstance(record, Schema):
        bag.schemas[record.id] = record
    elif isinstance(record, Channel):
        bag.channels[record.id] = record
    elif isinstance(record, Message):
        channel = bag.channels.get(record.channel_id)
        if channel is None:
            raise ValueError(f'message on unknown channel {record.channel_id}')
        schema = bag.schemas[channel.schema_id].name if channel.schema_id in bag.schemas else ''
        bag.messages.append(Raw(channel.topic, schema, record.log_time, record.sequence,
                                bytes(record.data)))
    elif isinstance(record, Metadata):
        bag.metadata[record.name] = dict(record.metadata)
    elif isinstance(record, (DataEnd, Footer)):
        bag.complete = isinstance(record, Footer) or bag.complete


def message_type(schema: str) -> Any:
    """Return the Python class of ``pkg/msg/Type``."""
    try:
        pkg, kind, name = schema.split('/')
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (ValueError, ImportError, AttributeError):
        raise BagError(f'unknown message type {schema!r}') from None


def decode(raw: Raw) -> Any:
    """Return the ROS message of a stored one (imports rclpy)."""
    from rclpy.serialization import deserialize_message
    return deserialize_message(raw.data, message_type(raw.schema))


def decode_plain(raw: Raw) -> Any:
    """Return a stored message as a :mod:`~fikm_ros.msgs.plain` object, else as ROS's.

    Raises:
        BagError: the data is not a message of its type.

    """
    try:
        msg = layouts.read(raw.schema, raw.data)
    except ValueError as exc:
        raise BagError(f'{raw.topic} at {raw.log_time} ns: {exc}') from None
    return decode(raw) if msg is None else msg


class Decoded(NamedTuple):
    """One message read by :func:`read_messages`."""

    topic: str
    schema: str  # pkg/msg/Type
    log_time: int  # [ns]
    message: Any  # a plain object (fikm_ros.msgs.plain) or, for other types, ROS's


def read_messages(path: str | Path, topics: Iterable[str] | None = None,
                  start_ns: int | None = None, end_ns: int | None = None) -> Iterator[Decoded]:
    """Yield the messages of an MCAP file in the order written, decoded, one at a time.

    Like ``mcap_ros2.reader.read_ros2_messages``: only those on ``topics`` (all when None)
    with start_ns <= log time < end_ns [ns]; the file is streamed, never held in memory.
    The types fikm_ros records decode to plain objects without rclpy; others through it.

    Raises:
        BagError: not an MCAP file, or truncated or corrupt where it stops.

    """
    wanted = None if topics is None else set(topics)
    bag = Bag(Path(path))  # the schemas and channels seen so far
    with _open(bag.path) as stream:
        try:
            for record in _records(stream):
                if not isinstance(record, Message):
                    _take(bag, record)
                    continue
                channel = bag.channels.get(record.channel_id)
                if channel is None or (wanted is not None and channel.topic not in wanted):
                    continue
                if (start_ns is not None and record.log_time < start_ns) or \
                        (end_ns is not None and record.log_time >= end_ns):
                    continue
                schema = bag.schemas[channel.schema_id].name \
                    if channel.schema_id in bag.schemas else ''
                raw = Raw(channel.topic, schema, record.log_time, record.sequence,
                          bytes(record.data))
                yield Decoded(raw.topic, schema, raw.log_time, decode_plain(raw))
        except CUT as exc:
            raise BagError(f'{path}: truncated or corrupt ({type(exc).__name__}: {exc}); '
                           'fikm bag recover can save what was written') from None
