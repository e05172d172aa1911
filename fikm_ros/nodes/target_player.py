"""target_player: publish a scenario's desired path as target_pose, target_twist or joy.

It waits for a subscriber, holds the start for ``--lead-in`` seconds, plays the path at the
scenario's rate, holds the end for ``--hold`` seconds (the last pose, a zero twist, or the
joystick with the deadman released) and exits.
"""
import argparse
import sys

from geometry_msgs.msg import PoseStamped, TwistStamped
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import Joy

from fikm_ros.errors import FikmError
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.msgs import convert
from fikm_ros.nodes.events import Matched
from fikm_ros.nodes.run import init_ros, rcl_reason
from fikm_ros.sim.scaled import prepare_any
from fikm_ros.sim.scenario import scenario_names
from fikm_ros.teleop.joy import JoyConfig, twist_to_joy


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    p = argparse.ArgumentParser(
        prog='target_player', description=__doc__.split('\n\n')[0],
        epilog='ROS arguments follow --ros-args (e.g. -r target_pose:=/arm/target_pose).')
    p.add_argument('--scenario', default='arm7_line_10s',
                   help=f'one of: {", ".join(scenario_names())} (default arm7_line_10s)')
    p.add_argument('--robot', help='the scenario scaled to this arm (sim/scaled.py): panda, '
                   'ur5 or a URDF path')
    p.add_argument('--base-link', help='with --robot: the base link (a URDF path: base_link)')
    p.add_argument('--tip-link', help='with --robot: the tip link (a URDF path: tool0)')
    mode = p.add_mutually_exclusive_group()
    mode.add_argument('--twist', action='store_true', help='send target_twist instead')
    mode.add_argument('--joy', action='store_true', help='send joy (the inverse mapping)')
    p.add_argument('--lead-in', type=float, default=1.0, help='hold the start first [s]')
    p.add_argument('--hold', type=float, default=1.0, help='hold the end after [s]')
    p.add_argument('--wait', type=float, default=30.0, help='wait for a subscriber [s]')
    p.add_argument('--wait-for', default='fikm_node', metavar='NODE',
                   help='start once a node of this name subscribes (default fikm_node; '
                        "'': any subscriber)")
    p.add_argument('--scale-linear', type=float, default=JoyConfig().scale_linear,
                   help="fikm_node's joy.scale_linear [m/s] (with --joy)")
    return p


class TargetPlayer(Node):
    """Plays one scenario; ``done`` turns True at the end."""

    def __init__(self, args: argparse.Namespace) -> None:
        """Load the scenario and create the publisher of the chosen input."""
        super().__init__('target_player')
        prep = prepare_any(args.scenario, args.robot, args.base_link, args.tip_link)
        self.scenario, self.args = prep.scenario, args
        self.frame = prep.chain.base_frame
        self.rotation = Kinematics(prep.chain).fk(prep.q0).rotation
        self.joy = JoyConfig(scale_linear=args.scale_linear)
        self.dt = 1.0 / self.scenario.rate_hz
        if args.joy:  # fail before playing when the path is too fast for the stick
            for t in np.arange(0.0, self.scenario.duration, self.dt):
                twist_to_joy(self.joy, self._velocity(float(t)), np.zeros(3))
        kind: type = PoseStamped
        topic = 'target_pose'
        if args.joy:
            kind, topic = Joy, 'joy'
        elif args.twist:
            kind, topic = TwistStamped, 'target_twist'
        # Playing starts once the DDS writer has matched every subscriber the graph knows:
        # the graph can know of one before its reader matches, and what is published in
        # between is lost (fikm_ros.nodes.events.Matched).
        self.matched = Matched()
        self.pub = self.create_publisher(kind, topic, 10,
                                         event_callbacks=self.matched.callbacks())
        self.done = False
        self.k = 0
        self.start_ns = 0
        self.waited = 0
        self.timer = self.create_timer(self.dt, self._on_timer)

    def _velocity(self, t: float) -> np.ndarray:
        """Return the desired velocity (3,) [m/s] over the cycle starting at t."""
        sc = self.scenario
        return (sc.desired(t + self.dt) - sc.desired(t)) / self.dt

    def _ready(self) -> bool:
        """Whether the subscriber waited for is known and every known one is matched.

        Another subscriber (sim_arm_node draws the target) can be discovered first: playing
        then would lose the path's start to the node that tracks it.
        """
        known = self.pub.get_subscription_count()
        if known == 0 or self.matched.count < known:
            return False
        wanted = self.args.wait_for
        return not wanted or any(info.node_name == wanted for info in
                                 self.get_subscriptions_info_by_topic(self.pub.topic_name))

    def _on_timer(self) -> None:
        if self.start_ns == 0 and not self._ready():
            self.waited += 1
            if self.waited * self.dt > self.args.wait:
                raise FikmError(f'no subscriber on {self.pub.topic_name} after '
                                f'{self.args.wait:g} s')
            return
        ns = int(self.get_clock().now().nanoseconds)
        if self.start_ns == 0:
            self.start_ns = ns
            self.get_logger().info(f'playing {self.scenario.name} on {self.pub.topic_name}')
        t = self.k * self.dt - self.args.lead_in  # scenario time: < 0 lead-in, > t1 hold
        self.k += 1
        sc = self.scenario
        if t > sc.duration + self.args.hold:
            self.done = True
            return
        moving = 0.0 <= t < sc.duration
        if self.args.joy or self.args.twist:
            velocity = self._velocity(t) if moving else np.zeros(3)
            self.pub.publish(self._velocity_msg(velocity, True, ns))
        else:
            self.pub.publish(convert.pose_stamped(
                (sc.desired(max(t, 0.0)), self.rotation), self.frame, ns))

    def _velocity_msg(self, velocity: np.ndarray, enabled: bool, ns: int) -> Joy | TwistStamped:
        """Return velocity as a TwistStamped, or as Joy through the inverse mapping."""
        if self.args.joy:
            axes, buttons = twist_to_joy(self.joy, velocity, np.zeros(3), enabled)
            msg = Joy(axes=axes, buttons=buttons)
            msg.header.stamp = convert.to_stamp(ns)
            return msg
        twist = TwistStamped()
        twist.header.stamp = convert.to_stamp(ns)
        twist.header.frame_id = self.frame
        twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z = (
            float(v) for v in velocity)
        return twist


def main(argv: list[str] | None = None) -> int:
    """Run target_player until the scenario has played."""
    argv = sys.argv if argv is None else argv
    try:
        args = build_parser().parse_args(remove_ros_args(argv)[1:])
        init_ros(argv)
    except RuntimeError as exc:  # rcl could not parse the ROS arguments
        print(f'target_player: error: bad ROS arguments: {rcl_reason(exc)}', file=sys.stderr)
        return 1
    except FikmError as exc:
        print(f'target_player: error: {exc}', file=sys.stderr)
        return 1
    node = None
    code = 0
    try:
        node = TargetPlayer(args)
        while rclpy.ok() and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
        node.get_logger().info('done')
    except FikmError as exc:
        print(f'target_player: error: {exc}', file=sys.stderr)
        code = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 130
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
