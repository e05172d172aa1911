"""The cost guard of issue 25: the FIKM step stays cheaper than its baseline, DLS, by ratio.

Timed in the same run, call by call in turns (fikm_ros.bench.compute), so that a noisy or
slower machine moves both alike; an absolute time would fail on the machine, not the change.
The limits are about 1.5 times the ratios of the step as it is (0.12 to 0.13 for the paper
step and 0.17 for the lag loop's, here on a quiet machine): the step as it was before its
packed, inlined kernels (0.25 and 0.33) fails them. The node's default cycle keeps the
benchmark's target (``make bench``, fikm_ros.bench.run.targets).
"""
from fikm_ros.bench.compute import LAG_METHOD, NODE_METHOD, bench_robot

#: method: the most its arm_7dof step may cost, as a fraction of DLS's step in the same run.
LIMITS = {'fikm': 0.2, LAG_METHOD: 0.25, NODE_METHOD: 1.0}


def test_the_fikm_step_stays_cheaper_than_dls():
    """arm_7dof, 300 samples: the paper step, the lag loop's and the node's default cycle."""
    rows = {r['method']: r for r in bench_robot('arm_7dof', 300)}
    dls = rows['dls']['step_median_us']
    ratios = {m: rows[m]['step_median_us'] / dls for m in LIMITS}
    over = {m: f'{r:.2f} of DLS ({rows[m]["step_median_us"]:.1f} µs against {dls:.1f} µs), '
               f'limit {LIMITS[m]}' for m, r in ratios.items() if r > LIMITS[m]}
    assert not over, f'the step got slower than its baseline: {over}'
