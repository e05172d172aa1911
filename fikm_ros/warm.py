"""Compile (or load from numba's cache) every kernel of the step: ``python -m fikm_ros.warm``.

``make setup`` runs it once, so that no process compiles in its first cycle: the step on a
small robot in each mode, and, with example-robot-data, the Panda under fikm_node's own
defaults with collision checking, jogged onto a table (ideal and lagging arm), which also
loads the convergence loop, the collision stage and its damper, the rule generator's URDF
path and a pose in a moving frame. (Without them, each first process of a fresh clone
compiled the collision stage itself, seconds of a test's time.)
"""
import shutil

import numpy as np

from fikm_ros import compiled
from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.frames import Frames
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
    for accel in (None, (10.0,)):  # fikm_node's default cycle (fikm_ros.lean_converge)
        config = ControllerConfig(task=chain.task, loop='commanded', acceleration=accel,
                                  iterations=50, settle_gain=2.0, stall_cycles=25)
        controller = Controller(chain, config)
        for _ in range(2):
            controller.step(chain.home + 0.3, Target(np.array([1.0, 0.5, 0.0])))
    Kinematics(chain).fk(chain.home + 0.3)  # the end-effector at the measured joints
    latency = LatencyEstimator(chain.n, 0.02)
    for k in range(3):
        latency.update(np.full(chain.n, 0.01 * k), np.full(chain.n, 0.01 * k))
    latency.fit()
    frames = Frames(chain)  # a pose in a frame that moves (link1, after the first joint)
    frames.to_base('link1', chain.home, np.zeros(3), np.eye(3))
    frames.quaternion_to_base('link1', chain.home, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    _warm_collisions()
    prune()


def prune() -> None:
    """Remove the kernels' caches of other versions of the sources (compiled.cache_dir)."""
    if compiled.CACHE is None:
        return
    for old in compiled.CACHE.parent.glob(compiled.PREFIX + '*'):
        if old != compiled.CACHE:
            shutil.rmtree(old, ignore_errors=True)


def _warm_collisions() -> None:
    """The Panda with collision checking: fikm_node's defaults, jogged onto a table."""
    from fikm_ros.sim import obstacles
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    if not EXAMPLE_ROBOTS.exists():  # a test dependency: not on every install
        return
    for lag in (False, True):
        run = obstacles.setup('panda', lag=lag)
        obstacles.add_table(run)
        obstacles.jog(run, (0.0, 0.0, -obstacles.SPEED), 0.2)
        obstacles.jog(run, (obstacles.SPEED, 0.0, 0.0), 0.1, judge=False)
        chain = run.teleop.chain  # a pose given in the tip's frame, which moves
        run.teleop.frames.to_base(chain.tip_frame, run.arm.q, np.zeros(3), np.eye(3))


if __name__ == '__main__':
    warm()
