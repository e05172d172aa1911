"""What the nodes' executor waits on: QoS event handlers, and inputs taken by the cycle.

rclpy gives every publisher and subscription two default event handlers (incompatible QoS,
incompatible type), and its executor adds each to the wait set on every wake, in Python: at
fikm_node's 200 wakes a second (50 Hz cycle, 100 Hz joint states, 50 Hz targets) its 18
handlers cost more CPU than the whole control cycle. So outputs carry none (a subscriber with
an incompatible QoS or type warns on its own side); inputs an executor runs (sim_arm_node's)
keep only the one that explains silence on our side, a publisher offering an incompatible
QoS; and fikm_node's inputs are not waited on at all (:class:`PolledInputs`).
"""
import math
import time
from typing import Any

from rclpy.callback_groups import CallbackGroup
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import qos_policy_name_from_kind
from rclpy.subscription import Subscription


def output_events() -> PublisherEventCallbacks:
    """Return the (empty) event callbacks of an output publisher."""
    return PublisherEventCallbacks(use_default_callbacks=False)


def input_events(node: Node, topic: str) -> SubscriptionEventCallbacks:
    """Return event callbacks that warn when a publisher on topic offers an incompatible QoS."""
    def warn(event: Any) -> None:
        node.get_logger().warning(
            f'a publisher on {topic} offers an incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}): none of its messages '
            'will arrive')
    return SubscriptionEventCallbacks(incompatible_qos=warn, use_default_callbacks=False)


#: How often the polled inputs' publishers, and the outputs' subscribers, are counted [s].
COUNT_PERIOD_S = 0.1


class PolledInputs(CallbackGroup):
    """A callback group whose subscriptions the executor never waits on: the cycle takes them.

    Each executor wake costs about as much as a control cycle in rclpy's Python executor,
    and joint states alone come at 100 Hz or more. The cycle needs only what arrived since
    the last one, so fikm_node takes its inputs at the start of each cycle (:meth:`take`,
    in order of arrival) instead of waking for each message.

    These subscriptions carry no event handlers (:meth:`events`): with rmw_fastrtps a
    handler's wait-set entry is ready while its reader holds unread data, so between two
    cycles the executor would spin. A publisher whose QoS is incompatible still says so on
    its own side (rclcpp and rclpy warn there by default).
    """

    def __init__(self) -> None:
        """Start with no subscriptions."""
        super().__init__()
        self.subscriptions: list[Subscription] = []
        self._published: list[Subscription] = []  # those with a publisher, at the last count
        self._heard: list[Subscription] = []  # those taken from: those, and the last count's
        self._counted = -math.inf  # when [s, monotonic]

    @staticmethod
    def events() -> SubscriptionEventCallbacks:
        """Return the (empty) event callbacks of a polled subscription."""
        return SubscriptionEventCallbacks(use_default_callbacks=False)

    def can_execute(self, entity: Any) -> bool:
        """Keep the subscriptions out of the executor's wait set."""
        return False

    def beginning_execution(self, entity: Any) -> bool:
        """Never let the executor run a subscription's callback."""
        return False

    def ending_execution(self, entity: Any) -> None:
        """Nothing to release."""

    def take(self) -> list[tuple[int, Subscription, Any]]:
        """Return every message waiting on the subscriptions, as (received ns, sub, msg).

        msg is what the subscription takes: its CDR bytes for a ``raw`` one. Sorted by the
        middleware's receive time (stable, so one topic keeps its order). A subscription
        with no publisher is skipped: a take costs tens of microseconds even when empty,
        and so does counting the publishers, so they are counted every
        :data:`COUNT_PERIOD_S` only (a new publisher's messages wait in its queue until then).
        One whose publishers have all gone is still taken from until the next count: what
        they sent before they left is in its queue (a publisher that sends its last message
        and exits lost it when the count came between that message and the next cycle: the
        last 3 of 30,000 poses of a 1 kHz stream, under load).
        """
        now = time.monotonic()
        if now - self._counted >= COUNT_PERIOD_S:
            heard = [s for s in self.subscriptions if s.get_publisher_count() > 0]
            self._heard = heard + [s for s in self._published if s not in heard]
            self._published, self._counted = heard, now
        out = []
        for sub in self._heard:
            while True:
                taken = take_message(sub)
                if taken is None:
                    break
                msg, info = taken
                out.append((int(info['received_timestamp']), sub, msg))
        out.sort(key=lambda item: item[0])
        return out


def take_message(sub: Subscription) -> tuple[Any, dict[str, Any]] | None:
    """Take one message waiting on sub without the executor: (message, info) or None.

    The one use of rclpy's private ``Subscription.handle.take_message`` (what its executor
    calls; ``info['received_timestamp']`` is the middleware's receive time [ns]). A test
    (test_private_apis.py) fails loudly if rclpy changes it.
    """
    with sub.handle:
        return sub.handle.take_message(sub.msg_type, sub.raw)


class Matched:
    """A publisher's matched event: how many subscriptions its DDS writer is matched with.

    ``get_subscription_count()`` reads the ROS graph, which can know of a subscription
    before the writer has matched its reader; what is published in between is lost. This
    count comes from the writer itself (the executor must spin for it to update).
    """

    def __init__(self) -> None:
        """Start at zero."""
        self.count = 0

    def __call__(self, info: Any) -> None:
        """Take the matched status of an event."""
        self.count = int(info.current_count)

    def callbacks(self) -> PublisherEventCallbacks:
        """Return the publisher event callbacks that keep this count."""
        return PublisherEventCallbacks(matched=self, use_default_callbacks=False)
