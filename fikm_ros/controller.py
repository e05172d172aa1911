"""The one controller: all the state of the loop and one deterministic step (Fig. 1).

Every driver (the live node, the offline simulator, replay, the benchmark, ``fikm solve``)
calls :meth:`Controller.step`; none carries its own copy of the algorithm.
"""
from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from fikm_ros.errors import ConfigError, require_positive
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.gain import AdaptiveGain, GainConfig
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, Pose, task_error, task_rows
from fikm_ros.kinematics.transforms import Array
from fikm_ros.limits import limit_floats
from fikm_ros.mapping import METHODS, ZERO, fikm_indirect_floats, make_mapping
from fikm_ros.stall import StallDetector

# States a step reports (the node adds the ones about its inputs).
TRACKING = 'TRACKING'
CONVERGED = 'CONVERGED'
UNREACHABLE = 'UNREACHABLE'
JOINT_LIMIT = 'JOINT_LIMIT'


@dataclass(frozen=True)
class ControllerConfig:
    """Options of the loop.

    Attributes:
        task: Task space: ``xy``, ``xyz`` or ``pose``.
        method: One of :data:`fikm_ros.mapping.METHODS`.
        rate_hz: Control frequency f_c [Hz] (Eq. 31: 50).
        gain: Which Sec. II-F modifications are on (only for the FIKM methods).
        feedforward: Beyond the paper: feed the target's motion over a cycle forward
            (:meth:`Controller._feedforward`); the feedback sees only the rest of the error.
        position_limits: Keep commands inside the joint limits less ``limit_margin``.
        velocity_limits: Scale steps so no joint exceeds its velocity limit.
        limit_margin: Margin inside the position limits [rad] or [m].
        converged_tolerance: Error below which the state is CONVERGED [m] (or [rad]).
        damping: λ of the DLS baseline.
        max_error: Beyond the paper (None there): the task error fed to the gain and the
            mapping is scaled down to at most this norm [m], the fuzzified dr range of
            Eq. 10, so a far target (out of reach, or a large step) is approached with
            bounded steps instead of saturating every joint.
        stall_cycles: Beyond the paper (None there): hold and report UNREACHABLE when the
            error has not improved by ``stall_progress`` [m] over this many cycles
            (:mod:`fikm_ros.stall`).

    """

    task: str = 'xyz'
    method: str = 'fikm'
    rate_hz: float = 50.0
    gain: GainConfig = field(default_factory=GainConfig)
    feedforward: bool = False
    position_limits: bool = True
    velocity_limits: bool = True
    limit_margin: float = 0.01
    converged_tolerance: float = 5e-4
    damping: float = 0.05
    max_error: float | None = None
    stall_cycles: int | None = None
    stall_progress: float = 1e-4

    def validate(self) -> None:
        """Raise ConfigError naming the first bad value."""
        task_rows(self.task)
        if self.method not in METHODS:
            raise ConfigError(f'method {self.method!r}: use one of {list(METHODS)}')
        require_positive(self, ('rate_hz', 'converged_tolerance', 'damping'))
        if self.max_error is not None:
            require_positive(self, ('max_error',))
        if self.stall_cycles is not None and not self.stall_cycles >= 2:
            raise ConfigError(f'stall_cycles = {self.stall_cycles!r} must be >= 2')
        if not self.limit_margin >= 0:
            raise ConfigError(f'limit_margin = {self.limit_margin!r} must be >= 0')


class Target(NamedTuple):
    """A desired end-effector state in the base frame."""

    position: Array  # (3,) [m]
    rotation: Array | None = None  # (3, 3); used by the ``pose`` task
    velocity: Array | None = None  # (m,) task velocity [m/s | rad/s], for feed-forward


class StepResult(NamedTuple):
    """What one cycle produced."""

    command: Array  # (n,) joint position command
    velocity: Array  # (n,) joint velocity of the command [/s]
    d_theta: Array  # (n,) the applied joint step
    error: Array  # (m,) task error before the step
    error_norm: float  # |error| [m]
    gain: float  # K_applied
    oscillating: bool
    state: str  # TRACKING, CONVERGED, UNREACHABLE or JOINT_LIMIT
    pose: Pose  # end-effector pose at the measured q



