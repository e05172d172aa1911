"""Replay's plain messages: read from CDR, they equal what rclpy reads, field by field."""
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, TwistStamped
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension

from fikm_ros.msgs import plain


def _as_plain(msg):
    """Return a ROS message as nested Python values."""
    if hasattr(msg, 'get_fields_and_field_types'):
        return {f: _as_plain(getattr(msg, f)) for f in msg.get_fields_and_field_types()}
    if isinstance(msg, (list, tuple)) or hasattr(msg, 'tolist'):
        return [_as_plain(v) for v in msg]
    return msg


def _ours(obj):
    """Return a plain object as nested Python values (the layout as ROS names it)."""
    if isinstance(obj, plain.Float64MultiArray):
        dims, offset = obj.layout
        return {'layout': {'dim': [{'label': a, 'size': b, 'stride': c} for a, b, c in dims],
                           'data_offset': offset}, 'data': list(obj.data)}
    if hasattr(obj, '__slots__') and not isinstance(obj, (list, tuple)):
        return {f: _ours(getattr(obj, f)) for f in obj.__slots__}
    if isinstance(obj, list):
        return [_ours(v) for v in obj]
    return obj


def _samples():
    js = JointState(name=['joint1', 'a_much_longer_joint_name', 'j'],
                    position=[0.1, -2.5, 3e-9], velocity=[1.0, 2.0, -0.0], effort=[])
    js.header.stamp, js.header.frame_id = Time(sec=1_797_000_000, nanosec=123_456_789), 'base'
    pose = PoseStamped()
    pose.header.frame_id = 'base_link'
    pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 0.2, -0.6, 0.6
    pose.pose.orientation.x, pose.pose.orientation.w = 0.6, 0.8
    twist = TwistStamped()
    twist.header.frame_id = 'tool'
    twist.twist.linear.x, twist.twist.angular.z = 0.1, -0.5
    joy = Joy(axes=[0.5, -1.0, 0.25], buttons=[0, 1, 1, 0, 1])
    array = Float64MultiArray(data=[1.5, -2.5])
    array.layout.dim = [MultiArrayDimension(label='joints', size=2, stride=2)]
    array.layout.data_offset = 3
    return [js, pose, twist, joy, array, Bool(data=True), JointState()]


@pytest.mark.parametrize('msg', _samples(), ids=lambda m: type(m).__name__)
def test_plain_read_equals_rclpy(msg):
    """Each recorded type reads to the values rclpy reads (names, floats bit for bit)."""
    schema = f'{type(msg).__module__.split(".")[0]}/msg/{type(msg).__name__}'
    data = serialize_message(msg)
    ours = plain.read(schema, data)
    assert _ours(ours) == _as_plain(deserialize_message(data, type(msg)))


def test_unknown_type_is_left_to_rclpy_and_truncation_is_an_error():
    """Another type gives None; a cut message raises ValueError naming the type."""
    assert plain.read('std_msgs/msg/Empty', b'\x00\x01\x00\x00\x00') is None
    data = serialize_message(_samples()[0])
    with pytest.raises(ValueError, match='JointState'):
        plain.read('sensor_msgs/msg/JointState', data[:len(data) // 2])
