"""One live run: sim_arm_node, fikm_node and target_player as processes, watched by a Monitor.

Used by ``fikm demo`` and the integration tests. Imports rclpy.
"""
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rclpy

from fikm_ros.errors import FikmError
from fikm_ros.kinematics.fk import Kinematics, task_rows
from fikm_ros.live.monitor import Monitor
from fikm_ros.live.processes import Processes, join_domain
from fikm_ros.sim.metrics import Metrics
from fikm_ros.sim.simulate import IDEAL, ArmModel, Prepared
from fikm_ros.sim.tracking import Tracking, excusing, moved_cycles, window_metrics

LEAD_IN_S = 1.0
HOLD_S = 0.8


@contextmanager
def watching(domain_id: int) -> Iterator[tuple[Monitor, Processes]]:
    """Yield a Monitor in this process and Processes to start, on a private domain.

    rclpy is started for it and shut down after, and every process started is stopped.
    """
    env = join_domain(domain_id)
    rclpy.init()
    monitor = Monitor()
    try:
        with Processes(env) as procs:
            yield monitor, procs
    finally:
        monitor.destroy_node()
        rclpy.try_shutdown()


def ros_args(params: dict[str, object]) -> list[str]:
    """Return ``--ros-args -p k:=v ...`` for params."""
    out = ['--ros-args']
    for key, value in params.items():
        text = str(value).lower() if isinstance(value, bool) else str(value)
        out += ['-p', f'{key}:={text}']
    return out


