"""The lagging-arm matrix: each scenario on the ideal arm and on arms that lag and answer late.

Beyond the paper. The loop is fikm_node's own, with its default parameters (the commanded
loop, acceleration limits, the error cap and the stall hold); each cell is judged against
the same loop on the ideal arm:

- settling: a path's arm within 1 mm at most :data:`SETTLE_S` after it ends, and there to
  the end of the run (no limit cycle); a step within 1 mm at most :data:`SETTLE_S` later
  than on the ideal arm;
- tracking: ē <= ē_ideal + v (tau + 2 latency), v the path's mean speed;
- no overshoot: the peak joint speed at most :data:`SPEED_RATIO` times the ideal arm's,
  and no commanded velocity changing by more than a·dt in a cycle.
"""
from typing import NamedTuple

import numpy as np

from fikm_ros.controller import ControllerConfig
from fikm_ros.latency import LatencyEstimator
from fikm_ros.mapping import rulebases_for
from fikm_ros.sim.metrics import command_accel_peak
from fikm_ros.sim.scaled import SOURCES, prepare_any
from fikm_ros.sim.simulate import IDEAL, ArmModel, Prepared, Run, simulate
from fikm_ros.teleop.params import default_parameters, teleop_config

SCENARIOS = ('arm7_line_10s', 'arm7_line_2s', 'arm7_curve', 'planar4_curve', 'planar2_step')
TAUS = (0.05, 0.15)  #: [s]
LATENCIES = (0.0, 0.05)  #: [s] each way
SETTLE_S = 1.5
SPEED_RATIO = 1.3


class Cell(NamedTuple):
    """One scenario on one arm, against the ideal arm; errors [m], times [s]."""

    scenario: str
    tau_s: float
    latency_s: float
    e_avg: float
    e_avg_bound: float  # ē_ideal + v (tau + 2 latency)
    e_max: float
    settle_1mm: float | None  # after the path ends (None: never, or left again)
    settle_bound: float  # SETTLE_S, plus the ideal arm's for a step
    speed_peak: float  # [/s]
    speed_peak_ideal: float
    accel_peak: float  # largest change of a commanded velocity per cycle × rate [/s²]
    accel_limit: float  # the smallest of the joints' limits [/s²]
    arm_latency_s: float = float('nan')  # the node's estimate at the end (NaN: unknown)
    arm_lag_s: float = float('nan')  # and of the arm's lag

    @property
    def ok(self) -> dict[str, bool]:
        """Each target, met or not."""
        settle = self.settle_1mm is not None and self.settle_1mm <= self.settle_bound + 1e-9
        return {'settling': settle, 'tracking': self.e_avg <= self.e_avg_bound,
                'speed': self.speed_peak <= SPEED_RATIO * self.speed_peak_ideal + 1e-9,
                'acceleration': self.accel_peak <= self.accel_limit * (1 + 1e-9)}


def node_config(prep: Prepared, **options: object) -> ControllerConfig:
    """Return fikm_node's loop options at its defaults for prep's robot (options override)."""
    params = {**default_parameters('fikm_node'), 'robot': prep.scenario.robot, **options}
    return teleop_config(params, prep.chain).controller


def physics_lag(prep: Prepared) -> float:
    """Return the physics arm's effective lag [s] for prep's robot (a step response)."""
    from fikm_ros.sim.physics import effective_lag
    arm = ArmModel(physics=True).build(prep.chain, prep.q0, prep.urdf).arm
    return effective_lag(arm.physics)


def estimated_latency(run: Run, rate_hz: float) -> float:
    """Return fikm_node's ``arm_latency_s`` at the end of run [s] (NaN: unknown)."""
    return estimated_fit(run, rate_hz)[0]


def estimated_fit(run: Run, rate_hz: float) -> tuple[float, float]:
    """Return fikm_node's ``arm_latency_s`` and ``arm_lag_s`` at the end of run [s].

    The estimates of :class:`~fikm_ros.latency.LatencyEstimator`, fed the measured joints
    and the commands of each cycle, as the node feeds it (NaN: unknown).
    """
    estimator = LatencyEstimator(run.q.shape[1], 1.0 / rate_hz)
    for q, command in zip(run.q, run.command):
        estimator.update(q, command)
    return estimator.fit()


def cells(name: str, taus: tuple[float, ...] = TAUS,
          latencies: tuple[float, ...] = LATENCIES, anticipate: bool | str = False,
          physics: bool = False, robot: str | None = None,
          **options: object) -> list[Cell]:
    """Return the cells of scenario name: the ideal arm first, then each lagging arm.

    ``options`` are fikm_node parameters that differ from its defaults; ``anticipate``
    sets ``anticipate_s`` to each arm's tau + 2 latency (``'auto'``: to auto, the delay
    measured on line). The targets are judged against the
    node's defaults on the ideal arm. ``physics``: the arms are the MuJoCo arm at each
    latency, and tau is its effective lag fitted from a step response (:func:`physics_lag`).
    ``robot`` (panda, ur5): name is a scenario of :mod:`fikm_ros.sim.scaled` on that arm.
    """
    prep = prepare_any(name, robot)
    sc = prep.scenario
    base = node_config(prep)
    rbs = rulebases_for(prep.chain, prep.chain.task, base.method)
    limit = float(np.min(base.accelerations(prep.chain)))
    speed = sc.length / sc.duration if sc.kind == 'track' else 0.0
    ideal = simulate(prep, base, rbs, IDEAL).metrics
    out = []
    arms = [ArmModel(physics_lag(prep), lat, physics=True) for lat in latencies] if physics \
        else [ArmModel(t, lat) for t in taus for lat in latencies]
    for arm in [IDEAL] + arms:
        delay = arm.tau_s + 2 * arm.latency_s
        lead = {'anticipate_s': 'auto' if anticipate == 'auto' else delay} if anticipate else {}
        config = node_config(prep, **options, **lead)
        run = simulate(prep, config, rbs, arm)
        m = run.metrics
        settle = SETTLE_S if sc.kind == 'track' else SETTLE_S + (ideal.converge_1mm or 0.0)
        out.append(Cell(sc.name, arm.tau_s, arm.latency_s, m.e_avg,
                        ideal.e_avg + speed * delay, m.e_max, m.converge_1mm, settle,
                        m.joint_speed_peak, ideal.joint_speed_peak,
                        command_accel_peak(run.velocity, sc.rate_hz), limit,
                        *estimated_fit(run, sc.rate_hz)))
    return out


def matrix(scenarios: tuple[str, ...] | None = None, anticipate: bool | str = False,
           physics: bool = False, robot: str | None = None,
           **options: object) -> list[Cell]:
    """Return every scenario's cells (see :func:`cells`).

    scenarios: None: all (:data:`SCENARIOS`, or with ``robot`` the scaled ones).
    """
    if scenarios is None:
        scenarios = SCENARIOS if robot is None else tuple(SOURCES)
    return [c for name in scenarios
            for c in cells(name, TAUS, LATENCIES, anticipate, physics, robot, **options)]