class Controller:
    """FIKM (or a baseline) with the adaptive gain, limits and feed-forward."""

    def __init__(self, chain: Chain, config: ControllerConfig,
                 rulebases: tuple[RuleBase, ...] | None = None) -> None:
        """Set up the loop for chain; rule bases (one per task row) for rule-based methods."""
        config.validate()
        self.chain = chain
        self.config = config
        self.kinematics = Kinematics(chain)
        self.mapping = make_mapping(config.method, rulebases, config.damping)
        fikm = config.method.startswith('fikm')
        gain_config = config.gain if fikm else GainConfig(False, False, False)
        self.gain = AdaptiveGain(gain_config)
        self.dt = 1.0 / config.rate_hz
        self._closed_form = config.method == 'fikm'
        self._lower, self._upper = chain.lower.tolist(), chain.upper.tolist()
        self._vmax = chain.velocity.tolist()
        self.stall = None if config.stall_cycles is None else StallDetector(
            config.stall_cycles, config.stall_progress, 10 * config.converged_tolerance)

    def _feedforward(self, dr_ff: Array, jac: Array) -> Array:
        """Return the joint step that realises the target's motion dr_ff (m,) over one cycle.

        Beyond the paper. One FIKM step moves only part of the way (its mapping is a scaled
        transpose, dθ = D_c J^T D_r dr with D_c = diag(1/c_j), D_r = diag(1/r_i), Eq. 29-30),
        and mapping what is left again and again converges, too slowly for a cycle, to
        dθ = D_c J^T (J D_c J^T)^-1 dr: the same column weights, and J dθ = dr. That limit is
        computed here directly (an m x m solve, damped by ``damping`` near singularities).
        """
        c = np.abs(jac).sum(axis=0)
        w = np.divide(1.0, c, out=np.zeros_like(c), where=c > ZERO)  # D_c
        jw = jac * w  # J D_c
        lam2 = self.config.damping ** 2
        return jw.T @ np.linalg.solve(jw @ jac.T + lam2 * np.eye(len(dr_ff)), dr_ff)

    def reset(self) -> None:
        """Clear the filters, the gain history and a stall (a new target, a resume)."""
        self.gain.reset()
        if self.stall is not None:
            self.stall.reset()

    def step(self, q: Array, target: Target) -> StepResult:
        """Run one cycle: from the measured joints q (n,) toward target.

        Eq. 1 (Jacobian) -> error dr -> Sec. II-F gain and filters (Eq. 26-27) -> mapping
        (Eq. 28-30 or a baseline) -> limits -> command q + dθ. The cycle runs on plain
        floats (see :class:`~fikm_ros.kinematics.fk.Kinematics`); the result is numpy.
        """
        cfg = self.config
        ql = q.tolist() if isinstance(q, np.ndarray) else [float(v) for v in q]
        frames, rows = self.kinematics.jacobian_floats(ql, cfg.task)
        pose = Pose(np.array(frames.position), np.array(frames.rotation).reshape(3, 3))
        if cfg.task == 'pose':
            error = task_error(pose, target.position, target.rotation, cfg.task).tolist()
        else:
            goal = target.position.tolist() if isinstance(target.position, np.ndarray) \
                else [float(v) for v in target.position]
            error = [g - p for g, p in zip(goal, frames.position)][:len(rows)]
        error_norm = math.sqrt(sum(e * e for e in error))
        if self.stall is not None and self.stall.update(target.position, error_norm):
            hold = np.zeros(self.chain.n)
            return StepResult(np.array(ql), hold, hold, np.array(error), error_norm, 0.0,
                              False, UNREACHABLE, pose)
        dr = error
        dr_ff: list[float] | None = None
        if cfg.feedforward and target.velocity is not None:
            # The target's motion over a cycle is fed forward; the feedback path (gain,
            # filters, mapping) sees only the error that motion does not explain.
            dr_ff = [float(v) * self.dt for v in target.velocity][:len(rows)]
            dr = [e - f for e, f in zip(error, dr_ff)]
        dr_norm = math.sqrt(sum(e * e for e in dr))
        if cfg.max_error is not None and dr_norm > cfg.max_error:
            dr = [e * (cfg.max_error / dr_norm) for e in dr]
        shaped = self.gain.apply(dr)
        if self._closed_form:
            d_theta = fikm_indirect_floats(shaped.dr, rows)
        else:
            d_theta = self.mapping(np.array(shaped.dr), np.array(rows)).tolist()
        self.gain.record(d_theta)
        if dr_ff is not None:
            ff = self._feedforward(np.array(dr_ff), np.array(rows))
            d_theta = [a + b for a, b in zip(d_theta, ff.tolist())]
        limited = limit_floats(self._lower, self._upper, self._vmax, ql, d_theta, self.dt,
                               cfg.position_limits, cfg.velocity_limits, cfg.limit_margin)
        step = limited.d_theta
        state = TRACKING
        if error_norm < cfg.converged_tolerance:
            state = CONVERGED
        elif limited.at_position_limit:
            state = JOINT_LIMIT
        elif error_norm > 10 * cfg.converged_tolerance:
            moved = math.sqrt(sum(sum(a * b for a, b in zip(row, step)) ** 2 for row in rows))
            if moved < 1e-3 * error_norm:
                state = UNREACHABLE
        d = np.array(step)
        return StepResult(np.array([a + b for a, b in zip(ql, step)]), d / self.dt, d,
                          np.array(error), error_norm, shaped.gain, shaped.oscillating, state,
                          pose)
