"""Joint limits on a step, and the acceleration-limited command (limits.py, smoother.py)."""
import numpy as np
import pytest

from fikm_ros.controller import JOINT_LIMIT, Controller, ControllerConfig, Target
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.limits import limit_step
from fikm_ros.robots import load_robot
from fikm_ros.smoother import follow, stopping_speed

DT = 0.02


def _limit(chain, q, step):
    """Run limit_step with the chain's limits."""
    return limit_step(chain.lower, chain.upper, chain.velocity, np.asarray(q, float),
                      np.asarray(step, float), DT, True, True, 0.01)


def test_velocity_limit_keeps_direction():
    """Velocity limiting scales the whole step, so its direction is kept."""
    chain = load_robot('arm_7dof')
    step = np.array([1.0, -0.5, 0.2, 0.0, 0.1, 0.0, 0.3])
    out, _, _ = _limit(chain, np.zeros(7), step)
    assert np.max(np.abs(out) / (chain.velocity * DT)) == pytest.approx(1.0)
    np.testing.assert_allclose(out / np.linalg.norm(out), step / np.linalg.norm(step))


def test_position_limit_allows_moving_away():
    """A joint beyond its limit may move back but not further out; NaN steps become zero."""
    chain = load_robot('arm_7dof')
    q = np.zeros(7)
    q[1] = chain.upper[1] + 0.05
    out, _, at_limit = _limit(chain, q, [0, 0.01, 0, 0, 0, 0, np.nan])
    assert out[1] == 0.0 and at_limit and out[6] == 0.0
    back, _, _ = _limit(chain, q, [0, -0.01, 0, 0, 0, 0, 0])
    assert back[1] == pytest.approx(-0.01)


def test_stopping_speed_stops_within_the_distance():
    """Braking by a·dt a cycle from stopping_speed(d) covers at most d, and one step at most d."""
    for d in (1e-5, 1e-3, 0.05, 0.7):
        for a in (2.0, 10.0, 100.0):
            v, travelled = stopping_speed(d, a, DT), 0.0
            while v > 0:
                travelled += v * DT
                v = max(v - a * DT, 0.0)
            assert travelled <= d * (1 + 1e-9), (d, a)
    assert stopping_speed(0.0, 10.0, DT) == 0.0


def _limits(chain, a):
    """The positional arguments of follow after the goal velocity."""
    return chain.lower, chain.upper, chain.velocity, np.full(chain.n, a)


def test_follow_reaches_a_far_goal_within_the_acceleration_limit():
    """A far goal is reached without overshoot, the velocity changing by at most a·dt."""
    chain = load_robot('planar_2dof')
    q, v = np.zeros(2), np.zeros(2)
    goal, velocities = np.array([1.5, -0.8]), []
    for _ in range(200):
        follow(q, v, goal, goal, *_limits(chain, 20.0), DT, 0.01, False)
        velocities.append(v.copy())
        assert q[0] <= 1.5 + 1e-12 and q[1] >= -0.8 - 1e-12  # no overshoot
    changes = np.abs(np.diff(np.vstack([np.zeros(2), velocities]), axis=0))
    assert changes.max() <= 20.0 * DT + 1e-12
    np.testing.assert_allclose(q, goal, atol=1e-12)
    assert np.all(v == 0.0)


def test_follow_tracks_a_moving_goal_exactly():
    """A goal moving smoothly within the limits is followed exactly: q_s is q_c."""
    chain = load_robot('arm_7dof')
    q, v = np.zeros(7), np.zeros(7)
    for k in range(1, 100):
        goal = np.full(7, 0.001 * k * k * DT * DT)  # accelerating at 0.002 rad/s²
        previous = np.full(7, 0.001 * (k - 1) ** 2 * DT * DT)
        follow(q, v, goal, previous, *_limits(chain, 10.0), DT, 0.01, False)
        np.testing.assert_allclose(q, goal, atol=1e-12)


def test_brake_keeps_the_direction_and_the_limit():
    """Braking scales the whole velocity down, by at most a·dt per joint, to rest."""
    chain = load_robot('arm_7dof')
    q = np.zeros(7)
    v = np.array([1.0, -0.5, 0.2, 0.0, 0.1, 0.0, 0.3])
    direction = v / np.linalg.norm(v)
    while np.any(v != 0.0):
        before = v.copy()
        follow(q, v, q, q, *_limits(chain, 10.0), DT, 0.01, True)
        assert np.abs(v - before).max() <= 10.0 * DT + 1e-12
        if np.any(v != 0.0):
            np.testing.assert_allclose(v / np.linalg.norm(v), direction)


def test_a_joint_brakes_in_time_before_its_position_limit():
    """Driven at its limit at full speed, a joint stops inside it, braking at a, not clamped."""
    chain = load_robot('arm_7dof')
    q, v = np.zeros(7), np.zeros(7)
    goal = np.zeros(7)
    goal[0] = 10.0  # far beyond upper = 2.9
    braked = False
    for _ in range(300):
        before = v.copy()
        braked |= follow(q, v, goal, goal, *_limits(chain, 10.0), DT, 0.01, False)
        assert abs(v[0] - before[0]) <= 10.0 * DT + 1e-12
        assert q[0] <= chain.upper[0] - 0.01 + 1e-12
    assert braked and v[0] == 0.0 and q[0] == pytest.approx(chain.upper[0] - 0.01, abs=1e-3)


def _controller(**options):
    """A 7-DOF controller as the node runs it, at the node's default limits."""
    chain = load_robot('arm_7dof')
    config = ControllerConfig(max_error=0.1, stall_cycles=25, acceleration=(10.0,), **options)
    return chain, Controller(chain, config)


@pytest.mark.parametrize('loop', ['measured', 'commanded'])
def test_every_hold_and_new_target_stays_within_the_acceleration_limit(loop):
    """A far target, a hold mid-motion, a new target and a reset all change v by <= a·dt."""
    chain, controller = _controller(loop=loop)
    kin = Kinematics(chain)
    q = chain.home.copy()
    far = Target(kin.fk(q).position + np.array([0.3, 0.4, -0.2]))
    near = Target(kin.fk(q).position + np.array([-0.1, 0.0, 0.1]))
    velocities = []
    for k in range(120):
        if 30 <= k < 45:
            command, velocity = controller.brake(q)  # a hold (stale target, pause)
        else:
            if k == 45:
                controller.reset()  # what Teleop does on resuming
            result = controller.step(q, far if k < 70 else near)
            command, velocity = result.command, result.velocity
        velocities.append(velocity)
        q = command  # the ideal arm
    changes = np.abs(np.diff(np.vstack([np.zeros(7), velocities]), axis=0))
    assert changes.max() <= 10.0 * DT + 1e-9
    assert np.all(velocities[44] == 0.0)  # the hold came to rest


def test_unreachable_hold_brakes():
    """An unreachable target ends in the UNREACHABLE hold, braked within the limit."""
    chain, controller = _controller(loop='commanded')
    q = chain.home.copy()
    target = Target(np.array([3.0, 0.0, 0.5]))  # beyond the 1.5 m reach
    velocities, states = [], []
    for _ in range(300):
        result = controller.step(q, target)
        velocities.append(result.velocity)
        states.append(result.state)
        q = result.command
    changes = np.abs(np.diff(np.vstack([np.zeros(7), velocities]), axis=0))
    assert changes.max() <= 10.0 * DT + 1e-9
    assert states[-1] in ('UNREACHABLE', JOINT_LIMIT) and np.all(velocities[-1] == 0.0)
