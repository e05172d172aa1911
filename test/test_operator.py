"""The operator's inputs in the core: spacemouse, clutched pose device, speed_scale."""
import numpy as np
import pytest
from test_teleop import IDENTITY, Loop

from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import axis_angle_matrix, matrix_to_quat
from fikm_ros.teleop.inputs import ClutchIn, DevicePoseIn, DeviceTwistIn, JoyIn, SpeedScaleIn
from fikm_ros.teleop.joy import JoyConfig, joy_to_twist

SPACENAV = JoyConfig().with_profile('spacenav')


def test_spacenav_profile_maps_six_axes_without_a_deadman():
    """spacenav_node's Joy: axes 0-5 are x, y, z, roll, pitch, yaw; no button needed."""
    axes = (0.5, -0.25, 1.0, 0.2, -0.4, 0.6)
    joy = joy_to_twist(SPACENAV, JoyIn(0.0, 0.0, axes, (0, 0)))
    assert joy.enabled
    band = 0.1  # the profile's deadband, rescaled so that full deflection stays full speed
    expect = [np.sign(a) * (abs(a) - band) / (1 - band) for a in axes]
    np.testing.assert_allclose(joy.linear, np.array(expect[:3]) * 0.2)
    np.testing.assert_allclose(joy.angular, np.array(expect[3:]) * 0.5)
    turbo = joy_to_twist(SPACENAV, JoyIn(0.0, 0.0, axes, (0, 1)))  # the right button
    np.testing.assert_allclose(turbo.linear, np.array(expect[:3]) * 0.6)


def test_deadband_zeroes_drift_and_keeps_full_deflection():
    cfg = JoyConfig(deadband=0.2).with_profile('spacenav')
    drift = joy_to_twist(cfg, JoyIn(0.0, 0.0, (0.15, -0.19, 0.0, 0.0, 0.0, 0.0), ()))
    np.testing.assert_array_equal(drift.linear, 0.0)
    full = joy_to_twist(cfg, JoyIn(0.0, 0.0, (1.0, -1.0, 0.0, 0.0, 0.0, 0.0), ()))
    np.testing.assert_allclose(full.linear, [0.2, -0.2, 0.0])


def test_unknown_profile_and_bad_deadband_are_refused():
    with pytest.raises(ConfigError, match='spacenav'):
        JoyConfig().with_profile('ps5')
    with pytest.raises(ConfigError, match='joy.deadband'):
        JoyConfig(deadband=1.5).validate()


def test_spacemouse_joy_moves_the_tip_along_the_pushed_axis():
    """Synthetic spacenav Joy messages through the loop: +x on the cap moves the tip +x."""
    loop = Loop(joy=SPACENAV)
    start = loop.ee()
    for _ in range(50):
        loop.send(JoyIn, 0.0, (1.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0, 0))
        loop.cycle()
    moved = loop.ee() - start
    assert moved[0] > 0.1 and abs(moved[1]) < 0.02 and abs(moved[2]) < 0.02
    for _ in range(20):  # the cap springs back: zero axes, the arm stops
        loop.send(JoyIn, 0.0, (0.0,) * 6, (0, 0))
        loop.cycle()
    still = loop.ee()
    for _ in range(10):
        loop.send(JoyIn, 0.0, (0.0,) * 6, (0, 0))
        loop.cycle()
    assert np.linalg.norm(loop.ee() - still) < 1e-3


@pytest.mark.parametrize('frame', ['base', 'tip'])
def test_unstamped_device_twist_is_taken_in_joy_frame(frame):
    """spacenav/twist (geometry_msgs/Twist, unstamped) moves along joy.frame's axes."""
    loop = Loop(robot='puma560', joy=JoyConfig(frame=frame))
    tip0 = loop.teleop.kinematics.fk(loop.q)
    for _ in range(25):
        loop.send(DeviceTwistIn, (0.1, 0.0, 0.0), (0.0, 0.0, 0.0))
        loop.cycle()
    moved = loop.ee() - tip0.position
    axis = np.array([1.0, 0.0, 0.0]) if frame == 'base' else tip0.rotation[:, 0]
    assert float(moved @ axis) / np.linalg.norm(moved) > 0.95


class Device:
    """A pose device in the base frame: where it is, and how it turned."""

    def __init__(self, loop, position=(0.5, 0.5, 0.5)):
        self.loop, self.p, self.r = loop, np.array(position, float), np.eye(3)

    def send(self):
        self.loop.send(DevicePoseIn, self.loop.t, '', tuple(self.p), tuple(matrix_to_quat(self.r)))


