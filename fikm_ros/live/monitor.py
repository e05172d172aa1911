"""A node that watches fikm_node from outside: its commands, status, target and pose."""
from collections.abc import Callable
import gc
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from fikm_ros.kinematics.transforms import Array
from fikm_ros.msgs.convert import stamp_ns, status_values
from fikm_ros.nodes.realtime import dds_threads_fifo, fifo
from fikm_ros.sim.tracking import Tracking, pair_cycles

#: The monitor's DDS threads, and its thread while it streams inputs, run under SCHED_FIFO at
#: this priority where Linux allows it: below the nodes' loops (``thread_priority`` 50), which
#: it never delays, above every normally scheduled process. On a machine whose two cores were
#: held by busy loops and the nodes, a test streaming twists under normal scheduling paused
#: for over 100 ms (the node's twist timeout), and the node braked for an input an operator's
#: device would not have stopped sending.
PRIORITY = 40


class Monitor(Node):
    """Collects what fikm_node (named ``node``) publishes, with receive times [ns]."""

    def __init__(self, node: str = 'fikm_node', name: str = 'fikm_monitor',
                 priority: int = PRIORITY) -> None:
        """Subscribe joint_commands, joint_states and node's ~/ee_pose, ~/target, ~/status.

        priority: of the DDS threads and of :meth:`stream` (SCHED_FIFO; 0: normal scheduling).
        """
        super().__init__(name)
        self.priority = priority
        dds_threads_fifo(priority)  # where not allowed: normal scheduling, as the nodes'
        self._fifo_checked = time.monotonic()
        self.commands: list[tuple[int, int, list[str], Array, Array]] = []
        self.states: list[tuple[int, list[str], Array]] = []
        self.state_stamps: list[int] = []  # of the joint states, as self.states [ns]
        self.ee: list[tuple[int, Array]] = []
        self.targets: dict[int, Array] = {}
        self.status: list[tuple[int, str, dict[str, str]]] = []
        self.sent: list[float] = []  # when stream() published, wall clock [s]
        self.command_subscription = self.create_subscription(JointState, 'joint_commands',
                                                             self._on_command, 100)
        self.state_subscription = self.create_subscription(JointState, 'joint_states',
                                                           self._on_state, 100)
        self.others = [
            self.create_subscription(PoseStamped, f'{node}/ee_pose', self._on_ee, 100),
            self.create_subscription(PoseStamped, f'{node}/target', self._on_target, 100),
            self.create_subscription(DiagnosticStatus, f'{node}/status', self._on_status, 100)]

    def only_commands(self) -> None:
        """Stop listening to everything but joint_commands (a lighter load, for the benchmark)."""
        for sub in [self.state_subscription, *self.others]:
            self.destroy_subscription(sub)
        self.others = []

    def _now(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _on_command(self, msg: JointState) -> None:
        self.commands.append((self._now(), stamp_ns(msg.header.stamp), list(msg.name),
                              np.array(msg.position), np.array(msg.velocity)))

    def _on_state(self, msg: JointState) -> None:
        self.states.append((self._now(), list(msg.name), np.array(msg.position)))
        self.state_stamps.append(stamp_ns(msg.header.stamp))

    def _on_ee(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        self.ee.append((stamp_ns(msg.header.stamp), np.array([p.x, p.y, p.z])))

    def _on_target(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        self.targets[stamp_ns(msg.header.stamp)] = np.array([p.x, p.y, p.z])

    def _on_status(self, msg: DiagnosticStatus) -> None:
        self.status.append((self._now(), msg.message, status_values(msg)))

    def clear(self) -> None:
        """Forget everything collected so far."""
        for store in (self.commands, self.states, self.state_stamps, self.ee, self.status,
                      self.sent):
            store.clear()
        self.targets.clear()

    def _keep_fifo(self) -> None:
        """Put DDS threads started since under SCHED_FIFO too (checked at most every 0.5 s).

        Fast DDS starts some threads after the participant (a thread inherits its creator's
        policy: one the test's thread starts is normally scheduled).
        """
        now = time.monotonic()
        if self.priority > 0 and now - self._fifo_checked >= 0.5:
            self._fifo_checked = now
            dds_threads_fifo(self.priority)

    def spin_for(self, seconds: float) -> None:
        """Process callbacks for seconds of wall time."""
        self.spin_until(lambda: False, seconds)

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Process callbacks until done() or timeout [s]; return done()."""
        from rclpy import spin_once
        self._keep_fifo()
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if done():
                return True
            spin_once(self, timeout_sec=0.01)
        return done()

    def stream(self, pub: Any, make: Callable[[], Any], seconds: float,
               rate: float = 50.0) -> int:
        """Publish make() at rate [Hz] for seconds while spinning; return how many.

        Python's collector waits until the stream ends: a full collection in a test process
        took up to 270 ms, over a twist stream's 100 ms timeout, so the node braked for an
        input the stream never stopped sending (a device's driver has no such pauses).
        """
        end = time.monotonic() + seconds
        due = time.monotonic()
        sent = 0
        collecting = gc.isenabled()
        gc.disable()
        try:
            with fifo(self.priority):  # as a device's driver: never starved by busy processes
                while (now := time.monotonic()) < end:
                    if now >= due:
                        pub.publish(make())
                        self.sent.append(time.time())
                        sent += 1
                        due += 1.0 / rate
                    self.spin_until(lambda: False, min(0.002, max(min(due, end) - now, 0.0)))
        finally:
            if collecting:
                gc.enable()
        return sent

    def longest_send_gap(self) -> tuple[float, float]:
        """Return the longest interval between stream()'s publishes since clear() [s].

        With the time it ended (wall clock) [s]; (0, 0) before two publishes.
        """
        if len(self.sent) < 2:
            return 0.0, 0.0
        gaps = np.diff(self.sent)
        k = int(np.argmax(gaps))
        return float(gaps[k]), self.sent[k + 1]

    def tracking(self, rows: tuple[int, ...] = (0, 1, 2)) -> Tracking:
        """Return target_k against ee_{k+1} over the cycles seen."""
        return pair_cycles(self.targets, self.ee, rows)

    def last_state(self) -> str:
        """Return the newest status message ('' before any)."""
        return self.status[-1][1] if self.status else ''

    def publisher(self, kind: Any, topic: str) -> Any:
        """Return a publisher (for tests that send inputs)."""
        return self.create_publisher(kind, topic, 10)
