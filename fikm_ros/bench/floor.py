"""The floor of fikm_node's CPU at 50 Hz: rclpy and Fast DDS doing its I/O, and nothing else.

``python -m fikm_ros.bench.floor --ros-args -p rate_hz:=50.0`` is a bare node, named
fikm_node, that does with DDS what fikm_node's cycle does and nothing more: the same
subscriptions, taken by the same :class:`~fikm_ros.nodes.events.PolledInputs` on the same
:class:`~fikm_ros.nodes.ticker.Ticker`, and one joint_commands published each tick (the same
CDR bytes each time). :func:`bench_floor` runs it and fikm_node in turn beside sim_arm_node
and a circling target, as :func:`fikm_ros.bench.live.bench_live` does: what fikm_node uses
beyond it is the IK, the checks and the conversions (ours); the rest is the stack's.
"""
import statistics
import sys
import threading
import time
from typing import Any


def make_floor_node() -> Any:
    """Return the bare node (rclpy initialised); its ``close()`` stops its ticker."""
    from rclpy.node import Node
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from fikm_ros.msgs.roles import ROLES, TOPIC_INPUTS
    from fikm_ros.nodes.events import PolledInputs, output_events
    from fikm_ros.nodes.fikm_node import INPUT_DEPTH, LATCHED
    from fikm_ros.nodes.outputs import QOS_DEPTH
    from fikm_ros.nodes.ticker import Ticker
    from fikm_ros.record.bag import message_type

    class FloorNode(Node):
        """fikm_node's inputs and command output, with nothing between them."""

        def __init__(self) -> None:
            super().__init__('fikm_node')
            rate = float(self.declare_parameter('rate_hz', 50.0).value)
            self.inputs = PolledInputs()
            for role in TOPIC_INPUTS:
                spec = ROLES[role]
                self.inputs.subscriptions.append(self.create_subscription(
                    message_type(spec.schema), spec.topic, lambda _msg: None,
                    LATCHED if spec.latched else INPUT_DEPTH, callback_group=self.inputs,
                    event_callbacks=self.inputs.events(), raw=True))
            self.pub = self.create_publisher(JointState, 'joint_commands', QOS_DEPTH,
                                             event_callbacks=output_events())
            self.data = serialize_message(JointState(
                name=[f'joint{i}' for i in range(1, 8)], position=[0.0] * 7, velocity=[0.0] * 7))
            self.lock = threading.Lock()  # fikm_node's cycle holds its lock too
            self.ticker = Ticker(1.0 / rate, self.tick, print)
            self.ticker.start()

        def tick(self) -> None:
            """Take every input waiting, publish the command."""
            with self.lock:
                self.inputs.take()
                self.pub.publish(self.data)

        def close(self) -> None:
            """Stop the ticker."""
            self.ticker.stop()
    return FloorNode()


def _run(command: tuple[str, ...], seconds: float, domain_id: int) -> float:
    """Return the CPU [% of a core] of a node started as command over seconds, live."""
    from geometry_msgs.msg import PoseStamped

    from fikm_ros.bench.live import circling_target, cpu_seconds
    from fikm_ros.live.session import LiveRun
    from fikm_ros.sim.simulate import prepare
    prep = prepare('arm7_line_10s')
    with LiveRun(prep, domain_id, node_command=command) as run:
        monitor, proc = run.monitor, run.procs.procs['fikm_node']
        pub = monitor.publisher(PoseStamped, 'target_pose')
        target = circling_target(monitor, prep.scenario.points[0], 0.05)
        started = time.monotonic()
        while len(monitor.commands) < 10:  # either node commands once it has a target
            if time.monotonic() - started > 60.0:  # (the bare one has no status to wait on)
                raise RuntimeError(f'{command[-1]}: no commands in 60 s:\n'
                                   f'{run.procs.log("fikm_node")[-2000:]}')
            monitor.stream(pub, target, 0.2)
        monitor.only_commands()
        monitor.stream(pub, target, 1.0)
        cpu0, wall0 = cpu_seconds(proc.pid), time.monotonic()
        monitor.stream(pub, target, seconds)
        return (cpu_seconds(proc.pid) - cpu0) / (time.monotonic() - wall0) * 100


def bench_floor(seconds: float, domain_id: int, runs: int = 2) -> dict[str, Any]:
    """Return the bare node's and fikm_node's CPU at 50 Hz [% of a core], runs of each in turn.

    And the median of what fikm_node used beyond the bare node in each turn [points].
    """
    floor: list[float] = []
    node: list[float] = []
    for _ in range(runs):
        floor.append(_run((sys.executable, '-m', 'fikm_ros.bench.floor'), seconds, domain_id))
        node.append(_run(('fikm_node',), seconds, domain_id))
    return {'seconds': seconds, 'floor_pct_of_core': floor, 'node_pct_of_core': node,
            'over_floor_points': statistics.median(n - f for n, f in zip(node, floor))}


def main() -> int:
    """Run the bare node until Ctrl-C."""
    from fikm_ros.nodes.run import spin_node
    return spin_node('fikm_floor', make_floor_node)


if __name__ == '__main__':
    sys.exit(main())
