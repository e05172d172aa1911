"""The teleoperation loop: inputs in, one deterministic cycle, command and status out.

:class:`Teleop` is the single controller object every driver shares: the live node feeds it
the messages it receives and calls :meth:`Teleop.cycle` on its timer; ``fikm replay`` feeds it
the same messages from a bag. It owns all the state of the loop: the latest joint states,
the target and where it came from, the twist integration, pause, and the
:class:`~fikm_ros.controller.Controller` with its filters and gain history.
"""
from collections import deque
import math
from typing import TYPE_CHECKING

import numpy as np

from fikm_ros.collision.report import Report
from fikm_ros.controller import Controller, Target
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Pose, PoseAt
from fikm_ros.kinematics.frames import Frames
from fikm_ros.kinematics.transforms import Array
from fikm_ros.latency import LatencyEstimator
from fikm_ros.states import Source, State
from fikm_ros.teleop.clutch import Clutch
from fikm_ros.teleop.handlers import InputHandlers
from fikm_ros.teleop.motion import integrate_twist
from fikm_ros.teleop.output import LEVELS, OK, WARN, CycleOutput, TeleopConfig, with_arm_delay

if TYPE_CHECKING:  # the collision stage imports coal: only with collisions on
    from fikm_ros.collision.guard import Guard

NO_TARGET, STALE_TARGET = State.NO_TARGET, State.STALE_TARGET
NO_JOINT_STATES, STALE_JOINT_STATES = State.NO_JOINT_STATES, State.STALE_JOINT_STATES
INPUT_REJECTED, PAUSED = State.INPUT_REJECTED, State.PAUSED


