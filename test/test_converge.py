"""FIKM iterated within the cycle (converge.py): it reaches the target, inside the limits."""
import re

import numpy as np
import pytest

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.converge import converge, rotation_error
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import axis_angle_matrix, rotation_vector
from fikm_ros.robots import load_robot
from fikm_ros.teleop.params import default_parameters, teleop_config


def _solve(chain, q0, goal, rotation, dt, position=True, velocity=True, iterations=50,
           band=0.0, wrist_speed=0.5):
    kin = Kinematics(chain)
    return converge(q0, goal, rotation, iterations, 1e-9, chain.lower, chain.upper,
                    chain.velocity, dt, position, velocity, 0.01, *kin.arrays,
                    kin.jacobian(q0, chain.task)[1].shape[0], band, wrist_speed)


@pytest.mark.parametrize('robot', ['arm_7dof', 'puma560', 'planar_4dof'])
def test_a_reachable_goal_is_reached_within_the_cycle(robot):
    """Unbounded by velocity, a goal 0.2 rad of joint motion away is reached to 1e-6."""
    chain = load_robot(robot)
    kin = Kinematics(chain)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q0 = chain.home + rng.uniform(-0.3, 0.3, chain.n)
        goal = kin.fk(q0 + rng.uniform(-0.2, 0.2, chain.n))
        step, used, held = _solve(chain, q0, goal.position, goal.rotation, 1.0, True, False)
        pose, jac = kin.jacobian(q0 + step, chain.task)
        error = np.concatenate([goal.position - pose.position,
                                rotation_vector(goal.rotation @ pose.rotation.T)])
        assert np.linalg.norm(error[:jac.shape[0]]) < 1e-6, (used, error)
        assert used <= 50 and not held


def test_the_step_stays_in_the_box_of_the_limits():
    """Each joint moves at most vmax dt, and never past its position limit less the margin."""
    chain = load_robot('arm_7dof')
    kin = Kinematics(chain)
    q0 = chain.home.copy()
    q0[1] = chain.upper[1] - 0.02  # near its upper limit
    far = kin.fk(q0).position + np.array([0.3, -0.2, -0.3])
    step, _, _ = _solve(chain, q0, far, np.eye(3), 0.02)
    assert np.all(np.abs(step) <= chain.velocity * 0.02 + 1e-12)
    assert np.all(q0 + step <= chain.upper - 0.01 + 1e-12)
    assert np.all(q0 + step >= chain.lower + 0.01 - 1e-12)


def test_rotation_error_is_the_log_map():
    """The compiled log map equals rotation_vector, near 0, in general and near pi."""
    rng = np.random.default_rng(1)
    out = np.empty(3)
    for angle in (1e-12, 1e-5, 0.3, 2.0, 3.0, np.pi - 1e-8):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        goal = axis_angle_matrix(axis, angle)
        other = rng.normal(size=3)
        rot = axis_angle_matrix(other / np.linalg.norm(other), 0.4)
        rotation_error(goal @ rot, rot, out)
        np.testing.assert_allclose(out, rotation_vector(goal), atol=1e-6)


def test_the_node_default_converges_where_the_paper_step_lags():
    """On a moving target the default (50 iterations) is within 1e-6 m of it after each
    cycle; one step a cycle (the paper's) lags it by millimetres."""
    chain = load_robot('arm_7dof')
    kin = Kinematics(chain)
    p = default_parameters('fikm_node')
    lag = {}
    for iterations in (50, 1):
        config = teleop_config({**p, 'iterations': iterations, 'acceleration_limits': []},
                               chain).controller
        controller = Controller(chain, config)
        q, start, worst = chain.home.copy(), kin.fk(chain.home).position, 0.0
        for k in range(100):
            goal = start + 0.05 * np.array([np.sin(k / 25), 1 - np.cos(k / 25), 0.0])
            q = controller.step(q, Target(goal)).command
            worst = max(worst, float(np.linalg.norm(kin.fk(q).position - goal)))
        lag[iterations] = worst
    assert lag[50] < 1e-6 < 1e-3 < lag[1], lag


def test_iterations_must_be_a_whole_number():
    with pytest.raises(Exception, match='iterations = 0 must be a whole number >= 1'):
        ControllerConfig(iterations=0).validate()


def test_the_wrist_band_leaves_a_slow_step_exact():
    """With the band on, a pose step whose joints stay under wrist_speed is the exact one, to
    the bit; one that needs a fast hand turn on the PUMA's wrist keeps every joint under it
    while the position stays within 0.01 mm."""
    chain = load_robot('puma560')
    kin = Kinematics(chain)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q0 = chain.home + rng.uniform(-0.3, 0.3, chain.n)
        goal = kin.fk(q0 + rng.uniform(-0.004, 0.004, chain.n))  # <= 0.2 rad/s at 50 Hz
        exact = _solve(chain, q0, goal.position, goal.rotation, 0.02)
        banded = _solve(chain, q0, goal.position, goal.rotation, 0.02, band=0.2)
        assert np.array_equal(exact[0], banded[0])
    q0 = np.array([0.35, 0.67, -2.09, 0.14, -0.02, 0.47])  # q5 near 0: joints 4 and 6 aligned
    pose = kin.fk(q0)
    turn = axis_angle_matrix(np.array([1.0, 0.0, 0.0]), 0.01) @ pose.rotation
    exact, _, _ = _solve(chain, q0, pose.position, turn, 0.02)
    banded, _, _ = _solve(chain, q0, pose.position, turn, 0.02, band=0.2)
    assert np.max(np.abs(exact)) > 0.5 * 0.02  # the exact turn races joints 4 and 6
    assert np.max(np.abs(banded)) <= 0.5 * 0.02 + 1e-12
    assert np.linalg.norm(kin.fk(q0 + banded).position - pose.position) < 1e-5  # 0.01 mm


@pytest.mark.parametrize('field, value, words', [
    ('wrist_band', -0.1, 'wrist_band = -0.1 must be in [0, pi]'),
    ('wrist_speed', 0.0, 'wrist_speed = 0.0 must be > 0')])
def test_bad_wrist_settings_are_named(field, value, words):
    with pytest.raises(Exception, match=re.escape(words)):
        ControllerConfig(task='pose', **{field: value}).validate()
