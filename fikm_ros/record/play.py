"""``fikm play``: republish a bag's input topics over DDS with the recorded timing."""
import time

import rclpy
from rclpy.node import Node

from fikm_ros.nodes.convert import stamp_ns, to_stamp
from fikm_ros.record.bag import Bag, BagError, decode
from fikm_ros.record.runs import topic

DEFAULT_ROLES = ('target_pose', 'target_twist', 'joy')


def play(bag: Bag, topics: list[str] | None = None, rate: float = 1.0,
         restamp: bool = True, wait_s: float = 10.0) -> int:
    """Publish the bag's messages on topics (default: the operator inputs); return how many.

    With ``restamp`` the header stamps are shifted by the same offset as the clock, so that
    a node judging staleness by stamp sees them as fresh. Playing starts when every topic
    has a subscriber, or after ``wait_s``.
    """
    if not rate > 0:
        raise BagError(f'--rate {rate} must be > 0')
    names = topics or [topic(bag, r) for r in DEFAULT_ROLES]
    msgs = [m for m in sorted(bag.messages, key=lambda m: m.sequence) if m.topic in names]
    if not msgs:
        raise BagError(f'{bag.path}: none of {names} in the bag (has {sorted(bag.topics())})')
    node = Node('fikm_play')
    try:
        pubs = {name: node.create_publisher(type(decode(next(m for m in msgs
                                                             if m.topic == name))), name, 10)
                for name in {m.topic for m in msgs}}
        deadline = time.monotonic() + wait_s  # DDS discovery can take a few seconds
        while time.monotonic() < deadline and any(
                p.get_subscription_count() == 0 for p in pubs.values()):
            rclpy.spin_once(node, timeout_sec=0.05)
        if any(p.get_subscription_count() == 0 for p in pubs.values()):
            missing = [n for n, p in pubs.items() if p.get_subscription_count() == 0]
            node.get_logger().warning(f'no subscriber on {missing} after {wait_s:g} s; '
                                      'publishing anyway')
        time.sleep(1.0)  # and for the subscriber to match the publisher in turn
        t0_log, t0_wall = msgs[0].log_time, time.monotonic()
        offset = int(node.get_clock().now().nanoseconds) - t0_log
        for m in msgs:
            due = t0_wall + (m.log_time - t0_log) * 1e-9 / rate
            while (wait := due - time.monotonic()) > 0:
                rclpy.spin_once(node, timeout_sec=min(wait, 0.01))
            msg = decode(m)
            if restamp and hasattr(msg, 'header') and stamp_ns(msg.header.stamp) > 0:
                msg.header.stamp = to_stamp(stamp_ns(msg.header.stamp) + offset)
            pubs[m.topic].publish(msg)
        return len(msgs)
    finally:
        node.destroy_node()
