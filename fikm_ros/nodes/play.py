"""``fikm play``: republish a bag's input topics over DDS with the recorded timing."""
import time

import rclpy
from rclpy.node import Node

from fikm_ros.msgs.convert import stamp_ns, to_stamp
from fikm_ros.msgs.roles import PLAYED
from fikm_ros.nodes.events import Matched
from fikm_ros.nodes.realtime import dds_threads_fifo, fifo
from fikm_ros.record.bag import Bag, BagError, decode
from fikm_ros.record.runs import topic

#: Playing starts no earlier than this after the node is created [s]: Fast DDS announces a
#: new participant a few times at once, then every 3 s, so a subscriber that missed the
#: first announcements matches the player up to about 3 s late.
DISCOVERY_S = 3.5


def play(bag: Bag, topics: list[str] | None = None, rate: float = 1.0,
         restamp: bool = True, wait_s: float = 10.0, priority: int = 0) -> int:
    """Publish the bag's messages on topics (default: the operator inputs); return how many.

    With ``restamp`` the header stamps are shifted by the same offset as the clock, so that
    a node judging staleness by stamp sees them as fresh. Playing starts 1 s after every
    topic's writer has matched a subscriber (DDS level, :class:`Matched`), or after ``wait_s``,
    and not before :data:`DISCOVERY_S`. With ``priority`` (1-99) it publishes under
    SCHED_FIFO, its DDS threads too: on a busy machine a normally scheduled player sends late
    and in bursts (a golden line's first targets came 1.5 cycles late beside two busy loops).
    """
    if not rate > 0:
        raise BagError(f'--rate {rate} must be > 0')
    if not 0 <= priority <= 99:
        raise BagError(f'--priority {priority}: use 1 to 99, or 0 for normal scheduling')
    names = topics or [topic(bag, r) for r in PLAYED]
    msgs = [m for m in sorted(bag.messages, key=lambda m: m.sequence) if m.topic in names]
    if not msgs:
        raise BagError(f'{bag.path}: none of {names} in the bag (has {sorted(bag.topics())})')
    node = Node('fikm_play')
    started = time.monotonic()
    try:
        matched = {name: Matched() for name in {m.topic for m in msgs}}
        pubs = {name: node.create_publisher(
                    type(decode(next(m for m in msgs if m.topic == name))), name, 10,
                    event_callbacks=count.callbacks())
                for name, count in matched.items()}
        deadline = time.monotonic() + wait_s  # DDS discovery can take a few seconds
        while time.monotonic() < deadline and any(c.count == 0 for c in matched.values()):
            rclpy.spin_once(node, timeout_sec=0.05)
        missing = [name for name, c in matched.items() if c.count == 0]
        if missing:
            node.get_logger().warning(f'no subscriber matched on {missing} after {wait_s:g} s; '
                                      'publishing anyway')
        # The subscriber matches the publisher in turn, in about the same time or, when it
        # missed this participant's first announcements, at the next one (every 3 s here).
        time.sleep(max(1.0, DISCOVERY_S - (time.monotonic() - started)))
        why = dds_threads_fifo(priority)
        if why:
            node.get_logger().warning(f'--priority {priority}: normal scheduling ({why})')
        with fifo(priority):
            _publish(node, msgs, pubs, rate, restamp)
        return len(msgs)
    finally:
        node.destroy_node()


def _publish(node: Node, msgs: list, pubs: dict, rate: float, restamp: bool) -> None:
    """Publish msgs on pubs (by topic) with their recorded timing, sped up by rate."""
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
