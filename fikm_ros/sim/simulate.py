"""The closed-loop simulator of Sec. IV-B: the arm follows the commanded joints at f_c.

The arm is :class:`~fikm_ros.sim.arm.SimArm`, the model sim_arm_node runs: the paper's
ideal arm by default, or one that lags and answers late (:class:`ArmModel`).
"""
from dataclasses import dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, task_rows
from fikm_ros.kinematics.transforms import Array
from fikm_ros.robots import load_robot
from fikm_ros.sim.arm import SimArm, Ticked
from fikm_ros.sim.metrics import Metrics, compute_metrics
from fikm_ros.sim.scenario import Scenario, load_scenario
from fikm_ros.sim.solve import solve

#: On an arm that lags, runs go on this long after the path ends, to see them settle [s].
LAG_SETTLE_S = 2.0


@dataclass(frozen=True)
class ArmModel:
    """The simulated arm: ideal (tau_s 0, as the paper's), lagging and late, or physical.

    Attributes:
        tau_s: Time constant of the first-order lag [s]; 0: the ideal arm.
        latency_s: Transport delay of the commands and, again, of the joint states [s].
        rate_hz: The arm's tick and joint_states rate [Hz] (sim_arm_node's default).
        physics: The MuJoCo arm of :mod:`fikm_ros.sim.physics` instead (tau_s unused): a DH
            robot with bodies from its link segments (:func:`fikm_ros.sim.physics.from_dh`).

    """

    tau_s: float = 0.0
    latency_s: float = 0.0
    rate_hz: float = 100.0
    physics: bool = False

    @property
    def ideal(self) -> bool:
        """Whether this is the paper's arm, at its command by the next cycle."""
        return self.tau_s == 0.0 and self.latency_s == 0.0 and not self.physics

    def build(self, chain: Chain, q0: Array, urdf: Path | None = None) -> Ticked:
        """Return the arm model at rest at q0 (n,), ticking at rate_hz.

        urdf: the robot's file, for the physics arm (None: from the chain's DH segments).
        """
        if self.physics:
            from fikm_ros.sim.physics import PhysicsArm, from_dh
            body = from_dh(chain, q0) if urdf is None else \
                PhysicsArm(chain, urdf.read_text(), urdf.parent, q0)
            return Ticked(SimArm(chain, q0, 'physics', 0.05, self.latency_s, body),
                          self.rate_hz)
        dynamics = 'lag' if self.tau_s > 0 else 'ideal'
        return Ticked(SimArm(chain, q0, dynamics, self.tau_s or 0.05, self.latency_s),
                      self.rate_hz)

    def settle_s(self, scenario: Scenario) -> float:
        """Return how long a run of scenario goes on after its path ends [s]."""
        if self.ideal:
            return scenario.settle if scenario.kind == 'track' else 0.0
        return LAG_SETTLE_S


IDEAL = ArmModel()


class Run(NamedTuple):
    """The record of one simulated run, one row per control cycle."""

    t: Array  # (K,) [s]
    desired: Array  # (K, 3) [m]
    actual: Array  # (K, 3) [m] the end-effector the next cycle measures
    q: Array  # (K, n) measured joints at the start of the cycle
    command: Array  # (K, n)
    velocity: Array  # (K, n) commanded velocity [/s]
    gain: Array  # (K,)
    states: list[str]
    metrics: Metrics


@dataclass(frozen=True)
class Prepared:
    """A scenario with its robot and start configuration."""

    scenario: Scenario
    chain: Chain
    q0: Array
    rotation: Array | None = None  # (3, 3) the tip's, held (the ``pose`` task); None: free
    urdf: Path | None = None  # the robot's file, for the physics arm


def prepare(name: str) -> Prepared:
    """Load scenario ``name`` and its robot; find the start configuration.

    A path that starts at the robot's home is filled in from FK; one that starts elsewhere
    gets its start configuration by :func:`solve` from the scenario's ``seed_q``.
    """
    robot = load_scenario(name, np.zeros(3)).robot
    chain = load_robot(robot)
    home_position = Kinematics(chain).fk(chain.home).position
    scenario = load_scenario(name, home_position)
    if scenario.start_q is not None:
        q0 = scenario.start_q
    elif scenario.seed_q is not None:
        q0 = solve(chain, scenario.points[0], seed=scenario.seed_q).q
    else:
        q0 = chain.home.copy()
    return Prepared(scenario, chain, q0)


def simulate(prepared: Prepared, config: ControllerConfig,
             rulebases: tuple[RuleBase, ...] | None = None, arm: ArmModel = IDEAL) -> Run:
    """Run the scenario closed loop: each cycle the controller steps and the arm follows.

    The desired point is sampled once per cycle (f_s = f_c, Eq. 31); with feed-forward on,
    the target carries as its velocity its motion over the last cycle, (d_k - d_(k-1)) / dt,
    zero at the first: what a teleoperation loop knows at cycle k (no look-ahead), and the
    motion the error of cycle k contains. The arm ticks at ``arm.rate_hz``, half a tick out
    of phase with the cycles; each cycle steps from the joint states the arm last published.
    The error of cycle k is between desired point k and the end-effector that cycle k+1
    measures, as live (:mod:`fikm_ros.sim.tracking`): on the ideal arm, where cycle k's
    command puts it, the generated trajectory against the desired one (Sec. IV-B). On an
    arm that is not ideal, runs go on :data:`LAG_SETTLE_S` after the path.
    """
    sc, chain = prepared.scenario, prepared.chain
    config = replace(config, rate_hz=sc.rate_hz, task=chain.task)
    controller = Controller(chain, config, rulebases)
    kin = Kinematics(chain)
    model = arm.build(chain, prepared.q0.astype(float), prepared.urdf)
    rows = list(task_rows(chain.task)[:3]) if chain.task != 'pose' else [0, 1, 2]
    dt = 1.0 / sc.rate_hz
    n_cycles = int(round((sc.duration + arm.settle_s(sc)) * sc.rate_hz)) + 1
    t = np.arange(n_cycles, dtype=float) * dt
    desired = np.array([sc.desired(tk) for tk in t])
    qs = np.empty((n_cycles + 1, chain.n))
    commands = np.empty((n_cycles, chain.n))
    velocities = np.empty((n_cycles, chain.n))
    gains = np.empty(n_cycles)
    states: list[str] = []
    names = chain.joint_names
    for k in range(n_cycles + 1):
        qs[k] = measured = model.measured(k * dt)
        if k == n_cycles:
            break
        velocity = np.zeros(len(task_rows(chain.task)))
        if k:
            velocity[:len(rows)] = (desired[k] - desired[k - 1])[rows] / dt
        result = controller.step(measured, Target(desired[k], prepared.rotation, velocity))
        model.arm.command(k * dt, names, list(result.command))
        commands[k], velocities[k] = result.command, result.velocity
        gains[k] = result.gain
        states.append(result.state)
    actual = np.array([kin.fk(q).position for q in qs[1:]])
    err = np.linalg.norm((desired - actual)[:, rows], axis=1)
    motion_end = sc.duration if sc.kind == 'track' else 0.0
    return Run(t, desired, actual, qs[:-1], commands, velocities, gains, states,
               compute_metrics(t, err, qs[:-1], motion_end))
