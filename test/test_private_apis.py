"""The private APIs of libraries fikm_ros relies on, each behind one wrapper: still there.

If one of these fails after a library upgrade, the wrapper named in it is the one place
to change.
"""
import time

import numpy as np
import pytest


def test_rclpy_takes_a_raw_message_with_its_receive_time(monkeypatch):
    """nodes.events.take_message: Subscription.handle.take_message gives CDR and its info."""
    rclpy = pytest.importorskip('rclpy')
    from live_helpers import DOMAIN_ID
    from sensor_msgs.msg import JointState

    from fikm_ros.nodes.events import take_message
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN_ID))  # this run's own domain
    rclpy.init()
    try:
        node = rclpy.create_node('fikm_private_api_test')
        sub = node.create_subscription(JointState, 'private_api_test', lambda _m: None, 10,
                                       raw=True)
        pub = node.create_publisher(JointState, 'private_api_test', 10)
        taken = None
        for _ in range(200):
            time.sleep(0.01)
            pub.publish(JointState(name=['a'], position=[0.5]))
            taken = take_message(sub)
            if taken is not None:
                break
        assert taken is not None, 'no message taken in 200 tries'
        data, info = taken
        assert isinstance(data, bytes) and int(info['received_timestamp']) > 0
        assert np.isfinite(float(info['received_timestamp']))
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
