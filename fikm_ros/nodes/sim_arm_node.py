"""sim_arm_node: a simulated arm that follows joint_commands and publishes joint_states."""
import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from fikm_ros.collision.scene import Scene
from fikm_ros.collision.source import urdf_source
from fikm_ros.errors import FikmError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.frames import Frames
from fikm_ros.msgs import convert
from fikm_ros.nodes.description import LATCHED, RobotDescription
from fikm_ros.nodes.events import input_events, output_events
from fikm_ros.nodes.parameters import declare_parameters
from fikm_ros.nodes.realtime import log_fifo
from fikm_ros.nodes.run import parameter_help, spin_node, wants_help
from fikm_ros.sim.arm import SimArm
from fikm_ros.teleop.params import coerce, default_parameters, load_chain


def physics_arm(p: dict[str, Any], chain: Chain, q0: Any, offered: str | None) -> Any:
    """Return the MuJoCo arm of the parameters' URDF, or of a DH robot with link bodies."""
    from fikm_ros.sim.physics import PhysicsArm, from_dh  # MuJoCo only where it is asked for
    source = urdf_source({**p, 'robot_description': offered or p['robot_description']})
    kp, kd, gravity = tuple(p['servo_kp']), tuple(p['servo_kd']), bool(p['gravity_compensation'])
    if source is None:  # a DH robot, as fikm sim --arm physics has it
        return from_dh(chain, q0, kp, kd, gravity)
    text, folder, where = source
    return PhysicsArm(chain, text, folder, q0, kp, kd, gravity, where)


