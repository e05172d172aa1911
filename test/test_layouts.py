"""Reading by kept layout: the message the cursor reads, for every bag and random messages."""
import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from fikm_ros.msgs import layouts, plain
from fikm_ros.msgs.roles import ROLES, event, layout_event
from fikm_ros.paths import share_dir
from fikm_ros.record.bag import read_bag

JS, POSE = 'sensor_msgs/msg/JointState', 'geometry_msgs/msg/PoseStamped'
floats = st.floats(allow_nan=False, width=64)
names = st.lists(st.text(st.characters(codec='utf-8', exclude_characters='\x00'),
                         max_size=12), max_size=8)


@pytest.mark.parametrize('bag', sorted((share_dir() / 'bags').glob('*.mcap')),
                         ids=lambda p: p.stem)
def test_every_recorded_message_reads_as_the_cursor_reads_it(bag):
    """Every JointState and PoseStamped of the shipped bags, each read after the others."""
    raws = [r for r in read_bag(bag).messages if r.schema in layouts.LAYOUTS]
    assert raws
    for raw in raws:
        assert layouts.read(raw.schema, raw.data) == plain.read(raw.schema, raw.data), raw


@pytest.mark.parametrize('bag', sorted((share_dir() / 'bags').glob('*.mcap')),
                         ids=lambda p: p.stem)
def test_an_input_by_its_layout_is_the_event_of_the_message_read(bag):
    """Every JointState and PoseStamped of the shipped bags, as each input role takes it.

    By its kept layout (what fikm_node and replay do) the event is the one of the message
    read, float for float (repr: NaN and -0.0 too).
    """
    roles = [name for name, role in ROLES.items() if role.from_values is not None]
    by_layout = 0
    for raw in read_bag(bag).messages:
        for role in (r for r in roles if ROLES[r].schema == raw.schema):
            fast = layout_event(role, raw.schema, raw.data, raw.log_time)
            want = event(role, layouts.read(raw.schema, raw.data), raw.log_time)
            if fast is not None:
                by_layout += 1
                assert repr(fast) == repr(want), raw
    assert by_layout > 0


def _joint_state(name, position, velocity, sec=1, frame='base'):
    msg = JointState(name=name, position=position, velocity=velocity)
    msg.header.stamp, msg.header.frame_id = Time(sec=sec, nanosec=7), frame
    return serialize_message(msg)


@settings(max_examples=60, deadline=None)
@given(names, st.data())
def test_random_joint_states_of_one_layout_and_of_others(name, data):
    """Messages that share a layout and messages that change it read as by the cursor."""
    n = len(name)
    first = _joint_state(name, data.draw(st.lists(floats, min_size=n, max_size=n)), [])
    same = _joint_state(name, data.draw(st.lists(floats, min_size=n, max_size=n)), [],
                        sec=data.draw(st.integers(-2**31, 2**31 - 1)))
    other = _joint_state(data.draw(names), data.draw(st.lists(floats, max_size=8)),
                         data.draw(st.lists(floats, max_size=8)))
    for msg in (first, same, other, first, same):
        assert layouts.read(JS, msg) == plain.read(JS, msg)


@settings(max_examples=60, deadline=None)
@given(names, st.data())
def test_random_inputs_by_layout_are_the_events_of_the_messages_read(name, data):
    """Joint states and poses of any floats (NaN, inf, -0.0), by layout as read."""
    n, anything = len(name), st.floats(width=64)
    msgs = [(role, JS, _joint_state(name, data.draw(st.lists(anything, min_size=n, max_size=n)),
                                    data.draw(st.lists(anything, max_size=3))))
            for role in ('joint_states', 'joint_states')]
    for role in ('target_pose', 'device_pose', 'target_pose'):
        pose = PoseStamped()
        pose.header.stamp = Time(sec=data.draw(st.integers(-2**31, 2**31 - 1)), nanosec=9)
        p, o = pose.pose.position, pose.pose.orientation
        p.x, p.y, p.z, o.x, o.y, o.z, o.w = data.draw(st.lists(anything, min_size=7,
                                                                max_size=7))
        msgs.append((role, POSE, serialize_message(pose)))
    by_layout = 0
    for role, schema, msg in msgs * 2:
        fast = layout_event(role, schema, msg, 123_456_789)
        want = event(role, layouts.read(schema, msg), 123_456_789)
        by_layout += fast is not None
        assert fast is None or repr(fast) == repr(want)
    assert by_layout >= len(msgs)  # the second time round, every one


