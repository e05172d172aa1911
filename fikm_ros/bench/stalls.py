"""How long the machine itself stops: a thread that sleeps 1 ms, again and again, and times it.

``python -m fikm_ros.bench.stalls [--seconds 10] [--priority 50]`` prints the distribution of
the time between its wake-ups [ms] and the stalls over 5 ms. A stall that a thread under
``SCHED_FIFO`` (``--priority``, fikm_node's ``thread_priority``) also sees is not another
process taking the core: the whole machine stopped (on a virtual machine, the host took its
CPUs back: the steal time of ``/proc/stat``), and no scheduling inside can prevent it.
"""
import argparse
import os
import threading
import time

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


def main(argv: list[str] | None = None) -> int:
    """Measure and print the wake-up gaps and the stalls."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=10.0, help='how long to measure [s]')
    ap.add_argument('--priority', type=int, default=0,
                    help='SCHED_FIFO priority of the measuring thread (0: normal scheduling)')
    args = ap.parse_args(argv)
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
