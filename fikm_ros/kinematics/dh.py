"""Robot models from a standard Denavit-Hartenberg table in YAML."""
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fikm_ros.errors import RobotFileError
from fikm_ros.kinematics.chain import PRISMATIC, REVOLUTE, Chain, Joint
from fikm_ros.kinematics.transforms import Array, rot_x, rot_z, translation, xyz_rpy
from fikm_ros.paths import load_yaml, yaml_problem

#: Columns of a DH row. a, d [m]; alpha, theta [rad]; limits [rad] or [m]; velocity [/s].
DH_COLUMNS = {'name', 'type', 'a', 'alpha', 'd', 'theta', 'lower', 'upper', 'velocity',
              'acceleration'}
TOP_KEYS = {'name', 'base_frame', 'tip_frame', 'task', 'base', 'tool', 'home', 'joints',
            'description'}


def load_dh(path: str | Path) -> Chain:
    """Load a robot from a DH YAML file.

    Each joint i moves about (revolute) or along (prismatic) z_{i-1}, then the fixed standard-DH
    transform Rz(theta) Tz(d) Tx(a) Rx(alpha) leads to frame i. ``base`` and ``tool`` are
    optional ``{xyz: [..], rpy: [..]}`` origins before joint 1 and after the last frame.

    Raises:
        RobotFileError: the file is missing or not YAML, a column is unknown or a value bad.

    """
    path = Path(path)
    try:
        data = load_yaml(path.read_text())
    except OSError as exc:
        raise RobotFileError(f'{path}: cannot read robot file ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise RobotFileError(f'{path}: not valid YAML ({yaml_problem(exc)})') from None
    if not isinstance(data, dict) or not isinstance(data.get('joints'), list) or not (
            data['joints']):
        raise RobotFileError(f'{path}: a DH robot file needs a non-empty list "joints"')
    return chain_from_dh(data, str(path))


def chain_from_dh(data: dict[str, Any], source: str) -> Chain:
    """Build a Chain from the parsed DH YAML ``data``; ``source`` names it in errors."""
    extra = set(data) - TOP_KEYS
    if extra:
        raise RobotFileError(f'{source}: unknown key(s) {sorted(extra)}; '
                             f'valid: {sorted(TOP_KEYS)}')
    base = _origin(data.get('base'), source, 'base')
    tool = _origin(data.get('tool'), source, 'tool')
    joints: list[Joint] = []
    origin = base
    frames: dict[str, tuple[int, Array]] = {}
    bound = 0.0  # the base offset moves with no joint: it is not in Eq. 8
    for i, row in enumerate(data['joints']):
        where = f'{source}: joint {i + 1}'
        if not isinstance(row, dict):
            raise RobotFileError(f'{where}: each DH row must be a mapping of {sorted(DH_COLUMNS)}')
        bad = set(row) - DH_COLUMNS
        if bad:
            raise RobotFileError(f'{where}: unknown DH column(s) {sorted(bad)}; '
                                 f'valid: {sorted(DH_COLUMNS)}')
        kind = row.get('type', REVOLUTE)
        if kind not in (REVOLUTE, PRISMATIC):
            raise RobotFileError(f'{where}: type {kind!r} is not revolute or prismatic')
        a, alpha, d, theta = (_num(row.get(k, 0.0), where, k)
                              for k in ('a', 'alpha', 'd', 'theta'))
        default = math.pi if kind == REVOLUTE else 1.0
        lower = _num(row.get('lower', -default), where, 'lower')
        upper = _num(row.get('upper', default), where, 'upper')
        velocity = _num(row.get('velocity', 2.0), where, 'velocity')
        if not lower < upper or velocity <= 0:
            raise RobotFileError(f'{where}: need lower < upper and velocity > 0 '
                                 f'(got {lower}, {upper}, {velocity})')
        acceleration = None
        if 'acceleration' in row:
            acceleration = _num(row['acceleration'], where, 'acceleration')
            if not 0 < acceleration < math.inf:
                raise RobotFileError(f'{where}: acceleration must be > 0 and finite '
                                     f'(got {acceleration})')
        name = str(row.get('name', f'joint{i + 1}'))
        joints.append(Joint(name, kind, origin, np.array([0.0, 0.0, 1.0]), lower, upper,
                            velocity, acceleration))
        origin = rot_z(theta) @ translation(0.0, 0.0, d) @ translation(a, 0.0, 0.0) @ rot_x(alpha)
        frames[f'link{i + 1}'] = (i + 1, origin)  # standard DH frame {i}, at the link's end
        # Eq. 8: |l_p| for the link length and |d_q|_max for the offset (plus stroke if prismatic).
        stroke = max(abs(lower), abs(upper)) if kind == PRISMATIC else 0.0
        bound += abs(a) + abs(d) + stroke
    bound += _l1(tool[:3, 3])
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        raise RobotFileError(f'{source}: joint names are not unique: {names}')
    home = np.array(data.get('home', [0.0] * len(joints)), dtype=float)
    if home.shape != (len(joints),):
        raise RobotFileError(f'{source}: home has {home.size} values for {len(joints)} joints')
    return Chain(
        name=str(data.get('name', Path(source).stem)),
        base_frame=str(data.get('base_frame', 'base_link')),
        tip_frame=str(data.get('tip_frame', 'tool0')),
        joints=tuple(joints),
        tip=origin @ tool,
        home=home,
        reach_bound=float(bound),
        task=str(data.get('task', 'xyz')),
        frames=frames,
    )


def _num(value: Any, where: str, key: str) -> float:
    """Return value as a finite float or raise RobotFileError naming it."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise RobotFileError(f'{where}: {key} = {value!r} is not a number') from None
    if not math.isfinite(out):
        raise RobotFileError(f'{where}: {key} = {value!r} is not finite')
    return out


def _origin(spec: Any, source: str, key: str) -> Array:
    """Return the 4x4 transform of an optional ``{xyz, rpy}`` mapping."""
    if spec is None:
        return np.eye(4)
    usage = f'{source}: {key} must be {{xyz: [x, y, z], rpy: [r, p, y]}}'
    try:
        xyz = [float(v) for v in spec.get('xyz', (0, 0, 0))]
        rpy = [float(v) for v in spec.get('rpy', (0, 0, 0))]
    except (AttributeError, TypeError, ValueError):
        raise RobotFileError(usage) from None
    if len(xyz) != 3 or len(rpy) != 3:
        raise RobotFileError(usage)
    return xyz_rpy((xyz[0], xyz[1], xyz[2]), (rpy[0], rpy[1], rpy[2]))


def _l1(v: Array) -> float:
    """Return the L1 norm of v."""
    return float(np.abs(v).sum())
