"""Helpers of the integration tests: streaming inputs at 50 Hz while the monitor listens."""
import os

from geometry_msgs.msg import PoseStamped, TwistStamped
import numpy as np
import pytest
from sensor_msgs.msg import Joy

from fikm_ros.bench.stalls import outside, rate_outside
from fikm_ros.msgs.convert import to_stamp
from fikm_ros.sim.tracking import RECOVERY_S, excusing

#: The pytest-xdist worker this process is (0 without xdist) and the run it belongs to.
WORKER = int(os.environ.get('PYTEST_XDIST_WORKER', 'gw0')[2:])
_RUN = os.getppid() if 'PYTEST_XDIST_WORKER' in os.environ else os.getpid()
#: This test run's private DDS domain (tests started by another run never hear it), one per
#: xdist worker: odd for worker 0, even for worker 1.
DOMAIN_ID = 1 + (_RUN % 49) * 2 + WORKER % 2
#: A second private domain of this worker, for a test that starts a run of its own.
SECOND_DOMAIN_ID = DOMAIN_ID + 99  # 100 to 198


def pose_msg(monitor, position, frame='base_link', quat=(0.0, 0.0, 0.0, 1.0)):
    """Return a PoseStamped stamped now."""
    msg = PoseStamped()
    msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in position)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = quat
    return msg


def twist_msg(monitor, linear):
    """Return a TwistStamped in the base frame, stamped now."""
    msg = TwistStamped()
    msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
    msg.header.frame_id = 'base_link'
    msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = (float(v) for v in linear)
    return msg


def joy_msg(monitor, axes, buttons):
    """Return a Joy stamped now."""
    msg = Joy(axes=[float(a) for a in axes], buttons=[int(b) for b in buttons])
    msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
    return msg


def stream(monitor, pub, make, seconds, rate=50.0):
    """Publish make() at rate for seconds while the monitor spins."""
    monitor.stream(pub, make, seconds, rate)


def ee_now(monitor):
    """Return the newest end-effector position (3,)."""
    return monitor.ee[-1][1].copy()


def all_commands_finite(monitor):
    """Return whether every joint command seen had finite positions and velocities."""
    return all(np.all(np.isfinite(c[3])) and np.all(np.isfinite(c[4]))
               for c in monitor.commands)


def too_little(what):
    """Skip the test: the machine's own stalls left too little of the run to judge.

    Not a failure of the code: a virtual machine whose host takes its CPUs back (about 100
    ms at a time, several times a second under a 2-core load) stops the run's processes on
    them; what is left cannot tell a slow node from a stopped machine. On an idle machine
    the probe sees none, and the test judges the whole run.
    """
    test = os.environ.get('PYTEST_CURRENT_TEST', '').split(' ')[0]  # -rs names the helper
    pytest.skip(f'{test}: the machine stalled: {what}')


def judged_rate(stamps, probe, period_s=0.02, least=0.5):
    """The rate [Hz] of stamps (K,) [s] where the machine did not stop (StallProbe probe).

    Skips, saying so, when the stalls leave less than ``least`` of the time to judge.
    """
    rate, covered, _ = rate_outside(stamps, probe.windows(), period_s)
    span = float(stamps[-1] - stamps[0])
    if covered < least * span:
        too_little(f'{len(probe.windows())} stalls, {span - covered:.2f} s of {span:.2f} s')
    return rate


def gaps_outside(stamps, probe, period_s=0.02):
    """Say where stamps (K,) [s] left gaps of over 1.5 periods that no stall of probe explains:
    each gap's length [ms] and its end, relative to the first stamp [s] (for a failure's line).
    """
    t = np.asarray(stamps, dtype=float)
    keep = outside(t, probe.windows(), period_s)
    gaps = np.diff(t)
    far = np.flatnonzero(keep & (gaps > 1.5 * period_s))
    said = ', '.join(f'{1e3 * gaps[k]:.0f} ms at {t[k + 1] - t[0]:.2f} s' for k in far[:6])
    return f'{len(far)} unexplained gaps' + (f' ({said})' if said else '')


