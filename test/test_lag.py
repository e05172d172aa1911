"""Arms that lag and answer late: the arm model, the commanded loop, the latency estimate."""
import numpy as np
import pytest

from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.latency import LatencyEstimator
from fikm_ros.robots import load_robot
from fikm_ros.sim.arm import SimArm, Ticked
from fikm_ros.sim.lag import SCENARIOS, cells, node_config
from fikm_ros.sim.simulate import ArmModel, prepare, simulate
from fikm_ros.teleop.inputs import JointStateIn, PoseIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop


def test_sim_arm_delays_commands_and_states():
    """A command acts latency_s after it is received; a tick publishes joints that old."""
    chain = load_robot('planar_2dof')
    arm = SimArm(chain, np.zeros(2), 'ideal', latency_s=0.05)
    arm.advance(0.0)
    arm.command(0.0, ['joint1', 'joint2'], [0.3, -0.2])
    assert np.all(arm.advance(0.04) == 0.0) and np.all(arm.q == 0.0)  # not arrived
    assert np.all(arm.advance(0.06) == 0.0)  # arrived at 0.05; published state is of 0.01
    np.testing.assert_array_equal(arm.q, [0.3, -0.2])
    assert np.all(arm.advance(0.10) == 0.0)  # the newest tick 0.05 before is 0.04's
    np.testing.assert_array_equal(arm.advance(0.11), [0.3, -0.2])  # the tick of 0.06


def test_sim_arm_lag_is_first_order_under_the_velocity_limit():
    """The lag closes 1 - exp(-dt/tau) of the way per tick, never above the velocity limit."""
    chain = load_robot('arm_7dof')
    arm = SimArm(chain, np.zeros(7), 'lag', tau_s=0.1)
    arm.advance(0.0)
    arm.command(0.0, chain.joint_names, [0.01] * 7)
    q = arm.advance(0.01)
    np.testing.assert_allclose(q, 0.01 * (1 - np.exp(-0.1)))
    arm.command(0.01, chain.joint_names, [2.0] * 7)
    step = arm.advance(0.02) - q
    assert np.max(step / (chain.velocity * 0.01)) == pytest.approx(1.0)


def test_the_ideal_arm_model_is_the_papers():
    """Through the arm model at latency 0, the ideal arm gives the paper loop's run exactly."""
    prep = prepare('arm7_line_5s')
    config = node_config(prep, loop='measured', acceleration_limits=[])
    run = simulate(prep, config)
    kin = Kinematics(prep.chain)
    # Each cycle measures exactly the command of the one before (Sec. IV-B).
    np.testing.assert_array_equal(run.q[1:], run.command[:-1])
    np.testing.assert_array_equal(run.actual[0], kin.fk(run.command[0]).position)


def test_commanded_loop_is_the_papers_on_the_ideal_arm():
    """On the ideal arm the commanded loop steps from what the paper's measures: same run."""
    prep = prepare('arm7_curve')
    paper = simulate(prep, node_config(prep, loop='measured'))
    ours = simulate(prep, node_config(prep, loop='commanded'))
    np.testing.assert_array_equal(paper.command, ours.command)


@pytest.mark.parametrize('name', SCENARIOS)
def test_lagging_arm_targets(name):
    """On every lagging, late arm: settles, tracks within the delay's bound, no overshoot."""
    for cell in cells(name):
        assert all(cell.ok.values()), (cell, cell.ok)


def test_the_papers_loop_fails_on_a_lagging_arm():
    """The measured loop, stepping from joints that have not caught up, misses the targets."""
    line = cells('arm7_line_10s', taus=(0.15,), latencies=(0.05,), loop='measured',
                 iterations=1)[1]
    assert not line.ok['tracking'] and not line.ok['settling']


class _Jittered(Ticked):
    """The arm ticking at 100 Hz, each tick up to jitter_s early or late (a loaded timer)."""

    def __init__(self, arm: SimArm, jitter_s: float) -> None:
        super().__init__(arm, 100.0)
        self.jitter = np.random.default_rng(3).uniform(-jitter_s, jitter_s, 100_000)

    def measured(self, t: float) -> np.ndarray:
        while (self._ticks + 0.5) * self.tick + self.jitter[self._ticks] < t:
            self._published = self.arm.advance((self._ticks + 0.5) * self.tick
                                               + self.jitter[self._ticks])
            self._ticks += 1
        return self._published


