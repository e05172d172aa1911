"""Bad input never moves the arm (ROS-free): rejection, reach, singularity, random inputs."""
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.mapping import METHODS
from fikm_ros.robots import bundled_robots, load_robot
from fikm_ros.teleop.inputs import JointStateIn, JoyIn, PoseIn, TwistIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop

DT = 0.02
NAN, INF = float('nan'), float('inf')


def node_teleop(robot):
    """A Teleop with fikm_node's default parameters."""
    chain = load_robot(robot)
    params = dict(default_parameters('fikm_node'), robot=robot)
    return chain, Teleop(chain, teleop_config(params, chain))


def run(chain, teleop, target, cycles, q=None):
    """Close the loop over an ideal arm on a pose target; return the commands and states."""
    q = chain.home.astype(float).copy() if q is None else q
    commands, states = [q], []
    for k in range(cycles):
        t = 1.0 + k * DT
        teleop.handle(JointStateIn(t, tuple(chain.joint_names), tuple(q)))
        teleop.handle(PoseIn(t, t, '', tuple(target), (0.0, 0.0, 0.0, 1.0)))
        out = teleop.cycle(t)
        if out.command is not None:
            assert np.all(np.isfinite(out.command))
            q = out.command
        commands.append(q)
        states.append(out.state)
    return np.array(commands), states


@pytest.mark.parametrize('event, words', [
    (TwistIn(1.0, 1.0, '', (NAN, 0.0, 0.0), (0.0, 0.0, 0.0)), 'target_twist linear'),
    (TwistIn(1.0, 1.0, '', (0.0, 0.0, 0.0), (0.0, INF, 0.0)), 'target_twist angular'),
    (TwistIn(1.0, 1.0, 'camera', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), "'camera'"),
    (JoyIn(1.0, 1.0, (0.0, NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0, 0, 0, 0, 1, 0)), 'joy axes'),
    (JointStateIn(1.0, ('joint1', 'joint2'), (0.0, NAN)), "'joint2' is nan"),
    (JointStateIn(1.0, ('joint1', 'joint2'), (0.0,)), '2 names but 1 positions'),
])
def test_non_finite_inputs_are_rejected_whole(event, words):
    """NaN, infinity or a wrong frame anywhere rejects the message and keeps the target."""
    chain, teleop = node_teleop('arm_7dof')
    q = chain.home
    teleop.handle(JointStateIn(1.0, tuple(chain.joint_names), tuple(q)))
    goal = (0.25, -0.55, 0.55)
    teleop.handle(PoseIn(1.0, 1.0, '', goal, (0.0, 0.0, 0.0, 1.0)))
    why = teleop.handle(event)
    assert why is not None and words in why
    out = teleop.cycle(1.0)
    assert out.state == 'INPUT_REJECTED' and words in out.detail
    assert np.all(np.isfinite(out.command))
    np.testing.assert_array_equal(out.target.position, goal)
    assert np.all(np.abs(out.command - q) <= chain.velocity * DT + 1e-12)


def test_old_stamp_is_stale():
    """A pose whose stamp is older than target_timeout_s is stale on arrival."""
    chain, teleop = node_teleop('arm_7dof')
    teleop.handle(JointStateIn(10.0, tuple(chain.joint_names), tuple(chain.home)))
    teleop.handle(PoseIn(10.0, 9.0, '', (0.25, -0.55, 0.55), (0.0, 0.0, 0.0, 1.0)))
    out = teleop.cycle(10.0)
    assert out.state == 'STALE_TARGET' and '1.000 s old' in out.detail


@pytest.mark.parametrize('robot, target', [
    ('arm_7dof', (3.0, 0.0, 0.0)), ('planar_2dof', (0.0, 2.5, 0.0)),
    ('planar_4dof', (-1.0, 1.2, 0.0))])
def test_out_of_reach_stops_at_the_boundary(robot, target):
    """Out of reach: bounded steps toward it, then the arm stops still and says UNREACHABLE."""
    chain, teleop = node_teleop(robot)
    commands, states = run(chain, teleop, target, 400)
    steps = np.abs(np.diff(commands, axis=0))
    assert np.all(steps <= chain.velocity * DT + 1e-12)
    assert set(states[-50:]) == {'UNREACHABLE'}
    last = steps[-50:].sum(axis=0)
    assert np.all(last <= 0.02 * chain.velocity * DT * 50), last  # (nearly) still
    start = teleop.kinematics.fk(chain.home).position
    end = teleop.kinematics.fk(commands[-1]).position
    assert np.linalg.norm(end - np.array(target)) < np.linalg.norm(start - np.array(target))


def test_stretched_start_has_no_jump():
    """From the fully stretched (singular) start of the large step, no joint exceeds its limit."""
    chain, teleop = node_teleop('planar_2dof')
    commands, states = run(chain, teleop, (0.0, 1.5, 0.0), 100)
    assert np.all(np.abs(np.diff(commands, axis=0)) <= chain.velocity * DT + 1e-12)
    assert states[-1] in ('CONVERGED', 'TRACKING', 'UNREACHABLE')


@settings(max_examples=200, deadline=None)
@given(robot=st.sampled_from(bundled_robots()), method=st.sampled_from(METHODS),
       u=st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7),
       target=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
       scale=st.sampled_from([1e-9, 1e-3, 1.0, 1e3]))
def test_random_inputs_give_finite_limited_steps(robot, method, u, target, scale):
    """Any configuration and any target: the step is finite and inside the limits."""
    chain = load_robot(robot)
    lo, hi = np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi)
    q = lo + (hi - lo) * np.array(u[:chain.n])
    config = ControllerConfig(task=chain.task, method=method)
    rbs = None
    if method in ('fikm-direct', 'fikm-rules'):
        from fikm_ros.mapping import rulebases_for
        rbs = rulebases_for(chain, chain.task, method)
    controller = Controller(chain, config, rbs)
    result = controller.step(q, Target(np.array(target) * scale))
    assert np.all(np.isfinite(result.command)) and np.all(np.isfinite(result.velocity))
    assert np.all(np.abs(result.d_theta) <= chain.velocity * DT * (1 + 1e-9))
    inside = (result.command >= chain.lower - 1e-12) & (result.command <= chain.upper + 1e-12)
    assert np.all(inside)


@pytest.mark.parametrize('offset', [2.0, -2.0])
def test_clock_offset_is_named_and_receive_check_ignores_it(offset):
    """A stamp 2 s off its receive time holds, naming the clock offset; stamp_check receive
    judges by arrival instead and tracks."""
    from fikm_ros.teleop.params import default_parameters, teleop_config
    from fikm_ros.teleop.session import Teleop
    for check in ('stamp', 'receive'):
        chain = load_robot('arm_7dof')
        params = {**default_parameters('fikm_node'), 'stamp_check': check}
        teleop = Teleop(chain, teleop_config(params, chain))
        for k in range(5):
            t = 10.0 + 0.02 * k
            teleop.handle(JointStateIn(t, tuple(chain.joint_names), tuple(chain.home)))
            teleop.handle(PoseIn(t, t + offset, '', (0.25, -0.55, 0.55), (0.0, 0.0, 0.0, 1.0)))
            out = teleop.cycle(t)
        if check == 'stamp':
            assert out.state == 'STALE_TARGET' and f'stamped {offset:+.3f} s' in out.detail
            assert 'clock offset' in out.detail and out.command is None
        else:  # not held: it tracks the target, or has reached it
            assert out.state in ('TRACKING', 'CONVERGED') and out.command is not None, \
                out.detail
