"""CDR written from plain messages: what rclpy and our readers decode, for random messages."""
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from fikm_ros.msgs import cdr, layouts, plain

floats = st.floats(width=64)  # NaN too: the writer packs any double as it is
doubles = st.lists(st.floats(allow_nan=False, width=64), max_size=9)
text = st.text(st.characters(codec='utf-8', exclude_characters='\x00'), max_size=14)
stamps = st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1))


def _stamped(ros, stamp, frame):
    ros.header.stamp, ros.header.frame_id = Time(sec=stamp[0], nanosec=stamp[1]), frame
    return ros


@settings(max_examples=80, deadline=None)
@given(stamps, text, st.lists(text, max_size=8), doubles, doubles, doubles)
def test_joint_states_decode_as_rclpy_writes_them(stamp, frame, names, position, velocity,
                                                  effort):
    """rclpy decodes our bytes to the message it would have sent; so do plain and layouts."""
    msg = plain.JointState(plain.Header(plain.Time(*stamp), frame), names, position, velocity,
                           effort)
    data = cdr.joint_state(msg)
    ros = _stamped(JointState(name=names, position=position, velocity=velocity,
                              effort=effort), stamp, frame)
    assert deserialize_message(data, JointState) == ros
    assert plain.read('sensor_msgs/msg/JointState', data) == msg
    assert layouts.read('sensor_msgs/msg/JointState', data) == msg
    again = plain.read('sensor_msgs/msg/JointState', serialize_message(ros))
    assert cdr.joint_state(again) == data  # read back from rclpy's bytes: the same bytes again


@settings(max_examples=60, deadline=None)
@given(stamps, text, st.lists(floats, min_size=7, max_size=7))
def test_pose_stamped_decodes_as_rclpy_writes_it(stamp, frame, v):
    msg = plain.PoseStamped(plain.Header(plain.Time(*stamp), frame), plain.Pose(
        plain.Vector3(*v[:3]), plain.Quaternion(*v[3:])))
    data = cdr.pose_stamped(msg)
    got = deserialize_message(data, PoseStamped)
    assert (got.header.stamp.sec, got.header.stamp.nanosec, got.header.frame_id) == \
        (*stamp, frame)
    p, o = got.pose.position, got.pose.orientation
    assert repr([p.x, p.y, p.z, o.x, o.y, o.z, o.w]) == repr(v)  # bits, NaN included
    assert layouts.read('geometry_msgs/msg/PoseStamped', data).header == msg.header


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(text, st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1)),
                max_size=3), st.integers(0, 2**32 - 1), doubles)
def test_float64_multi_arrays_decode_as_rclpy_writes_them(dims, offset, data):
    msg = plain.Float64MultiArray((tuple(dims), offset), data)
    written = cdr.float64_multi_array(msg)
    ros = Float64MultiArray(data=data, layout=MultiArrayLayout(dim=[
        MultiArrayDimension(label=lb, size=s, stride=st_) for lb, s, st_ in dims],
        data_offset=offset))
    assert deserialize_message(written, Float64MultiArray) == ros
    assert plain.read('std_msgs/msg/Float64MultiArray', written) == msg


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 255), text, text, text, st.lists(st.tuples(text, text), max_size=12))
def test_diagnostic_status_decodes_as_rclpy_writes_it(level, name, message, hardware, values):
    msg = plain.DiagnosticStatus(bytes([level]), name, message, hardware,
                                 [plain.KeyValue(k, v) for k, v in values])
    ros = DiagnosticStatus(level=bytes([level]), name=name, message=message,
                           hardware_id=hardware,
                           values=[KeyValue(key=k, value=v) for k, v in values])
    assert deserialize_message(cdr.diagnostic_status(msg), DiagnosticStatus) == ros


def test_every_output_type_the_node_writes_has_a_writer():
    """The recorded cycle outputs (but the trajectory, rclpy's) are all written here."""
    from fikm_ros.msgs.roles import CYCLE_OUTPUTS, ROLES
    recorded = {ROLES[r].schema for r in (*CYCLE_OUTPUTS, 'status') if ROLES[r].recorded}
    assert recorded <= set(cdr.WRITERS)


unit = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 * 10**9 - 1), st.lists(floats, min_size=6, max_size=6),  # int32 s
       st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=3,
                max_size=3), st.tuples(unit, unit, unit, unit))
def test_the_node_writes_the_messages_replay_and_the_simulator_build(ns, q, p, quat):
    """The command and poses as values: packed (fikm_node), they decode to the message
    ``from_output`` builds (the simulator's ROS one, replay's plain one), NaN included."""
    import numpy as np

    from fikm_ros.controller import Target
    from fikm_ros.kinematics.fk import Pose, PoseAt
    from fikm_ros.kinematics.transforms import quat_to_matrix
    from fikm_ros.msgs.convert import ROS, OutputContext
    from fikm_ros.msgs.roles import ROLES
    from fikm_ros.states import State
    from fikm_ros.teleop.output import CycleOutput
    rotation = quat_to_matrix(np.array(quat) / (np.linalg.norm(quat) or 1.0)) \
        if np.linalg.norm(quat) > 1e-3 else np.eye(3)
    pose = Pose(np.array(p), rotation)
    out = CycleOutput(1.0, State.TRACKING, 0, '', np.array(q[:3]), np.array(q[3:]),
                      PoseAt(None, np.array(q[:3]), pose),  # known: no FK to run
                      Target(np.array(p), rotation), 0.1, 1.0, False)
    names = ['a', 'bb', 'ccc']
    for role in ('joint_commands', 'ee_pose', 'target'):
        r = ROLES[role]
        values = r.values_out(out, OutputContext(names, 'base_link', ns, plain.PLAIN))
        commanding = all(np.isfinite(q))
        if role == 'joint_commands' and not commanding:
            assert values is None  # never a non-finite command
            continue
        data = cdr.pack(r.schema, values)
        assert layouts.values(r.schema, data) in (None, values)
        assert layouts.read(r.schema, data) == r.from_output(
            out, OutputContext(names, 'base_link', ns, plain.PLAIN))
        assert layouts.values(r.schema, data) == values  # the layout is kept by now
        ros = r.from_output(out, OutputContext(names, 'base_link', ns, ROS))
        assert serialize_message(deserialize_message(data, type(ros))) == \
            serialize_message(ros)
