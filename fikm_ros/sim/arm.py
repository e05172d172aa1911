"""The simulated arm of sim_arm_node: joints that follow their commands, ideal or lagged."""
import math

import numpy as np

from fikm_ros.errors import ConfigError, InputError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array

DYNAMICS = ('ideal', 'lag')


class SimArm:
    """Joint positions driven by position commands, inside the joint and velocity limits.

    ``ideal``: the joints are at the last command (as in the paper's simulations, Sec. IV-B).
    ``lag``: a first-order lag with time constant tau_s, each joint under its velocity limit.
    """

    def __init__(self, chain: Chain, q0: Array, dynamics: str = 'ideal', tau_s: float = 0.05):
        """Start at q0 (n,); raises ConfigError for a bad option."""
        if dynamics not in DYNAMICS:
            raise ConfigError(f'dynamics {dynamics!r}: use one of {", ".join(DYNAMICS)}')
        if not tau_s > 0:
            raise ConfigError(f'tau_s = {tau_s!r} must be > 0')
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (chain.n,) or not np.all(np.isfinite(q0)):
            raise ConfigError(f'initial_positions needs {chain.n} finite values, got {list(q0)}')
        self.chain = chain
        self.dynamics = dynamics
        self.tau_s = tau_s
        self.q = np.clip(q0, chain.lower, chain.upper)
        self.target = self.q.copy()
        self._index = {name: k for k, name in enumerate(chain.joint_names)}

    def command(self, names: list[str], positions: list[float]) -> None:
        """Take a position command by joint name; unknown joints are ignored."""
        if len(names) != len(positions):
            raise InputError(f'joint_commands has {len(names)} names, {len(positions)} positions')
        if not all(math.isfinite(p) for p in positions):
            raise InputError('joint_commands has a non-finite position')
        for name, p in zip(names, positions):
            k = self._index.get(name)
            if k is not None:
                self.target[k] = p
        self.target = np.clip(self.target, self.chain.lower, self.chain.upper)
        if self.dynamics == 'ideal':
            self.q = self.target.copy()

    def advance(self, dt: float) -> Array:
        """Move the joints over dt [s] and return them (n,)."""
        if self.dynamics == 'lag':
            step = (self.target - self.q) * (1.0 - math.exp(-dt / self.tau_s))
            peak = float(np.max(np.abs(step) / (self.chain.velocity * dt))) if dt > 0 else 0.0
            if peak > 1.0:
                step = step / peak
            self.q = self.q + step
        return self.q.copy()
