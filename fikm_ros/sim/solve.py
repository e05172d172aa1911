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
          tolerance: float = 1e-4, max_cycles: int = 2000) -> Solution:
    """Run the controller from ``seed`` (default: home) until the error is below tolerance.

    Raises:
        NotConverged: the error did not fall below tolerance within max_cycles (out of reach,
            say); the exception carries the best Solution found.

    """
    config = config or ControllerConfig(task=chain.task)
    config = replace(config, converged_tolerance=tolerance, task=config.task or chain.task)
    controller = Controller(chain, config)
    q = (chain.home if seed is None else np.asarray(seed, dtype=float)).copy()
    target = Target(np.asarray(position, dtype=float), rotation)
    best = Solution(q, np.inf, 0, False)
    for cycle in range(1, max_cycles + 1):
        result = controller.step(q, target)
        if result.error_norm < best.error:
            best = Solution(q.copy(), result.error_norm, cycle - 1, False)
        if result.state == CONVERGED:
            return Solution(q, result.error_norm, cycle - 1, True)
        q = result.command
    raise NotConverged(f'did not converge within {max_cycles} cycles: best error '
                       f'{best.error * 1000:.3f} mm', best)
