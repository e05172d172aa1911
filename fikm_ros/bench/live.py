"""The live loop over DDS: achieved rate, timer jitter, target-to-command latency, CPU."""
import math
import os
from pathlib import Path
import shutil
import tempfile
import time
from typing import Any, Callable

import numpy as np

from fikm_ros.kinematics.transforms import Array


def cpu_seconds(pid: int) -> float:
    """Return the user + system CPU time of a process [s]."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def circling_target(monitor: Any, start: Array, radius: float,
                    sent: list[int] | None = None) -> Callable[[], Any]:
    """Return a maker of target_pose messages on a circle of radius [m] from start (3,).

    The target goes round at 1 rad/s, each message stamped now; each stamp is also appended
    to sent.
    """
    from fikm_ros.msgs.convert import pose_stamped
    t0 = time.monotonic()

    def target() -> Any:
        phase = time.monotonic() - t0
        p = start + radius * np.array([math.sin(phase), 1 - math.cos(phase), 0.0])
        ns = int(monitor.get_clock().now().nanoseconds)
        if sent is not None:
            sent.append(ns)
        return pose_stamped((p, np.eye(3)), 'base_link', ns)
    return target


def bench_live(rate_hz: float, seconds: float, domain_id: int,
               listen: bool = True, record: bool = False) -> dict[str, Any]:
    """Run fikm_node at rate_hz with the simulated arm, a moving target_pose at 50 Hz.

    fikm_node runs with its default parameters (no recording; with record, recording the
    run to a file of a new folder, removed after). The deadlines missed (counted
    by its cycle clock, fikm_ros.nodes.ticker) and the cycle's p99 (the worst period's, the
    whole cycle, publishing included) are fikm_node's own, from ``/diagnostics``. Its cycle
    times are the
    stamps of the joint_commands it publishes (each is stamped with its cycle's time); the
    latency is from a target's publication (its stamp) to the next command's stamp. The
    monitor listens to joint_commands only, so as to load the machine as little as it can;
    without listen not even to them (1 kHz in Python would take most of a core): the rate is
    then fikm_node's own too, and there is no jitter or latency. ``steal_s`` is the time the
    host took this virtual machine's CPUs meanwhile (:func:`fikm_ros.bench.stalls.steal_s`):
    no process inside can keep a deadline through it.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped

    from fikm_ros.bench.stalls import steal_s
    from fikm_ros.live.session import LiveRun
    from fikm_ros.sim.simulate import prepare
    prep = prepare('arm7_line_10s')
    start = prep.scenario.points[0]
    sent: list[int] = []
    diagnostics: list[dict[str, str]] = []
    folder = tempfile.mkdtemp(prefix='fikm_bench_record_') if record else None
    params: dict[str, Any] = {'rate_hz': rate_hz}
    if folder is not None:
        params['record_path'] = str(Path(folder) / 'run.mcap')
    with LiveRun(prep, domain_id, params) as run:
        run.wait_ready()
        m = run.monitor
        m.only_commands()
        if not listen:  # the node's own report only: a monitor taking every command is a load
            m.destroy_subscription(m.command_subscription)

        def on_diagnostics(msg: Any) -> None:
            diagnostics.append({kv.key: kv.value for kv in msg.status[0].values})
        m.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
        pub = m.publisher(PoseStamped, 'target_pose')
        pid = run.procs.procs['fikm_node'].pid
        target = circling_target(m, start, 0.05, sent)

        m.stream(pub, target, 1.0)
        sent.clear()
        m.commands.clear()
        cpu0, wall0, steal0 = cpu_seconds(pid), time.monotonic(), steal_s()
        m.stream(pub, target, seconds)
        cpu = (cpu_seconds(pid) - cpu0) / (time.monotonic() - wall0)
        steal = steal_s() - steal0
        m.spin_for(0.1)
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)
    # fikm_node's own report of the timed periods (the first began before them).
    report = diagnostics[2:] if len(diagnostics) > 2 else diagnostics
    cycle_p99 = [float(d['cycle_time_p99_us']) for d in report if d.get('cycle_time_p99_us')]
    rates = [float(d['rate_hz']) for d in report if d.get('rate_hz')]
    out: dict[str, Any] = {
        'rate_hz': rate_hz, 'cpu_pct_of_core': cpu * 100, 'seconds': seconds, 'recorded': record,
        'listened': listen, 'steal_s': steal,
        'cycle_p99_us': max(cycle_p99) if cycle_p99 else math.nan,
        'reported_hz': float(np.mean(rates)) if rates else math.nan,
        'missed_deadlines': int(report[-1]['missed_deadlines']) - int(
            diagnostics[0]['missed_deadlines']) if report else -1,
        'missed_in_a_row': max(int(d['missed_in_a_row']) for d in report) if report else -1}
    if not listen:
        achieved = out['reported_hz']
        return {**out, 'achieved_hz': achieved,
                'rate_error_pct': float((achieved - rate_hz) / rate_hz * 100),
                'cycles': int(round(achieved * seconds))}
    cycles = np.array(sorted(c[1] for c in m.commands), dtype=np.int64)
    poses = np.array(sent, dtype=np.int64)
    period = np.diff(cycles) * 1e-9
    jitter = np.abs(period - 1.0 / rate_hz) * 1e3
    nxt = np.searchsorted(cycles, poses, side='right')
    ok = nxt < len(cycles)
    latency = (cycles[nxt[ok]] - poses[ok]) * 1e-6
    achieved = float(1.0 / np.mean(period))
    return {**out, 'achieved_hz': achieved,
            'rate_error_pct': float((achieved - rate_hz) / rate_hz * 100),
            'jitter_p50_ms': float(np.percentile(jitter, 50)),
            'jitter_p99_ms': float(np.percentile(jitter, 99)),
            'jitter_max_ms': float(jitter.max()),
            'latency_p50_ms': float(np.percentile(latency, 50)),
            'latency_p99_ms': float(np.percentile(latency, 99)),
            'cycles': int(len(cycles))}
