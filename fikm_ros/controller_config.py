"""The options of the one controller (:class:`fikm_ros.controller.Controller`) and their checks."""
from dataclasses import dataclass, field
import math

import numpy as np

from fikm_ros.anticipate import check as check_anticipate
from fikm_ros.errors import ConfigError, require_positive
from fikm_ros.gain import GainConfig
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import task_rows
from fikm_ros.kinematics.transforms import Array
from fikm_ros.loop import LOOPS, MEASURED
from fikm_ros.mapping import REGISTRY


@dataclass(frozen=True)
class ControllerConfig:
    """Options of the loop.

    Attributes:
        task: Task space: ``xy``, ``xyz`` or ``pose``.
        method: One of :data:`fikm_ros.mapping.METHODS`.
        rate_hz: Control frequency f_c [Hz] (Eq. 31: 50).
        gain: Which Sec. II-F modifications are on (only for the FIKM methods).
        feedforward: Beyond the paper: feed the target's motion over a cycle forward
            (:func:`fikm_ros.stages.feedforward`); the feedback sees only the rest of the error.
        anticipate_s: Beyond the paper, with feed-forward: aim this far ahead along the
            target's velocity [s], to make up for the delay of an arm that lags and answers
            late (about tau + 2 latency; 0: off); ``auto``: the delay measured on line
            (:mod:`fikm_ros.anticipate`).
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
        loop: ``measured`` (the paper: each step from the measured joints) or, beyond the
            paper, ``commanded`` (from the last command, for an arm that lags;
            :mod:`fikm_ros.loop`).
        max_lead_s: ``commanded``: the command leads the measured joints by at most what
            each joint covers at its velocity limit in this time [s] (0: no bound).
        fused: Run the closed-form FIKM's step after the error as one compiled call (False:
            stage by stage, as the other methods; the same result to the bit).
        iterations: 1 (the paper): one FIKM step a cycle with the Sec. II-F gain. More,
            beyond the paper, for the closed-form ``fikm``: the cycle iterates FIKM's
            mapping on the arm's model up to this many times, within the joint limits
            (:mod:`fikm_ros.converge`); the gain, feed-forward and max_error are then not
            used.
        acceleration: Beyond the paper (None there: off): the acceleration limit [/s²] of
            the joints the robot file gives none, one value for all or one per joint. The
            command sent follows the loop's with its velocity changed by at most a·dt per
            cycle, holds brake, and a joint brakes in time before its position limit
            (:mod:`fikm_ros.smoother`).
        settle_gain: Beyond the paper (0: off): ``commanded``, once the loop has converged
            and the arm is at rest, its measured tip's error is integrated into the goal at
            this rate [1/s], so an arm that sags or sticks short of its command settles on
            the target (:mod:`fikm_ros.settle`).
        wrist_band: With iterations, the pose task (0: off, exact every cycle): the hand's
            orientation may trail the target's by up to this [rad] where turning it
            exactly takes a joint faster than ``wrist_speed`` [rad/s], as near a wrist
            singularity (:mod:`fikm_ros.converge`).
        wrist_speed: That bound [rad/s].

    """

    task: str = 'xyz'
    method: str = 'fikm'
    rate_hz: float = 50.0
    gain: GainConfig = field(default_factory=GainConfig)
    feedforward: bool = False
    anticipate_s: float | str = 0.0
    position_limits: bool = True
    velocity_limits: bool = True
    limit_margin: float = 0.01
    converged_tolerance: float = 5e-4
    damping: float = 0.05
    max_error: float | None = None
    stall_cycles: int | None = None
    stall_progress: float = 1e-4
    loop: str = MEASURED
    max_lead_s: float = 0.5
    acceleration: tuple[float, ...] | None = None
    fused: bool = True
    iterations: int = 1
    settle_gain: float = 0.0
    wrist_band: float = 0.2
    wrist_speed: float = 0.5

    def validate(self) -> None:
        """Raise ConfigError naming the first bad value."""
        task_rows(self.task)
        if self.method not in REGISTRY:
            raise ConfigError(f'method {self.method!r}: use one of {list(REGISTRY)}')
        require_positive(self, ('rate_hz', 'converged_tolerance', 'damping'))
        if self.max_error is not None:
            require_positive(self, ('max_error',))
        if self.stall_cycles is not None and not self.stall_cycles >= 2:
            raise ConfigError(f'stall_cycles = {self.stall_cycles!r} must be >= 2')
        if not self.limit_margin >= 0:
            raise ConfigError(f'limit_margin = {self.limit_margin!r} must be >= 0')
        if not (isinstance(self.iterations, int) and self.iterations >= 1):
            raise ConfigError(f'iterations = {self.iterations!r} must be a whole number >= 1')
        if self.loop not in LOOPS:
            raise ConfigError(f'loop {self.loop!r}: use one of {", ".join(LOOPS)}')
        check_anticipate(self.anticipate_s)
        if not 0 <= self.wrist_band <= math.pi:
            raise ConfigError(f'wrist_band = {self.wrist_band!r} must be in [0, pi] (0: off)')
        if not 0 < self.wrist_speed < math.inf:
            raise ConfigError(f'wrist_speed = {self.wrist_speed!r} must be > 0')
        if not 0 <= self.settle_gain < math.inf:
            raise ConfigError(f'settle_gain = {self.settle_gain!r} must be >= 0 (0: off)')
        if not self.max_lead_s >= 0:
            raise ConfigError(f'max_lead_s = {self.max_lead_s!r} must be >= 0 (0: no bound)')
        if self.acceleration is not None and not (
                self.acceleration and all(0 < a < math.inf for a in self.acceleration)):
            raise ConfigError(f'acceleration limits {list(self.acceleration)} must be one or '
                              'more finite values > 0')

    def accelerations(self, chain: Chain) -> Array:
        """Return the acceleration limits (n,) [/s²]: the robot file's, else the config's.

        Raises ConfigError when the config gives neither one value nor one per joint.
        """
        file = chain.acceleration
        given = self.acceleration or (math.inf,)
        if len(given) not in (1, chain.n):
            raise ConfigError(f'acceleration limits {list(given)}: give one value or one per '
                              f'joint ({chain.n})')
        return np.where(np.isnan(file), np.broadcast_to(np.asarray(given, float), chain.n),
                        file)
