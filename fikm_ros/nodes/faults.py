"""Faults in fikm_node's cycle: logged with their traceback, once per kind per minute."""
import time
import traceback
from typing import Any

PERIOD_S = 60.0  #: a kind of fault is logged again after this [s]


class FaultLog:
    """Logs exceptions of the cycle to the node's log without flooding it."""

    def __init__(self, logger: Any) -> None:
        """Log through logger (the node's)."""
        self.logger = logger
        self._last: dict[tuple[str, str], float] = {}
        self.count = 0

    def report(self, exc: BaseException) -> None:
        """Log exc with its traceback, unless one of its kind was logged within PERIOD_S."""
        self.count += 1
        frames = traceback.extract_tb(exc.__traceback__)
        where = f'{frames[-1].filename}:{frames[-1].lineno}' if frames else ''
        kind = (type(exc).__name__, where)
        now = time.monotonic()
        if now - self._last.get(kind, -PERIOD_S) < PERIOD_S:
            return
        self._last[kind] = now
        text = ''.join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        self.logger.error(f'the cycle failed ({self.count} so far); holding the arm, no '
                          f'command until a cycle works again:\n{text}')