class Teleop(InputHandlers):
    """FIKM teleoperation: validated inputs, holding rules and the controller's step."""

    def __init__(self, chain: Chain, config: TeleopConfig,
                 rulebases: tuple[RuleBase, ...] | None = None,
                 guard: 'Guard | None' = None) -> None:
        """Set up the loop (guard: the collision stage, or None); ConfigError for a bad option."""
        config.validate()
        self.chain = chain
        self.config = config
        self.controller = Controller(chain, config.controller, rulebases, guard)
        self.kinematics = self.controller.kinematics
        self.frames = Frames(chain)
        self._joints: dict[str, tuple[float, float]] = {}  # name -> (position, receive time)
        self._newest: tuple[Array, float] | None = None  # of the chain's joints
        self._history: deque[tuple[float, Array]] = deque()
        self._source: Source | None = None
        self._target: Target | None = None
        self._target_time = 0.0  # stamp of the newest input of the source [s]
        self._twist = (np.zeros(3), np.zeros(3))
        self._joy_enabled = False
        self._paused = False
        self._reset_pending = False
        self._held = False  # the hold command was sent
        self._active = False  # the last cycle stepped the controller
        self._rejected: tuple[float, str] | None = None
        self._last_t: float | None = None
        self._offset = 0.0  # the newest target's stamp less its receive time [s]
        self.clutch = Clutch()
        self.speed_scale = 1.0
        self._set_speed_scale(config.speed_scale)
        self.latency = LatencyEstimator(chain.n, self.controller.dt)

    def fault(self, t: float, why: str) -> CycleOutput:
        """Return the output of a cycle that failed at t [s]: ERROR, nothing commanded.

        The command and the filters are forgotten: the next cycle that works starts from the
        measured joints, without a jump.
        """
        self.controller.command.forget()
        self.controller.reset()
        self._held, self._active = False, False
        return CycleOutput(t, State.ERROR, LEVELS[State.ERROR], why, None, None, None,
                           self._target, math.nan, math.nan, False)

    # -- the cycle -------------------------------------------------------------------------

    def cycle(self, t: float) -> CycleOutput:
        """Run the cycle at time t [s]: hold, stop, or one controller step.

        A message rejected within the last ``target_timeout_s`` shows as INPUT_REJECTED
        (with what was wrong) unless the joint states or a pause already stop the arm.
        """
        out, q = self._cycle(t)
        self.latency.update(q, out.command, t)
        latency, lag = self.latency.fit()
        out = with_arm_delay(out, latency, lag)
        recent = self._rejected is not None and t - self._rejected[0] <= \
            self.config.target_timeout_s
        if recent and self._rejected and out.state not in (
                NO_JOINT_STATES, STALE_JOINT_STATES, PAUSED):
            doing = 'tracking the previous target' if out.state.stepped else 'holding'
            out = out._replace(state=INPUT_REJECTED, level=WARN,
                               detail=f'{self._rejected[1]}; {doing}')
        return out

    def _cycle(self, t: float) -> tuple[CycleOutput, Array | None]:
        """Hold, stop, or step the controller once; return the output and the measured q."""
        dt = self.controller.dt
        step_dt = dt if self._last_t is None else min(max(t - self._last_t, 0.0), 2 * dt)
        self._last_t = t
        q, why = self._measured(t)
        if q is None:
            self._held, self._active = False, False
            self.controller.command.forget()
            state = NO_JOINT_STATES if why.startswith('no') else STALE_JOINT_STATES
            return self._output(t, state, why, None, None, None), None
        pose_source = self._source == Source.POSE and not (self._reset_pending or self._paused)
        # The loop's end-effector (where the last command goes, in the commanded loop); a
        # pose target needs none.
        ee = None if pose_source else self.kinematics.fk(self.controller.command.start(q))
        if ee is not None and self._reset_pending:
            self._reset_pending = False
            self.controller.reset()
            self._source, self._target_time = Source.RESET, t
            self._target = Target(ee.position.copy(), ee.rotation.copy())
        if ee is not None and self._paused:
            return self._hold(t, q, PAUSED, 'paused by ~/pause; call it with false to '
                              'resume'), q
        target, state, why = self._current_target(t, ee, step_dt)
        if target is None:
            return self._hold(t, q, state, why), q
        if not self._active:
            self.controller.reset()
        self._held, self._active = False, True
        result = self.controller.step(q, target)
        state, why = result.state, f'{self._source} target'
        report = result.collision
        if report.limited and self._source is not None and self._source.integrated:
            # A jog does not run ahead into what stopped it: it goes on from the command.
            at = self.kinematics.fk(result.command)
            self._target = Target(at.position, at.rotation, target.velocity)
        if report.limited or state == State.OBSTACLE:
            why = f'{why}; {collision_detail(report, state == State.OBSTACLE)}'
        ee_pose = PoseAt(self.kinematics, q, result.pose if result.start is q else None)
        return CycleOutput(t, state, LEVELS.get(state, OK), why, result.command,
                           result.velocity, ee_pose, target, result.error_norm,
                           result.gain, result.oscillating, math.nan, report.distance,
                           report.pair), q

    def _measured(self, t: float) -> tuple[Array | None, str]:
        """Return the measured joints (n,), or None and why they are not usable."""
        if not self._joints:
            return None, 'no joint_states received'
        if self._newest is None:  # kept by the joint states' handler once it has them all
            missing = next(n for n in self.chain.joint_names if n not in self._joints)
            return None, f'no position for joint {missing!r} in joint_states'
        q, oldest = self._newest
        age = t - oldest  # the oldest joint's
        if age > self.config.joint_state_timeout_s:
            return None, (f'joint_states are {age:.3f} s old (joint_state_timeout_s '
                          f'{self.config.joint_state_timeout_s:g})')
        return q.copy(), ''

    def _current_target(self, t: float, ee: Pose | None,
                        dt: float) -> tuple[Target | None, State, str]:
        """Return this cycle's target, or None with the holding state and why.

        With a target the state is TRACKING (the step decides the real one) and why is ''.
        """
        if self._source is None:
            return None, NO_TARGET, 'no target received yet'
        age, timeout = t - self._target_time, self.config.target_timeout_s
        offset = self._offset if self.config.stamp_check == 'stamp' else 0.0
        held = self._source == Source.RESET or (self._source == Source.DEVICE
                                                  and not self.clutch.engaged)
        name, limit = 'target_timeout_s', timeout
        if self._source.integrated and self.config.twist_timeout_s:
            name, limit = 'twist_timeout_s', self.config.twist_timeout_s
        if not held and (age > limit or abs(offset) > timeout):
            if self._source.integrated:
                self._target = None
            why = f'{self._source} target is {age:.3f} s old ({name} {limit:g})'
            if abs(offset) > timeout:
                why += (f'; it was stamped {offset:+.3f} s from when it arrived: a clock offset '
                        'between the hosts? Synchronise them, or set stamp_check: receive')
            return None, STALE_TARGET, why
        if self._source == Source.JOY and not self._joy_enabled:
            self._target = None
            return None, NO_TARGET, f'joy: deadman button {self.config.joy.enable_button} released'
        if self._source.integrated and ee is not None:
            return self._integrate(ee, dt), State.TRACKING, ''
        if self._source == Source.DEVICE and ee is not None:
            cfg = self.config
            self._target = self.clutch.target(ee, cfg.motion_scale, cfg.rotation_scale)
            if self._target is None:
                return None, NO_TARGET, 'device_pose: the clutch has not been engaged'
        if self._target is None:
            return None, NO_TARGET, 'no target received yet'
        return self._target, State.TRACKING, ''

    def _integrate(self, ee: Pose, dt: float) -> Target:
        """Move the twist target by v dt from where it was (or from the end-effector)."""
        linear, angular = [v * self.speed_scale for v in self._twist]
        self._target = integrate_twist(self._target, ee, linear, angular, dt,
                                       self.config.twist_max_lead_m,
                                       self.config.controller.task)
        return self._target

    def _hold(self, t: float, q: Array, state: State, why: str) -> CycleOutput:
        """Brake within the acceleration limits, command where it stopped once, then nothing.

        Without acceleration limits the hold is at once: at the measured joints (the paper's
        loop) or at the last command (the commanded loop). q (n,) is measured.
        """
        command = velocity = None
        if not self._held:
            command, velocity = self.controller.brake(q)
            self._held = not self.controller.command.moving
        self._active = False
        return self._output(t, state, why, command, velocity, PoseAt(self.kinematics, q))

    def _output(self, t: float, state: State, why: str, command: Array | None,
                velocity: Array | None, ee: PoseAt | None) -> CycleOutput:
        """Build an output of a cycle that did not step."""
        return CycleOutput(t, state, LEVELS.get(state, OK), why, command, velocity, ee,
                           self._target, float('nan'), float('nan'), False)


def collision_detail(report: Report, held: bool) -> str:
    """Return the status's words for what the collision stage did."""
    where = f'{report.pair} at {report.distance * 100:.1f} cm'
    if report.stopping:
        return f'stopping: {where}, nearer than the arm can stop for'
    if held:
        return f'holding: the way to the target is through {where}'
    return f'approach limited: {where}'
