"""The robot from ``/robot_description``, as robot_state_publisher publishes it.

Jazzy's robot_state_publisher publishes the URDF as ``std_msgs/String`` with transient-local
durability, so a node started later still gets it. fikm_node and sim_arm_node take it from
there when both ``robot`` and ``robot_description`` are empty. The first description that
loads is the robot for good: a different one arriving later is refused, saying so (the loop,
its rule bases and a recording are all of one robot; restart the node to change it).
"""
import math
from typing import Any, Callable

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from fikm_ros.errors import FikmError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.nodes.realtime import normal_scheduling
from fikm_ros.states import State
from fikm_ros.teleop.output import WARN, CycleOutput

#: What robot_state_publisher offers: kept for late joiners, reliable.
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     reliability=ReliabilityPolicy.RELIABLE)


class RobotDescription:
    """Waits for the URDF on its topic (when the parameters name no robot) and starts once."""

    def __init__(self, node: Node, params: dict[str, Any], start: Callable[[Chain], None]):
        """Subscribe if params name no robot; start(chain) runs when a description loads."""
        self.node, self.params, self._start = node, params, start
        self.topic: str | None = None
        self.text: str | None = None  # the description in use
        self.offered: str | None = None  # the description start() is being called for
        self.why = ''
        if params['robot'] or params['robot_description']:
            return
        self.topic = node.resolve_topic_name(params['robot_description_topic'])
        node.create_subscription(String, params['robot_description_topic'], self._on_message,
                                 LATCHED)
        node.get_logger().info(f'waiting for the robot on {self.topic} (robot and '
                               'robot_description are empty)')

    def _on_message(self, msg: String) -> None:
        if self.text is not None:
            if msg.data != self.text:
                self.node.get_logger().warning(
                    f'refused a different robot description on {self.topic}: the loop is '
                    'built for the first one; restart fikm_node to change the robot')
            return
        p = self.params
        self.offered = msg.data
        try:
            with normal_scheduling():  # the executor's thread runs the node's loop under FIFO
                chain = load_urdf(msg.data, p['base_link'], p['tip_link'], p['task'] or 'pose',
                                  from_string=True)
                self._start(chain)
        except FikmError as exc:
            self.why = f'the description on {self.topic} was refused: {exc}'
            self.node.get_logger().error(self.why)
            return
        self.text = msg.data
        self.node.get_logger().info(f'robot {chain.name} from {self.topic}')

    def waiting(self, ns: int) -> CycleOutput:
        """Return the cycle output of a cycle without a robot, at ns [ns]."""
        why = self.why or f'waiting for a URDF on {self.topic} (std_msgs/String, transient ' \
                          'local, as robot_state_publisher publishes it)'
        return CycleOutput(ns * 1e-9, State.NO_ROBOT_DESCRIPTION, WARN, why, None, None, None,
                           None, math.nan, math.nan, False)
