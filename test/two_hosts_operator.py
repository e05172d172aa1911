"""The operator host of the two-host test: stream a slowly moving target_pose at 50 Hz.

Usage: two_hosts_operator.py MAX_SECONDS (the test stops it when it has seen enough).
"""
import sys
import time

from geometry_msgs.msg import PoseStamped
import rclpy

from fikm_ros.msgs.convert import to_stamp


def main() -> None:
    """Publish for SECONDS once a subscriber is matched."""
    seconds = float(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node('operator')
    pub = node.create_publisher(PoseStamped, 'target_pose', 10)
    while pub.get_subscription_count() == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    start = time.monotonic()
    while (t := time.monotonic() - start) < seconds:
        msg = PoseStamped()
        msg.header.stamp = to_stamp(node.get_clock().now().nanoseconds)
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = \
            0.35 + 0.01 * t, -0.5, 0.45
        msg.pose.orientation.w = 1.0
        pub.publish(msg)
        time.sleep(0.02)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
