"""fikm_node's cycle clock (fikm_ros.nodes.ticker): fixed deadlines, skipped misses, a stop."""
import os
import threading
import time

import pytest

from fikm_ros.nodes import realtime
from fikm_ros.nodes.ticker import Ticker


def _run(period_s, tick, seconds, report=None):
    errors = []
    ticker = Ticker(period_s, tick, report or errors.append)
    ticker.start()
    time.sleep(seconds)
    ticker.stop()
    return ticker, errors


def test_ticks_in_a_thread_on_every_deadline_or_counts_it_missed():
    """Over 1 s at 100 Hz a real thread ticks on each deadline, or counts it as missed: ticks
    and misses add up to the deadlines that passed, however loaded the machine is (a thread
    starved beside both cores' work ticked 79 times; the rate itself is judged live, with
    the machine's stalls left out: test_live.py)."""
    stamps, errors = [], []
    ticker = Ticker(0.01, lambda: stamps.append(time.monotonic()), errors.append)
    started = time.monotonic()
    ticker.start()
    time.sleep(1.0)
    asked = int((time.monotonic() - started) / 0.01)  # deadlines passed when stop is asked
    ticker.stop()
    ended = int((time.monotonic() - started) / 0.01)  # and when the thread has ended
    assert ticker.ticks == len(stamps) and not errors
    assert stamps and stamps[0] >= started + 0.01, 'the first tick came before its deadline'
    assert asked - 2 <= ticker.ticks + ticker.missed <= ended, \
        (ticker.ticks, ticker.missed, asked, ended)


class FakeClock:
    """A monotonic clock that moves only when slept on or worked on."""

    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now

    def sleep(self, seconds):
        self.now += seconds


def test_a_slow_tick_skips_the_deadlines_it_overran_and_counts_them():
    """A tick of 35 ms at 100 Hz: the next runs at once, late; then the ticks are back on
    their grid of deadlines, the 2 deadlines passed meanwhile skipped, not made up."""
    clock, stamps = FakeClock(), []

    def tick():
        stamps.append(clock.now)
        if len(stamps) == 5:
            clock.sleep(0.035)  # the tick's own work
        if len(stamps) == 9:
            ticker.stop()
    ticker = Ticker(0.01, tick, print, clock, clock.sleep)
    ticker.run()
    ms = [round((t - 100.0) * 1e3, 6) for t in stamps]
    assert ms == [10, 20, 30, 40, 50, 85, 90, 100, 110], ms
    assert ticker.missed_in_a_row == 2 and ticker.missed == 2, (ticker.missed,
                                                                ticker.missed_in_a_row)


def test_ticks_stay_on_their_deadlines_whatever_each_tick_takes():
    """Ticks of 3 ms at 100 Hz come every 10 ms, not every 13 (no drift: absolute deadlines)."""
    clock, stamps = FakeClock(), []

    def tick():
        stamps.append(clock.now)
        clock.sleep(0.003)
        if len(stamps) == 50:
            ticker.stop()
    ticker = Ticker(0.01, tick, print, clock, clock.sleep)
    ticker.run()
    assert abs(stamps[-1] - stamps[0] - 0.49) < 1e-9, stamps[-1] - stamps[0]
    assert ticker.missed == 0


def test_an_exception_is_reported_and_the_ticks_go_on():
    """A tick that raises is reported; the next deadlines are kept."""
    calls = []

    def tick():
        calls.append(1)
        raise RuntimeError('boom')
    reports = []
    _run(0.01, tick, 0.2, reports.append)
    assert len(calls) >= 15 and len(reports) == len(calls)
    assert str(reports[0]) == 'boom'


def test_stop_waits_for_the_tick_under_way():
    """stop() returns after a tick in progress ends, and no tick starts after it."""
    inside = threading.Event()
    ended = []

    def tick():
        inside.set()
        time.sleep(0.05)
        ended.append(time.monotonic())
    ticker = Ticker(0.001, tick, print)
    ticker.start()
    assert inside.wait(2.0)
    ticker.stop()
    stopped = time.monotonic()
    n = len(ended)
    time.sleep(0.05)
    assert ended and ended[-1] <= stopped and len(ended) == n


