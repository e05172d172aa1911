"""Compile (or load from numba's cache) every kernel of the step: ``python -m fikm_ros.warm``.

``make setup`` runs it once, so that no process compiles in its first cycle.
"""
import numpy as np

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.latency import LatencyEstimator
from fikm_ros.mapping import rulebases_for
from fikm_ros.robots import load_robot


def warm() -> None:
    """Compile (or load from the cache) every kernel by running each once on a small robot."""
    chain = load_robot('planar_2dof')
    for method in ('fikm', 'fikm-direct', 'dls'):
        for loop, accel in (('measured', None), ('commanded', (10.0,))):
            config = ControllerConfig(task=chain.task, method=method, feedforward=True,
                                      loop=loop, acceleration=accel, anticipate_s=0.1)
            controller = Controller(chain, config, rulebases_for(chain, chain.task, method))
            for _ in range(2):
                controller.step(chain.home + 0.3, Target(np.array([1.0, 0.5, 0.0]), None,
                                                         np.zeros(2)))
            controller.step(chain.home + 0.3, Target(np.array([1.0, 0.5, 0.0])))  # fikm_ros.lean
            controller.brake(chain.home + 0.3)
    latency = LatencyEstimator(chain.n, 0.02)
    for k in range(3):
        latency.update(np.full(chain.n, 0.01 * k), np.full(chain.n, 0.01 * k))
    latency.fit()


if __name__ == '__main__':
    warm()
