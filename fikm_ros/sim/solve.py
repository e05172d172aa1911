"""One-shot IK: run the mapping to convergence toward a fixed target (Sec. IV-C's first case)."""
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from fikm_ros.controller import CONVERGED, Controller, ControllerConfig, Target
from fikm_ros.errors import NotConverged
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array


class Solution(NamedTuple):
    """Result of :func:`solve`."""

    q: Array  # (n,) joint positions
    error: float  # residual task error [m] (position rows) or combined for ``pose``
    cycles: int
    converged: bool


def solve(chain: Chain, position: Array, rotation: Array | None = None,
          seed: Array | None = None, config: ControllerConfig | None = None,
          tolerance: float = 1e-4, max_cycles: int = 2000, restarts: int = 10,
          patience: int = 40) -> Solution:
    """Run the controller from ``seed`` (default: home) until the error is below tolerance.

    A run that has not improved its best error by 1 % in ``patience`` cycles is stuck (at a
    joint limit, say): the solve starts again from joints drawn at random within the limits
    (a fixed draw: the same answer every time), up to ``restarts`` times, within
    ``max_cycles`` cycles in all.

    Raises:
        NotConverged: the error did not fall below tolerance within max_cycles (out of reach,
            say); the exception carries the best Solution found.

    """
    config = config or ControllerConfig(task=chain.task)
    config = replace(config, converged_tolerance=tolerance, task=config.task or chain.task)
    target = Target(np.asarray(position, dtype=float), rotation)
    rng = np.random.default_rng(0)
    low = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    high = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    q = (chain.home if seed is None else np.asarray(seed, dtype=float)).copy()
    best = Solution(q, np.inf, 0, False)
    cycle = 0
    for _ in range(restarts + 1):
        controller = Controller(chain, config)
        mark, run_best, since = np.inf, np.inf, 0
        while cycle < max_cycles and since < patience:
            cycle += 1
            result = controller.step(q, target)
            if result.error_norm < best.error:
                best = Solution(q.copy(), result.error_norm, cycle - 1, False)
            if result.state == CONVERGED:
                return Solution(q, result.error_norm, cycle - 1, True)
            run_best = min(run_best, result.error_norm)
            since += 1
            if run_best < 0.99 * mark:  # 1 % better than when last counted from
                mark, since = run_best, 0
            q = result.command
        if cycle >= max_cycles:
            break
        q = rng.uniform(low, high)
    raise NotConverged(f'did not converge within {max_cycles} cycles: best error '
                       f'{best.error * 1000:.3f} mm', best)
