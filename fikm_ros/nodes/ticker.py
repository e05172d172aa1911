"""fikm_node's cycle clock: a thread that calls the cycle on fixed deadlines, not the executor.

rclpy's executor costs about as much per wake as the whole control cycle: it builds a new
wait set of every timer, service and guard condition of the node, in Python, each time. At
50 Hz that was half of fikm_node's CPU, and at 1 kHz it would be most of a core. The cycle
needs no executor: its inputs are taken by the cycle itself
(:class:`fikm_ros.nodes.events.PolledInputs`) and publishing is a plain call. So, on the
system clock, the cycle runs in this thread, on absolute deadlines of the monotonic clock
(no drift), and the executor only wakes for what is rare: services, parameters, the robot
description, diagnostics. Under ``use_sim_time`` the node keeps an rclpy timer, which
follows ``/clock``.

A cycle that starts late runs at once; deadlines passed by more than a period are not made
up with a burst of cycles but skipped (as an rcl timer does), and counted.
"""
from collections.abc import Callable
import ctypes
import threading
import time
from typing import Any

PR_SET_TIMERSLACK = 29  #: prctl(2): this thread's timer slack [ns]
TIMER_SLACK_NS = 1000  #: Linux's default is 50 µs: a twentieth of a 1 kHz cycle


def _tighten_timer_slack() -> None:
    """Make this thread's sleeps end within about 1 µs of their deadline (Linux only)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_TIMERSLACK, TIMER_SLACK_NS, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the default slack
        pass


class Ticker:
    """Call ``tick()`` every period [s] in a thread of its own, until :meth:`stop`.

    Attributes:
        ticks: Calls made.
        missed: Deadlines skipped because a call (or the machine) ran past them.
        missed_in_a_row: The longest run of consecutive skipped deadlines.
        period_in_a_row: The same since the last :meth:`take_period`.

    """

    def __init__(self, period_s: float, tick: Callable[[], None],
                 report: Callable[[BaseException], Any],
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], Any] = time.sleep) -> None:
        """Prepare to call tick every period_s; an exception out of tick goes to report.

        clock [s] and sleep: the monotonic clock's (another pair for a test).
        """
        if not period_s > 0:
            raise ValueError(f'period {period_s} must be > 0')
        self.period_s = period_s
        self._tick, self._report = tick, report
        self._clock, self._sleep = clock, sleep
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self.run, name='fikm_cycle', daemon=True)
        self.ticks = self.missed = self.missed_in_a_row = self.period_in_a_row = 0

    def start(self) -> None:
        """Start calling: the first call is one period from now."""
        self._thread.start()

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop calling and wait for a call under way to end (safe to call twice)."""
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout_s)

    def take_period(self) -> tuple[int, int]:
        """Return the deadlines missed since start, and the longest run in a row since.

        Since the last call, that is: each call starts a new period.
        """
        longest, self.period_in_a_row = self.period_in_a_row, 0
        return self.missed, longest

    def run(self) -> None:
        """Call tick on the deadlines until :meth:`stop` (the thread's body)."""
        _tighten_timer_slack()
        period, clock = self.period_s, self._clock
        deadline = clock() + period
        while not self._stop.is_set():
            wait = deadline - clock()
            if wait > 0:
                self._sleep(wait)
                if self._stop.is_set():
                    break
            try:
                self._tick()
            except Exception as exc:  # noqa: BLE001 - the clock must outlive any tick
                self._report(exc)
            self.ticks += 1
            deadline += period
            late = clock() - deadline
            if late >= period:  # a whole period behind: skip to the last deadline passed
                skipped = int(late // period)
                self.missed += skipped
                self.missed_in_a_row = max(self.missed_in_a_row, skipped)
                self.period_in_a_row = max(self.period_in_a_row, skipped)
                deadline += skipped * period