@dataclass
class LiveRun:
    """Three processes on a private domain and the monitor; a context manager."""

    prep: Prepared
    domain_id: int
    node_params: dict[str, object] = field(default_factory=dict)
    arm: ArmModel = IDEAL
    log_dir: Path | None = None
    view_port: int | None = None  #: also start fikm_view on this port
    #: The IK node's command before its ``--ros-args`` (another node in its place: the
    #: benchmark's floor, fikm_ros.bench.floor).
    node_command: tuple[str, ...] = ('fikm_node',)

    def __enter__(self) -> 'LiveRun':
        """Start rclpy in this process on the domain, the arm and the IK node."""
        env = join_domain(self.domain_id)
        rclpy.init()
        self.monitor = Monitor()
        self.procs = Processes(env, self.log_dir)
        robot = self.prep.scenario.robot
        links = self.robot_links()
        q0 = '[' + ', '.join(repr(float(v)) for v in self.prep.q0) + ']'
        arm: dict[str, object] = {'dynamics': 'lag', 'tau_s': self.arm.tau_s} \
            if self.arm.tau_s > 0 else {}
        if self.arm.physics:
            arm = {'dynamics': 'physics'}
        self.procs.start('sim_arm_node', ['sim_arm_node', *ros_args(
            {'robot': robot, **links, 'initial_positions': q0, 'latency_s': self.arm.latency_s,
             'rate_hz': self.arm.rate_hz, **arm})])
        self.procs.start('fikm_node', [*self.node_command, *ros_args(
            {'robot': robot, **links, **self.node_params})])
        if self.view_port is not None:
            self.procs.start('fikm_view', ['fikm_view', *ros_args(
                {'robot': robot, **links, 'port': self.view_port})])
        return self

    def robot_links(self) -> dict[str, str]:
        """Return the base_link and tip_link parameters of a URDF robot (none for a DH one)."""
        if self.prep.urdf is None:
            return {}
        return {'base_link': self.prep.chain.base_frame, 'tip_link': self.prep.chain.tip_frame}

    def wait_ready(self, timeout: float = 60.0) -> None:
        """Wait until fikm_node has the arm's joint states and the monitor hears both nodes.

        (DDS discovery between processes started together can take a few seconds; the first
        start of a run on a loaded machine, with its imports from a cold disk cache, took over
        30 s.) The deadline only stops a wait that would never end: the start-up's speed is
        timed by the benchmark.
        """
        ok = self.monitor.spin_until(
            lambda: self.monitor.last_state() not in ('', 'NO_JOINT_STATES')
            and bool(self.monitor.states), timeout)
        if not ok:
            logs = ''.join(f'\n--- {name}:\n{self.procs.log(name)[-1500:]}'
                           for name in self.procs.procs)
            raise FikmError(
                f'fikm_node did not come up with joint states in {timeout:g} s: its state '
                f'{self.monitor.last_state() or "never heard"!r}, '
                f'{len(self.monitor.states)} joint states heard; {self.procs.alive()}{logs}')

    def play(self, *extra: str, timeout: float | None = None) -> int:
        """Run target_player for the scenario to its end; return its exit code."""
        sc = self.prep.scenario
        hold = max(HOLD_S, self.settle_s + 0.4)
        robot = [] if self.prep.urdf is None else [
            '--robot', str(self.prep.urdf), '--base-link', self.prep.chain.base_frame,
            '--tip-link', self.prep.chain.tip_frame]
        player = self.procs.start('target_player', [
            'target_player', '--scenario', sc.name, *robot, '--lead-in', str(LEAD_IN_S),
            '--hold', str(hold), *extra])
        limit = timeout or LEAD_IN_S + sc.duration + hold + 30.0
        self.monitor.spin_until(lambda: player.poll() is not None, limit)
        self.monitor.spin_for(0.2)
        if player.poll() is None:
            raise FikmError(f'target_player did not finish in {limit:g} s')
        return int(player.returncode)

    def metrics(self, tr: Tracking | None = None,
                excused: Sequence[tuple[float, float]] = ()) -> Metrics:
        """Return the live tracking metrics over the scenario's motion.

        tr: the cycles to judge (default: the node's own, target_k against ee_{k+1});
        excused: the machine's stalls meanwhile, whose cycles are left out
        (:func:`fikm_ros.sim.tracking.excusing`).
        """
        tr, q, start = self._judged(tr, excused)
        return window_metrics(tr, q, start, self.prep.scenario.duration, self.settle_s)

    def cycles(self, tr: Tracking | None = None, excused: Sequence[tuple[float, float]] = ()
               ) -> tuple[np.ndarray, np.ndarray, list[tuple[float, float]]]:
        """Return the times [s] from the motion's start and errors [m] of the cycles kept.

        From the motion's start to the last cycle seen (past :meth:`metrics`' window: the
        hold goes on after it). The third: the excused stalls on those times [s].
        """
        tr, _, start = self._judged(tr, excused)
        t = tr.t - start
        wall = float(tr.stamps[0]) * 1e-9 - float(tr.t[0]) + start  # the start's wall clock
        stalls = [(a - wall, b - wall) for a, b in excused]
        return t[t >= -1e-9], tr.error[t >= -1e-9], stalls

    def _judged(self, tr: Tracking | None,
                excused: Sequence[tuple[float, float]]) -> tuple[Tracking, np.ndarray, float]:
        """Return the cycles kept, their commands (K, n) and the motion's start [s]."""
        chain_task = 'xy' if self.prep.chain.task == 'xy' else 'xyz'
        if tr is None:
            tr = self.monitor.tracking(task_rows(chain_task))
        # The motion starts at the first cycle whose target moved (not at LEAD_IN_S: the
        # first targets can be lost while DDS discovery completes), stalled or not.
        moved = moved_cycles(tr)
        start = float(tr.t[moved[0]]) if moved.size else LEAD_IN_S
        tr = excusing(tr, excused)
        if len(tr.t) < 2:
            raise FikmError('no tracking cycles were seen')
        commands = {c[1]: c[3] for c in self.monitor.commands}
        q = np.array([commands.get(int(s), np.full(len(self.prep.q0), np.nan))
                      for s in tr.stamps], dtype=float)
        # A command lost on the way (a loaded machine drops some) is taken halfway between
        # its neighbours: repeating the one before made the next look like a double step,
        # a joint speed twice the node's.
        k = np.arange(len(q))
        seen = ~np.isnan(q[:, 0])
        if not seen.any():
            q[:] = self.prep.q0
        else:
            for j in range(q.shape[1]):
                q[:, j] = np.interp(k, k[seen], q[seen, j])
        return tr, q, start

    def arm_tracking(self) -> Tracking:
        """Return target_k against the tip where the arm was when the simulator reads it.

        The node's ee_{k+1} is the arm as the joint states cycle k+1 read show it, and
        those are 0 to 1 tick old, as the two processes' clocks happen to stand: half a tick
        offline. Here the arm's stamped joint states are interpolated (in joint space) to
        cycle k+1's time less half a tick, the instant the simulator reads, so a live run
        and the offline one measure the same thing.
        """
        names = self.prep.chain.joint_names
        stamps = np.array(self.monitor.state_stamps, dtype=np.int64)
        order = np.argsort(stamps, kind='stable')
        rows = [self.monitor.states[i] for i in order]
        q = np.array([[dict(zip(r[1], r[2])).get(n, np.nan) for n in names] for r in rows])
        node = self.monitor.tracking()
        if len(stamps) < 2 or len(node.t) < 2:
            return node
        dt_ns = int(round(1e9 / self.prep.scenario.rate_hz))
        when = node.stamps + dt_ns - int(round(0.5e9 / self.arm.rate_hz))
        at = np.column_stack([np.interp(when, stamps[order], q[:, j])
                              for j in range(len(names))])
        kin = Kinematics(self.prep.chain)
        actual = np.array([kin.fk(qk).position for qk in at])
        rows_task = list(task_rows('xy' if self.prep.chain.task == 'xy' else 'xyz'))
        error = np.linalg.norm((node.target - actual)[:, rows_task], axis=1)
        return Tracking(node.stamps, node.t, node.target, actual, error)

    @property
    def settle_s(self) -> float:
        """Return how long after the path the run is measured [s] (as the simulator does)."""
        sc = self.prep.scenario
        return sc.settle if self.arm.ideal else self.arm.settle_s(sc)

    def command_rate(self, seconds: float) -> float:
        """Return the joint_commands rate [Hz] over the last seconds of commands received."""
        stamps = [c[0] for c in self.monitor.commands]
        if len(stamps) < 2:
            return 0.0
        recent = [s for s in stamps if s >= stamps[-1] - seconds * 1e9]
        return (len(recent) - 1) / ((recent[-1] - recent[0]) * 1e-9)

    def __exit__(self, *exc: object) -> None:
        """Stop the processes with SIGINT, then rclpy here."""
        self.codes = self.procs.stop_all()
        self.monitor.destroy_node()
        rclpy.try_shutdown()
