"""How long the machine itself stops: a thread that sleeps 1 ms, again and again, and times it.

``python -m fikm_ros.bench.stalls [--seconds 10] [--priority 50]`` prints the distribution of
the time between its wake-ups [ms] and the stalls over 5 ms. A stall that a thread under
``SCHED_FIFO`` (``--priority``, fikm_node's ``thread_priority``) also sees is not another
process taking the core: the whole machine stopped (on a virtual machine, the host took its
CPUs back: the steal time of ``/proc/stat``), and no scheduling inside can prevent it.

``--record FILE`` instead writes each stall as it happens, one thread pinned to each CPU
waking every quarter of ``--over-ms``, until stopped: :class:`StallProbe` runs it beside a
live test, so that what the machine took is not held against the node
(:func:`rate_outside`, :func:`fikm_ros.sim.tracking.excusing`).
"""
import argparse
from collections.abc import Sequence
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, TextIO

import numpy as np

from fikm_ros.nodes.realtime import run_fifo

STALL_S = 0.005  #: a wake-up this much after the last one is a stall [s]


def steal_s() -> float:
    """Return the steal time of all CPUs since boot [s] (Linux's /proc/stat; 0 elsewhere)."""
    try:
        with open('/proc/stat') as stat:
            fields = stat.readline().split()
        return int(fields[8]) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return 0.0


def wake_gaps(seconds: float, sleep_s: float = 0.001) -> list[float]:
    """Sleep sleep_s [s] in a loop for seconds [s]; return the time between wake-ups [s]."""
    gaps, last = [], time.monotonic()
    end = last + seconds
    while last < end:
        time.sleep(sleep_s)
        now = time.monotonic()
        gaps.append(now - last)
        last = now
    return gaps


def _watch(cpu: int, priority: int, over_s: float, out: TextIO, lock: Any,
           stop: threading.Event) -> None:
    """On cpu, under priority: write ``cpu start end`` (wall clock [s]) for each gap > over_s."""
    tid = threading.get_native_id()
    try:
        os.sched_setaffinity(tid, {cpu})
    except (OSError, AttributeError):
        pass  # not Linux: wherever the thread runs
    run_fifo(tid, priority)
    last = time.monotonic()
    while not stop.is_set():
        time.sleep(over_s / 4)  # light beside the nodes it watches, fine enough for over_s
        now = time.monotonic()
        if now - last > over_s:
            end = time.time()
            with lock:
                out.write(f'{cpu} {end - (now - last):.6f} {end:.6f}\n')
                out.flush()
        last = now


def record(path: str, seconds: float, priority: int, over_s: float = STALL_S) -> None:
    """Write each stall over over_s [s] that a CPU sees to path (line 1: ``ready``) until SIGTERM.

    ``seconds`` > 0 also ends it.
    """
    run_fifo(threading.get_native_id(), priority)  # the threads need the GIL from this one
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else [0]
    lock = threading.Lock()
    with open(path, 'w') as out:
        threads = [threading.Thread(target=_watch, args=(c, priority, over_s, out, lock, stop),
                                    daemon=True) for c in cpus]
        with lock:  # 'ready' first: a thread's first wake-up, late on a loaded machine, waits
            for t in threads:
                t.start()
            out.write('ready\n')
            out.flush()
        stop.wait(seconds if seconds > 0 else None)
        stop.set()
        for t in threads:
            t.join()


class StallProbe:
    """``--record`` as a process beside a run; a context manager.

    :meth:`windows` gives the stalls seen so far, those of at least ``over_s`` [s] (a cycle of
    a 50 Hz loop: a shorter one costs it no tick). Under ``SCHED_FIFO`` (priority 99 where
    Linux allows it) a stall is the machine's own; without it, also another process's.
    """

    def __init__(self, priority: int = 99, over_s: float = 0.02) -> None:
        self.priority, self.over_s = priority, over_s
        self._final: list[tuple[float, float]] | None = None

    def __enter__(self) -> 'StallProbe':
        """Start the probe and wait until its threads watch."""
        fd, name = tempfile.mkstemp(prefix='fikm_stalls_', suffix='.txt')
        os.close(fd)
        self.path = Path(name)
        self.proc = subprocess.Popen([sys.executable, '-m', 'fikm_ros.bench.stalls', '--record',
                                      name, '--seconds', '0', '--priority', str(self.priority),
                                      '--over-ms', str(1e3 * self.over_s)])
        begun = time.monotonic()
        while not self.path.read_text().startswith('ready'):
            if self.proc.poll() is not None or time.monotonic() > begun + 120.0:
                self.proc.kill()
                took = time.monotonic() - begun
                raise RuntimeError(f'the stall probe did not start in {took:.0f} s '
                                   f'(exit {self.proc.poll()})')
            time.sleep(0.05)
        return self

    def windows(self) -> list[tuple[float, float]]:
        """Return the stalls seen so far: (start, end) on the wall clock [s], in order."""
        if self._final is not None:
            return self._final
        rows = [line.split() for line in self.path.read_text().splitlines()[1:]]
        return sorted((float(r[1]), float(r[2])) for r in rows if len(r) == 3)

    def __exit__(self, *exc: object) -> None:
        """Stop the probe and remove its file; :meth:`windows` keeps what it saw."""
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(10.0)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self._final = self.windows()
        self.path.unlink(missing_ok=True)


