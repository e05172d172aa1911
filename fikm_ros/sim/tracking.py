"""Tracking error of a live or recorded run, paired as the offline simulator pairs it.

The simulator's error of cycle k is desired point k against the end-effector where cycle
k's command puts it (Sec. IV-B). Live, the node publishes the target of cycle k on
``~/target`` and the measured end-effector on ``~/ee_pose`` (both stamped with the cycle
time); the arm has reached cycle k's command when cycle k+1 measures it. So the error of
cycle k is ``|target_k - ee_{k+1}|``.
"""
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from fikm_ros.kinematics.transforms import Array
from fikm_ros.sim.metrics import Metrics, compute_metrics


class Tracking(NamedTuple):
    """Per-cycle tracking of a run."""

    stamps: Array  # (K,) cycle stamps [ns] (int64)
    t: Array  # (K,) cycle times [s] from the first cycle with a target
    target: Array  # (K, 3) [m]
    actual: Array  # (K, 3) the end-effector one cycle later [m]
    error: Array  # (K,) [m]


#: How long a loop takes to catch up after the machine stopped [s] (:func:`excusing`): the
#: slowest arm of the live tests lags 0.15 s and answers 0.05 s late each way.
RECOVERY_S = 0.5


def pair_cycles(targets: dict[int, Array], ee: list[tuple[int, Array]],
                rows: tuple[int, ...] = (0, 1, 2)) -> Tracking:
    """Pair target_k with ee_{k+1} over consecutive cycles (stamps in integer ns).

    ``rows`` picks the position coordinates the task controls ((0, 1) for a planar arm).
    """
    ee = sorted(ee, key=lambda s: s[0])
    t, tgt, act = [], [], []
    for (stamp, _p), (_next_stamp, p_next) in zip(ee, ee[1:]):
        if stamp in targets:
            t.append(stamp)
            tgt.append(targets[stamp])
            act.append(p_next)
    if not t:
        empty = np.zeros((0, 3))
        return Tracking(np.zeros(0, dtype=np.int64), np.zeros(0), empty, empty, np.zeros(0))
    times = (np.array(t) - t[0]) * 1e-9
    target, actual = np.array(tgt), np.array(act)
    error = np.linalg.norm((target - actual)[:, list(rows)], axis=1)
    return Tracking(np.array(t, dtype=np.int64), times, target, actual, error)


def moved_cycles(tr: Tracking) -> NDArray[np.intp]:
    """Return the indices k whose target differs from cycle k+1's: where the target moved."""
    return np.nonzero(np.linalg.norm(np.diff(tr.target, axis=0), axis=1) > 1e-9)[0]


def excusing(tr: Tracking, windows: Sequence[tuple[float, float]],
             recovery_s: float = RECOVERY_S, period_s: float = 0.02) -> Tracking:
    """Return tr without the cycles the machine's stalls touched.

    ``windows``: (start, end) on the wall clock [s] (:class:`fikm_ros.bench.stalls.StallProbe`);
    a cycle stamped from one period [s] before a stall's start (its error is read at the next
    cycle) to recovery_s [s] after its end is left out: the processes on a CPU stopped, the
    target ran ahead meanwhile, and the loop catches up.
    """
    s = tr.stamps.astype(float) * 1e-9
    keep = np.ones(len(s), dtype=bool)
    for a, b in windows:
        keep &= (s < a - period_s) | (s > b + recovery_s)
    return Tracking(tr.stamps[keep], tr.t[keep], tr.target[keep], tr.actual[keep],
                    tr.error[keep])


def window_metrics(tr: Tracking, q: Array, start: float, duration: float,
                   settle: float = 0.4) -> Metrics:
    """Metrics over the motion [start, start + duration] plus settle, as Sec. IV defines them.

    ``q`` (K, n) are the commands of the same cycles (for joint speed peaks); times are
    those of ``tr.t``.
    """
    keep = (tr.t >= start - 1e-9) & (tr.t <= start + duration + settle + 1e-9)
    t = tr.t[keep] - start
    return compute_metrics(t, tr.error[keep], q[keep], duration)
