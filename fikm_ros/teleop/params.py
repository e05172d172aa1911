"""fikm_node's parameters: defaults from config/fikm_node.yaml, and the core options they make.

ROS-free: the node declares each default and hands the values here as a flat dict.
"""
import math
from pathlib import Path
from typing import Any

from fikm_ros.controller import ControllerConfig
from fikm_ros.errors import ConfigError
from fikm_ros.gain import GainConfig
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.mapping import MODES
from fikm_ros.paths import config_dir, load_yaml
from fikm_ros.robots import load_robot
from fikm_ros.teleop.joy import ANGULAR, LINEAR, JoyConfig
from fikm_ros.teleop.output import TeleopConfig


def flatten(tree: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    """Return a nested mapping as {'a.b.c': value}."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(flatten(value, name + '.'))
        else:
            out[name] = value
    return out


def default_parameters(node: str = 'fikm_node', path: Path | None = None) -> dict[str, Any]:
    """Return the documented defaults of node's parameters, flattened."""
    path = path or config_dir() / f'{node}.yaml'
    data = load_yaml(path.read_text())
    return flatten(data[node]['ros__parameters'])


#: The presets: parameter values that replace the defaults (``preset``).
PRESETS: dict[str, dict[str, Any]] = {
    'paper': {'mode': 'indirect', 'iterations': 1, 'adaptive_gain': True,
              'oscillation_suppression': True, 'filters': True, 'gain_reading': 'average',
              'loop': 'measured', 'feedforward': False, 'anticipate_s': 0.0,
              'acceleration_limits': [], 'max_error_m': 0.0, 'stall_cycles': 0,
              'settle_gain': 0.0},
}


def with_preset(p: dict[str, Any]) -> dict[str, Any]:
    """Return the parameters p with their ``preset`` applied.

    A preset's value replaces a parameter left at its default; one given another value
    wins. Raises ConfigError naming an unknown preset.
    """
    name = p.get('preset', '')
    if not name:
        return p
    if name not in PRESETS:
        raise ConfigError(f'preset {name!r}: use one of {", ".join(PRESETS)} (or leave it empty)')
    defaults = default_parameters('fikm_node')
    return {**p, **{k: v for k, v in PRESETS[name].items() if p.get(k) == defaults[k]}}


def load_chain(p: dict[str, Any]) -> Chain:
    """Return the robot the parameters name (robot, or robot_description with the links)."""
    task = p['task'] or None
    if p['robot_description']:
        return load_urdf(p['robot_description'], p['base_link'], p['tip_link'], task or 'pose',
                         from_string=True)
    if not p['robot']:
        raise ConfigError('set robot (a bundled name or a .yaml/.urdf path) or robot_description')
    return load_robot(p['robot'], p['base_link'], p['tip_link'], task)


def teleop_config(p: dict[str, Any], chain: Chain) -> TeleopConfig:
    """Return the loop options of the parameters; raises ConfigError naming a bad one."""
    p = with_preset(p)
    if p['mode'] not in MODES:
        raise ConfigError(f'mode {p["mode"]!r}: use one of {", ".join(MODES)}')
    gain = GainConfig(bool(p['adaptive_gain']), bool(p['oscillation_suppression']),
                      bool(p['filters']), str(p['gain_reading']))
    controller = ControllerConfig(
        task=chain.task, method=MODES[p['mode']], rate_hz=float(p['rate_hz']), gain=gain,
        feedforward=bool(p['feedforward']),
        anticipate_s='auto' if p['anticipate_s'] == 'auto' else float(p['anticipate_s']),
        position_limits=bool(p['position_limits']),
        velocity_limits=bool(p['velocity_limits']), limit_margin=float(p['limit_margin']),
        converged_tolerance=float(p['converged_tolerance']), damping=float(p['damping']),
        max_error=float(p['max_error_m']) or None, stall_cycles=int(p['stall_cycles']) or None,
        loop=str(p['loop']), max_lead_s=float(p['max_lead_s']),
        acceleration=acceleration_limits(p['acceleration_limits'], chain.n),
        iterations=int(p['iterations']), settle_gain=float(p['settle_gain']),
        wrist_band=float(p['wrist_band_rad']), wrist_speed=float(p['wrist_speed']))
    joy = JoyConfig(
        axis_linear=tuple(int(p[f'joy.axis_linear.{a}']) for a in LINEAR),  # type: ignore
        axis_angular=tuple(int(p[f'joy.axis_angular.{a}']) for a in ANGULAR),  # type: ignore
        scale_linear=float(p['joy.scale_linear']), scale_angular=float(p['joy.scale_angular']),
        scale_linear_turbo=float(p['joy.scale_linear_turbo']),
        scale_angular_turbo=float(p['joy.scale_angular_turbo']),
        enable_button=int(p['joy.enable_button']),
        enable_turbo_button=int(p['joy.enable_turbo_button']), frame=str(p['joy.frame']),
        deadband=float(p['joy.deadband'])).with_profile(str(p['joy.profile']))
    config = TeleopConfig(controller, chain.base_frame, float(p['target_timeout_s']),
                          float(p['joint_state_timeout_s']), float(p['twist_max_lead_m']), joy,
                          str(p['stamp_check']), float(p['motion_scale']),
                          float(p['rotation_scale']), int(p['clutch_button']),
                          float(p['speed_scale']), float(p['twist_timeout_s']))
    config.validate()
    return config


def acceleration_limits(values: list[float], n: int) -> tuple[float, ...] | None:
    """Return the ``acceleration_limits`` parameter as the controller takes it (None: off).

    [] or [0.0] is off; one value is for every joint, or one per joint (n).
    """
    if not values or list(values) == [0.0]:
        return None
    if len(values) not in (1, n) or not all(0 < v < math.inf for v in values):
        raise ConfigError(f'parameter acceleration_limits = {list(values)}: give one value '
                          f'> 0 for all joints or one per joint ({n}); [] or [0.0] is off')
    return tuple(float(v) for v in values)


def command_order(names: list[str], chain: Chain) -> tuple[int, ...]:
    """Return the chain indices of ``command_joint_names`` (empty: chain order).

    Raises ConfigError naming a joint that is not in the chain, or one given twice.
    """
    index = {name: k for k, name in enumerate(chain.joint_names)}
    for name in names:
        if name not in index:
            raise ConfigError(f'parameter command_joint_names: {name!r} is not a joint of '
                              f'{chain.name} (joints: {chain.joint_names})')
    if len(set(names)) != len(names):
        raise ConfigError(f'parameter command_joint_names = {names}: a joint is given twice')
    return tuple(index[name] for name in names)


#: List parameters whose items are strings (an empty list default says no type).
STRING_LISTS = {'command_joint_names', 'collision_allow'}
#: String parameters that also take a bool (``collision:=true`` reads as one): 'true'/'false'.
SWITCHES = {'collision'}
#: Number parameters that also take the string 'auto'.
NUMBER_OR_AUTO = {'anticipate_s'}


def coerce(values: dict[str, Any], defaults: dict[str, Any]) -> dict[str, Any]:
    """Return values with each converted to its default's type; ConfigError names a bad one.

    An integer is accepted for a float; a list default takes a list of numbers.
    """
    out = {}
    for name, default in defaults.items():
        value = values.get(name, default)
        if name in SWITCHES and isinstance(value, bool):
            value = str(value).lower()
        if name in NUMBER_OR_AUTO and isinstance(value, str):
            if value != 'auto':
                raise ConfigError(f'parameter {name} = {value!r} must be a number or auto '
                                  f'(default {default!r})')
            out[name] = value
            continue
        kind = type(default)
        ok = isinstance(value, kind) and not (kind is int and isinstance(value, bool))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if kind is list and name in STRING_LISTS and isinstance(value, (list, tuple)):
            value, ok = [str(v) for v in value], all(isinstance(v, str) for v in value)
        elif kind is list and isinstance(value, (list, tuple)):
            try:
                value, ok = [float(v) for v in value], True
            except (TypeError, ValueError):
                ok = False
        if not ok:
            raise ConfigError(f'parameter {name} = {value!r} must be a {kind.__name__} '
                              f'(default {default!r})')
        out[name] = value
    return out
