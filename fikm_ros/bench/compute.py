"""Cost per cycle: the whole step and the mapping alone, FIKM against the usual alternatives.

Every method is timed in the same run, call by call, on the same configurations and targets
(fixed seed), so the ratios hold on a noisy machine.
"""
from collections.abc import Callable
from functools import partial
import time
from typing import Any

import numpy as np

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import task_rows
from fikm_ros.kinematics.transforms import Array
from fikm_ros.mapping import REGISTRY, make_mapping, rulebases_for
from fikm_ros.robots import load_robot

ROBOTS = ('planar_2dof', 'planar_4dof', 'puma560', 'arm_7dof')
#: The methods timed: the registry's, but for the slow rule-evaluated indirect FIKM.
METHODS = tuple(spec.name for spec in REGISTRY.values() if spec.benchmarked)


#: fikm_node's loop for an arm that lags: from the last command, with acceleration limits.
LAG_LOOP: dict[str, Any] = {'method': 'fikm', 'loop': 'commanded', 'acceleration': (10.0,)}
LAG_METHOD = 'fikm+lag-loop'
#: fikm_node's default cycle: that loop with the mapping iterated to convergence (issue 21).
NODE_LOOP: dict[str, Any] = {**LAG_LOOP, 'iterations': 50}
NODE_METHOD = 'fikm 50 (node default)'


def percentiles(samples_ns: list[int]) -> tuple[float, float]:
    """Return the median and p99 [µs] of timings in ns."""
    a = np.array(samples_ns) * 1e-3
    return float(np.median(a)), float(np.percentile(a, 99))


def time_interleaved(calls: dict[str, Callable[[int], Any]],
                     n: int) -> dict[str, tuple[float, float]]:
    """Time each call f(k) for k < n, the calls taking turns; return median and p99 [µs].

    Taking turns call by call spreads the machine's noise evenly over the methods.
    """
    samples: dict[str, list[int]] = {name: [] for name in calls}
    clock = time.perf_counter_ns
    for k in range(n):
        for name, f in calls.items():
            t0 = clock()
            f(k)
            samples[name].append(clock() - t0)
    return {name: percentiles(v) for name, v in samples.items()}


def time_calls(f: Callable[[int], Any], n: int) -> tuple[float, float]:
    """Time f(k) for k < n one call at a time; return median and p99 [µs]."""
    return time_interleaved({'f': f}, n)['f']


def workload(chain: Chain, n: int, seed: int = 0) -> tuple[Array, Array]:
    """Return n configurations (n, dof) and targets (n, 3) 5 cm around the end-effector."""
    from fikm_ros.kinematics.fk import Kinematics
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi)
    qs = lo + (hi - lo) * rng.uniform(0.2, 0.8, (n, chain.n))
    kin = Kinematics(chain)
    targets = np.array([kin.fk(q).position for q in qs]) + rng.normal(0.0, 0.05, (n, 3))
    if chain.task == 'xy':
        targets[:, 2] = 0.0
    return qs, targets


def _step(controller: Controller, qs: Array, goals: list[Target], k: int) -> Any:
    """Run the whole step on sample k."""
    return controller.step(qs[k], goals[k])


def _mapping(mapping: Callable[[Array, Array], Array], jacs: list[Array], drs: Array,
             k: int) -> Any:
    """Call a mapping on sample k (the closed-form FIKM's is compiled, as the step calls it)."""
    return mapping(drs[k], jacs[k])


