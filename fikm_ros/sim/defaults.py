"""The study that chose fikm_node's defaults: each candidate loop through three studies.

Each candidate is fikm_node's parameters with a few changed, run through:

- the singularity study (:mod:`fikm_ros.sim.singularity`, quick form, limits on): its worst
  ē over DLS λ 0.05's on the paths the arm can follow, how many paths it settles within
  1 mm 0.3 s after their end, and its joint-speed peak on the wrist lines;
- the lag matrix (:mod:`fikm_ros.sim.lag`): the cells that meet every target, of 25;
- the tool-frame jogs (:mod:`fikm_ros.sim.jogs`): the worst off-axis angle of a linear jog
  and the worst tip motion in a 0.6 rad turn, over the UR5, Panda and Kinova.

``fikm defaults`` prints it; the README shows it.
"""
from typing import Any

from fikm_ros.sim.jogs import jog_figures
from fikm_ros.sim.lag import matrix
from fikm_ros.sim.singularity import PATHS, QUICK_SETTLE_S, chain_of, run_path
from fikm_ros.teleop.params import default_parameters, teleop_config

#: label: the fikm_node parameters that differ from its defaults.
CANDIDATES: dict[str, dict[str, Any]] = {
    'preset paper': {'preset': 'paper'},
    'one step (round 2)': {'iterations': 1},
    'one step + feedforward': {'iterations': 1, 'feedforward': True},
    '10 iterations': {'iterations': 10},
    '50 iterations (default)': {},
}


def _singularity(options: dict[str, Any]) -> dict[str, Any]:
    """The candidate's figures in the singularity study."""
    params = {**default_parameters('fikm_node'), **options}
    ratios, settled, wrist_speed, paths = [], 0, 0.0, 0
    for path in PATHS:
        chain = chain_of(path.robot)
        if chain is None:
            continue
        paths += 1
        config = teleop_config(params, chain).controller
        ours = run_path(path, chain, 'candidate', '', 0.0, True, QUICK_SETTLE_S, config=config)
        if path.kind == 'joint' and path.name != 'folded':
            dls = run_path(path, chain, 'dls 0.05', 'dls', 0.05, True, QUICK_SETTLE_S)
            ratios.append(ours['e_avg_cm'] / max(dls['e_avg_cm'], 1e-9))
        settle = ours['settle_1mm_s']
        settled += settle is not None and settle <= 0.3
        if path.name == 'wrist line':
            wrist_speed = max(wrist_speed, ours['joint_speed_peak'])
    return {'e_avg_over_dls': max(ratios), 'settled': settled, 'paths': paths,
            'wrist_line_speed': wrist_speed}


def study(progress: Any = None) -> list[dict[str, Any]]:
    """Return a row of figures per candidate."""
    rows = []
    for label, options in CANDIDATES.items():
        if progress:
            progress(f'{label} ...')
        cells = matrix(**options)
        jogs = jog_figures(**options).values()
        rows.append({'candidate': label, **_singularity(options),
                     'lag_cells_met': sum(all(c.ok.values()) for c in cells),
                     'lag_cells': len(cells),
                     'jog_off_axis_deg': max(j['off_axis_deg'] for j in jogs),
                     'turn_tip_mm': max(j['turn_tip_mm'] for j in jogs)})
    return rows