def test_a_changed_string_of_the_same_size_is_read_again():
    """The same layout with another joint name (same length) gives that name, not the kept."""
    a = _joint_state(['joint1', 'joint2'], [0.1, 0.2], [])
    b = _joint_state(['joint1', 'joint3'], [0.1, 0.2], [])
    c = _joint_state(['joint1'], [0.1], [0.3], frame='basex')  # frame 5 longer, one joint less
    assert len(a) == len(b)
    assert layouts.read(JS, a).name == ['joint1', 'joint2']
    assert layouts.read(JS, b).name == ['joint1', 'joint3']
    assert layouts.read(JS, c) == plain.read(JS, c)


def test_a_pose_reads_by_layout_and_bad_data_is_still_an_error():
    """Poses of one layout; a cut message raises ValueError as the cursor's read does."""
    msg = PoseStamped()
    msg.header.frame_id = 'base_link'
    for x in (0.1, -0.3):
        msg.pose.position.x, msg.pose.orientation.w = x, 1.0
        data = serialize_message(msg)
        assert layouts.read(POSE, data) == plain.read(POSE, data)
        assert layouts.read(POSE, data).pose.position.x == x
    with pytest.raises(ValueError, match='PoseStamped'):
        layouts.read(POSE, data[:len(data) // 2])
    bad = bytes([1]) + data[1:]  # another encapsulation, the same size
    with pytest.raises(ValueError):
        layouts.read(POSE, bad)
    assert layouts.read('std_msgs/msg/Empty', b'\x00\x01\x00\x00\x00') is None


def test_the_kept_layouts_are_bounded():
    """A stream whose frame keeps changing keeps at most MAX_LAYOUTS layouts."""
    for k in range(layouts.MAX_LAYOUTS + 10):
        data = _joint_state(['j'], [0.5], [], frame='f' * k)
        assert layouts.read(JS, data).header.frame_id == 'f' * k
    assert 0 < len(layouts._kept) <= layouts.MAX_LAYOUTS


@pytest.mark.parametrize('bag', sorted((share_dir() / 'bags').glob('*.mcap')),
                         ids=lambda p: p.stem)
def test_every_recorded_message_matches_itself_by_layout_and_no_other(bag):
    """matches() says what == of the read messages says: each against itself and the next."""
    raws = [r for r in read_bag(bag).messages if r.schema in layouts.VALUES]
    after, later = {}, {}  # each message's next of its type (itself for the last)
    for raw in reversed(raws):
        after[id(raw)] = later.get(raw.schema, raw)
        later[raw.schema] = raw
    by_layout = 0
    for raw in raws:
        other = after[id(raw)]
        layouts.read(raw.schema, raw.data)  # keeps its layout
        itself, next_one = plain.read(raw.schema, raw.data), plain.read(other.schema, other.data)
        assert layouts.matches(raw.schema, raw.data, itself) is True, raw
        same = layouts.matches(raw.schema, raw.data, next_one)
        assert same in (None, itself == next_one), (raw, other)
        by_layout += same is not None
    assert by_layout > len(raws) // 2  # most by layout: a stream keeps its layout


@settings(max_examples=80, deadline=None)
@given(names, st.data())
def test_a_message_that_differs_anywhere_does_not_match(name, data):
    """A stamp, a name, a frame, a float by one bit or a length moved: matches() is False."""
    n = len(name)
    position = data.draw(st.lists(floats, min_size=n, max_size=n))
    velocity = data.draw(st.lists(floats, max_size=3))
    wire = _joint_state(name, position, velocity)
    msg = layouts.read(JS, wire)
    layouts.read(JS, wire)
    assert layouts.matches(JS, wire, msg) is True
    changed = [plain.read(JS, _joint_state(name, position, velocity, sec=2)),
               plain.read(JS, _joint_state(name, position, velocity, frame='basf'))]
    if n:
        bumped = position.copy()
        bumped[-1] = math.nextafter(bumped[-1], 0.0 if bumped[-1] else 1.0)  # one bit
        renamed = name.copy()
        renamed[0] += 'x'
        changed += [plain.read(JS, _joint_state(name, bumped, velocity)),
                    plain.read(JS, _joint_state(renamed, position, velocity))]
    if velocity:  # the same count of floats, split otherwise between the two sequences
        changed.append(plain.read(JS, _joint_state(name + ['x'], position + velocity[:1],
                                                   velocity[1:])))
    for other in changed:
        assert other != msg
        assert layouts.matches(JS, wire, other) is False, other
