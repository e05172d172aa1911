from pathlib import Path

import numpy as np
import pytest
import yaml

from fikm_ros.controller import CONVERGED, Controller, ControllerConfig, Target
from fikm_ros.errors import NotConverged
from fikm_ros.gain import GainConfig
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.paths import config_dir
from fikm_ros.robots import load_robot
from fikm_ros.sim.scenario import scenario_names
from fikm_ros.sim.simulate import prepare, simulate
from fikm_ros.sim.solve import solve

DATA = Path(__file__).parent / 'data'

PAPER_LENGTHS = {'planar2_curve': (3.99, 6.0), 'planar4_curve': (3.63, 3.0),
                 'arm7_complex': (5.28, 12.6), 'arm7_curve': (0.3155, 4.0),
                 'arm7_line_10s': (0.935, 10.0), 'arm7_line_5s': (0.935, 5.0),
                 'arm7_line_2s': (0.935, 2.0)}


@pytest.mark.parametrize('name', sorted(PAPER_LENGTHS))
def test_scenarios_keep_papers_length_and_duration(name):
    """Each tracking scenario has the paper's l_path and t1 (Eq. 32-40)."""
    prep = prepare(name)
    length, duration = PAPER_LENGTHS[name]
    assert prep.scenario.length == pytest.approx(length, abs=0.002)
    assert prep.scenario.duration == duration
    start = Kinematics(prep.chain).fk(prep.q0).position
    np.testing.assert_allclose(start[:2], prep.scenario.points[0][:2], atol=2e-4)


def test_two_dof_large_step_converges_within_1mm_in_1s():
    """Sec. IV-C.1: (1.5, 0) -> (0, 1.5), singular at both ends, within 1 mm in 1 s."""
    m = simulate(prepare('planar2_step'), ControllerConfig()).metrics
    assert m.converge_1mm is not None and m.converge_1mm <= 1.0


def test_four_dof_large_step_converges_within_01mm_in_1s():
    """Sec. IV-C.2: (1.5, 0) -> (0, 1.0) within 0.1 mm in 1 s."""
    m = simulate(prepare('planar4_step'), ControllerConfig()).metrics
    assert m.converge_01mm is not None and m.converge_01mm <= 1.0


@pytest.mark.parametrize('name', sorted(PAPER_LENGTHS))
def test_paper_mode_within_1mm_04s_after_the_path(name):
    """Sec. V-A: every tracking run is within 1 mm 0.4 s after the path stops (e_ss < 1 mm)."""
    m = simulate(prepare(name), ControllerConfig()).metrics
    assert m.e_ss < 1e-3
    assert m.converge_1mm is not None and m.converge_1mm <= 0.4


@pytest.mark.parametrize('name', sorted(PAPER_LENGTHS))
def test_paper_mode_average_error_within_1_5x_the_papers(name):
    """FIKM as written tracks with ē at most 1.5x the paper's at the same length and time."""
    prep = prepare(name)
    m = simulate(prep, ControllerConfig()).metrics
    assert m.e_avg * 100 <= 1.5 * prep.scenario.paper['e_avg_cm']


@pytest.mark.parametrize('start_deg', [0, 90, 180, 270])
@pytest.mark.parametrize('turn', [1, -1])
def test_four_dof_curve_does_not_hinge_on_its_start(tmp_path, start_deg, turn):
    """The 4-DOF circle, started at any quarter and run either way round, is within 1.5x."""
    data = yaml.safe_load((config_dir() / 'scenarios' / 'planar4_curve.yaml').read_text())
    data['path'] = dict(data['path'], start_angle=float(np.radians(start_deg)),
                        sweep=turn * data['path']['sweep'])
    variant = tmp_path / 'planar4_variant.yaml'
    variant.write_text(yaml.safe_dump(data))
    m = simulate(prepare(str(variant)), ControllerConfig()).metrics
    assert m.e_avg * 100 <= 1.5 * data['paper']['e_avg_cm']
    assert m.e_ss < 1e-3


def test_average_error_grows_more_slowly_than_speed():
    """Table III: ē grows by x3 or less for x5 in speed (the paper: x1.78), each step less."""
    paper = ControllerConfig()
    e = [simulate(prepare(f'arm7_line_{t}s'), paper).metrics.e_avg for t in (10, 5, 2)]
    assert e[1] / e[0] < 10 / 5 and e[2] / e[1] < 5 / 2
    assert e[2] / e[0] <= 3.0


def test_a_scale_free_reading_grows_as_the_speed():
    """The relative reading of Fig. 5 (e / d_avg) cannot give Table III's trend: x4.5 or more."""
    relative = ControllerConfig(gain=GainConfig(reading='relative'))
    e = [simulate(prepare(f'arm7_line_{t}s'), relative).metrics.e_avg for t in (10, 2)]
    assert e[1] / e[0] > 4.5