def _fit(tau: float, latency: float, name: str = 'arm7_curve',
         stalled=lambda k: False, jitter_s: float = 0.0) -> tuple[float, float]:
    """Run fikm_node's Teleop on the arm model; return its arm_latency_s, arm_lag_s at the end.

    stalled(k): no joint states arrive in cycle k (the arm's process stopped); jitter_s: the
    arm's ticks come up to that early or late.
    """
    prep = prepare(name)
    params = {**default_parameters('fikm_node'), 'robot': prep.scenario.robot}
    teleop = Teleop(prep.chain, teleop_config(params, prep.chain))
    arm = ArmModel(tau, latency).build(prep.chain, prep.q0)
    if jitter_s:
        arm = _Jittered(arm.arm, jitter_s)
    names, sc = tuple(prep.chain.joint_names), prep.scenario
    dt = 1.0 / sc.rate_hz
    for k in range(int(sc.duration * sc.rate_hz)):
        t = k * dt
        if not stalled(k):
            teleop.handle(JointStateIn(t, names, tuple(arm.measured(t))))
        teleop.handle(PoseIn(t, 0.0, '', tuple(sc.desired(t)), (0.0, 0.0, 0.0, 1.0)))
        out = teleop.cycle(t)
        if out.command is not None:
            arm.arm.command(t, list(names), list(out.command))
    return out.arm_latency_s, out.arm_lag_s


def test_latency_and_lag_are_fitted():
    """An ideal arm answers within the cycle (0 s, no lag); a transport delay is found both
    ways, and a first-order lag as its tau (the arm's 100 Hz ticks read at 50 Hz: a little
    longer)."""
    approx = pytest.approx
    assert _fit(0.0, 0.0) == (approx(0.0, abs=0.005), approx(0.0, abs=0.005))
    assert _fit(0.0, 0.05) == (approx(0.1, abs=0.005), approx(0.0, abs=0.01))
    assert _fit(0.0, 0.1, 'arm7_line_10s')[0] == approx(0.2, abs=0.01)
    for tau in (0.05, 0.15):
        latency, lag = _fit(tau, 0.05)
        assert latency == approx(0.1, abs=0.005) and tau <= lag <= 1.2 * tau, (tau, lag)


def test_joint_states_that_stall_do_not_move_the_fit():
    """The joint states stopped for 0.1 s every second (the arm's process stalled): the
    latency and the lag read as without the stops."""
    stalls = lambda k: k % 50 >= 45  # noqa: E731
    for tau in (0.05, 0.15):
        latency, lag = _fit(tau, 0.05, 'arm7_line_10s', stalls)
        assert latency == pytest.approx(0.1, abs=0.005) and tau <= lag <= 1.2 * tau, (tau, lag)


def test_an_arm_whose_ticks_jitter_is_fitted_as_one_that_does_not():
    """The arm's ticks 0.5 ms early or late at random (a timer on a loaded machine), its
    latency 0.05 s five ticks: the latency reads as on a steady timer, the lag within 15 %
    (the joints sampled a little early or late look noisier). When a tick published the
    joints of the tick at or before 0.05 s ago, the delay jumped by a tick at random: here the
    fit read 0.14 and 0.22 s of latency with no lag, live on a loaded machine 0.02 to 0.98."""
    for tau in (0.05, 0.15):
        latency, lag = _fit(tau, 0.05, 'arm7_line_10s', jitter_s=0.0005)
        assert latency == pytest.approx(0.1, abs=0.005) and 0.85 * tau <= lag <= 1.2 * tau, \
            (tau, lag)


def test_latency_unknown_without_motion():
    """At rest, or before enough motion, the estimate is NaN, not a guess."""
    est = LatencyEstimator(3, 0.02)
    for _ in range(100):
        est.update(np.zeros(3), np.zeros(3))
    assert np.isnan(est.latency_s)
    est.update(None, None)
    assert np.isnan(est.latency_s)


