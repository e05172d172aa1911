import numpy as np
import pytest

from fikm_ros.controller import ControllerConfig
from fikm_ros.fuzzy.generate import GenerationConfig
from fikm_ros.fuzzy.robot_rules import robot_rulebases
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.mapping import FikmRules, fikm_indirect, make_mapping
from fikm_ros.robots import load_robot
from fikm_ros.sim.simulate import prepare, simulate


def closed_form(dr, jac):
    r = np.abs(jac).sum(axis=1)
    c = np.abs(jac).sum(axis=0)
    return np.array([sum(jac[i, j] * dr[i] / r[i] for i in range(len(dr)) if r[i] > 1e-9)
                     / c[j] if c[j] > 1e-9 else 0.0 for j in range(jac.shape[1])])


def random_cases(name, count=20):
    chain = load_robot(name)
    kin = Kinematics(chain)
    rng = np.random.default_rng(2)
    for _ in range(count):
        _, jac = kin.jacobian(rng.uniform(-2, 2, chain.n), chain.task)
        yield chain, jac, rng.uniform(-0.08, 0.08, jac.shape[0])


def test_indirect_closed_form_is_eq29():
    """fikm_indirect computes (1/c_j) Σ_i J_ij dr_i / r_i (Eq. 28-29)."""
    for _, jac, dr in random_cases('arm_7dof'):
        np.testing.assert_allclose(fikm_indirect(dr, jac), closed_form(dr, jac), atol=1e-12)


def test_zero_column_gives_zero_step():
    """Eq. 30: c_j = 0 gives dθ_j = 0, and a zero row is skipped (r_i = 0)."""
    jac = np.array([[0.0, 1.0, 0.0], [0.0, 0.5, 0.0]])
    out = fikm_indirect(np.array([0.1, 0.1]), jac)
    assert out[0] == 0.0 and out[2] == 0.0 and out[1] > 0


def test_indirect_rule_base_equals_closed_form():
    """Evaluating the indirect rule base equals the closed form within the model's error."""
    chain = load_robot('arm_7dof')
    mapping = FikmRules(robot_rulebases(chain, 'xyz', 'indirect'))
    for _, jac, dr in random_cases('arm_7dof'):
        np.testing.assert_allclose(mapping(dr, jac), fikm_indirect(dr, jac), atol=1e-6)


@pytest.mark.parametrize('generator, tol_max', [('paper', 0.2), ('symmetric', 0.05)])
def test_direct_rule_base_tracks_like_indirect(generator, tol_max):
    """Closed loop, the direct model (Eq. 4, 25) tracks nearly as the indirect one (Sec. IV-B).

    The symmetric generator's finer model is closer to the closed form in e_max.
    """
    prep = prepare('arm7_line_10s')
    rbs = robot_rulebases(prep.chain, 'xyz', 'direct', GenerationConfig(generator=generator))
    direct = simulate(prep, ControllerConfig(method='fikm-direct'), rbs).metrics
    indirect = simulate(prep, ControllerConfig(method='fikm')).metrics
    assert direct.e_avg == pytest.approx(indirect.e_avg, rel=0.1)
    assert direct.e_max == pytest.approx(indirect.e_max, rel=tol_max)


@pytest.mark.parametrize('method', ['fikm', 'pinv', 'dls', 'transpose'])
def test_step_reduces_error(method):
    """Every mapping's step moves the end-effector toward a small target offset."""
    mapping = make_mapping(method)
    for _, jac, dr in random_cases('arm_7dof'):
        d_theta = mapping(dr, jac)
        assert float((jac @ d_theta) @ dr) > 0
        np.testing.assert_allclose(mapping(np.zeros_like(dr), jac), 0.0, atol=1e-15)
