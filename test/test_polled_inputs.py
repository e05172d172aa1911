"""fikm_node's polled inputs: what a publisher sent before it left is still taken."""
from fikm_ros.nodes import events
from fikm_ros.nodes.events import PolledInputs


class FakeSubscription:
    """A queue of (received ns, message), with a publisher count a test sets."""

    def __init__(self, publishers):
        self.publishers = publishers
        self.queue = []

    def get_publisher_count(self):
        return self.publishers


def test_the_last_messages_of_a_publisher_that_left_are_taken(monkeypatch):
    """Sent, then the publisher gone before the next cycle: the cycle after the count takes
    them; a subscription that never had a publisher is not taken from."""
    def take(sub):
        return (sub.queue.pop(0), {'received_timestamp': 0}) if sub.queue else None
    monkeypatch.setattr(events, 'take_message', take)
    clock = [100.0]
    monkeypatch.setattr(events.time, 'monotonic', lambda: clock[0])
    poses, silent = FakeSubscription(1), FakeSubscription(0)
    inputs = PolledInputs()
    inputs.subscriptions = [poses, silent]
    poses.queue.append('pose 1')
    assert [m for _, _, m in inputs.take()] == ['pose 1']
    poses.queue.append('pose 2')  # the last one sent: then its publisher exits
    poses.publishers = 0
    clock[0] += 2 * events.COUNT_PERIOD_S  # the count comes before the cycle that takes it
    assert [m for _, _, m in inputs.take()] == ['pose 2']
    clock[0] += 2 * events.COUNT_PERIOD_S  # gone at two counts: skipped
    poses.queue.append('never sent by anyone')
    silent.queue.append('nor this')
    assert inputs.take() == []
