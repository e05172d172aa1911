"""The teleoperation loop (ROS-free): holding, rejection, joystick, pause, reset, determinism."""
import numpy as np
import pytest

from fikm_ros.errors import ConfigError
from fikm_ros.robots import load_robot
from fikm_ros.teleop.inputs import JointStateIn, JoyIn, PauseIn, PoseIn, ResetIn, TwistIn
from fikm_ros.teleop.joy import JoyConfig, joy_to_twist, twist_to_joy
from fikm_ros.teleop.session import Teleop, TeleopConfig

DT = 0.02
IDENTITY = (0.0, 0.0, 0.0, 1.0)


class Loop:
    """A Teleop closed over an ideal arm: joint states are the last command."""

    def __init__(self, robot='arm_7dof', **options):
        self.chain = load_robot(robot)
        self.teleop = Teleop(self.chain, TeleopConfig(base_frame=self.chain.base_frame,
                                                      **options))
        self.q = self.chain.home.astype(float).copy()
        self.t = 1.0
        self.outputs = []

    def ee(self):
        return self.teleop.kinematics.fk(self.q).position

    def send(self, event_type, *fields):
        return self.teleop.handle(event_type(self.t, *fields))

    def cycle(self, states=True):
        if states:
            self.teleop.handle(JointStateIn(self.t, tuple(self.chain.joint_names),
                                            tuple(self.q)))
        out = self.teleop.cycle(self.t)
        if out.command is not None:
            assert np.all(np.isfinite(out.command))
            self.q = out.command
        self.outputs.append(out)
        self.t += DT
        return out

    def pose(self, position, frame='', quat=IDENTITY):
        return self.send(PoseIn, self.t, frame, tuple(position), quat)


def test_no_target_holds_once():
    """Without a target the measured position is commanded once, then nothing."""
    loop = Loop()
    first, second = loop.cycle(), loop.cycle()
    assert first.state == second.state == 'NO_TARGET'
    np.testing.assert_array_equal(first.command, loop.chain.home)
    assert second.command is None


def test_pose_target_converges_and_goes_stale():
    """A pose target is reached within 1 mm; without new targets it goes stale and holds."""
    loop = Loop()
    goal = loop.ee() + np.array([0.05, 0.05, -0.05])
    for _ in range(100):
        loop.pose(goal)
        loop.cycle()
    assert np.linalg.norm(loop.ee() - goal) < 1e-3
    states = [loop.cycle().state for _ in range(30)]
    assert states[-1] == 'STALE_TARGET'
    assert [o.command is not None for o in loop.outputs[-30:]].count(True) <= 26


@pytest.mark.parametrize('position, frame, quat, words', [
    ((np.nan, 0.0, 0.5), '', IDENTITY, 'non-finite'),
    ((0.3, 0.0, 0.5), 'world', IDENTITY, "'world', which the robot model does not have "
     '(frames: base_link, link1'),
    ((0.3, 0.0, 0.5), '', (0.0, 0.0, 0.0, 0.0), 'zero quaternion'),
    ((0.3, 0.0, 0.5), '', (0.0, np.inf, 0.0, 1.0), 'non-finite'),
])
def test_bad_pose_is_rejected_and_previous_target_stays(position, frame, quat, words):
    """A bad pose is rejected whole with a message naming what was wrong."""
    loop = Loop()
    goal = loop.ee() + np.array([0.02, 0.0, 0.0])
    loop.pose(goal)
    loop.cycle()
    why = loop.pose(position, frame, quat)
    assert why is not None and words in why
    out = loop.cycle()
    assert out.state == 'INPUT_REJECTED' and words in out.detail
    np.testing.assert_array_equal(out.target.position, goal)


def test_non_unit_quaternion_is_normalised():
    """A non-unit quaternion is accepted as its normalised rotation."""
    loop = Loop('puma560')
    assert loop.pose(loop.ee(), quat=(0.0, 0.0, 0.0, 3.0)) is None
    np.testing.assert_allclose(loop.cycle().target.rotation, np.eye(3))


def test_joint_states_by_name_with_extra_and_missing_joints():
    """Joint states match by name; extra joints are ignored; a missing one stops commands."""
    loop = Loop()
    names = list(reversed(loop.chain.joint_names)) + ['gripper']
    q = np.linspace(0.1, 0.7, 7)
    loop.teleop.handle(JointStateIn(loop.t, tuple(names), tuple(list(q[::-1]) + [9.0])))
    out = loop.cycle(states=False)
    np.testing.assert_array_equal(out.command, q)
    partial = Loop()
    partial.teleop.handle(JointStateIn(partial.t, ('joint1', 'joint2'), (0.0, 0.0)))
    out = partial.cycle(states=False)
    assert out.state == 'NO_JOINT_STATES' and 'joint3' in out.detail and out.command is None
    assert 'positions' in partial.teleop.handle(JointStateIn(0.0, ('joint1',), ()))


def test_stale_joint_states_stop_commands():
    """Joint states older than the timeout give STALE_JOINT_STATES and no command."""
    loop = Loop()
    loop.pose(loop.ee())
    loop.cycle()
    loop.t += 1.0
    loop.pose(loop.ee())
    out = loop.cycle(states=False)
    assert out.state == 'STALE_JOINT_STATES' and out.command is None


