"""fikm_node's cycle outputs: its publishers, what a cycle publishes, and the state it logs.

The command always goes out. ``~/ee_pose``, ``~/target`` and ``~/status`` are built only
while something subscribes to them or the run is recorded, and published only while
something subscribes: a publication costs about 0.1 ms, as much as the control step.
"""
import math
import time
from typing import Any

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.publisher import Publisher
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from fikm_ros.kinematics.chain import Chain
from fikm_ros.msgs import convert
from fikm_ros.msgs.cdr import WRITERS, diagnostic_status, pack
from fikm_ros.msgs.convert import OutputContext
from fikm_ros.msgs.roles import ROLES, cycle_messages
from fikm_ros.nodes.events import COUNT_PERIOD_S
from fikm_ros.nodes.recording import RunRecording
from fikm_ros.states import State
from fikm_ros.teleop.output import CycleOutput

QOS_DEPTH = 10
STATUS = ROLES['status'].schema
#: The states a working loop moves between every few cycles (logged as one).
RUNNING = (State.TRACKING, State.CONVERGED)


class CycleOutputs:
    """The publishers of a cycle's outcome, by role, and the last state logged."""

    def __init__(self, node: Node, params: dict[str, Any], quiet: Any,
                 status: Publisher) -> None:
        """Create the publishers params ask for (quiet: their event callbacks)."""
        self.node, self.status = node, status
        self.last_state = ''

        def publisher(kind: Any, topic: str) -> Publisher:
            return node.create_publisher(kind, topic, QOS_DEPTH, event_callbacks=quiet)
        self.commands = publisher(JointState, 'joint_commands')
        self.ee = publisher(PoseStamped, '~/ee_pose')
        self.target = publisher(PoseStamped, '~/target')
        array = publisher(Float64MultiArray, params['commands_topic']) \
            if params['commands_topic'] else None
        trajectory = publisher(JointTrajectory, params['trajectory_topic']) \
            if params['trajectory_topic'] else None
        self.by_role = {'joint_commands': self.commands, 'ee_pose': self.ee,
                        'target': self.target, 'commands_topic': array,
                        'trajectory': trajectory}
        self.enabled = [r for r, p in self.by_role.items() if p is not None]
        self._heard: dict[str, bool] = {}
        self._counted = -math.inf  # when the subscribers were counted [s, monotonic]

    def publish(self, out: CycleOutput, ns: int, cycle_us: float, chain: Chain,
                order: tuple[int, ...], dt_ns: int, rec: RunRecording) -> None:
        """Publish one cycle's command (if any), end-effector pose, target and status.

        Each is built as its values or a plain message and written as CDR
        (:mod:`fikm_ros.msgs.cdr`): those bytes are published and recorded.
        """
        recording = rec.active
        heard = self.heard()
        ctx = OutputContext(chain.joint_names, chain.base_frame, ns, convert.WIRE, order, dt_ns)
        views = recording or heard['ee_pose'] or heard['target']
        msgs = cycle_messages(out, ctx, self.enabled, views=views, as_values=True)
        if out.command is not None and 'joint_commands' not in msgs:
            self.node.get_logger().error('non-finite command withheld')  # the core never does
        for role, msg in msgs.items():
            r = ROLES[role]
            if r.values_out is not None:  # the command and the poses: their values
                sent = pack(r.schema, msg)
            elif r.schema in WRITERS:
                sent = WRITERS[r.schema](msg)
            else:  # the trajectory: rclpy's message, not recorded
                sent = msg
            if isinstance(sent, bytes):
                rec.record_cdr(role, r.schema, sent, ns)
            publisher = self.by_role[role]
            if publisher is not None and heard.get(role, True):  # commands always go out
                publisher.publish(sent)
        if recording or heard['status']:
            data = diagnostic_status(convert.status(
                out, self.node.get_fully_qualified_name(), chain.name, cycle_us,
                {'recording': rec.recording}, convert.WIRE))
            rec.record_cdr('status', STATUS, data, ns)
            if heard['status']:
                self.status.publish(data)
        self.log_state(out)

    def heard(self) -> dict[str, bool]:
        """Return whether ee_pose, target and status have subscribers.

        Counted every :data:`~fikm_ros.nodes.events.COUNT_PERIOD_S` only: a count costs as
        much as a publication.
        """
        now = time.monotonic()
        if now - self._counted >= COUNT_PERIOD_S:
            self._heard = {'ee_pose': self.ee.get_subscription_count() > 0,
                           'target': self.target.get_subscription_count() > 0,
                           'status': self.status.get_subscription_count() > 0}
            self._counted = now
        return self._heard

    def log_state(self, out: CycleOutput) -> None:
        """Log a change of state, with why.

        TRACKING and CONVERGED are one state for the log (:data:`RUNNING`): a target that
        moves slowly crosses the converged tolerance every few cycles, and a line each time
        would bury the log (and cost about 1 ms each, rclpy's logger reads the caller's frame).
        """
        key = 'RUNNING' if out.state in RUNNING else out.state
        if key != self.last_state:
            logger = self.node.get_logger()
            if out.level == 0:
                logger.info(f'{out.state}: {out.detail}')
            else:
                logger.warning(f'{out.state}: {out.detail}')
            self.last_state = key
