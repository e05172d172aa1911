"""The cost guard of issue 25: the FIKM step stays cheaper than its baseline, DLS, by ratio.

Timed in the same run, call by call in turns (fikm_ros.bench.compute), so that a noisy or
slower machine moves both alike; an absolute time would fail on the machine, not the change.
On this 2-core VM (2026-12-24), 300 samples: the paper step 0.17 to 0.20 of DLS, the lag
loop's 0.23 to 0.25; the step as it was before its packed, inlined kernels (baa2abd's
parent, checked out and timed the same way) 0.32 and 0.39. The limits lie between: a
quarter above the one, a fifth below the other. (They were 0.2 and 0.25, set when the
ratios read 0.12 and 0.17 on another host: here the step reached them.) The node's default
cycle keeps the benchmark's target (``make bench``, fikm_ros.bench.run.targets).
"""
from fikm_ros.bench.compute import LAG_METHOD, NODE_METHOD, bench_robot

#: method: the most its arm_7dof step may cost, as a fraction of DLS's step in the same run.
LIMITS = {'fikm': 0.25, LAG_METHOD: 0.31, NODE_METHOD: 1.0}


def test_the_fikm_step_stays_cheaper_than_dls():
    """arm_7dof, 300 samples: the paper step, the lag loop's and the node's default cycle."""
    rows = {r['method']: r for r in bench_robot('arm_7dof', 300)[0]}
    dls = rows['dls']['step_median_us']
    ratios = {m: rows[m]['step_median_us'] / dls for m in LIMITS}
    over = {m: f'{r:.2f} of DLS ({rows[m]["step_median_us"]:.1f} µs against {dls:.1f} µs), '
               f'limit {LIMITS[m]}' for m, r in ratios.items() if r > LIMITS[m]}
    assert not over, f'the step got slower than its baseline: {over}'
