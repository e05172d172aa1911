"""Scenarios of the paper's Sec. IV-C/D: a robot, a start and a desired path in time."""
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import Array
from fikm_ros.paths import config_dir, load_yaml, yaml_problem

PAPER_KEYS = ('e_max_cm', 'e_avg_cm', 'e_ss_cm')


@dataclass(frozen=True)
class Scenario:
    """A scenario file, parsed.

    Attributes:
        name: File stem.
        robot: Bundled robot name or path.
        kind: ``step`` (one target, Sec. IV-C) or ``track`` (a path, Sec. IV-D).
        start_q: Joint positions at t = 0 (n,), or None for the robot's home.
        seed_q: For ``start_q`` None and a path not starting at home: seed of the start IK.
        points: The desired path as a dense polyline (K, 3) [m], or the step's target (1, 3).
        duration: t1 [s]: time to run along the path (constant speed), or the step's run time.
        settle: Time after t1 over which e_ss is taken [s] (0.4).
        rate_hz: f_s = f_c [Hz].
        paper: The paper's e_max, ē, e_ss [cm] (None where it gives none).
        description: One line on the shape chosen.

    """

    name: str
    robot: str
    kind: str
    start_q: Array | None
    seed_q: Array | None
    points: Array
    duration: float
    settle: float
    rate_hz: float
    paper: dict[str, float | None]
    description: str

    @property
    def length(self) -> float:
        """Path length l_path [m]."""
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))

    def desired(self, t: float) -> Array:
        """Return the desired position (3,) at time t [s]: constant speed along the path."""
        if self.kind == 'step' or len(self.points) == 1:
            return self.points[-1]
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        u = np.clip(t / self.duration, 0.0, 1.0) * s[-1]
        return np.array([np.interp(u, s, self.points[:, k]) for k in range(3)])


def scenario_names() -> list[str]:
    """Return the bundled scenario names."""
    return sorted(p.stem for p in (config_dir() / 'scenarios').glob('*.yaml'))


def load_scenario(name: str, start_position: Array | None = None) -> Scenario:
    """Load a bundled scenario by name, or a scenario YAML by path.

    ``start_position`` (3,) is where the path starts when its file says ``from: start``
    (the end-effector at the start configuration), filled in by the caller.
    """
    path = Path(name) if name.endswith(('.yaml', '.yml')) else (
        config_dir() / 'scenarios' / f'{name}.yaml')
    if not path.exists():
        raise ConfigError(f'no scenario {name!r}: use one of {", ".join(scenario_names())}')
    try:
        data = load_yaml(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML ({yaml_problem(exc)})') from None
    try:
        return _parse(path.stem, data, start_position)
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f'{path}: bad scenario ({type(exc).__name__}: {exc})') from None


def _parse(name: str, data: dict[str, Any], start: Array | None) -> Scenario:
    """Build a Scenario from its YAML mapping."""
    path = data['path']
    points = _path_points(path, start)
    paper = {k: (None if data.get('paper', {}).get(k) is None else float(data['paper'][k]))
             for k in PAPER_KEYS}
    return Scenario(
        name=name, robot=str(data['robot']),
        kind='step' if path['type'] == 'step' else 'track',
        start_q=None if data.get('start_q') is None else np.array(data['start_q'], float),
        seed_q=None if data.get('seed_q') is None else np.array(data['seed_q'], float),
        points=points, duration=float(data['duration']), settle=float(data.get('settle', 0.4)),
        rate_hz=float(data.get('rate_hz', 50.0)), paper=paper,
        description=str(data.get('description', '')))


def _path_points(path: dict[str, Any], start: Array | None) -> Array:
    """Turn a path spec (step, line, polyline, arc) into a dense polyline (K, 3)."""
    kind = path['type']
    if kind == 'step':
        return np.array([_xyz(path['to'])])
    if kind in ('line', 'polyline'):
        first = [] if path.get('from', 'start') == 'start' else [_xyz(path['from'])]
        if not first:
            if start is None:
                raise ValueError('path starts at the start pose, which is not known')
            first = [np.asarray(start, float)]
        corners = [_xyz(p) for p in (path['points'] if kind == 'polyline' else [path['to']])]
        loop = corners * int(path.get('repeat', 1))
        return np.array(first + loop)
    if kind == 'arc':
        center, u, v = _xyz(path['center']), _xyz(path['u']), _xyz(path['v'])
        radius, a0, sweep = float(path['radius']), float(path['start_angle']), float(path['sweep'])
        angles = a0 + np.linspace(0.0, sweep, max(int(abs(sweep) / 0.005), 2))
        return center + radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
    raise ValueError(f'unknown path type {kind!r} (step, line, polyline, arc)')


def _xyz(p: Any) -> Array:
    """Return a point as (3,), padding a planar (x, y) with z = 0."""
    a = np.array(p, dtype=float)
    return np.append(a, 0.0) if a.shape == (2,) else a
