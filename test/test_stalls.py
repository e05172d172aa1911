"""The machine-stall probe (fikm_ros.bench.stalls): its gaps cover the time, its output."""
import os
import signal
import time

from live_helpers import settled_after
import numpy as np
import pytest

from fikm_ros.bench import stalls
from fikm_ros.sim.tracking import RECOVERY_S, Tracking, excusing


def test_wake_gaps_cover_the_time_in_steps_of_about_the_sleep():
    """The gaps add up to the time measured, the last one past it; none under the sleep.
    (How many there are is the machine's: a loaded one wakes a thread late.)"""
    gaps = stalls.wake_gaps(0.3)
    assert 0.3 <= sum(gaps) < 0.3 + gaps[-1] + 1e-9, (sum(gaps), gaps[-1])
    assert min(gaps) >= 0.001 and len(gaps) <= 300, (min(gaps), len(gaps))


def test_main_prints_the_distribution_stalls_and_steal(capsys):
    assert stalls.main(['--seconds', '0.2']) == 0
    out = capsys.readouterr().out
    assert 'wake-ups in 0.2 s, priority 0: p50' in out and 'stalls over 5 ms' in out, out
    assert stalls.steal_s() >= 0.0


def test_a_probe_stopped_for_200_ms_records_that_stall():
    """SIGSTOP on the probe's process stops its threads as a host stops a virtual machine."""
    with stalls.StallProbe(priority=0) as probe:
        time.sleep(0.3)
        stopped = time.time()
        os.kill(probe.proc.pid, signal.SIGSTOP)
        time.sleep(0.2)
        os.kill(probe.proc.pid, signal.SIGCONT)
        time.sleep(0.2)
        windows = probe.windows()
    seen = [(a, b) for a, b in windows if abs(a - stopped) < 0.05 and 0.15 < b - a < 0.35]
    assert seen, (stopped, windows)
    assert probe.proc.returncode == 0, probe.proc.returncode


def test_points_outside_and_stalled_in_measure_the_windows():
    """A stamp inside a window, or within pad_s after its end, is not outside it; the time
    the windows cover of a span is their overlap with it."""
    windows = [(1.0, 1.1), (2.0, 2.5)]
    keep = stalls.points_outside([0.9, 1.05, 1.3, 1.7, 2.2, 3.1], windows, 0.5)
    assert keep.tolist() == [True, False, False, True, False, True]
    assert stalls.stalled_in(windows, 1.05, 2.1) == pytest.approx(0.15)
    assert stalls.stalled_in(windows, 3.0, 4.0) == 0.0


def test_rate_outside_leaves_out_the_ticks_a_stall_took():
    """50 Hz with 100 ms lost: 50 Hz where the machine ran, lower over the whole."""
    t = np.concatenate([np.arange(0, 1.0, 0.02), np.arange(1.1, 2.0, 0.02)])
    whole = (len(t) - 1) / (t[-1] - t[0])
    rate, covered, n = stalls.rate_outside(t, [(1.0 - 0.001, 1.1 - 0.001)], 0.02)
    assert whole < 48.0 and abs(rate - 50.0) < 1e-6, (whole, rate)
    assert n == len(t) - 3 and abs(covered - (t[-1] - t[0] - 0.14)) < 1e-9, (n, covered)
    assert stalls.rate_outside(t, [], 0.02)[0] == whole


def test_excusing_leaves_out_the_cycles_from_before_a_stall_to_its_recovery():
    stamps = (np.arange(100) * 20_000_000 + 1_000_000_000_000_000_000).astype(np.int64)
    s0 = stamps[0] * 1e-9
    tr = Tracking(stamps, np.arange(100) * 0.02, np.zeros((100, 3)), np.zeros((100, 3)),
                  np.arange(100, dtype=float))
    out = excusing(tr, [(s0 + 0.505, s0 + 0.605)], recovery_s=0.2)
    gone = sorted(set(range(100)) - set(out.error.astype(int)))
    assert gone == list(range(25, 41)), gone  # 0.485 s (a period before) to 0.805 s
    assert excusing(tr, []).t.size == 100


def test_ready_is_the_first_line_when_stalls_come_at_once(tmp_path):
    """The record's first line is 'ready' even when its threads see a stall at once (a
    loaded machine wakes them late): StallProbe waits for that line, and found a stall
    there instead, 120 s in a fresh clone's make test."""
    path = tmp_path / 'stalls.txt'
    stalls.record(str(path), 0.05, 0, over_s=1e-7)  # every wake-up a stall
    lines = path.read_text().splitlines()
    assert lines[0] == 'ready' and len(lines) > 2, lines[:3]
    assert all(len(line.split()) == 3 for line in lines[1:]), lines[:3]


def test_settling_counts_a_stall_seen_by_both_cpus_once():
    """live_helpers.settled_after: the deadline moves on by a stall inside the settling and its
    recovery once, though both CPUs' threads saw it; a later stall only leaves its own cycles
    (and recovery's) out; an error over 1 mm outside them fails."""
    t = np.arange(0.0, 9.0, 0.02)  # the motion ends at 5 s; 4 s of hold
    error = np.where(t < 5.0 + 1.5 + 0.1 + RECOVERY_S, 0.01, 0.0)  # settled only after
    stall = (5.5, 5.6)
    late = [(7.0, 7.1), (7.0, 7.1), (7.9, 8.0), (7.9, 8.0)]  # each seen by both CPUs
    error[(t > 7.0) & (t < 7.1 + RECOVERY_S)] = 0.02  # the loop caught up after a stall
    ok, worst = settled_after(t, error, 5.0, 1.5, [stall, stall, *late])
    assert ok and worst == 0.0, worst
    ok, worst = settled_after(t, error, 5.0, 1.5, [stall])  # the later stalls not excused
    assert not ok and worst == 0.02
    error[t > 8.6] = 0.002
    assert not settled_after(t, error, 5.0, 1.5, [stall, stall, *late])[0]
