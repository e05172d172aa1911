"""The operator's inputs live over DDS: spacemouse, unstamped twist, clutch, speed_scale."""
import numpy as np
import pytest

pytest.importorskip('rclpy')

from geometry_msgs.msg import PoseStamped, Twist  # noqa: E402
from live_helpers import DOMAIN_ID, ee_now, joy_msg, pose_msg, stream  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from sensor_msgs.msg import Joy  # noqa: E402
from std_msgs.msg import Bool  # noqa: E402

from fikm_ros.live.session import LiveRun  # noqa: E402
from fikm_ros.record.bag import read_bag  # noqa: E402
from fikm_ros.record.replay import replay  # noqa: E402
from fikm_ros.sim.simulate import prepare  # noqa: E402


@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    return tmp_path_factory.mktemp('operator') / 'operator.mcap'


@pytest.fixture(scope='module')
def live(recording):
    """fikm_node with the spacenav profile and a clutch scale of 0.5, recorded.

    twist_timeout_s is the pose's 0.5 s here: the distances compared are speed_scale's, and a
    loaded machine can stall the test's own stream for 0.1 s, which brakes the arm (the
    timeout has its own test, in test_live.py).
    """
    params = {'joy.profile': 'spacenav', 'motion_scale': 0.5, 'record_path': str(recording),
              'twist_timeout_s': 0.5}
    with LiveRun(prepare('arm7_line_10s'), DOMAIN_ID, params) as run:
        run.wait_ready()
        assert run.monitor.spin_until(lambda: bool(run.monitor.ee), 10.0), \
            f'no end-effector pose in 10 s, state {run.monitor.last_state()!r}'
        run.params = AsyncParameterClient(run.monitor, 'fikm_node')
        assert run.params.wait_for_services(10.0)
        yield run
    assert all(code in (0, -2) for code in run.codes.values()), run.codes


def set_param(live, name, value):
    """Set a parameter of fikm_node with a real parameter client; return the result."""
    future = live.params.set_parameters([Parameter(name, value=value)])
    assert live.monitor.spin_until(future.done, 5.0), f'set_parameters {name}: no answer in 5 s'
    return future.result().results[0]


def get_param(live, name):
    future = live.params.get_parameters([name])
    assert live.monitor.spin_until(future.done, 5.0), f'get_parameters {name}: no answer in 5 s'
    return future.result().values[0].double_value


def twist(linear):
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.linear.z = (float(v) for v in linear)
    return msg


def test_spacenav_joy_moves_the_tip(live):
    """sensor_msgs/Joy as spacenav_node publishes it (6 axes, 2 buttons), no deadman."""
    m = live.monitor
    start = ee_now(m)
    stream(m, m.publisher(Joy, 'joy'), lambda: joy_msg(m, [0.6, 0, 0, 0, 0, 0], [0, 0]), 1.0)
    stream(m, m.publisher(Joy, 'joy'), lambda: joy_msg(m, [0.0] * 6, [0, 0]), 0.5)
    moved = ee_now(m) - start
    assert moved[0] > 0.05 and abs(moved[1]) < 0.01 and abs(moved[2]) < 0.01, moved


def test_speed_scale_is_set_at_run_time_and_checked(live):
    """speed_scale: set with a parameter client while the node runs; refused out of (0, 1]
    with its range; a whole number is taken; the other parameters stay read-only."""
    ok = set_param(live, 'speed_scale', 0.5)
    assert ok.successful, ok.reason
    assert get_param(live, 'speed_scale') == 0.5
    for bad in (1.5, 0.0, -0.2):
        result = set_param(live, 'speed_scale', bad)
        assert not result.successful
        assert '(0, 1]' in result.reason or 'Max: 1.0' in result.reason, result.reason
    assert get_param(live, 'speed_scale') == 0.5
    whole = set_param(live, 'speed_scale', 1)  # `ros2 param set /fikm_node speed_scale 1`
    assert whole.successful, whole.reason
    assert get_param(live, 'speed_scale') == 1.0
    rate = set_param(live, 'rate_hz', 10.0)
    assert not rate.successful and 'read-only' in rate.reason


def _median_tip_speed(monitor, since_ns):
    """The median speed [m/s] of the tip between the node's cycles stamped since since_ns.

    Per cycle, on the cycles' own stamps (~/ee_pose): a loaded machine that starves the
    test's publisher past twist_timeout_s brakes the arm for a moment, which a distance over
    the stream's wall time counted (7.9 cm where 10 were asked, in a run under a 2-core
    load); the median is the speed the arm was jogged at.
    """
    samples = [(t, p) for t, p in monitor.ee if t >= since_ns]
    assert len(samples) >= 10, f'{len(samples)} ~/ee_pose samples while jogging'
    t = np.array([s[0] for s in samples], dtype=float) * 1e-9
    p = np.array([s[1] for s in samples])
    return float(np.median(np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(t)))


def test_speed_scale_halves_the_spacemouse_twist(live):
    """spacenav/twist (geometry_msgs/Twist, unstamped) at 0.1 m/s: the tip at 0.1 m/s at
    speed_scale 1, at half that at 0.5."""
    m = live.monitor
    pub = m.publisher(Twist, 'spacenav/twist')
    speed = {}
    for scale in (1.0, 0.5):
        assert set_param(live, 'speed_scale', scale).successful
        stream(m, pub, lambda: twist((0.1, 0.0, 0.0)), 0.3)  # up to speed
        since = int(m.get_clock().now().nanoseconds)
        stream(m, pub, lambda: twist((0.1, 0.0, 0.0)), 0.7)
        speed[scale] = _median_tip_speed(m, since)
        stream(m, pub, lambda: twist((0.0, 0.0, 0.0)), 0.5)
    assert speed[1.0] == pytest.approx(0.1, rel=0.15), speed
    assert speed[0.5] == pytest.approx(speed[1.0] / 2, rel=0.15), speed


def test_clutch_moves_by_half_the_device_and_re_engages_without_a_jump(live):
    m = live.monitor
    device = m.publisher(PoseStamped, 'device_pose')
    clutch = m.publisher(Bool, 'clutch')
    hand = np.array([1.0, 1.0, 1.0])  # the device's own workspace: far from the arm
    start = ee_now(m)

    def hold(seconds, engaged):
        clutch.publish(Bool(data=engaged))
        stream(m, device, lambda: pose_msg(m, hand), seconds)
    hold(0.5, True)
    assert np.linalg.norm(ee_now(m) - start) < 1e-3  # engaging: no jump to the device
    hand = hand + [0.1, 0.0, 0.0]
    hold(1.5, True)
    np.testing.assert_allclose(ee_now(m) - start, [0.05, 0.0, 0.0], atol=2e-3)
    held = ee_now(m)
    hand = hand + [0.0, 0.3, 0.0]
    hold(1.0, False)  # released: the device moves, the arm holds
    np.testing.assert_allclose(ee_now(m), held, atol=1e-3)
    m.clear()
    hold(1.0, True)  # engaged again 0.3 m away: no jump
    steps = np.diff(np.array([c[3] for c in m.commands]), axis=0)
    assert np.max(np.abs(steps)) < 1e-3
    np.testing.assert_allclose(ee_now(m), held, atol=1e-3)


def test_the_recording_replays_exactly(live, recording):
    """Everything above, the parameter changes included, replays bit for bit."""
    live.procs.stop('fikm_node')
    r = replay(read_bag(recording))
    assert r.matches, r.first_mismatch
    assert r.cycles > 200