def _run(loop, device, cycles):
    for _ in range(cycles):
        device.send()
        loop.cycle()


def test_clutch_engage_move_release_reengage_without_a_jump():
    """Engaged: the target follows motion_scale x the device; released: it holds; engaged
    again, the arm does not move until the device does."""
    loop = Loop(robot='puma560', motion_scale=0.5)
    device = Device(loop)
    _run(loop, device, 5)
    assert loop.outputs[-1].state == 'NO_TARGET'  # not engaged yet: nothing moves
    start = loop.teleop.kinematics.fk(loop.q)
    loop.send(ClutchIn, True)
    _run(loop, device, 5)
    np.testing.assert_allclose(loop.ee(), start.position, atol=1e-6)  # engaging alone: no jump
    device.p += [0.10, 0.0, -0.04]
    device.r = axis_angle_matrix(np.array([0.0, 0.0, 1.0]), 0.2)
    _run(loop, device, 100)
    np.testing.assert_allclose(loop.ee(), start.position + 0.5 * np.array([0.10, 0.0, -0.04]),
                               atol=1e-3)
    def angle(r):
        return np.degrees(np.arccos(np.clip((np.trace(r @ start.rotation.T) - 1) / 2, -1, 1)))
    assert angle(loop.outputs[-1].target.rotation) == pytest.approx(11.46, abs=0.01)  # 0.2 rad
    assert angle(loop.teleop.kinematics.fk(loop.q).rotation) > 4.0  # the arm turns towards it
    loop.send(ClutchIn, False)  # released: the device moves, the target holds
    held, target = loop.ee(), loop.outputs[-1].target
    device.p += [-0.3, 0.2, 0.1]
    _run(loop, device, 30)
    np.testing.assert_array_equal(loop.outputs[-1].target.position, target.position)
    np.testing.assert_allclose(loop.ee(), held, atol=1e-4)  # still closing on its turn
    assert loop.outputs[-1].state in ('CONVERGED', 'TRACKING')
    held = loop.ee()
    loop.send(ClutchIn, True)  # engaged again far from where it was released: no jump
    commands = []
    for _ in range(10):
        device.send()
        commands.append(loop.cycle().command)
    assert max(np.max(np.abs(c - commands[0])) for c in commands) < 1e-4
    device.p += [0.0, 0.02, 0.0]  # and it moves on from where the arm is
    _run(loop, device, 100)
    np.testing.assert_allclose(loop.ee(), held + [0.0, 0.01, 0.0], atol=1e-3)


def test_a_joystick_button_works_the_clutch():
    loop = Loop(robot='puma560', clutch_button=0)
    device = Device(loop)
    loop.send(JoyIn, 0.0, (), (1,))  # pressed: engaged
    _run(loop, device, 3)
    start = loop.ee()
    device.p += [0.05, 0.0, 0.0]
    _run(loop, device, 100)
    assert loop.ee()[0] - start[0] == pytest.approx(0.05, abs=1e-3)
    loop.send(JoyIn, 0.0, (), (0,))  # released
    device.p += [0.05, 0.0, 0.0]
    _run(loop, device, 30)
    assert loop.ee()[0] - start[0] == pytest.approx(0.05, abs=1e-3)


def test_speed_scale_scales_the_twist_and_the_joint_velocity_limits():
    full, half = Loop(), Loop()
    half.send(SpeedScaleIn, 0.5)
    for loop in (full, half):
        start = loop.ee()
        for _ in range(10):
            loop.send(DeviceTwistIn, (0.05, 0.0, 0.0), (0.0, 0.0, 0.0))
            loop.cycle()
        loop.moved = loop.ee() - start
    assert half.moved[0] == pytest.approx(0.5 * full.moved[0], rel=0.05)
    np.testing.assert_allclose(half.teleop.controller._limits[2], 0.5 * half.chain.velocity)
    assert half.send(SpeedScaleIn, 0.0) is not None  # out of (0, 1]: rejected, unchanged
    assert half.teleop.speed_scale == 0.5


def test_speed_scale_caps_a_pose_targets_joint_speed():
    loop = Loop()
    loop.send(SpeedScaleIn, 0.1)
    loop.pose(loop.ee() + [0.3, 0.0, 0.0], quat=IDENTITY)
    loop.cycle()
    speeds = []
    for _ in range(5):
        q0 = loop.q.copy()
        loop.cycle()
        speeds.append(np.max(np.abs(loop.q - q0) / loop.chain.velocity) / 0.02)
    assert max(speeds) <= 0.1 + 1e-9