def test_twist_moves_along_the_commanded_direction():
    """A twist moves the end-effector along it, about v t."""
    loop = Loop()
    start = loop.ee()
    for _ in range(50):
        loop.send(TwistIn, loop.t, '', (0.0, 0.05, 0.0), (0.0, 0.0, 0.0))
        loop.cycle()
    moved = loop.ee() - start
    assert moved[1] > 0.04 and np.linalg.norm(moved[[0, 2]]) < 0.005


def test_twist_target_leads_by_at_most_the_limit():
    """An integrated twist target never runs more than twist_max_lead_m ahead of the arm."""
    loop = Loop(twist_max_lead_m=0.01)
    for _ in range(20):
        loop.send(TwistIn, loop.t, '', (0.0, 0.0, 5.0), (0.0, 0.0, 0.0))
        out = loop.cycle()
        assert np.linalg.norm(out.target.position - out.ee_pose.position) <= 0.01 + 1e-12


def test_joystick_deadman():
    """With the deadman held the stick moves the arm; released, the arm holds."""
    loop = Loop()
    joy = JoyConfig()
    axes, buttons = twist_to_joy(joy, np.array([0.1, 0.0, 0.0]), np.zeros(3))
    start = loop.ee()
    for _ in range(25):
        loop.send(JoyIn, loop.t, tuple(axes), tuple(buttons))
        loop.cycle()
    assert loop.ee()[0] - start[0] > 0.03
    released = [0] * len(buttons)
    held_at = loop.q.copy()
    for _ in range(10):
        loop.send(JoyIn, loop.t, tuple(axes), tuple(released))
        out = loop.cycle()
        assert out.state == 'NO_TARGET' and 'deadman' in out.detail
    np.testing.assert_array_equal(loop.q, held_at)


def test_joy_mapping_round_trip_and_errors():
    """twist_to_joy is the inverse of joy_to_twist; turbo scales; bad messages are named."""
    joy = JoyConfig()
    v, w = np.array([0.1, -0.05, 0.2]), np.array([0.1, 0.0, -0.3])
    axes, buttons = twist_to_joy(joy, v, w)
    back = joy_to_twist(joy, JoyIn(0.0, 0.0, tuple(axes), tuple(buttons)))
    np.testing.assert_allclose(back.linear, v)
    np.testing.assert_allclose(back.angular, w)
    buttons[joy.enable_turbo_button] = 1
    turbo = joy_to_twist(joy, JoyIn(0.0, 0.0, tuple(axes), tuple(buttons)))
    np.testing.assert_allclose(turbo.linear, v * joy.scale_linear_turbo / joy.scale_linear)
    with pytest.raises(ConfigError, match='full deflection'):
        twist_to_joy(joy, np.array([1.0, 0.0, 0.0]), np.zeros(3))
    assert 'axis 4' in Loop().send(JoyIn, 0.0, (0.0, 0.0), (1,) * 6)


def test_pause_holds_and_resume_does_not_jump():
    """Pause commands the measured position once; resume continues from it within limits."""
    loop = Loop()
    goal = loop.ee() + np.array([0.2, 0.1, -0.2])
    for _ in range(10):
        loop.pose(goal)
        loop.cycle()
    loop.send(PauseIn, True)
    paused_at = loop.q.copy()
    for _ in range(5):
        loop.pose(goal)
        out = loop.cycle()
        assert out.state == 'PAUSED'
    np.testing.assert_array_equal(loop.q, paused_at)
    loop.send(PauseIn, False)
    loop.pose(goal)
    out = loop.cycle()
    assert np.all(np.abs(out.command - paused_at) <= loop.chain.velocity * DT + 1e-12)


def test_reset_targets_the_current_pose():
    """Reset makes the current pose the target: the arm stays where it is."""
    loop = Loop()
    for _ in range(5):
        loop.pose(loop.ee() + np.array([0.1, 0.0, 0.0]))
        loop.cycle()
    loop.send(ResetIn)
    here = loop.ee()
    out = loop.cycle()
    np.testing.assert_array_equal(out.target.position, here)


def test_same_inputs_same_commands_bit_for_bit():
    """Two loops fed the same events produce identical commands (replay is exact)."""
    runs = []
    for _ in range(2):
        loop = Loop()
        goal = loop.ee() + np.array([0.1, -0.1, 0.1])
        for k in range(60):
            if k % 3 == 0:
                loop.pose(goal + 0.001 * k)
            loop.cycle()
        runs.append(np.array([o.command for o in loop.outputs if o.command is not None]))
    assert runs[0].tobytes() == runs[1].tobytes()


def test_bad_options_are_named():
    """Bad loop options raise ConfigError naming the option."""
    chain = load_robot('arm_7dof')
    with pytest.raises(ConfigError, match='target_timeout_s'):
        Teleop(chain, TeleopConfig(target_timeout_s=-1.0))
    with pytest.raises(ConfigError, match='joy.scale_linear'):
        Teleop(chain, TeleopConfig(joy=JoyConfig(scale_linear=0.0)))