@pytest.mark.parametrize('name', sorted(PAPER_LENGTHS))
def test_feedforward_is_a_fifth_of_the_paper(name):
    """With feed-forward (beyond the paper) ē is at most a fifth of the paper's FIKM ē."""
    prep = prepare(name)
    plain = simulate(prep, ControllerConfig()).metrics
    ff = simulate(prep, ControllerConfig(feedforward=True)).metrics
    assert ff.e_avg < plain.e_avg
    assert ff.e_avg * 100 <= prep.scenario.paper['e_avg_cm'] / 5


def test_simulation_is_deterministic():
    """Two runs of the same scenario give the same commands bit for bit."""
    a = simulate(prepare('arm7_curve'), ControllerConfig())
    b = simulate(prepare('arm7_curve'), ControllerConfig())
    assert np.array_equal(a.command, b.command)


def test_zero_step_at_target():
    """At the target the step is zero and the state CONVERGED."""
    chain = load_robot('arm_7dof')
    ctl = Controller(chain, ControllerConfig())
    here = Kinematics(chain).fk(chain.home).position
    result = ctl.step(chain.home, Target(here))
    assert result.state == CONVERGED
    np.testing.assert_allclose(result.d_theta, 0.0, atol=1e-15)


@pytest.mark.parametrize('name, target', [
    ('planar_2dof', [0.6, 0.9, 0.0]), ('planar_4dof', [-0.4, 0.8, 0.0]),
    ('arm_7dof', [0.5, -0.3, 0.3]), ('arm_7dof', [0.6, -0.4, -0.1]),
    ('puma560', [0.5, 0.2, 0.3])])
def test_solve_reaches_within_1mm(name, target):
    """fikm solve's mapping reaches reachable targets within 1 mm on the bundled robots."""
    chain = load_robot(name, task='xy' if name.startswith('planar') else 'xyz')
    sol = solve(chain, np.array(target))
    assert sol.converged and sol.error < 1e-3


def test_solve_manufacturer_urdf_pose():
    """A pose reachable by the UR-style URDF (package:// meshes) is solved within 1 mm."""
    chain = load_urdf(DATA / 'ur_style_arm.urdf', 'base_link', 'tool0', task='pose')
    goal = Kinematics(chain).fk(np.array([0.3, -1.2, 1.4, -1.5, -1.4, 0.2]))
    sol = solve(chain, goal.position, goal.rotation, seed=np.array([0, -1.0, 1.0, -1.0, -1.0, 0]))
    assert sol.converged
    reached = Kinematics(chain).fk(sol.q).position
    assert np.linalg.norm(reached - goal.position) < 1e-3


def test_solve_out_of_reach_raises():
    """An unreachable target raises NotConverged carrying the best solution."""
    with pytest.raises(NotConverged) as info:
        solve(load_robot('arm_7dof'), np.array([3.0, 0.0, 0.0]), max_cycles=300)
    assert info.value.result.error > 1.0


def test_every_scenario_runs():
    """Every bundled scenario simulates to finite metrics."""
    for name in scenario_names():
        m = simulate(prepare(name), ControllerConfig()).metrics
        assert np.isfinite(m.e_max) and np.isfinite(m.e_avg)


def test_solve_reaches_every_target_of_the_random_set():
    """fikm solve --random-set: the 24 targets on the Panda, UR5, Kinova and Z1 URDFs, each
    within 1 mm and 0.01 rad (its wall time is in the README, from the same command)."""
    from fikm_ros.sim.solve_set import solve_set
    rows = solve_set()
    assert len(rows) == 24 and {r['task'] for r in rows} == {'xyz', 'pose'}
    for r in rows:
        assert r['converged'] and r['position_mm'] < 1.0 and r['orientation_rad'] < 0.01, r


def test_preset_paper_is_the_papers_configuration_and_fikm_paper_is_unchanged(capsys):
    """fikm_node's preset paper is the loop fikm paper simulates, whose output is, to the
    byte, what it printed before the converging default (test/data/fikm_paper.txt)."""
    from dataclasses import replace

    from fikm_ros.cli.cmd_sim import _config
    from fikm_ros.cli.main import main
    from fikm_ros.teleop.params import default_parameters, teleop_config
    chain = load_robot('arm_7dof')
    params = default_parameters('fikm_node')
    paper = teleop_config({**params, 'preset': 'paper'}, chain).controller
    assert paper == replace(_config('fikm', False), task=chain.task)
    assert teleop_config(params, chain).controller.iterations == 50  # the default is not
    assert teleop_config({**params, 'preset': 'paper', 'iterations': 7},
                         chain).controller.iterations == 7  # a value given wins
    assert main(['paper']) == 0
    assert capsys.readouterr().out == (DATA / 'fikm_paper.txt').read_text()
