"""Publish target_pose and joint_states at RATE Hz each for SECONDS; print the counts sent.

Usage: python load_publisher.py RATE SECONDS (a helper process of the load test).
"""
import sys
import time

from geometry_msgs.msg import PoseStamped
import rclpy
from sensor_msgs.msg import JointState

from fikm_ros.msgs.convert import to_stamp


def main() -> None:
    """Publish until done, then print 'sent POSES STATES'."""
    rate, seconds = float(sys.argv[1]), float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node('load_publisher')
    poses = node.create_publisher(PoseStamped, 'target_pose', 1000)
    states = node.create_publisher(JointState, 'joint_states', 1000)
    names = [f'joint{k}' for k in range(1, 8)]
    while poses.get_subscription_count() == 0 or states.get_subscription_count() == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(1.0)
    sent = [0, 0]
    start = time.monotonic()
    k = 0
    while (now := time.monotonic()) - start < seconds:
        due = start + k / rate
        if now < due:
            time.sleep(min(due - now, 0.001))
            continue
        stamp = to_stamp(int(node.get_clock().now().nanoseconds))
        js = JointState(name=names, position=[0.05] * 7)
        js.header.stamp = stamp
        states.publish(js)
        pose = PoseStamped()
        pose.header.stamp = stamp
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 0.3, -0.5, 0.5
        pose.pose.orientation.w = 1.0
        poses.publish(pose)
        sent[0] += 1
        sent[1] += 1
        k += 1
    time.sleep(1.0)
    print(f'sent {sent[0]} {sent[1]}', flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