def test_a_period_that_is_not_positive_is_refused():
    with pytest.raises(ValueError, match='period 0 must be > 0'):
        Ticker(0, lambda: None, print)


def test_the_longest_run_of_misses_is_per_period():
    """take_period: the misses since start, and the longest run since the last call."""
    clock = FakeClock()
    ticker = Ticker(0.01, lambda: None, print, clock, clock.sleep)
    ticker.missed, ticker.period_in_a_row = 5, 3
    assert ticker.take_period() == (5, 3)
    assert ticker.take_period() == (5, 0)


def _in_a_thread(body):
    """Run body(native_id) in a new thread (so this process's own scheduling is untouched)."""
    out = []
    thread = threading.Thread(target=lambda: out.append(body(threading.get_native_id())))
    thread.start()
    thread.join()
    return out[0]


def test_thread_priority_puts_the_thread_under_sched_fifo_or_says_why():
    """As root (CI) the thread runs SCHED_FIFO at the priority; without the right, the reason."""
    def body(tid):
        why = realtime.run_fifo(tid, 20)
        return why, os.sched_getscheduler(tid), os.sched_getparam(tid).sched_priority
    why, policy, priority = _in_a_thread(body)
    if os.geteuid() == 0:
        assert (why, policy, priority) == ('', os.SCHED_FIFO, 20)
    else:
        assert 'CAP_SYS_NICE' in why and policy == os.SCHED_OTHER, (why, policy)


def test_thread_priority_0_leaves_normal_scheduling_and_a_bad_one_is_named():
    assert _in_a_thread(lambda tid: (realtime.run_fifo(tid, 0), os.sched_getscheduler(tid))) \
        == ('', os.SCHED_OTHER)
    why = _in_a_thread(lambda tid: realtime.run_fifo(tid, 100))  # FIFO's range is 1-99
    assert 'Invalid argument' in why or 'Operation not permitted' in why, why


def test_normal_scheduling_lowers_the_thread_for_the_body_and_gives_its_policy_back():
    """Building a robot under SCHED_FIFO held a loop of the same priority 110 ms: inside the
    body the thread is normally scheduled; after it, even after an error, FIFO again."""
    def body(tid):
        why = realtime.run_fifo(tid, 20)
        seen = []
        with pytest.raises(RuntimeError):
            with realtime.normal_scheduling():
                seen.append(os.sched_getscheduler(tid))
                raise RuntimeError('a broken URDF')
        seen.append((os.sched_getscheduler(tid), os.sched_getparam(tid).sched_priority))
        return why, seen
    why, seen = _in_a_thread(body)
    if os.geteuid() == 0:
        assert why == '' and seen == [os.SCHED_OTHER, (os.SCHED_FIFO, 20)], seen
    else:  # nothing to lower: the body runs as it is
        assert seen == [os.SCHED_OTHER, (os.SCHED_OTHER, 0)], (why, seen)


def test_fifo_raises_the_thread_for_the_body_and_gives_its_policy_back():
    """The monitor streams an operator's inputs under SCHED_FIFO (as root), normal after, even
    after an error; a thread already under FIFO keeps its priority."""
    def body(tid):
        seen = []
        with pytest.raises(RuntimeError):
            with realtime.fifo(30):
                seen.append((os.sched_getscheduler(tid), os.sched_getparam(tid).sched_priority))
                raise RuntimeError('a bad message')
        seen.append(os.sched_getscheduler(tid))
        realtime.run_fifo(tid, 20)
        with realtime.fifo(30):
            seen.append(os.sched_getparam(tid).sched_priority)
        return seen
    seen = _in_a_thread(body)
    if os.geteuid() == 0:
        assert seen == [(os.SCHED_FIFO, 30), os.SCHED_OTHER, 20], seen
    else:
        assert seen == [(os.SCHED_OTHER, 0), os.SCHED_OTHER, 0], seen