class SimArmNode(Node):
    """Joint states at rate_hz from a :class:`SimArm`; markers of the arm and the target."""

    def __init__(self) -> None:
        """Declare the parameters, then build the arm: now, or when the robot arrives."""
        super().__init__('sim_arm_node')
        defaults = default_parameters('sim_arm_node')
        p = coerce(declare_parameters(self, 'sim_arm_node', defaults), defaults)
        p['task'] = ''
        if not p['rate_hz'] > 0:
            raise FikmError(f'rate_hz = {p["rate_hz"]} must be > 0')
        self.p = p
        self.dt = 1.0 / p['rate_hz']
        self.target: PoseStamped | None = None
        self._last_tick: float | None = None
        self._ticks = 0
        self.arm: SimArm | None = None
        self.description = RobotDescription(self, {**p, 'task': ''}, self._start)
        if self.description.topic is None:
            self._start(load_chain(p))
        # its threads under SCHED_FIFO once the arm is built (fikm_ros.nodes.realtime): the
        # executor spins the loop in this one
        log_fifo(self.get_logger(), 'the arm loop', int(p['thread_priority']))

    def _start(self, chain: Chain) -> None:
        """Build the arm of chain and connect the topics."""
        p = self.p
        self.chain = chain
        q0 = np.array(p['initial_positions']) if p['initial_positions'] else self.chain.home
        physics = None
        if p['dynamics'] == 'physics':
            physics = physics_arm(p, chain, q0, self.description.offered)
        arm = SimArm(self.chain, q0, p['dynamics'], p['tau_s'], p['latency_s'], physics)
        self.scene = Scene()
        self.frames = Frames(chain)
        self.pub_status = self.create_publisher(DiagnosticStatus, '~/status', 10,
                                                event_callbacks=output_events())
        if physics is not None:
            self.create_subscription(MarkerArray, 'collision_objects', self._on_scene, LATCHED)
            self.get_logger().info('physics: servo bandwidth '
                                   f'{[round(float(v), 1) for v in physics.bandwidth_hz()]} Hz')
        self.kinematics = Kinematics(self.chain)
        self.kinematics.frames(q0)  # load the compiled chain pass now, not in the first tick
        quiet = output_events()  # see fikm_ros.nodes.events
        self.pub_states = self.create_publisher(JointState, 'joint_states', 10,
                                                event_callbacks=quiet)
        self.pub_markers = self.create_publisher(MarkerArray, '~/markers', 10,
                                                 event_callbacks=quiet) \
            if p['markers'] else None
        self.create_subscription(JointState, 'joint_commands', self._on_command, 10,
                                 event_callbacks=input_events(self, 'joint_commands'))
        self.create_subscription(PoseStamped, 'target_pose', self._on_target, 10,
                                 event_callbacks=input_events(self, 'target_pose'))
        self.arm = arm
        self.create_timer(self.dt, self._on_timer)
        lag = f' tau {p["tau_s"]:g} s' if p['dynamics'] == 'lag' else ''
        self.get_logger().info(f'{self.chain.name} at {[round(float(v), 4) for v in arm.q]}, '
                               f'{p["dynamics"]}{lag}, latency {p["latency_s"]:g} s, '
                               f'{p["rate_hz"]:g} Hz')

    def _now(self) -> float:
        """Return the node's clock [s]."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg: JointState) -> None:
        if self.arm is None:
            return
        try:
            self.arm.command(self._now(), list(msg.name), list(msg.position))
        except FikmError as exc:
            self.get_logger().warning(f'command ignored: {exc}', throttle_duration_sec=1.0)

    def _on_target(self, msg: PoseStamped) -> None:
        self.target = msg

    def _on_scene(self, msg: MarkerArray) -> None:
        """Make the markers static bodies of the physics arm's world."""
        if self.arm is None or self.arm.physics is None:
            return
        markers = list(convert.collision_objects_in(msg, 0).markers)
        for why in self.scene.apply(markers, self.frames.lookup(self.arm.q)):
            self.get_logger().warning(f'collision_objects: {why}')
        self.arm.physics.set_scene(self.scene.bodies())

    def _on_timer(self) -> None:
        if self.arm is None:
            return
        now = time.monotonic()
        if self._last_tick is not None and now - self._last_tick > 10 * self.dt:
            self.get_logger().warning(f'timer late: {(now - self._last_tick) * 1e3:.0f} ms '
                                      'since the last joint_states')
        self._last_tick = now
        ns = int(self.get_clock().now().nanoseconds)
        q = self.arm.advance(ns * 1e-9)  # as measured latency_s ago
        stamp = ns - int(round(self.arm.latency_s * 1e9))
        velocity, effort = self.arm.published
        states = convert.joint_state(self.chain.joint_names, q,
                                     velocity if self.arm.physics is not None else None, stamp)
        if self.arm.physics is not None:
            states.effort = [float(v) for v in effort]
        self.pub_states.publish(states)
        self._ticks += 1
        if self._ticks % 10 == 0 and self.pub_status.get_subscription_count() > 0:
            self.pub_status.publish(self._status())
        # built only for a listener (RViz): 5 % of a core at 100 Hz for nobody
        if self.pub_markers is not None and self.pub_markers.get_subscription_count() > 0:
            self.pub_markers.publish(self._markers(self.arm.q, ns))

    def _status(self) -> DiagnosticStatus:
        """Return the arm's status: its dynamics and, on physics, its contacts now.

        And the joints whose servo is at its torque limit (the level WARN while one is).
        """
        values = {'dynamics': self.p['dynamics']}
        if self.arm is not None and self.arm.physics is not None:
            scene, scene_depth, own, own_depth = self.arm.physics.contacts()
            values.update(scene_contacts=str(scene), scene_penetration_m=f'{scene_depth:.6g}',
                          self_contacts=str(own), self_penetration_m=f'{own_depth:.6g}',
                          saturated_joints=' '.join(self.arm.physics.saturated()))
        saturated = bool(values.get('saturated_joints'))
        msg = DiagnosticStatus(name=self.get_fully_qualified_name(),
                               message='torque limit reached' if saturated else 'OK',
                               level=DiagnosticStatus.WARN if saturated else DiagnosticStatus.OK,
                               hardware_id=self.chain.name)
        msg.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        return msg

    def _markers(self, q: Any, ns: int) -> MarkerArray:
        """Return the arm as a line strip through its joint frames, and the target sphere."""
        arm = Marker(ns='arm', id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
        arm.header.frame_id = self.chain.base_frame
        arm.header.stamp = convert.to_stamp(ns)
        arm.scale.x = 0.03
        arm.color.r, arm.color.g, arm.color.b, arm.color.a = 0.2, 0.5, 0.9, 1.0
        arm.pose.orientation.w = 1.0
        tip, origins, _axes = self.kinematics.frames(q)
        arm.points = [Point(x=float(x), y=float(y), z=float(z))
                      for x, y, z in [(0.0, 0.0, 0.0), *origins, tip.position]]
        out = MarkerArray(markers=[arm])
        if self.target is not None:
            ball = Marker(ns='target', id=1, type=Marker.SPHERE, action=Marker.ADD)
            ball.header = arm.header
            ball.pose = self.target.pose
            ball.scale.x = ball.scale.y = ball.scale.z = 0.05
            ball.color.r, ball.color.g, ball.color.b, ball.color.a = 0.9, 0.3, 0.2, 0.8
            out.markers.append(ball)
        return out


def main(argv: list[str] | None = None) -> int:
    """Run sim_arm_node."""
    argv = sys.argv if argv is None else argv
    if wants_help(argv):
        print(parameter_help('sim_arm_node', 'A simulated arm: joint_commands in, joint_states '
                             'and ~/markers out.', default_parameters('sim_arm_node')))
        return 0
    return spin_node('sim_arm_node', SimArmNode, argv)


if __name__ == '__main__':
    sys.exit(main())
