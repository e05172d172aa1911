"""The one controller: all the state of the loop and one deterministic step (Fig. 1).

Every driver (the live node, the offline simulator, replay, the benchmark, ``fikm solve``)
calls :meth:`Controller.step`; none carries its own copy of the algorithm.
"""
import math
from typing import TYPE_CHECKING

import numpy as np

from fikm_ros.anticipate import Anticipation
from fikm_ros.collision.report import FREE
from fikm_ros.controller_config import ControllerConfig
from fikm_ros.converge import TOLERANCE, converge
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.gain import AdaptiveGain, GainConfig
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, Pose, task_error, task_rows
from fikm_ros.kinematics.transforms import Array, axis_angle_matrix
from fikm_ros.lean_converge import converged_step
from fikm_ros.lean_io import LeanResult, LeanStep
from fikm_ros.limits import limit_step
from fikm_ros.loop import COMMANDED, CommandState, max_lead
from fikm_ros.mapping import make_mapping, method_spec
from fikm_ros.settle import Settle
from fikm_ros.stages import (
    cap_error,
    feedforward,
    fikm_cycle,
    fikm_cycle_tracked,
    position_error,
    task_motion,
)
from fikm_ros.stall import StallDetector
from fikm_ros.states import State
from fikm_ros.step_io import StepResult, Target

if TYPE_CHECKING:  # the collision stage imports coal: only with collisions on
    from fikm_ros.collision.guard import Guard

# States a step reports (the node adds the ones about its inputs).
TRACKING, CONVERGED = State.TRACKING, State.CONVERGED
UNREACHABLE, JOINT_LIMIT, OBSTACLE = State.UNREACHABLE, State.JOINT_LIMIT, State.OBSTACLE
FLOAT = np.dtype(float)
__all__ = ['CONVERGED', 'JOINT_LIMIT', 'OBSTACLE', 'TRACKING', 'UNREACHABLE', 'Controller',
           'ControllerConfig', 'StepResult', 'Target']  # from controller_config.py, step_io.py


def _go(_error_norm: float) -> bool:
    """Never hold (no stall detector)."""
    return False


