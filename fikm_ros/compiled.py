"""The one place that compiles the hot path: ``numba.njit`` with an on-disk cache.

The step runs a few hundred floating-point operations on 2-7 joints; in Python each of them
costs tens of nanoseconds and each numpy call about a microsecond, so the step's kernels
(chain pass and Jacobian, gain, mapping, limits, the rule generator's Eq. 16 loop) are
compiled. They stay plain Python source: ``NUMBA_DISABLE_JIT=1`` runs the very same code
uncompiled. The cache lives beside the sources (or in numba's per-user cache directory when
that is read-only); ``make setup`` fills it.
"""
from typing import Any, Callable, TypeVar

import numba

F = TypeVar('F', bound=Callable[..., Any])


def kernel(func: F) -> F:
    """Compile func in nopython mode, IEEE arithmetic (no fastmath), cached on disk."""
    return numba.njit(cache=True, nogil=True)(func)  # type: ignore[return-value]


def warm() -> None:
    """Compile (or load from the cache) every kernel by running each once on a small robot."""
    import numpy as np

    from fikm_ros.controller import Controller, ControllerConfig, Target
    from fikm_ros.fuzzy.robot_rules import rulebases_for
    from fikm_ros.latency import LatencyEstimator
    from fikm_ros.robots import load_robot
    chain = load_robot('planar_2dof')
    for method in ('fikm', 'fikm-direct', 'dls'):
        for loop, accel in (('measured', None), ('commanded', (10.0,))):
            config = ControllerConfig(task=chain.task, method=method, feedforward=True,
                                      loop=loop, acceleration=accel, anticipate_s=0.1)
            controller = Controller(chain, config, rulebases_for(chain, chain.task, method))
            for _ in range(2):
                controller.step(chain.home + 0.3, Target(np.array([1.0, 0.5, 0.0]), None,
                                                         np.zeros(2)))
            controller.brake(chain.home + 0.3)
    latency = LatencyEstimator(chain.n, 0.02)
    for k in range(3):
        latency.update(np.full(chain.n, 0.01 * k), np.full(chain.n, 0.01 * k))


if __name__ == '__main__':
    warm()
