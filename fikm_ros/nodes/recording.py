"""fikm_node's recording of a run: every input as it arrived and every output it made.

A failure to open or write the file stops the recording only: the node keeps the arm
controlled and says why in the log and in ``~/status``.
"""
from pathlib import Path
from typing import Any

from rclpy.serialization import serialize_message

from fikm_ros.errors import FikmError
from fikm_ros.msgs.roles import ROLES
from fikm_ros.record.recorder import Recorder, resolve_path, schema_name


class RunRecording:
    """The node's recorder, by role; ``recording`` says what it is doing, for ~/status."""

    def __init__(self, logger: Any, split_mb: float = 0.0, split_s: float = 0.0) -> None:
        """Start off; logger is the node's; split at split_mb [MB] or split_s [s] (0: never).

        Splits are numbered ``<name>_0000.mcap``, ``<name>_0001.mcap``, ...: they sort in
        order, and ``fikm bag info``, ``replay`` and ``compare`` read their folder as one run.
        """
        self.logger = logger
        self.split_bytes = int(split_mb * 1e6)
        self.split_ns = int(split_s * 1e9)
        self.splits = 0
        self._base: Path | None = None
        self._metadata: dict[str, str] = {}
        self.recorder: Recorder | None = None
        self.recording = 'off'
        self.names: dict[str, str] = {}

    @property
    def active(self) -> bool:
        """Whether a file is being written."""
        return self.recorder is not None

    def start(self, path: str, metadata: dict[str, str], names: dict[str, str]) -> None:
        """Open the recording at path (a file, or a folder for a dated one)."""
        self.names, self._metadata = names, metadata
        try:
            target = resolve_path(path)
            if self.split_bytes or self.split_ns:
                self._base = target
                target = self._split_path()
            self.recorder = Recorder(target, metadata)
        except FikmError as exc:
            self.failed(str(exc))
            return
        self.recording = f'recording to {target}'
        self.logger.info(self.recording)

    def _split_path(self) -> Path:
        """Return the path of the next split."""
        assert self._base is not None
        return self._base.with_name(f'{self._base.stem}_{self.splits:04d}{self._base.suffix}')

    def _split(self, ns: int) -> None:
        """Start the next file when this one is past its size or its duration."""
        rec = self.recorder
        if rec is None or rec.first_ns is None:
            return
        if not ((self.split_bytes and rec.size >= self.split_bytes) or
                (self.split_ns and ns - rec.first_ns >= self.split_ns)):
            return
        rec.close()
        self.splits += 1
        try:
            self.recorder = Recorder(self._split_path(), self._metadata)
        except FikmError as exc:
            self.failed(str(exc))
            return
        self.recording = f'recording to {self.recorder.path}'
        self.logger.info(self.recording)

    def failed(self, why: str) -> None:
        """Stop recording, keep controlling, and say why."""
        self.recording = f'failed: {why}'
        self.logger.error(f'recording {self.recording}; the arm is still controlled')
        if self.recorder is not None:
            try:
                self.recorder.close()
            except OSError:
                pass
        self.recorder = None

    def record(self, role: str, msg: Any, ns: int) -> None:
        """Write a ROS message of role at ns [ns] (nothing while off): a service call's."""
        if self.recorder is not None and ROLES[role].recorded:
            self.record_cdr(role, schema_name(msg), serialize_message(msg), ns)

    def record_cdr(self, role: str, schema: str, data: bytes, ns: int) -> None:
        """Write CDR data of type schema of role at ns [ns], under the role's resolved name."""
        if self.recorder is None or not ROLES[role].recorded:
            return
        if self._base is not None and role == 'joint_states':  # a split starts a cycle's inputs
            self._split(ns)
            if self.recorder is None:
                return
        try:
            self.recorder.write_cdr(self.names[role], schema, data, ns)
        except OSError as exc:
            self.failed(f'writing {self.recorder.path}: {exc.strerror or exc}')

    def close(self, log: Any) -> None:
        """Finish the file (safe to call twice); log is a logger that outlives rosout."""
        if self.recorder is None:
            return
        try:
            self.recorder.close()
            log.info(f'recorded {self.recorder.count} messages to {self.recorder.path}')
        except OSError as exc:
            log.error(f'finishing {self.recorder.path}: {exc}')
