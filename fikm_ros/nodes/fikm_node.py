"""fikm_node: FIKM teleoperation IK at rate_hz over ROS 2, a thin shell over Teleop.

Subscribes target_pose, target_twist, joy and joint_states; publishes joint_commands,
~/ee_pose and ~/status every cycle; serves ~/pause and ~/reset. All decisions are the core's
(:class:`fikm_ros.teleop.session.Teleop`); this file only translates messages.
"""
import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistStamped
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger

from fikm_ros.fuzzy.robot_rules import rulebases_for
from fikm_ros.nodes import convert
from fikm_ros.nodes.params import coerce, default_parameters, load_chain, teleop_config
from fikm_ros.nodes.run import parameter_help, spin_node, wants_help
from fikm_ros.teleop.inputs import Event, PauseIn, ResetIn
from fikm_ros.teleop.session import CycleOutput, Teleop

QOS_DEPTH = 10


class FikmNode(Node):
    """The teleoperation IK node."""

    def __init__(self) -> None:
        """Declare and validate the parameters, build the loop, connect the topics."""
        super().__init__('fikm_node')
        defaults = default_parameters('fikm_node')
        dynamic = ParameterDescriptor(dynamic_typing=True)
        for name, value in defaults.items():
            self.declare_parameter(name, value, dynamic)
        self.params = coerce({n: self.get_parameter(n).value for n in defaults}, defaults)
        self.chain = load_chain(self.params)
        self.config = teleop_config(self.params, self.chain)
        method = self.config.controller.method
        started = time.perf_counter()
        rulebases = rulebases_for(self.chain, self.chain.task, method, self.params['rules_path'])
        if rulebases is not None:
            self.get_logger().info(f'rule bases ready in {time.perf_counter() - started:.2f} s')
        self.teleop = Teleop(self.chain, self.config, rulebases)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.recorder: Any = None
        self._last_state = ''
        self._last_rejection = 0.0

        self.pub_commands = self.create_publisher(JointState, 'joint_commands', QOS_DEPTH)
        self.pub_array = None
        if self.params['commands_topic']:
            self.pub_array = self.create_publisher(
                Float64MultiArray, self.params['commands_topic'], QOS_DEPTH)
        self.pub_ee = self.create_publisher(PoseStamped, '~/ee_pose', QOS_DEPTH)
        self.pub_status = self.create_publisher(DiagnosticStatus, '~/status', QOS_DEPTH)
        self.pub_target = self.create_publisher(PoseStamped, '~/target', QOS_DEPTH)
        self.create_subscription(PoseStamped, 'target_pose', self._on_pose, QOS_DEPTH)
        self.create_subscription(TwistStamped, 'target_twist', self._on_twist, QOS_DEPTH)
        self.create_subscription(Joy, 'joy', self._on_joy, QOS_DEPTH)
        self.create_subscription(JointState, 'joint_states', self._on_joints, QOS_DEPTH)
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.timer = self.create_timer(1.0 / self.config.controller.rate_hz, self._on_timer)
        self.get_logger().info(
            f'{self.chain.name}: {self.chain.n} joints {self.chain.joint_names}, task '
            f'{self.chain.task}, mode {self.params["mode"]}, {self.config.controller.rate_hz:g} '
            f'Hz, base frame {self.chain.base_frame!r}')

    # -- inputs ----------------------------------------------------------------------------

    def _now_ns(self) -> int:
        """Return the node clock's time in integer nanoseconds."""
        return int(self.get_clock().now().nanoseconds)

    def _take(self, topic: str, msg: Any, event: Event, ns: int) -> None:
        """Record an input and hand it to the loop; log a rejection (at most once a second)."""
        if self.recorder is not None:
            self.recorder.write(topic, msg, ns)
        why = self.teleop.handle(event)
        if why is not None and time.monotonic() - self._last_rejection > 1.0:
            self._last_rejection = time.monotonic()
            self.get_logger().warning(f'rejected: {why}')

    def _on_pose(self, msg: PoseStamped) -> None:
        ns = self._now_ns()
        self._take('target_pose', msg, convert.pose_in(msg, ns), ns)

    def _on_twist(self, msg: TwistStamped) -> None:
        ns = self._now_ns()
        self._take('target_twist', msg, convert.twist_in(msg, ns), ns)

    def _on_joy(self, msg: Joy) -> None:
        ns = self._now_ns()
        self._take('joy', msg, convert.joy_in(msg, ns), ns)

    def _on_joints(self, msg: JointState) -> None:
        ns = self._now_ns()
        self._take('joint_states', msg, convert.joint_state_in(msg, ns), ns)

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> Any:
        ns = self._now_ns()
        if self.recorder is not None:
            self.recorder.write_call('~/pause', {'data': bool(request.data)}, ns)
        self.teleop.handle(PauseIn(ns * 1e-9, bool(request.data)))
        response.success = True
        response.message = 'paused: holding' if request.data else 'resumed'
        self.get_logger().info(response.message)
        return response

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        ns = self._now_ns()
        if self.recorder is not None:
            self.recorder.write_call('~/reset', {}, ns)
        self.teleop.handle(ResetIn(ns * 1e-9))
        response.success = True
        response.message = 'target set to the current pose; filters and gain history cleared'
        self.get_logger().info(response.message)
        return response

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Parameters are read once at start-up: refuse changes, saying so."""
        names = ', '.join(p.name for p in params)
        return SetParametersResult(
            successful=False, reason=f'{names}: fikm_node reads its parameters at start-up; '
                                     'restart it with the new value')

    # -- the cycle -------------------------------------------------------------------------

    def _on_timer(self) -> None:
        ns = self._now_ns()
        started = time.perf_counter()
        out = self.teleop.cycle(ns * 1e-9)
        cycle_us = (time.perf_counter() - started) * 1e6
        self._publish(out, ns, cycle_us)

    def _publish(self, out: CycleOutput, ns: int, cycle_us: float) -> None:
        """Publish one cycle's command (if any), end-effector pose and status."""
        if out.command is not None and out.velocity is not None:
            if np.all(np.isfinite(out.command)) and np.all(np.isfinite(out.velocity)):
                msg = convert.joint_state(self.chain.joint_names, out.command, out.velocity, ns)
                self.pub_commands.publish(msg)
                self._record('joint_commands', msg, ns)
                if self.pub_array is not None:
                    array = Float64MultiArray(data=[float(v) for v in out.command])
                    self.pub_array.publish(array)
                    self._record(self.params['commands_topic'], array, ns)
            else:  # the core never does this; the node would rather hold than publish NaN
                self.get_logger().error('non-finite command withheld')
        if out.ee_pose is not None:
            pose = convert.pose_stamped(out.ee_pose, self.chain.base_frame, ns)
            self.pub_ee.publish(pose)
            self._record('~/ee_pose', pose, ns)
        if out.target is not None and np.isfinite(out.error_m):  # a cycle that stepped
            rotation = out.target.rotation if out.target.rotation is not None else np.eye(3)
            target = convert.pose_stamped((out.target.position, rotation),
                                          self.chain.base_frame, ns)
            self.pub_target.publish(target)
            self._record('~/target', target, ns)
        status = convert.status(out, self.get_fully_qualified_name(), self.chain.name, cycle_us)
        self.pub_status.publish(status)
        self._record('~/status', status, ns)
        if out.state != self._last_state:
            if out.level == 0:
                self.get_logger().info(f'{out.state}: {out.detail}')
            else:
                self.get_logger().warning(f'{out.state}: {out.detail}')
            self._last_state = out.state

    def _record(self, topic: str, msg: Any, ns: int) -> None:
        if self.recorder is not None:
            self.recorder.write(topic, msg, ns)

    def close(self) -> None:
        """Finish the recording (safe to call twice)."""
        if self.recorder is not None:
            self.recorder.close()


def main(argv: list[str] | None = None) -> int:
    """Run fikm_node."""
    argv = sys.argv if argv is None else argv
    if wants_help(argv):
        print(parameter_help('fikm_node', 'FIKM teleoperation IK (Xu and Nechyba): target_pose, '
                             'target_twist or joy plus joint_states in, joint_commands out.',
                             default_parameters('fikm_node')))
        return 0
    return spin_node('fikm_node', FikmNode, argv)


if __name__ == '__main__':
    sys.exit(main())