def judged_speed(samples, probe, seconds=1.0, recovery_s=0.3, least=0.25):
    """The speed [m/s] of samples [(stamp ns, point (3,))] over their last seconds [s].

    Along their net direction, over the intervals the machine's stalls (StallProbe probe)
    and the recovery_s after each left alone; skips, saying so, when that is under ``least``.
    """
    t = np.array([s[0] for s in samples], dtype=float) * 1e-9
    p = np.array([s[1] for s in samples])
    last = t >= t[-1] - seconds
    t, p = t[last], p[last]
    keep = outside(t, probe.windows(), recovery_s)
    covered = float(np.sum(np.diff(t)[keep]))
    if covered < least * seconds:
        too_little(f'{covered:.2f} s of the last {seconds:g} s left to judge')
    net = p[-1] - p[0]
    direction = net / max(float(np.linalg.norm(net)), 1e-12)
    return float(np.sum((np.diff(p, axis=0) @ direction)[keep])) / covered


def judged_cycles(tracking, probe, least=0.25):
    """The machine's stalls of StallProbe probe, checked to leave ``least`` of tracking's cycles.

    Returns the stall windows, for LiveRun.metrics(excused=...) and series(excused=...);
    skips, saying so, when they leave too few.
    """
    windows = probe.windows()
    kept = len(excusing(tracking, windows).t)
    if kept < least * len(tracking.t):
        too_little(f'{len(windows)} stalls left {kept} of {len(tracking.t)} cycles to judge')
    return windows


def offline_alike(run, t, motion_end):
    """ē [m] of the offline Run over the cycles at times t [s] from the motion's start.

    The live cycles a stall left alone, each against the offline cycle at its time: an
    average over some of a path's cycles is compared with one over the same part of it.
    """
    error = np.linalg.norm(run.desired - run.actual, axis=1)
    dt = float(run.t[1] - run.t[0])
    during = t[t <= motion_end + 1e-9]
    k = np.clip(np.round(during / dt).astype(int), 0, len(error) - 1)
    return float(np.mean(error[k]))


def settled_after(t, error, motion_end, settle_s, stalls=(), tolerance=1e-3, least=5):
    """Whether every cycle judged from settle_s [s] after the motion on is within tolerance.

    The live form of converge_1mm <= settle_s, where stalls left some cycles out. ``stalls``:
    their (start, end) [s] on the times of t, one per CPU that saw it (so often twice). Each
    with the RECOVERY_S after it is a span the loop was stopped, then caught up: the deadline
    is settle_s of time outside every span from the motion's end (a span inside the settling
    moves it on by its length, once, however many CPUs saw it), and a cycle in a span is not
    judged. Returns whether, and the largest error then [m]; skips, saying so, when fewer than
    ``least`` cycles are left to judge.
    """
    spans: list[list[float]] = []
    for a, b in sorted(stalls):  # their union, each with its recovery
        if spans and a <= spans[-1][1]:
            spans[-1][1] = max(spans[-1][1], b + RECOVERY_S)
        else:
            spans.append([a, b + RECOVERY_S])
    at, left = motion_end, settle_s  # walk settle_s of unstalled time on from the motion's end
    for a, b in spans:
        if b <= at:
            continue
        if a >= at + left:
            break
        left -= max(0.0, a - at)
        at = b
    deadline = at + left
    after = (t >= deadline) & outside_spans(t, spans)
    if after.sum() < least:
        too_little(f'{int(after.sum())} cycles left from {deadline - motion_end:.2f} s after '
                   f'the motion ({len(spans)} stalls with their recovery)')
    return bool(np.all(error[after] < tolerance)), float(np.max(error[after]))


def outside_spans(t, spans):
    """Which of the times t (K,) [s] are in none of the spans [(start, end)] [s]."""
    t = np.asarray(t, dtype=float)
    keep = np.ones(len(t), dtype=bool)
    for a, b in spans:
        keep &= (t < a) | (t > b)
    return keep