class Controller:
    """FIKM (or a baseline) with the adaptive gain, limits and feed-forward."""

    def __init__(self, chain: Chain, config: ControllerConfig,
                 rulebases: tuple[RuleBase, ...] | None = None,
                 guard: 'Guard | None' = None) -> None:
        """Set up the loop for chain; rule bases (one per task row) for rule-based methods.

        guard: the collision stage (None: off), which limits every step before it is sent.
        """
        config.validate()
        self.guard = guard
        self.chain = chain
        self.config = config
        self.kinematics = Kinematics(chain)
        self.mapping = make_mapping(config.method, rulebases, config.damping)
        spec = method_spec(config.method)
        gain_config = config.gain if spec.adaptive_gain else GainConfig(False, False, False)
        self.gain = AdaptiveGain(gain_config)
        self._m = len(task_rows(config.task))
        self.gain.size(self._m, chain.n)
        self.dt = 1.0 / config.rate_hz
        self._closed_form = spec.closed_form and config.fused
        self._iterate = spec.closed_form and config.iterations > 1
        self._accel = config.acceleration is not None
        self._limits = (chain.lower, chain.upper, chain.velocity)
        self._amax = config.accelerations(chain)
        #: The loop's joints and the command sent, what the next step starts from.
        self.command = CommandState(
            config.loop, max_lead(config.max_lead_s, chain.velocity),
            (*self._limits, self._amax) if self._accel else None, self.dt, config.limit_margin)
        self._no_ff = np.zeros(chain.n)
        #: anticipate_s: fixed, or the arm's measured delay (fikm_ros.anticipate).
        self.anticipation = Anticipation(config.anticipate_s, self._m, chain.n, self.dt)
        #: position_error's outputs: tip position, rotation, J and error, reused every cycle.
        self._work = (np.empty(3), np.empty((3, 3)), np.empty((self._m, chain.n)),
                      np.empty(self._m))
        self.settle = Settle(config.settle_gain if config.loop == COMMANDED else 0.0, self.dt)
        self.stall = None if config.stall_cycles is None else StallDetector(
            config.stall_cycles, config.stall_progress, 10 * config.converged_tolerance)
        #: The whole step in one compiled call, where it is one mapping (fikm_ros.lean).
        self._lean = None
        if self._closed_form and guard is None and self._m <= 3 and (self._iterate or (
                not self.settle.gain and self.stall is None)):
            gc = self.gain.config
            self._lean = LeanStep(
                self.kinematics, self.gain, self.command, self._limits, self._amax, self._m,
                self.dt, config.limit_margin, config.max_error or 0.0,
                config.converged_tolerance, (gc.code, gc.oscillation, gc.filters,
                                             config.position_limits, config.velocity_limits,
                                             self._accel))
            self._limits = self._lean.limits
            if self._accel:  # the command's limits: the same views (a speed scale on both)
                self.command.limits = (*self._limits, self._lean.amax)

    def _converge(self, q: Array, target: Target, pose: Pose) -> tuple[Array, bool]:
        """Return the step (n,) of FIKM iterated to the target from q (n,), a limit held.

        The second: whether a position limit held a joint (:func:`fikm_ros.converge.converge`).

        The goal is the target, ahead by the anticipation lead (``anticipate_s``, with the
        target's velocity). ``max_error`` is not used: the joints' box bounds each cycle's
        step, and a far target is approached in joint space (a straight line to it in the
        task space can pass the base, where the arm is slow).
        """
        cfg = self.config
        goal = np.array(target.position, dtype=float)
        rotation = pose.rotation if target.rotation is None else np.asarray(target.rotation)
        if self.anticipation.seconds and target.velocity is not None:
            lead = self.anticipation.lead(np.asarray(target.velocity, dtype=float)[:self._m])
            goal[:min(self._m, 3)] += lead[:3]
            if self._m == 6:
                turn = float(np.linalg.norm(lead[3:]))
                if turn > 0.0:
                    rotation = axis_angle_matrix(lead[3:] / turn, turn) @ rotation
        step, _, held = converge(q, goal, np.ascontiguousarray(rotation, dtype=float),
                                 cfg.iterations, TOLERANCE, *self._limits, self.dt,
                                 cfg.position_limits, cfg.velocity_limits, cfg.limit_margin,
                                 *self.kinematics.arrays, self._m, cfg.wrist_band,
                                 cfg.wrist_speed)
        return step, held

    def _where(self, target: Target) -> Array:
        """Return what tells whether the target moved: its position (3,).

        For the ``pose`` task also its rotation's entries (12,): a turn of about 1 mrad
        moves them by about 1e-3, so a rotation jog is no stall.
        """
        if self.config.task != 'pose' or target.rotation is None:
            return target.position
        return np.concatenate([target.position, np.asarray(target.rotation).ravel()])

    def set_speed_scale(self, scale: float) -> None:
        """Scale every joint's velocity limit to scale (0, 1] times the robot's."""
        self._limits[2][:] = self.chain.velocity * scale

    def reset(self) -> None:
        """Clear the filters, the gain history and a stall (a new target, a resume).

        The last command and its velocity stay: what follows starts from them, within the
        acceleration limits.
        """
        self.gain.reset()
        if self.stall is not None:
            self.stall.reset()

    def brake(self, q: Array) -> tuple[Array, Array]:
        """Return the command (n,) and velocity (n,) [/s] of a hold from the measured q (n,).

        See :meth:`fikm_ros.loop.CommandState.brake`.
        """
        cs = self.command
        before = None if cs.command is None else cs.command.copy()
        command, velocity = cs.brake(cs.start(np.asarray(q, dtype=float)))
        if before is not None and self.guard is not None:
            jac = self.kinematics.jacobian(before, self.config.task)[1]
            command, velocity, _ = self.guard.keep_clear(cs, before, command, velocity, jac,
                                                         self._limits[2], self.dt)
        self.anticipation.observe(np.asarray(q, dtype=float), command)
        return command, velocity

    def warm_up(self) -> None:
        """Run one step at home and forget it, so the compiled kernels are ready.

        Their first call loads them from numba's cache (about 0.25 s); a node does it at start
        instead of in its first cycle.
        """
        home = self.chain.home
        if self.guard is not None:
            self.guard.warm_up()
        self.step(home, Target(self.kinematics.fk(home).position + 0.01))
        self.brake(home)
        self.reset()
        self.command.forget()
        self.settle.forget()
        self.anticipation.forget()

    def step(self, q_measured: Array, target: Target) -> StepResult | LeanResult:
        """Run one cycle (:meth:`_step`); with ``anticipate_s: auto`` also measure the delay.

        Where the step is one mapping, and no feed-forward, it is one compiled call
        (:mod:`fikm_ros.lean`), whose result has the same fields.
        """
        lean, cfg = self._lean, self.config
        if lean is not None and (target.velocity is None or not (
                cfg.feedforward or (self._iterate and self.anticipation.seconds))):
            q, goal = q_measured, target.position
            if type(q) is not np.ndarray or q.dtype != FLOAT:  # as lean_step is compiled for
                q = np.asarray(q, dtype=float)
            if type(goal) is not np.ndarray or goal.dtype != FLOAT:
                goal = np.asarray(goal, dtype=float)
            result: StepResult | LeanResult = self._converged(lean, q, goal) \
                if self._iterate else lean.step(self.command, q, goal)
        else:
            result = self._step(q_measured, target)
        if self.anticipation.latency is not None:
            self.anticipation.observe(np.asarray(q_measured, dtype=float), result.command)
        return result

    def _converged(self, lean: LeanStep, q_measured: Array,
                   aim: Array) -> StepResult | LeanResult:
        """:meth:`_step`'s iterated cycle in two compiled calls (:mod:`fikm_ros.lean_converge`).

        On lean's buffers; q_measured (n,) and aim (3,) [m], float arrays; the stall detector
        and the settle stage around them, as in _step.
        """
        cfg, settle, stall = self.config, self.settle, self.stall
        goal = aim + settle.shift if settle.gain else aim
        result, held = converged_step(
            lean, self.command, q_measured, goal, int(cfg.iterations),
            float(cfg.wrist_band), float(cfg.wrist_speed),
            (lambda e: stall.update(goal, e)) if stall is not None else _go)
        if held:
            q = result.start
            command, velocity = self.brake(q_measured)
            return StepResult(command, velocity, command - q, result.error, result.error_norm,
                              0.0, False, UNREACHABLE, result.pose, q)
        if settle.gain:
            settle.update(q_measured, lambda qm: self.kinematics.fk(qm).position, aim,
                          result.state == CONVERGED, cfg.converged_tolerance)
        return result

    def _step(self, q_measured: Array, target: Target) -> StepResult:
        """Run one cycle: given the measured joints (n,), toward target.

        Start (the measured joints, or the last command: ``loop``) -> Eq. 1 (Jacobian) ->
        error dr -> Sec. II-F gain and filters (Eq. 26-27) -> mapping (Eq. 28-30 or a
        baseline) -> limits -> command q + dθ. The kernels are compiled (fikm_ros.compiled);
        for the closed-form FIKM everything after the error is one call, :func:`fikm_cycle`.
        """
        cfg, m = self.config, self._m
        q = self.command.start(np.asarray(q_measured, dtype=float))
        aim = target.position
        if self.settle.gain:  # the goal shifted by the measured offset at rest (settle.py)
            target = Target(np.asarray(aim, dtype=float) + self.settle.shift, target.rotation,
                            target.velocity)
        if cfg.task == 'pose':
            pose, jac = self.kinematics.jacobian(q, cfg.task)
            error = task_error(pose, target.position, target.rotation, cfg.task)
            error_norm = math.sqrt(float(error @ error))
        else:
            position, rotation, jac, error = self._work
            error_norm = position_error(q, np.asarray(target.position, dtype=float),
                                        *self.kinematics.arrays, *self._work)
            pose = Pose(position.copy(), rotation.copy())
            error = error.copy()
        if self.stall is not None and self.stall.update(self._where(target), error_norm):
            command, velocity = self.brake(q_measured)
            return StepResult(command, velocity, command - q, error, error_norm, 0.0, False,
                              UNREACHABLE, pose, q)
        dr, ff = error, self._no_ff
        if cfg.feedforward and target.velocity is not None:
            # The target's motion over a cycle is fed forward; the feedback path (gain,
            # filters, mapping) sees only the error that motion does not explain.
            velocity = np.asarray(target.velocity, dtype=float)[:m]
            dr_ff = velocity * self.dt
            dr = error - dr_ff
            if self.anticipation.seconds:  # toward where the target will be when it gets there
                dr = dr + self.anticipation.lead(velocity)
            ff = feedforward(dr_ff, jac, cfg.damping)
        g, lim, max_error = self.gain, self._limits, cfg.max_error or 0.0
        braking, sent = False, None
        if self._iterate:
            step, at_limit = self._converge(q, target, pose)
            k, osc, moved = 1.0, False, task_motion(jac, step)
        elif self._closed_form and self._accel and self.guard is None:
            gc, cs = g.config, self.command
            if cs.command is None or cs.virtual is None:
                cs.command, cs.virtual = q.copy(), q.copy()
            step, k, osc, at_limit, moved, braking = fikm_cycle_tracked(
                dr, jac, q, ff, max_error, g.errors, g.k_applied, g.dr_previous, g.last_step,
                g.changes, gc.code, g.peaks, gc.oscillation, gc.filters, *lim, self.dt,
                cfg.position_limits, cfg.velocity_limits, cfg.limit_margin, self._amax,
                cs.command, cs.velocity, cs.virtual)
            sent = (cs.command.copy(), cs.velocity.copy())
        elif self._closed_form:
            gc = g.config
            step, k, osc, at_limit, moved = fikm_cycle(
                dr, jac, q, ff, max_error, g.errors, g.k_applied, g.dr_previous, g.last_step,
                g.changes, gc.code, g.peaks, gc.oscillation, gc.filters, *lim, self.dt,
                cfg.position_limits, cfg.velocity_limits, cfg.limit_margin)
        else:
            shaped = g.apply(cap_error(dr, max_error))
            d_theta = self.mapping(shaped.dr, jac)
            g.record(d_theta)
            step, _, at_limit = limit_step(*lim, q, d_theta + ff, self.dt, cfg.position_limits,
                                           cfg.velocity_limits, cfg.limit_margin)
            k, osc, moved = shaped.gain, shaped.oscillating, task_motion(jac, step)
        report, before = FREE, q
        if self.guard is not None:
            if self.command.command is not None:
                before = self.command.command.copy()
            step, report = self.guard.limit(q, step, jac, lim[2], self.dt)
        if sent is None:
            command, velocity, braking = self.command.send(q, step)
        else:
            command, velocity = sent
        if self.guard is not None and bool(np.logical_or.reduce(command != q + step)):
            # (np.array_equal's test without its Python wrapper: tens of µs of a cold cycle)
            command, velocity, sent_report = self.guard.keep_clear(
                self.command, before, command, velocity, jac, lim[2], self.dt)
            report = report if not sent_report.limited else sent_report
        state = TRACKING
        if error_norm < cfg.converged_tolerance:
            state = CONVERGED
        elif report.stopping or (report.blocked and error_norm > 10 * cfg.converged_tolerance):
            state = OBSTACLE
        elif at_limit or braking:
            state = JOINT_LIMIT
        elif error_norm > 10 * cfg.converged_tolerance and moved < 1e-3 * error_norm:
            state = UNREACHABLE
        if self.settle.gain:
            self.settle.update(np.asarray(q_measured, dtype=float),
                               lambda qm: self.kinematics.fk(qm).position,
                               np.asarray(aim, dtype=float), state == CONVERGED,
                               cfg.converged_tolerance)
        return StepResult(command, velocity, step, error, error_norm, k, osc, state, pose, q,
                          report)
