"""The closed-loop simulator of Sec. IV-B: the arm follows the commanded joints at f_c."""
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, task_rows
from fikm_ros.kinematics.transforms import Array
from fikm_ros.robots import load_robot
from fikm_ros.sim.metrics import Metrics, compute_metrics
from fikm_ros.sim.scenario import Scenario, load_scenario
from fikm_ros.sim.solve import solve


class Run(NamedTuple):
    """The record of one simulated run, one row per control cycle."""

    t: Array  # (K,) [s]
    desired: Array  # (K, 3) [m]
    actual: Array  # (K, 3) [m] the end-effector after the cycle's command
    q: Array  # (K, n) measured joints at the start of the cycle
    command: Array  # (K, n)
    gain: Array  # (K,)
    states: list[str]
    metrics: Metrics


@dataclass(frozen=True)
class Prepared:
    """A scenario with its robot and start configuration."""

    scenario: Scenario
    chain: Chain
    q0: Array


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
             rulebases: tuple[RuleBase, ...] | None = None) -> Run:
    """Run the scenario closed loop: each cycle the controller steps and the arm moves there.

    The desired point is sampled once per cycle (f_s = f_c, Eq. 31); with feed-forward on,
    the target carries as its velocity its motion over the last cycle, (d_k - d_(k-1)) / dt,
    zero at the first: what a teleoperation loop knows at cycle k (no look-ahead), and the
    motion the error of cycle k contains. The error of cycle k is between desired point k
    and the end-effector where cycle k's command puts it: the generated trajectory against
    the desired one, point by point (Sec. IV-B).
    """
    sc, chain = prepared.scenario, prepared.chain
    config = replace(config, rate_hz=sc.rate_hz, task=chain.task)
    controller = Controller(chain, config, rulebases)
    kin = Kinematics(chain)
    rows = list(task_rows(chain.task)[:3]) if chain.task != 'pose' else [0, 1, 2]
    dt = 1.0 / sc.rate_hz
    run_end = sc.duration + (sc.settle if sc.kind == 'track' else 0.0)
    n_cycles = int(round(run_end * sc.rate_hz)) + 1
    q = prepared.q0.astype(float).copy()
    t = np.arange(n_cycles, dtype=float) * dt
    desired = np.array([sc.desired(tk) for tk in t])
    actual = np.empty((n_cycles, 3))
    qs = np.empty((n_cycles, chain.n))
    commands = np.empty((n_cycles, chain.n))
    gains = np.empty(n_cycles)
    states: list[str] = []
    for k in range(n_cycles):
        velocity = (desired[k] - desired[k - 1])[rows] / dt if k else np.zeros(len(rows))
        result = controller.step(q, Target(desired[k], None, velocity))
        actual[k] = kin.fk(result.command).position
        qs[k] = q
        commands[k] = result.command
        gains[k] = result.gain
        states.append(result.state)
        q = result.command
    err = np.linalg.norm((desired - actual)[:, rows], axis=1)
    motion_end = sc.duration if sc.kind == 'track' else 0.0
    return Run(t, desired, actual, qs, commands, gains, states,
               compute_metrics(t, err, qs, motion_end))


def simulate_named(name: str, config: ControllerConfig = ControllerConfig()) -> Run:
    """Prepare and simulate a bundled scenario."""
    return simulate(prepare(name), config)
