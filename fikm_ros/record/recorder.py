"""Write a run as a ROS 2 bag in MCAP, the way rosbag2 does (profile ``ros2``, CDR).

Shaped like ``mcap_ros2.writer.Writer``: a context manager, integer nanoseconds, channels
registered on first use, :meth:`Recorder.close` safe to call twice. Messages come as CDR
(:meth:`Recorder.write_cdr`: as they arrived, or as :mod:`fikm_ros.msgs.cdr` wrote them), or
as ROS messages that rclpy serialises (:meth:`Recorder.write`). Chunks are flushed at least every
``flush_period_s`` of log time, so a process killed outright loses at most that much.

A message is kept in a list until then and handed to the MCAP writer with the others at the
flush: the writer held it in memory until then anyway, and one message at a time, between
control cycles, cost about 26 µs with cold caches against 5 µs in a batch (issue 25).
"""
from datetime import datetime
from pathlib import Path
from typing import Any

from mcap.writer import CompressionType, Writer

from fikm_ros.errors import ConfigError
from fikm_ros.record.definitions import full_text
from fikm_ros.version import __version__

#: QoS the node offers (reliable, volatile, keep last 10), in rosbag2's YAML form.
QOS_YAML = """- history: 1
  depth: 10
  reliability: 1
  durability: 2
  deadline:
    sec: 9223372036
    nsec: 854775807
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: 1
  liveliness_lease_duration:
    sec: 9223372036
    nsec: 854775807
  avoid_ros_namespace_conventions: false
"""

METADATA_NAME = 'fikm_ros'


def schema_name(msg: Any) -> str:
    """Return ``pkg/msg/Type`` of a message instance."""
    module = type(msg).__module__.split('.')  # e.g. sensor_msgs.msg._joint_state
    return f'{module[0]}/msg/{type(msg).__name__}'


def resolve_path(path: str, now: datetime | None = None) -> Path:
    """Return the file to record to: path itself, or a dated file in the folder path."""
    p = Path(path)
    if p.is_dir() or path.endswith('/'):
        stamp = (now or datetime.now()).strftime('%Y%m%d_%H%M%S')
        return p / f'fikm_{stamp}.mcap'
    return p


class Recorder:
    """An MCAP ROS 2 bag being written."""

    def __init__(self, path: str | Path, metadata: dict[str, str],
                 flush_period_s: float = 0.5, chunk_size: int = 256 * 1024) -> None:
        """Open path and write the header and the run's metadata record.

        Raises:
            ConfigError: the file cannot be created (no such folder, no permission).

        """
        self.path = Path(path)
        try:
            self._stream = open(self.path, 'wb')  # noqa: SIM115 - closed by close()
        except OSError as exc:
            raise ConfigError(f'cannot record to {self.path}: {exc.strerror}') from None
        self._writer = Writer(self._stream, chunk_size=chunk_size,
                              compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library=f'fikm_ros {__version__}')
        self._writer.add_metadata(METADATA_NAME, metadata)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence = 0
        self._pending: list[tuple[int, int, bytes, int]] = []  # channel, ns, data, sequence
        self.first_ns: int | None = None  # log time of the first message [ns]
        self._flush_ns = int(flush_period_s * 1e9)
        self._last_flush: int | None = None
        self.count = 0
        self.closed = False

    def _channel(self, topic: str, name: str) -> int:
        """Return the channel id of topic (schema name ``pkg/msg/Type``), registered once."""
        if topic not in self._channels:
            if name not in self._schemas:
                self._schemas[name] = self._writer.register_schema(
                    name=name, encoding='ros2msg', data=full_text(name).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding='cdr', schema_id=self._schemas[name],
                metadata={'offered_qos_profiles': QOS_YAML})
        return self._channels[topic]

    def write(self, topic: str, msg: Any, log_time_ns: int) -> None:
        """Write the ROS message msg on topic; sequence numbers give the order of writing."""
        if not self.closed:
            from rclpy.serialization import serialize_message  # ROS messages only
            self.write_cdr(topic, schema_name(msg), serialize_message(msg), log_time_ns)

    def write_cdr(self, topic: str, schema: str, data: bytes, log_time_ns: int) -> None:
        """Write a message already in CDR (as it arrived) of type schema on topic."""
        if self.closed:
            return
        channel = self._channel(topic, schema)
        if self.first_ns is None:
            self.first_ns = log_time_ns
        self._sequence += 1
        self._pending.append((channel, log_time_ns, data, self._sequence))
        self.count += 1
        if self._last_flush is None:
            self._last_flush = log_time_ns
        elif log_time_ns - self._last_flush >= self._flush_ns:
            self.flush()
            self._last_flush = log_time_ns

    def _hand_over(self) -> None:
        """Hand the kept messages to the writer, in order."""
        add, pending = self._writer.add_message, self._pending
        self._pending = []
        for channel, ns, data, sequence in pending:
            add(channel, log_time=ns, data=data, publish_time=ns, sequence=sequence)

    def flush(self) -> None:
        """Write the kept messages out, as a chunk."""
        self._hand_over()
        self._writer.flush()

    def add_metadata(self, name: str, values: dict[str, str]) -> None:
        """Write another metadata record (values strings, as MCAP requires)."""
        if not self.closed:
            self._hand_over()  # the file as if each message had been handed over at once
            self._writer.add_metadata(name, values)

    @property
    def size(self) -> int:
        """Return the bytes written to the file so far (chunks are written as they fill)."""
        return self._stream.tell()

    def close(self) -> None:
        """Finish the file (summary, statistics, indexes); safe to call twice."""
        if self.closed:
            return
        self.closed = True
        try:
            self._hand_over()
            self._writer.finish()
        finally:
            self._stream.close()

    def __enter__(self) -> 'Recorder':
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
