"""fikm defaults: the node's defaults are the best candidate of the three studies."""
import json

from fikm_ros.cli.main import main


def test_the_defaults_are_the_best_measured_candidate(capsys):
    """In each column the default (50 iterations) is the best candidate or tied with it,
    but the wrist lines' joint speed, which the README gives as a target missed."""
    assert main(['defaults', '--json']) == 0
    rows = {r['candidate']: r for r in json.loads(capsys.readouterr().out)}
    ours = rows.pop('50 iterations (default)')
    assert ours['e_avg_over_dls'] <= 2.0 and ours['lag_cells_met'] == ours['lag_cells'] == 25
    assert ours['jog_off_axis_deg'] <= 0.5 and ours['turn_tip_mm'] < 1.0
    for r in rows.values():
        assert ours['e_avg_over_dls'] <= r['e_avg_over_dls'], r
        assert ours['settled'] >= r['settled'] and ours['lag_cells_met'] >= r['lag_cells_met']
        assert ours['jog_off_axis_deg'] <= r['jog_off_axis_deg'] + 1e-9, r
        assert ours['turn_tip_mm'] <= r['turn_tip_mm'] + 1e-9, r
