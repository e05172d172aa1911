"""The singularity study (fikm singularity --quick), as make test runs it."""
import math

import pytest

from fikm_ros.cli.main import main
from fikm_ros.sim.singularity import METHODS, PATHS, chain_of, study


@pytest.fixture(scope='module')
def rows():
    return study(quick=True)


def _row(rows, robot, path, method, limits):
    return next(r for r in rows if (r['robot'], r['path'], r['method'], r['limits'])
                == (robot, path, method, limits))


def test_every_path_method_and_limit_has_finite_figures(rows):
    """Every path (UR5 too: example-robot-data is a test dependency) x method x limits."""
    assert len(rows) == len(PATHS) * len(METHODS) * 2
    for r in rows:
        for key in ('joint_speed_peak', 'e_max_cm', 'e_avg_cm'):
            assert r[key] is not None and math.isfinite(r[key]), (r, key)
        assert r['settle_1mm_s'] is None or 0 <= r['settle_1mm_s'] <= 1.0


def test_with_limits_on_no_method_exceeds_a_joint_velocity_limit(rows):
    """At and near singular configurations the velocity limits hold for every method."""
    for r in rows:
        if r['limits'] == 'on':
            vmax = float(max(chain_of(r['robot']).velocity))
            assert r['joint_speed_peak'] <= vmax + 1e-6, r


@pytest.mark.parametrize('robot', ['puma560', 'ur5'])
def test_fikm_crosses_a_wrist_line_at_a_fraction_of_pinvs_joint_speed(rows, robot):
    """Robust near the wrist singularity: FIKM's joints stay slow where pinv's race."""
    fikm = _row(rows, robot, 'wrist line', 'fikm', 'off')
    pinv = _row(rows, robot, 'wrist line', 'pinv', 'off')
    assert fikm['joint_speed_peak'] < 1.0 < 4.0 < pinv['joint_speed_peak']


def test_fikm_gets_through_the_base_where_the_least_squares_methods_stick(rows):
    """The straight line through the folded 2-DOF arm's base: FIKM settles, pinv and DLS
    0.01 stay stuck at the base (limits on)."""
    assert _row(rows, 'planar_2dof', 'folded line', 'fikm', 'on')['settle_1mm_s'] is not None
    for method in ('pinv', 'dls 0.01'):
        stuck = _row(rows, 'planar_2dof', 'folded line', method, 'on')
        assert stuck['settle_1mm_s'] is None and stuck['e_max_cm'] > 20


def test_dls_tracks_closer_than_fikm_on_the_joint_paths_but_the_folded_one(rows):
    """The other side of the claim: on paths the arm can follow, DLS is more accurate (but
    through the folded arm's base, where FIKM's ē is the lower)."""
    for path in PATHS:
        if path.kind != 'joint' or path.name == 'folded':
            continue
        fikm = _row(rows, path.robot, path.name, 'fikm', 'on')
        dls = _row(rows, path.robot, path.name, 'dls 0.05', 'on')
        assert dls['e_avg_cm'] < fikm['e_avg_cm'], path.name


def test_cli_writes_the_plot(tmp_path, capsys):
    plot = tmp_path / 'singularity.png'
    assert main(['singularity', '--quick', '--plot', str(plot)]) == 0
    assert plot.stat().st_size > 10_000
    assert 'folded line' in capsys.readouterr().out


# FIKM iterated to convergence within the cycle ('fikm 50', fikm_node's default), limits on.
CONVERGED = 'fikm 50'


def test_converged_fikm_tracks_as_close_as_dls_on_every_path_the_arm_can_follow(rows):
    """On the joint paths (but the folded one) ē is within 2 times DLS λ 0.05's and e_max
    within 3 times."""
    for path in PATHS:
        if path.kind != 'joint' or path.name == 'folded':
            continue
        ours = _row(rows, path.robot, path.name, CONVERGED, 'on')
        dls = _row(rows, path.robot, path.name, 'dls 0.05', 'on')
        assert ours['e_avg_cm'] <= 2 * dls['e_avg_cm'], (path.name, ours, dls)
        assert ours['e_max_cm'] <= 3 * dls['e_max_cm'], (path.name, ours, dls)


def test_converged_fikm_settles_within_0_3_s_after_each_path(rows):
    """Within 1 mm at most 0.3 s after the path, on every path (the PUMA's wrist line too:
    its wrist passes through the singularity, not round it to a joint limit)."""
    for path in PATHS:
        settle = _row(rows, path.robot, path.name, CONVERGED, 'on')['settle_1mm_s']
        assert settle is not None and settle <= 0.3, (path.robot, path.name, settle)


@pytest.mark.parametrize('path', ['folded', 'folded line'])
def test_converged_fikm_gets_through_the_base_closer_than_every_baseline(rows, path):
    """Through the folded 2-DOF arm's base its e_max is the lowest of every method."""
    ours = _row(rows, 'planar_2dof', path, CONVERGED, 'on')['e_max_cm']
    others = {label: _row(rows, 'planar_2dof', path, label, 'on')['e_max_cm']
              for label, *_ in METHODS if label != CONVERGED}
    assert all(ours < e for e in others.values()), (ours, others)


@pytest.mark.parametrize('robot', ['puma560', 'ur5'])
def test_converged_fikm_along_a_wrist_line_is_no_faster_nor_further_off_than_one_step(
        rows, robot):
    """Along the wrist lines its peak joint speed and its e_max are no worse than one FIKM
    step a cycle's (the wrist band: its orientation trails there, by at most 0.2 rad)."""
    for limits in ('off', 'on'):
        ours = _row(rows, robot, 'wrist line', CONVERGED, limits)
        step = _row(rows, robot, 'wrist line', 'fikm', limits)
        assert ours['joint_speed_peak'] <= step['joint_speed_peak'], (ours, step)
        assert ours['e_max_cm'] <= step['e_max_cm'], (ours, step)
        assert ours['orientation_max_deg'] <= math.degrees(0.2) + 1e-6, ours
