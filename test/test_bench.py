"""fikm bench --quick runs every part and reports each target (the numbers are for make bench)."""
import json

from live_helpers import DOMAIN_ID, SECOND_DOMAIN_ID

from fikm_ros.cli.main import main


def test_bench_quick_reports_every_part(capsys, tmp_path):
    """The quick benchmark covers compute, operations, rules, replay, live loop and targets."""
    saved = tmp_path / 'bench.json'
    assert main(['bench', '--quick', '--json', '--output', str(saved),
                 '--domain-id', str(DOMAIN_ID), '--second-domain-id',
                 str(SECOND_DOMAIN_ID)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert json.loads(saved.read_text()) == out
    methods = {(r['robot'], r['method']) for r in out['compute']}
    assert ('arm_7dof', 'fikm') in methods and ('puma560', 'dls') in methods
    assert all(r['step_median_us'] > 0 for r in out['compute'])
    assert all(r['mapping_median_us'] > 0 for r in out['compute']  # fikm's mapping in these
               if r['method'] not in ('fikm+lag-loop', 'fikm 50 (node default)'))
    assert ('arm_7dof', 'fikm+lag-loop') in methods
    assert ('arm_7dof', 'fikm 50 (node default)') in methods
    assert {r['robot'] for r in out['rules']} == {'planar_2dof', 'planar_4dof', 'puma560',
                                                  'arm_7dof'}
    assert out['replay']['matches'] and out['replay']['cycles_per_s'] > 0
    assert out['replay']['host_python_us'] > 0
    r = out['replay']  # a replayed cycle's CPU time, hot and asleep before it (timed, so
    assert 0 < r['cycle_us'] < 1e5 and 0 < r['asleep_cycle_cpu_us'] < 1e5  # loose)
    assert r['asleep_s'] > 0
    assert [r['rate_hz'] for r in out['live']] == [50.0, 500.0, 1000.0]
    assert out['live_recorded']['recorded'] and out['live_recorded']['cpu_pct_of_core'] > 0
    assert len(out['live'][0]['cpu_runs']) == 1
    (recording, plain), = out['live_recorded']['pairs']  # one pair, at once, in --quick
    assert recording > 0 and plain > 0
    assert out['live_recorded']['cpu_over_plain'] == recording - plain
    (floor,), (node,) = out['floor']['floor_pct_of_core'], out['floor']['node_pct_of_core']
    assert floor > 0 and node > 0 and out['floor']['over_floor_points'] == node - floor
    assert out['live'][2]['missed_in_a_row'] >= 0 and out['live'][2]['cycle_p99_us'] > 0
    assert all(r['steal_s'] >= 0 for r in out['live'])  # the host's, beside each live run
    assert out['live'][0]['cycles'] >= 0.9 * 50 * 1.5  # --quick's 1.5 s at 50 Hz
    assert out['startup']['arm_7dof_s'] > 0 and out['startup']['panda_collision_s'] > 0
    assert out['startup']['robot_description_s'] > 0
    names = [t['target'] for t in out['targets']]
    assert 'arm_7dof step: lag loop - paper loop [µs]' in names
    assert 'arm_7dof node default cycle (50 iterations) median [µs]' in names
    assert 'arm_7dof FIKM step median [µs]' in names and '50 Hz: timer jitter p99 [ms]' in names
    assert '50 Hz, recording: fikm_node CPU over not recording, at once [points]' in names
    assert any(r['method'] == 'paper: FIKM' for r in out['operations'])
    view = out['view']  # chromium is a test dependency (make setup): never skipped here
    assert view['view_cpu_pct_of_core'] > 0 and view['page_fps'] > 0, view
    assert 'fikm_view watched, 50 Hz joint states: CPU [% of a core]' in names
    col = out['collisions']
    assert col['stage']['median_us'] > 0 and col['stage']['scene_objects'] == 3
    assert col['startup']['node_s'] > 0 and col['live']['cpu_pct_of_core'] > 0
    assert col['live']['least_m'] >= 0.02  # the node kept the Panda off the table, live
    assert 'Panda collision stage, self pairs + 3 boxes, median [µs]' in names
    assert all(r['real_time_factor'] > 0 for r in out['physics'])
    assert out['physics_node']['rate_hz'] > 50