def test_arm_model_options_are_checked():
    """A bad tau or latency is a ConfigError naming it."""
    from fikm_ros.errors import ConfigError
    chain = load_robot('planar_2dof')
    with pytest.raises(ConfigError, match='latency_s'):
        SimArm(chain, np.zeros(2), latency_s=-0.1)
    with pytest.raises(ConfigError, match='tau_s'):
        Ticked(SimArm(chain, np.zeros(2), 'lag', tau_s=0.0), 100.0)


def test_teleop_holds_brake_then_command_once():
    """A stale target mid-motion brakes within a·dt per cycle, commands rest once, then none."""
    prep = prepare('arm7_line_10s')
    params = {**default_parameters('fikm_node'), 'robot': prep.scenario.robot,
              'target_timeout_s': 0.1}
    teleop = Teleop(prep.chain, teleop_config(params, prep.chain))
    names, q = tuple(prep.chain.joint_names), prep.q0.copy()
    start = Kinematics(prep.chain).fk(q).position
    velocities, commands = [], []
    for k in range(80):
        t = 0.02 * k
        teleop.handle(JointStateIn(t, names, tuple(q)))
        if k < 20:  # a target moving at 0.35 m/s, then none: stale 0.1 s later
            where = start + np.array([0.2, 0.2, -0.2]) * t
            teleop.handle(PoseIn(t, 0.0, '', tuple(where), (0.0, 0.0, 0.0, 1.0)))
        out = teleop.cycle(t)
        commands.append(out.command)
        if out.command is not None:
            velocities.append(out.velocity)
            q = out.command  # the ideal arm
    stale = [k for k, c in enumerate(commands) if c is None]
    assert stale and all(c is None for c in commands[stale[0]:])  # nothing after the hold
    assert np.all(velocities[-1] == 0.0) and np.abs(velocities[19]).max() > 0.1  # braked
    dv = np.abs(np.diff(np.vstack([np.zeros(7), velocities]), axis=0))
    assert dv.max() <= 10.0 * 0.02 + 1e-9
    assert out.state == 'STALE_TARGET'


def test_pose_stream_velocity_is_fed_forward():
    """With feedforward on, a stream of poses carries its velocity: its motion over its stamps."""
    prep = prepare('arm7_line_10s')
    params = {**default_parameters('fikm_node'), 'robot': prep.scenario.robot,
              'feedforward': True}
    teleop = Teleop(prep.chain, teleop_config(params, prep.chain))
    names, q = tuple(prep.chain.joint_names), prep.q0.copy()
    start = Kinematics(prep.chain).fk(q).position
    v = np.array([0.05, -0.02, 0.01])
    for k in range(5):
        t = 1.0 + 0.02 * k
        teleop.handle(JointStateIn(t, names, tuple(q)))
        teleop.handle(PoseIn(t, t, '', tuple(start + v * 0.02 * k), (0.0, 0.0, 0.0, 1.0)))
        out = teleop.cycle(t)
        q = out.command
        if k == 0:
            np.testing.assert_array_equal(out.target.velocity, np.zeros(3))  # the first
    np.testing.assert_allclose(out.target.velocity, v, rtol=1e-9)


