"""The one controller (controller.py): options, the step's invariants, states and limits."""
import numpy as np
import pytest

from fikm_ros.controller import CONVERGED, UNREACHABLE, Controller, ControllerConfig, Target
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.robots import load_robot


@pytest.mark.parametrize('options, names', [
    ({'method': 'newton'}, 'newton'), ({'rate_hz': 0.0}, 'rate_hz'),
    ({'loop': 'predicted'}, 'predicted'), ({'max_lead_s': -1.0}, 'max_lead_s'),
    ({'acceleration': (0.0,)}, 'acceleration'), ({'anticipate_s': -0.1}, 'anticipate_s'),
    ({'limit_margin': -0.01}, 'limit_margin'), ({'stall_cycles': 1}, 'stall_cycles'),
])
def test_bad_options_name_themselves(options, names):
    """Each bad option is a ConfigError whose message names it."""
    with pytest.raises(ConfigError, match=names):
        Controller(load_robot('arm_7dof'), ControllerConfig(**options))


@pytest.mark.parametrize('method', ['fikm', 'fikm-direct', 'dls', 'pinv', 'transpose'])
def test_zero_step_at_the_target(method):
    """At the target the step is zero and the state CONVERGED, for every method."""
    from fikm_ros.mapping import rulebases_for
    chain = load_robot('arm_7dof')
    q = chain.home + 0.1
    here = Kinematics(chain).fk(q).position
    c = Controller(chain, ControllerConfig(method=method), rulebases_for(chain, 'xyz', method))
    result = c.step(q, Target(here))
    assert result.state == CONVERGED
    np.testing.assert_allclose(result.d_theta, 0.0, atol=1e-12)
    np.testing.assert_array_equal(result.command, q)


def test_file_acceleration_limits_win():
    """A robot file's acceleration limit wins over the option; the option fills the rest."""
    chain = load_robot('planar_2dof')  # its DH file gives 100 rad/s² per joint
    np.testing.assert_array_equal(ControllerConfig(acceleration=(7.0,)).accelerations(chain),
                                  [100.0, 100.0])
    arm = load_robot('arm_7dof')  # none in its file
    np.testing.assert_array_equal(ControllerConfig(acceleration=(7.0,)).accelerations(arm),
                                  np.full(7, 7.0))
    with pytest.raises(ConfigError, match='one per'):
        ControllerConfig(acceleration=(1.0, 2.0)).accelerations(arm)


def test_commanded_loop_starts_from_its_command_within_the_lead():
    """The commanded loop steps from its last command, brought within max_lead of the arm."""
    chain = load_robot('arm_7dof')
    c = Controller(chain, ControllerConfig(loop='commanded', max_lead_s=0.1))
    q = chain.home.copy()
    far = Target(Kinematics(chain).fk(q).position + np.array([0.3, 0.0, 0.0]))
    first = c.step(q, far)
    second = c.step(q, far)  # the arm has not moved: the step starts from the command
    np.testing.assert_array_equal(second.start, first.command)
    for _ in range(30):
        result = c.step(q, far)
    assert np.all(np.abs(result.start - q) <= 0.1 * chain.velocity + 1e-12)


def test_stall_holds_unreachable():
    """An out-of-reach target ends in UNREACHABLE with the arm held (node-like options)."""
    chain = load_robot('planar_2dof')
    c = Controller(chain, ControllerConfig(task='xy', max_error=0.1, stall_cycles=25))
    q, target = chain.home + np.array([0.3, 0.3]), Target(np.array([3.0, 0.0, 0.0]))
    for _ in range(200):
        result = c.step(q, target)
        q = result.command
    assert result.state == UNREACHABLE and np.all(result.velocity == 0.0)
