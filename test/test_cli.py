import json

from fikm_ros.cli.main import main


def test_paper_json_keys(capsys):
    """fikm paper --json lists objects with the documented keys for each scenario."""
    assert main(['paper', '--json']) == 0
    rows = json.loads(capsys.readouterr().out)
    keys = {'scenario', 'method', 'e_max_cm', 'e_avg_cm', 'e_ss_cm', 'paper_e_max_cm',
            'paper_e_avg_cm', 'paper_e_ss_cm', 'converge_1mm_s'}
    assert rows and all(keys <= set(r) for r in rows)
    assert {r['method'] for r in rows} == {'fikm', 'fikm+ff', 'dls'}
    line = [r for r in rows if r['scenario'] == 'arm7_line_10s' and r['method'] == 'fikm'][0]
    assert line['paper_e_avg_cm'] == 0.59


def test_solve_exit_codes(capsys):
    """fikm solve exits 0 when it converges and 1 when the target is out of reach."""
    assert main(['solve', '--robot', 'arm_7dof', '--target', '0.5', '-0.3', '0.3',
                 '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['converged'] and out['error_m'] < 1e-3
    assert main(['solve', '--robot', 'arm_7dof', '--target', '3', '0', '0',
                 '--max-cycles', '200']) == 1
    assert 'NOT converged' in capsys.readouterr().out


def test_bad_robot_is_one_line(capsys):
    """A bad robot is one clear line on stderr and exit code 2, no traceback."""
    assert main(['solve', '--robot', 'nope', '--target', '0', '0', '0']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'nope' in err and 'Traceback' not in err


def test_rules_prints_grid(capsys):
    """fikm rules prints the rule counts and a Table II-like grid."""
    assert main(['rules', 'planar_2dof']) == 0
    out = capsys.readouterr().out
    assert '3 functions for dr_i' in out and 'dr \\ J' in out


def test_sim_json(capsys):
    """fikm sim --json reports one scenario's metrics."""
    assert main(['sim', '--scenario', 'planar2_step', '--method', 'dls', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['scenario'] == 'planar2_step'
