"""A lagging, late arm with real processes: sim_arm_node (tau 0.15 s, latency 0.05 s)."""
import numpy as np
import pytest

pytest.importorskip('rclpy')

from live_helpers import (  # noqa: E402
    DOMAIN_ID,
    all_commands_finite,
    judged_cycles,
    offline_alike,
    settled_after,
    too_little,
)

from fikm_ros.bench.stalls import StallProbe, points_outside  # noqa: E402
from fikm_ros.cli.cmd_sim import row  # noqa: E402
from fikm_ros.live.session import LiveRun  # noqa: E402
from fikm_ros.sim.lag import SETTLE_S, SPEED_RATIO, node_config  # noqa: E402
from fikm_ros.sim.simulate import ArmModel, prepare, simulate  # noqa: E402

ARM = ArmModel(tau_s=0.15, latency_s=0.05)
#: How long a stall spoils the latency fit after it [s]: its averages weigh a cycle of motion
#: 0.05 (fikm_ros.latency.WEIGHT), so 75 cycles later what the stall gave weighs 2 %.
LATENCY_MEMORY_S = 1.5


def test_table_iii_line_on_a_lagging_late_arm():
    """Live on the lagging arm: ē within the delay's bound, settled in 1.5 s, no overshoot."""
    prep = prepare('arm7_line_10s')
    sc, config = prep.scenario, node_config(prep)
    ideal = row(prep, 'ideal', config)
    offline = simulate(prep, config, None, ARM)
    with LiveRun(prep, DOMAIN_ID, arm=ARM) as live:
        live.wait_ready()
        with StallProbe() as probe:
            assert live.play() == 0
        tr = live.monitor.tracking()
        # The cycles the machine's own stalls touched are left out (its CPUs stopped),
        # and the offline run is averaged over the same cycles.
        windows = judged_cycles(tr, probe)
        m = live.metrics(excused=windows)
        t, error, stalls = live.cycles(excused=windows)
        commands = [(c[1], c[4]) for c in live.monitor.commands]
        latencies = [(s[0] * 1e-9, s[2].get('arm_latency_s', '')) for s in live.monitor.status
                     if s[1] == 'TRACKING']  # the fit moves only with the arm
    assert all(code in (0, -2) for code in live.codes.values()), live.codes
    # ~/status reports the round trip (0.1 s), plus what a loaded machine adds by starving the
    # nodes' timers (0.10 to 0.14 s read beside two busy loops; up to five cycles allowed), or
    # one cycle less (0.08 s read once). Until sim_arm_node interpolated the joints it
    # publishes (fikm_ros.sim.arm.SimArm.advance), a tick that came a little early published
    # the joints of a tick before, and the fit traded latency against lag: 0.02 to 0.98 s
    # read under load. The fit averages the last second or so of motion, and holds at rest:
    # a stall in it spoils it (0.0 read once, 0.58 before, with 17 stalls in the run; 0.0
    # at rest again, with the stall in the motion's last second), so the reading judged is
    # the last one in motion clear of the stalls.
    stamped = [(t, float(v)) for t, v in latencies if v]
    known = [v for _, v in stamped]
    assert known, 'no arm_latency_s reported'
    clear = points_outside([t for t, _ in stamped], probe.windows(), LATENCY_MEMORY_S)
    if not clear.any():
        too_little(f'every arm_latency_s came within {LATENCY_MEMORY_S} s after one of '
                   f'{len(probe.windows())} stalls')
    judged = known[int(np.flatnonzero(clear)[-1])]
    assert 0.1 - 1.0 / sc.rate_hz - 1e-9 <= judged <= 0.1 + 5.0 / sc.rate_hz + 1e-9, \
        (judged, known[-5:], len(probe.windows()))
    # The delay's bound: the arm's (or, on a loaded machine, the longer one the node measured),
    # plus half a cycle: live, a target waits for the node's next timer tick (0 to 1/rate_hz
    # after it arrives), where the simulator samples it at the tick.
    # The node's estimate moves over a loaded run: the longest it reported is the bound's.
    delay = max(ARM.tau_s + 2 * ARM.latency_s, max(known)) + 0.5 / sc.rate_hz
    bound = ideal['e_avg_cm'] / 100 + sc.length / sc.duration * delay
    assert m.e_avg <= bound, (m.e_avg, bound, max(known))
    # Live agrees with the simulator's arm model: within 15 % of it, or of it with the extra
    # delay the node measured (a loaded machine's, somewhere between the two over the run).
    extra = delay - (ARM.tau_s + 2 * ARM.latency_s)
    alike = offline_alike(offline, t, sc.duration)
    # On a machine that stopped, the simulator's figure is no prediction, only a bound.
    low = alike * 0.85 if not windows else 0.0
    high = (alike + sc.length / sc.duration * extra) * 1.15
    assert low <= m.e_avg <= high, (m.e_avg, low, high, max(known), len(windows))
    ok, worst = settled_after(t, error, sc.duration, SETTLE_S, stalls)
    assert ok, (worst, m.converge_1mm, len(windows))
    # No overshoot: the commanded joint velocity peaks at most 1.3 times the ideal arm's, times
    # how much faster than the path the target moved in a cycle as the node saw it (1 on an
    # idle machine; on a loaded one two targets can come in one cycle, and a converging
    # loop follows them). The commands' own velocities: a loaded machine's timer ticks
    # unevenly, and a step over a short gap between two ticks is no faster command.
    commands.sort(key=lambda c: c[0])
    stamps = np.array([c[0] for c in commands]) * 1e-9
    velocity = np.array([c[1] for c in commands])
    peak = float(np.abs(velocity).max())
    bursts = max(1.0, float(np.linalg.norm(np.diff(tr.target, axis=0), axis=1).max())
                 / (sc.length / sc.duration / sc.rate_hz))
    assert peak <= SPEED_RATIO * ideal['joint_speed_peak'] * bursts, \
        (peak, ideal['joint_speed_peak'], bursts)
    consecutive = np.abs(np.diff(stamps) - 0.02) < 0.005
    dv = np.abs(np.diff(velocity, axis=0))[consecutive]
    assert dv.max() <= 10.0 * 0.02 + 1e-9
    assert all_commands_finite(live.monitor)