def bench_robot(robot: str, n: int) -> tuple[list[dict[str, Any]], dict[str, Any] | None]:
    """Time each method's whole step and mapping on robot; return one row per method.

    And Pinocchio's row (None without Pinocchio): its FK + Jacobian and our DLS, timed alone
    and in turns with our steps, where each call finds the caches as the others left them,
    as ours do. That pass is a second one: the rows of ours are those of the first, in the
    turns they always had (a step beside one more method costs a little more: arm_7dof's
    lag-loop step 4.2 -> 4.4 µs). The row has our paper and lag-loop steps of that pass too,
    which its ratios are of.
    """
    chain = load_robot(robot)
    qs, targets = workload(chain, n)
    m = len(task_rows(chain.task))
    goals = [Target(t) for t in targets]
    drs = np.random.default_rng(1).normal(0.0, 0.01, (n, m))
    steps: dict[str, Callable[[int], Any]] = {}
    maps: dict[str, Callable[[int], Any]] = {}
    for method in METHODS:
        rbs = rulebases_for(chain, chain.task, method)
        controller = Controller(chain, ControllerConfig(task=chain.task, method=method), rbs)
        steps[method] = partial(_step, controller, qs, goals)
        jacs = [controller.kinematics.jacobian(q, chain.task)[1] for q in qs]
        maps[method] = partial(_mapping, make_mapping(method, rbs), jacs, drs)
    # The same FIKM step in the loop for a lagging arm, timed in the same turns (issue 12).
    lag = Controller(chain, ControllerConfig(task=chain.task, **LAG_LOOP))
    steps[LAG_METHOD] = partial(_step, lag, qs, goals)
    node = Controller(chain, ControllerConfig(task=chain.task, **NODE_LOOP))
    steps[NODE_METHOD] = partial(_step, node, qs, goals)
    step_t, map_t = time_interleaved(steps, n), time_interleaved(maps, n)
    rows = [{'robot': robot, 'rows': m, 'dof': chain.n, 'method': method,
             'step_median_us': step_t[method][0], 'step_p99_us': step_t[method][1],
             'mapping_median_us': map_t[method][0], 'mapping_p99_us': map_t[method][1]}
            for method in METHODS]
    rows += [{'robot': robot, 'rows': m, 'dof': chain.n, 'method': name,
              'step_median_us': step_t[name][0], 'step_p99_us': step_t[name][1],
              'mapping_median_us': None, 'mapping_p99_us': None}
             for name in (LAG_METHOD, NODE_METHOD)]
    reference = pinocchio_step(chain, qs, targets)
    if reference is None:
        return rows, None
    beside = time_interleaved({**steps, PINOCCHIO: reference}, n)
    return rows, {'robot': robot, 'method': PINOCCHIO, 'step_median_us': beside[PINOCCHIO][0],
                  'step_p99_us': beside[PINOCCHIO][1],
                  'alone_median_us': time_calls(reference, n)[0],
                  'fikm_median_us': beside['fikm'][0], 'lag_median_us': beside[LAG_METHOD][0]}


PINOCCHIO = 'pinocchio+dls'


def pinocchio_step(chain: Chain, qs: Array, targets: Array) -> Callable[[int], Array] | None:
    """Return Pinocchio's FK + Jacobian plus our DLS mapping on chain, as a step of sample k.

    Built from chain's URDF; sample k: qs[k] (n,) toward targets[k] (3,). None without
    Pinocchio.
    """
    try:
        import pinocchio as pin
    except ImportError:
        return None
    from fikm_ros.kinematics.urdf_export import chain_to_urdf
    model = pin.buildModelFromXML(chain_to_urdf(chain))
    data = model.createData()
    frame = model.getFrameId(chain.tip_frame)
    rows = list(task_rows(chain.task))
    dls = make_mapping('dls')
    frame_kind = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def step(k: int) -> Array:
        q = qs[k]
        jac = pin.computeFrameJacobian(model, data, q, frame, frame_kind)[rows]
        pin.updateFramePlacement(model, data, frame)
        error = (targets[k] - data.oMf[frame].translation)
        dr = error[rows] if chain.task != 'pose' else np.concatenate([error, np.zeros(3)])
        return q + dls(dr, jac)
    return step


def bench_frames(n: int) -> dict[str, Any]:
    """Time taking a pose target given in the base frame and in a moving frame (arm_7dof).

    What a command frame adds: the frame's pose at the measured joints, per message.
    """
    from fikm_ros.teleop.inputs import JointStateIn, PoseIn
    from fikm_ros.teleop.params import default_parameters, teleop_config
    from fikm_ros.teleop.session import Teleop
    chain = load_robot('arm_7dof')
    teleop = Teleop(chain, teleop_config({**default_parameters('fikm_node')}, chain))
    teleop.handle(JointStateIn(1.0, tuple(chain.joint_names), tuple(chain.home + 0.1)))
    quat = (0.0, 0.0, 0.0, 1.0)
    target = (0.3, -0.4, 0.5)
    calls: dict[str, Callable[[int], Any]] = {
        frame or 'base': partial(_take, teleop, PoseIn(1.0, 1.0, frame, target, quat))
        for frame in ('', 'link7')}
    times = time_interleaved(calls, n)
    return {'base_median_us': times['base'][0], 'moving_median_us': times['link7'][0]}


def _take(teleop: Any, event: Any, _k: int) -> Any:
    """Hand the loop one event."""
    return teleop.handle(event)