def test_the_fit_kernel_reads_the_averages_as_the_formula_does():
    """fit_of (compiled): the lag of the least residual, tau from its coefficient; NaN
    while a lag has not been seen in motion or the fit explains too little."""
    import math

    from fikm_ros.latency import MAX_LATENCY_S, MIN_FIT, fit_of

    def formula(sums, dt):
        size = sums.shape[1] - 1
        if not sums[3, size] > 0 or not np.all(sums[3, :size] > 0):
            return math.nan, math.nan
        a = np.where(sums[0, :size] > 0, sums[1, :size] / np.where(sums[0, :size] > 0,
                                                                   sums[0, :size], 1.0), 0.0)
        residual = sums[2, :size] - a * sums[1, :size]
        d = int(np.argmin(residual))
        if 1.0 - residual[d] / sums[3, size] < MIN_FIT:
            return math.nan, math.nan
        tau = 0.0 if a[d] <= 0 else MAX_LATENCY_S if a[d] >= 1 else \
            min(-dt / math.log(a[d]), MAX_LATENCY_S)
        return d * dt, tau
    rng = np.random.default_rng(0)
    known = 0
    for k in range(2000):
        xx, motion = rng.uniform(0.01, 1.0, 50), rng.uniform(0.5, 2.0)
        a = rng.uniform(-0.2, 1.1, 50)
        yy = a * a * xx + rng.uniform(0.0, 1.0, 50) * motion
        sums = np.zeros((4, 51))
        sums[0, :50], sums[1, :50], sums[2, :50] = xx, a * xx, yy
        sums[3, :50], sums[3, 50] = rng.uniform(0.1, 1.0, 50), motion
        if k % 7 == 0:
            sums[3, 3] = 0.0  # a lag not yet seen in motion
        want, got = formula(sums, 0.02), fit_of(sums, 0.02)
        assert all(w == g or (math.isnan(w) and math.isnan(g)) for w, g in zip(want, got)), \
            (k, want, got)
        known += not math.isnan(got[0])
    assert 100 < known < 1900  # both answers were seen


def test_anticipate_auto_meets_the_lag_matrix_and_tracks_closer():
    """anticipate_s: auto on the 7-DOF line: every cell met, ē lower than without a lead."""
    from fikm_ros.sim.lag import cells
    plain = cells('arm7_line_10s', feedforward=True)
    auto = cells('arm7_line_10s', anticipate='auto', feedforward=True)
    assert all(all(c.ok.values()) for c in auto), [(c.tau_s, c.latency_s, c.ok) for c in auto]
    for a, b in zip(auto[1:], plain[1:]):  # the lagging arms
        assert a.e_avg < b.e_avg, (a.tau_s, a.latency_s, a.e_avg, b.e_avg)


def test_anticipate_s_takes_a_time_or_auto():
    """The parameter is a time >= 0 or 'auto'; anything else is refused, naming it."""
    from fikm_ros.errors import ConfigError
    from fikm_ros.robots import load_robot
    from fikm_ros.teleop.params import coerce, default_parameters, teleop_config
    chain = load_robot('arm_7dof')
    defaults = default_parameters('fikm_node')
    for value, want in ((0.2, 0.2), (1, 1.0), ('auto', 'auto')):
        params = coerce({**defaults, 'anticipate_s': value}, defaults)
        assert teleop_config(params, chain).controller.anticipate_s == want
    for bad in ('soon', -0.1):
        with pytest.raises(ConfigError, match='anticipate_s'):
            teleop_config(coerce({**defaults, 'anticipate_s': bad}, defaults), chain)


def test_joint_states_that_stall_leave_no_offset():
    """Joint states that stop for 0.1 s every second along the line (the last one repeated,
    the target too, as a loaded machine's stall gives them): settled within 1 mm 1.5 s
    after the line, as without stalls. The repeated measurement looks at rest; integrated
    by settle_gain while the goal moved, it left the tip 14.7 mm off."""
    from dataclasses import replace

    from fikm_ros.controller import Controller, Target
    from fikm_ros.sim.lag import SETTLE_S
    prep = prepare('arm7_line_10s')
    sc, chain = prep.scenario, prep.chain
    controller = Controller(chain, replace(node_config(prep), rate_hz=sc.rate_hz))
    assert controller.settle.gain > 0
    model = ArmModel(tau_s=0.15, latency_s=0.05).build(chain, prep.q0.astype(float))
    kin, dt = Kinematics(chain), 1.0 / sc.rate_hz
    stalled = lambda k: k % 50 >= 45  # noqa: E731 (the last 5 cycles of each second)
    error = []
    for k in range(int((sc.duration + SETTLE_S) * sc.rate_hz) + 1):
        if not stalled(k):
            q, goal = model.measured(k * dt), sc.desired(k * dt)
        command = controller.step(q, Target(goal, prep.rotation)).command
        model.arm.command(k * dt, chain.joint_names, list(command))
        tip = kin.fk(model.measured((k + 1) * dt)).position
        error.append(float(np.linalg.norm(sc.desired(k * dt) - tip)))
    assert error[-1] < 1e-3, (error[-1], np.linalg.norm(controller.settle.shift))
