"""The physics Panda with real processes: sim_arm_node on MuJoCo, fikm_node, target_player."""
import pytest

pytest.importorskip('rclpy')
pytest.importorskip('mujoco')

from live_helpers import (  # noqa: E402
    DOMAIN_ID,
    all_commands_finite,
    judged_cycles,
    offline_alike,
    settled_after,
)

from fikm_ros.bench.stalls import StallProbe  # noqa: E402
from fikm_ros.cli.cmd_sim import row  # noqa: E402
from fikm_ros.live.session import LiveRun  # noqa: E402
from fikm_ros.sim.lag import SETTLE_S, estimated_latency, node_config  # noqa: E402
from fikm_ros.sim.scaled import prepare_any  # noqa: E402
from fikm_ros.sim.simulate import ArmModel, simulate  # noqa: E402
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS  # noqa: E402

pytestmark = pytest.mark.skipif(not EXAMPLE_ROBOTS.exists(), reason='example-robot-data')
ARM = ArmModel(physics=True)


def test_the_scaled_line_on_the_physics_panda_live_as_offline():
    """fikm demo --robot panda --scenario line_5s --arm physics, asserted: ē of the arm read
    where the simulator reads it (LiveRun.arm_tracking) within 15 % of the offline run's, or
    of it with the extra delay the node measured live (a loaded machine's); e_max likewise
    (the target's held rotation is the arm's own: a target_player that solved another start
    turned the hand over, 30 cm off); settled."""
    prep = prepare_any('line_5s', 'panda')
    sc, config = prep.scenario, node_config(prep)
    offline = row(prep, 'physics', config, ARM)
    run = simulate(prep, config, None, ARM)
    known_offline = estimated_latency(run, sc.rate_hz)
    with LiveRun(prep, DOMAIN_ID, arm=ARM) as live:
        live.wait_ready()
        with StallProbe() as probe:
            assert live.play() == 0
        tr = live.arm_tracking()
        # The cycles the machine's own stalls touched are left out (its CPUs stopped),
        # and the offline run is averaged over the same cycles.
        windows = judged_cycles(tr, probe)
        m = live.metrics(tr, windows)
        t, error, stalls = live.cycles(tr, windows)
        latencies = [s[2].get('arm_latency_s', '') for s in live.monitor.status]
    assert all(code in (0, -2) for code in live.codes.values()), live.codes
    known = [float(v) for v in latencies if v]
    assert known, 'fikm_node never reported arm_latency_s'
    speed = sc.length / sc.duration
    extra = max(0.0, max(known) - known_offline) + 0.5 / sc.rate_hz
    alike = offline_alike(run, t, sc.duration)
    # On a machine that stopped, the simulator's figure is no prediction, only a bound.
    low, high = (0.85 * alike if not windows else 0.0), 1.15 * (alike + speed * extra)
    assert low <= m.e_avg <= high, (m.e_avg, low, high, max(known), known_offline, len(windows))
    e_max = 1.5 * (offline['e_max_cm'] / 100 + speed * extra)
    assert m.e_max <= e_max, (m.e_max, e_max, offline['e_max_cm'])
    ok, worst = settled_after(t, error, sc.duration, SETTLE_S, stalls)
    assert ok, (worst, m.converge_1mm, len(windows))
    assert all_commands_finite(live.monitor)

