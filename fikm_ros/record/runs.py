"""A recorded run as arrays: tracking error, commands and timing, and its metrics."""
from collections.abc import Sequence
from dataclasses import dataclass
import json

import numpy as np

from fikm_ros.kinematics.transforms import Array
from fikm_ros.msgs.convert import stamp_ns
from fikm_ros.msgs.roles import default_topics
from fikm_ros.record.bag import Bag, BagError, decode
from fikm_ros.sim.metrics import Metrics, compute_metrics
from fikm_ros.sim.tracking import Tracking, excusing, moved_cycles, pair_cycles
from fikm_ros.teleop.params import coerce, default_parameters, load_chain


@dataclass
class RunSeries:
    """What a bag says about tracking and commanding."""

    tracking: Tracking
    command_stamps: Array  # (C,) [s] header stamps of joint_commands, from the first
    commands: Array  # (C, n)
    velocities: Array  # (C, n)
    motion: tuple[float, float]  # first and last time the target moved [s], tracking times
    command_ns: Array  # (C,) int64 header stamps of joint_commands [ns]
    motion_start_ns: int  # stamp of the cycle the target first moved [ns]
    metrics: Metrics


def topic(bag: Bag, role: str) -> str:
    """Return the topic of a role in bag (its metadata, or the default name)."""
    topics = json.loads(bag.run.get('topics', '{}'))
    return topics.get(role, default_topics().get(role, role))


def recorded_task(bag: Bag) -> str:
    """Return the run's task space: recorded, or (older bags) its robot's from its parameters."""
    task = bag.run.get('task', '')
    if not task:
        defaults = default_parameters('fikm_node')
        params = coerce({**defaults, **json.loads(bag.run.get('parameters', '{}'))}, defaults)
        task = load_chain(params).task
    return task


def _positions(bag: Bag, role: str) -> dict[int, Array]:
    """Return {stamp ns: position (3,)} of a PoseStamped topic."""
    out = {}
    for raw in bag.on(topic(bag, role)):
        msg = decode(raw)
        p = msg.pose.position
        out[stamp_ns(msg.header.stamp)] = np.array([p.x, p.y, p.z])
    return out


def series(bag: Bag, rows: tuple[int, ...] | None = None,
           excused: Sequence[tuple[float, float]] = ()) -> RunSeries:
    """Extract the run; raises BagError when the bag has no tracking in it.

    ``excused``: the machine's stalls during it (:func:`fikm_ros.sim.tracking.excusing`).
    """
    if rows is None:
        rows = (0, 1) if recorded_task(bag) == 'xy' else (0, 1, 2)
    targets = _positions(bag, 'target')
    ee = sorted(_positions(bag, 'ee_pose').items())
    tr = pair_cycles(targets, ee, rows)
    if len(tr.t) < 2:
        raise BagError(f'{bag.path}: no tracking cycles (topics {topic(bag, "target")} and '
                       f'{topic(bag, "ee_pose")} are needed)')
    cmds = [decode(r) for r in bag.on(topic(bag, 'joint_commands'))]
    if not cmds:
        raise BagError(f'{bag.path}: no joint commands on {topic(bag, "joint_commands")}')
    command_ns = [stamp_ns(c.header.stamp) for c in cmds]
    stamps = (np.array(command_ns, dtype=np.int64) - command_ns[0]).astype(float) * 1e-9
    commands = np.array([list(c.position) for c in cmds])
    velocities = np.array([list(c.velocity) or [0.0] * len(c.position) for c in cmds])
    moved = moved_cycles(tr)  # where the motion is, whatever the stalls
    start, end = (float(tr.t[moved[0]]), float(tr.t[moved[-1] + 1])) if moved.size else (
        0.0, 0.0)
    start_ns = int(tr.stamps[moved[0]]) if moved.size else int(tr.stamps[0])
    tr = excusing(tr, excused)
    by_stamp = dict(zip(command_ns, commands))
    q = np.array([by_stamp.get(int(s), commands[0]) for s in tr.stamps])
    keep = tr.t >= start
    metrics = compute_metrics(tr.t[keep] - start, tr.error[keep], q[keep], end - start)
    return RunSeries(tracking=tr, command_stamps=stamps, commands=commands,
                     velocities=velocities, motion=(start, end),
                     command_ns=np.array(command_ns, dtype=np.int64), motion_start_ns=start_ns,
                     metrics=metrics)


def timing(s: RunSeries) -> tuple[float, float]:
    """Return the command rate [Hz] and the period jitter p99 [ms] of the joint commands."""
    if len(s.command_stamps) < 3:
        return 0.0, 0.0
    period = np.diff(s.command_stamps)
    nominal = float(np.median(period))
    active = period[period < 1.5 * nominal]  # gaps while holding are not jitter
    rate = 1.0 / float(np.mean(active))
    jitter = float(np.percentile(np.abs(active - nominal), 99)) * 1e3
    return rate, jitter