def outside(stamps: Sequence[float], windows: Sequence[tuple[float, float]],
            pad_s: float = 0.0) -> np.ndarray:
    """Return which intervals (K-1,) between stamps (K,) [s] miss every window [s].

    A window counts from its start to its end plus pad_s.
    """
    t = np.asarray(stamps, dtype=float)
    keep = np.ones(max(len(t) - 1, 0), dtype=bool)
    for a, b in windows:
        keep &= (t[1:] <= a) | (t[:-1] >= b + pad_s)
    return keep


def points_outside(stamps: Sequence[float], windows: Sequence[tuple[float, float]],
                   pad_s: float = 0.0) -> np.ndarray:
    """Return which stamps (K,) [s] lie in no window [s] (from its start to its end plus pad_s).

    A figure a loop averages over its last pad_s is the machine's at such a stamp.
    """
    t = np.asarray(stamps, dtype=float)
    keep = np.ones(len(t), dtype=bool)
    for a, b in windows:
        keep &= (t < a) | (t > b + pad_s)
    return keep


def stalled_in(windows: Sequence[tuple[float, float]], start: float, end: float) -> float:
    """Return how long the windows [s] cover of the span from start to end [s].

    Windows that overlap count the time they share twice.
    """
    return sum(max(0.0, min(b, end) - max(a, start)) for a, b in windows)


def rate_outside(stamps: Sequence[float], windows: Sequence[tuple[float, float]],
                 period_s: float) -> tuple[float, float, int]:
    """Return the rate [Hz] of stamps (K,) [s] over the intervals no stall touched.

    Also the time those intervals cover [s] and how many there are. A stall's window runs one
    period on: the tick it delayed is followed by one on time, a short interval.
    """
    keep = outside(stamps, windows, period_s)
    periods = np.diff(np.asarray(stamps, dtype=float))[keep]
    covered = float(np.sum(periods))
    return (len(periods) / covered if covered > 0 else 0.0), covered, int(len(periods))


def main(argv: list[str] | None = None) -> int:
    """Measure and print the wake-up gaps and the stalls (or record them, ``--record``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=10.0,
                    help='how long to measure [s] (with --record, 0: until SIGTERM)')
    ap.add_argument('--priority', type=int, default=0,
                    help='SCHED_FIFO priority of the measuring thread (0: normal scheduling)')
    ap.add_argument('--record', metavar='FILE',
                    help='write each stall to FILE as it happens, a thread on each CPU')
    ap.add_argument('--over-ms', type=float, default=1e3 * STALL_S,
                    help='a wake-up this much after the last one is a stall [ms]')
    args = ap.parse_args(argv)
    if args.record:
        record(args.record, args.seconds, args.priority, 1e-3 * args.over_ms)
        return 0
    why = run_fifo(threading.get_native_id(), args.priority)
    if why:
        print(f'priority {args.priority}: normal scheduling instead: {why}')
    steal = steal_s()
    gaps = sorted(wake_gaps(args.seconds))
    steal = steal_s() - steal
    n = len(gaps)
    ms = [1e3 * gaps[min(n - 1, int(q * n))] for q in (0.5, 0.99, 0.999)] + [1e3 * gaps[-1]]
    stalls = [g for g in gaps if g > STALL_S]
    print(f'{n} wake-ups in {args.seconds:g} s, priority {args.priority}: p50 {ms[0]:.2f} '
          f'p99 {ms[1]:.2f} p99.9 {ms[2]:.2f} max {ms[3]:.2f} ms; {len(stalls)} stalls over '
          f'{1e3 * STALL_S:g} ms, {sum(stalls):.2f} s in all; steal time {steal:.2f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
