import numpy as np
import pytest

from fikm_ros.fuzzy.generate import GenerationConfig, data_table, generate, inference_error
from fikm_ros.fuzzy.membership import memberships
from fikm_ros.fuzzy.robot_rules import robot_rulebases
from fikm_ros.fuzzy.rulebase import RuleBase, load_rulebases, save_rulebases
from fikm_ros.fuzzy.table_ii import compare, table_ii
from fikm_ros.robots import bundled_robots, load_robot

SYMMETRIC = GenerationConfig(generator='symmetric')


@pytest.fixture(scope='module')
def direct():
    return generate('direct', 1.5)


def test_memberships_sum_to_one():
    """Triangular functions of any partition sum to 1 across (and beyond) the range."""
    breaks = np.array([-1.5, -0.2, 0.0, 0.3, 1.5])
    x = np.linspace(-2, 2, 401)
    k, t = memberships(breaks, x)  # the two functions that are non-zero at each x
    truth = np.zeros((len(x), len(breaks)))
    truth[np.arange(len(x)), k] = 1.0 - t
    truth[np.arange(len(x)), k + 1] += t
    assert np.all((truth >= 0) & (truth <= 1))
    np.testing.assert_allclose(truth.sum(axis=1), 1.0)


def test_data_table_eq9():
    """Eq. 9: J in j_max/1000 steps, dθ in 0.04/j_max steps, dr within ±0.1 (Eq. 10)."""
    d = data_table('direct', 1.5)
    assert d.dr.size == 2001 * 6
    assert np.max(np.abs(d.dr)) == pytest.approx(0.1)
    np.testing.assert_allclose(d.dr, d.jac * d.out)
    assert sorted(set(np.round(d.out * 1.5, 9))) == pytest.approx([-0.1, -0.06, -0.02,
                                                                    0.02, 0.06, 0.1])


def test_direct_rule_base_meets_e_max(direct):
    """Sec. III: e_inf < 0.0013 (in dr units) with 3 dr functions and about 15 for J."""
    assert direct.e_inf < 0.0013
    assert len(direct.dr_breaks) == 3
    assert 11 <= len(direct.j_breaks) <= 25
    d = data_table('direct', 1.5)
    err = np.mean(np.abs(d.jac * (direct.evaluate(d.dr, d.jac) - d.out)))
    assert err == pytest.approx(direct.e_inf)


def test_table_ii_passes_only_in_dr_units():
    """Table II's own w meets e_max when the error is measured in dr, not in dθ."""
    paper = table_ii()
    d = data_table('direct', 1.5)
    err = paper.evaluate(d.dr, d.jac) - d.out
    assert inference_error(err, d.jac, 'paper') == pytest.approx(0.00106, abs=1e-5)
    assert inference_error(err, d.jac, 'symmetric') == pytest.approx(0.00242, abs=1e-5)


def test_paper_generator_reproduces_table_ii_outer_columns(direct):
    """The outer J > 0 columns match Table II within 2 %; J = 0 keeps Table II's sign; w is odd
    in dr_i (Table II's row B is zero)."""
    cols = {round(c.j, 4): c for c in compare(direct)}
    for j in (0.375, 0.75, 1.5):
        assert cols[j].ours_w == pytest.approx(cols[j].paper_w, rel=0.02)
    centre = cols[0.0]
    assert centre.ours_w is not None and centre.paper_w is not None
    assert centre.ours_w * centre.paper_w > 0  # Table II: -1.7134; an odd table forces 0
    np.testing.assert_allclose(direct.w, -direct.w[::-1], atol=1e-12)  # odd in dr_i


@pytest.mark.parametrize('robot', bundled_robots())
def test_every_bundled_robot_meets_e_max(robot):
    """Every direct rule base of every bundled robot meets e_max with at most 25 J functions."""
    chain = load_robot(robot)
    for rb in robot_rulebases(chain, chain.task):
        assert rb.e_inf < 0.0013 and len(rb.j_breaks) <= 25


def test_symmetric_rule_table_odd_symmetry():
    """The symmetric generator's w is odd in dr_i and in J_ij, and zero for dr_i = 0."""
    w = generate('direct', 1.5, SYMMETRIC).w
    np.testing.assert_allclose(w, -w[::-1], atol=1e-12)
    np.testing.assert_allclose(w, -w[:, ::-1], atol=1e-12)
    np.testing.assert_allclose(w[1], 0.0, atol=1e-12)
    assert w[0, 0] == pytest.approx(0.1 / 1.5, rel=0.05)  # Table II: 0.0667


def test_indirect_rule_base_is_exact():
    """J dr (Eq. 28) is bilinear: 3 x 3 rules reproduce it to rounding."""
    rb = generate('indirect', 1.5)
    assert rb.w.shape == (3, 3)
    rng = np.random.default_rng(1)
    dr, jac = rng.uniform(-0.1, 0.1, 500), rng.uniform(-1.5, 1.5, 500)
    np.testing.assert_allclose(rb.evaluate(dr, jac), jac * dr, atol=1e-9)


def test_range_extension_by_scaling(direct):
    """Sec. III: doubling the dr range by doubling every w_k loses no accuracy."""
    wide = direct.scaled(2.0)
    assert wide.dr_breaks[-1] == pytest.approx(0.2)
    d = data_table('direct', 1.5)
    err_wide = np.mean(np.abs(d.jac * (wide.evaluate(2 * d.dr, d.jac) - 2 * d.out)))
    assert err_wide == pytest.approx(2 * direct.e_inf, rel=1e-9)
    # Beyond the range evaluate() scales itself the same way.
    np.testing.assert_allclose(direct.evaluate(2 * d.dr, d.jac), wide.evaluate(2 * d.dr, d.jac))


def test_rule_base_yaml_roundtrip(tmp_path, direct):
    """A saved rule base loads back to the same inference."""
    path = tmp_path / 'rules.yaml'
    save_rulebases(path, {'position': direct})
    back = load_rulebases(path)['position']
    assert isinstance(back, RuleBase)
    x = np.linspace(-0.1, 0.1, 7)
    np.testing.assert_allclose(back.evaluate(x, x * 10), direct.evaluate(x, x * 10), atol=1e-8)


def test_arm_7dof_rule_bases():
    """arm_7dof gets one rule base per position row, each meeting e_max, for J in ±1.5."""
    rbs = robot_rulebases(load_robot('arm_7dof'), 'xyz')
    assert len(rbs) == 3 and all(rb.e_inf < 0.0013 for rb in rbs)
    assert rbs[0].j_max == pytest.approx(1.5)
