"""Publish target_pose and joint_states at RATE Hz each for SECONDS; print the counts sent.

Usage: python load_publisher.py RATE SECONDS POSE_READERS STATE_READERS (a helper process
of the load test): it starts once its writers have matched that many readers each. Prints
'sent POSES STATES FIRST LAST', the last two the stamps [ns] of the first and last sent.
"""
import sys
import time

from geometry_msgs.msg import PoseStamped
import rclpy
from rclpy.duration import Duration
from sensor_msgs.msg import JointState

from fikm_ros.live.monitor import PRIORITY
from fikm_ros.msgs.convert import to_stamp
from fikm_ros.nodes.events import Matched
from fikm_ros.nodes.realtime import dds_threads_fifo, fifo


def main() -> None:
    """Publish until done, then print what was sent (the module's line)."""
    rate, seconds = float(sys.argv[1]), float(sys.argv[2])
    readers = int(sys.argv[3]), int(sys.argv[4])
    rclpy.init()
    node = rclpy.create_node('load_publisher')
    # Each writer's own match, not the ROS graph's count: under load the graph knew of the
    # node's subscription before the writer had matched its reader, and what was published
    # in between was lost (219 of 29124 poses once); and the count of every reader, or the
    # test's own joint_states reader stands for the node's (6 of 30000 lost).
    matched = Matched(), Matched()
    poses = node.create_publisher(PoseStamped, 'target_pose', 1000,
                                  event_callbacks=matched[0].callbacks())
    states = node.create_publisher(JointState, 'joint_states', 1000,
                                   event_callbacks=matched[1].callbacks())
    pubs = poses, states
    while any(m.count < k for m, k in zip(matched, readers)):
        rclpy.spin_once(node, timeout_sec=0.05)
    sent = [0, 0]
    # A device's driver at 1 kHz: under SCHED_FIFO as the test's monitor (below the nodes),
    # or busy processes starve it (19,203 poses sent in 30 s beside three busy loops).
    dds_threads_fifo(PRIORITY)
    with fifo(PRIORITY):
        first, last = publish(node, poses, states, rate, seconds, sent)
    for publisher in pubs:  # delivered before this process and its writers go
        publisher.wait_for_all_acked(Duration(seconds=30))
    print(f'sent {sent[0]} {sent[1]} {first} {last}', flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


def publish(node, poses, states, rate, seconds, sent):
    """Publish both at rate [Hz] for seconds; count into sent; return the first, last stamps."""
    names = [f'joint{k}' for k in range(1, 8)]
    first = last = 0
    start = time.monotonic()
    k = 0
    while (now := time.monotonic()) - start < seconds:
        due = start + k / rate
        if now < due:
            time.sleep(min(due - now, 0.001))
            continue
        last = int(node.get_clock().now().nanoseconds)
        first = first or last
        stamp = to_stamp(last)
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
    return first, last


if __name__ == '__main__':
    main()
