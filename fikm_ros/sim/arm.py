"""The simulated arm of sim_arm_node and the offline simulator: ideal, or lagging and late.

One model for both, so that offline and live agree. Commands reach the joints ``latency_s``
after they are received, and the joint states a tick publishes are those of ``latency_s``
before it (transport delay both ways, as an arm driver adds). The joints follow the command
at once (``ideal``, the paper's Sec. IV-B), through a first-order lag of time constant
``tau_s`` under each joint's velocity limit (``lag``), or as a MuJoCo model of the URDF under
position servos (``physics``, :mod:`fikm_ros.sim.physics`).
"""
from collections import deque
import math
from typing import Any

import numpy as np

from fikm_ros.errors import ConfigError, InputError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array

DYNAMICS = ('ideal', 'lag', 'physics')
EPS_S = 1e-9  #: times this close count as simultaneous [s]


class SimArm:
    """Joint positions driven by position commands, inside the joint and velocity limits.

    Attributes:
        q: The joints now (n,), as the arm is; :meth:`advance` returns what it publishes.
        target: The command the joints follow now (n,).

    """

    def __init__(self, chain: Chain, q0: Array, dynamics: str = 'ideal', tau_s: float = 0.05,
                 latency_s: float = 0.0, physics: Any = None) -> None:
        """Start at rest at q0 (n,); raises ConfigError for a bad option.

        physics: the :class:`~fikm_ros.sim.physics.PhysicsArm` of ``dynamics: physics``.
        """
        if dynamics not in DYNAMICS:
            raise ConfigError(f'dynamics {dynamics!r}: use one of {", ".join(DYNAMICS)}')
        if (dynamics == 'physics') != (physics is not None):
            raise ConfigError('dynamics physics needs the physics arm (a URDF), and only it')
        if not tau_s > 0:
            raise ConfigError(f'tau_s = {tau_s!r} must be > 0')
        if not 0 <= latency_s < math.inf:
            raise ConfigError(f'latency_s = {latency_s!r} must be >= 0')
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (chain.n,) or not np.all(np.isfinite(q0)):
            raise ConfigError(f'initial_positions needs {chain.n} finite values, got {list(q0)}')
        self.chain = chain
        self.dynamics = dynamics
        self.tau_s = tau_s
        self.latency_s = latency_s
        self.q = np.clip(q0, chain.lower, chain.upper)
        self.target = self.q.copy()
        self.physics = physics
        #: Velocities and efforts of the joints now (n,): the physics arm's (zeros otherwise).
        self.qd, self.effort = np.zeros(chain.n), np.zeros(chain.n)
        #: The joints' (velocities, efforts) as last published (latency_s ago).
        self.published = (self.qd, self.effort)
        self._index = {name: k for k, name in enumerate(chain.joint_names)}
        self._pending: deque[tuple[float, Array]] = deque()  # (when it acts [s], target)
        self._history: deque[tuple[float, Array, Array, Array]] = deque(
            [(-math.inf, self.q.copy(), self.qd, self.effort)])
        self._t: float | None = None  # time of the last tick [s]

    def command(self, t: float, names: list[str], positions: list[float]) -> None:
        """Take a position command received at t [s], by joint name; unknown joints ignored.

        It acts ``latency_s`` later; raises InputError for a malformed one.
        """
        if len(names) != len(positions):
            raise InputError(f'joint_commands has {len(names)} names, {len(positions)} positions')
        if not all(math.isfinite(p) for p in positions):
            raise InputError('joint_commands has a non-finite position')
        base = self._pending[-1][1] if self._pending else self.target
        target = base.copy()
        for name, p in zip(names, positions):
            k = self._index.get(name)
            if k is not None:
                target[k] = p
        target = np.clip(target, self.chain.lower, self.chain.upper)
        self._pending.append((t + self.latency_s, target))
        if self.dynamics == 'ideal' and self.latency_s == 0.0:
            self._act(t)

    def advance(self, t: float) -> Array:
        """Move the joints to time t [s] (a tick) and return the joints it publishes (n,).

        Those are the joints of ``latency_s`` before t (of the start, before any tick): the
        tick's at or before then for the ideal arm, which jumps; for the lag and physics,
        whose joints move smoothly, interpolated between the ticks around then. Taking the
        tick before made the delay jump by a tick wherever latency_s is a multiple of it
        (0.05 s at 100 Hz): a timer that ticks a little early or late flips the choice, and
        the joints seemed to move by half a cycle's motion, then by one and a half.
        """
        last = t if self._t is None else self._t
        while self._pending and self._pending[0][0] <= t + EPS_S:
            when = max(self._pending[0][0], last)
            self._move(when - last)
            last = when
            self._act(when)
        self._move(t - last)
        self._t = t
        history = self._history
        history.append((t, self.q.copy(), self.qd.copy(), self.effort.copy()))
        at = t - self.latency_s
        while len(history) > 1 and history[1][0] <= at + EPS_S:
            history.popleft()
        t0, q0, qd0, effort0 = history[0]
        if len(history) == 1 or t0 == -math.inf or at <= t0 + EPS_S or \
                self.dynamics == 'ideal':
            self.published = (qd0, effort0)
            return q0.copy()
        t1, q1, qd1, effort1 = history[1]
        w = (at - t0) / (t1 - t0)
        self.published = (qd0 + (qd1 - qd0) * w, effort0 + (effort1 - effort0) * w)
        return q0 + (q1 - q0) * w

    def _act(self, t: float) -> None:
        """Make the commands due by t [s] the target (ideal: the joints are there)."""
        while self._pending and self._pending[0][0] <= t + EPS_S:
            self.target = self._pending.popleft()[1]
        if self.dynamics == 'ideal':
            self.q = self.target.copy()
        elif self.physics is not None:
            self.physics.set_target(self.target)

    def _move(self, dt: float) -> None:
        """Follow the target over dt [s]: the lag under the velocity limits, or the servos."""
        if dt <= 0:
            return
        if self.physics is not None:
            self.physics.step(dt)
            self.q, self.qd, self.effort = self.physics.q, self.physics.qd, self.physics.effort
            return
        if self.dynamics != 'lag':
            return
        step = (self.target - self.q) * (1.0 - math.exp(-dt / self.tau_s))
        peak = float(np.max(np.abs(step) / (self.chain.velocity * dt)))
        if peak > 1.0:
            step = step / peak
        self.q = self.q + step


class Ticked:
    """A :class:`SimArm` ticking at rate_hz, half a tick out of phase with t = 0.

    What a loop sees of it: :meth:`measured` returns the joint states the arm last
    published before t, as sim_arm_node's timer publishes them.
    """

    def __init__(self, arm: SimArm, rate_hz: float) -> None:
        """Tick arm at rate_hz [Hz]; its first tick is half a tick before t = 0."""
        self.arm = arm
        self.tick = 1.0 / rate_hz
        self._ticks = 0
        self._published = arm.advance(-0.5 * self.tick)

    def measured(self, t: float) -> Array:
        """Run the ticks before t [s]; return the joints (n,) last published."""
        while (self._ticks + 0.5) * self.tick < t:
            self._published = self.arm.advance((self._ticks + 0.5) * self.tick)
            self._ticks += 1
        return self._published
