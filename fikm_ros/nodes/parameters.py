"""Declaring a node's parameters as ROS users expect: typed, described, ranged, read-only.

Each parameter's description is its comment in ``config/<node>.yaml`` (the documented
defaults), its type that of its default (an empty list's from :data:`LIST_TYPES`), its range
from :data:`RANGES`; all but :data:`RUNTIME` are read once at start-up, so they are
``read_only``. ``ros2 param describe /fikm_node rate_hz`` then explains each. A value rclpy
refuses (a wrong type, out of range) becomes one FikmError naming the parameter.
"""
from collections.abc import Callable
import re
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from fikm_ros.errors import ConfigError
from fikm_ros.paths import config_dir
from fikm_ros.teleop.params import NUMBER_OR_AUTO, STRING_LISTS, SWITCHES

#: (low, high, what the user is told) of the parameters that have a range.
RANGES: dict[str, tuple[float, float, str]] = {
    'rate_hz': (1e-3, 1e4, 'must be > 0'),
    'thread_priority': (0, 99, 'must be in [0, 99] (0: normal scheduling)'),
    'limit_margin': (0.0, 1.0, 'must be in [0, 1]'),
    'converged_tolerance': (1e-9, 1.0, 'must be > 0'),
    'damping': (1e-9, 10.0, 'must be > 0'),
    'max_error_m': (0.0, 10.0, 'must be in [0, 10] (0: off)'),
    'stall_cycles': (0, 100000, 'must be >= 0 (0: off)'),
    'iterations': (1, 1000, 'must be in [1, 1000]'),
    'wrist_band_rad': (0.0, 3.14159, 'must be in [0, pi] (0: off)'),
    'wrist_speed': (1e-6, 100.0, 'must be > 0'),
    'collision_detection_distance': (1e-6, 10.0, 'must be > 0'),
    'scene_min_distance': (1e-6, 10.0, 'must be > 0'),
    'self_min_distance': (1e-6, 10.0, 'must be > 0'),
    'collision_gain': (1e-6, 1e4, 'must be > 0'),
    'collision_deceleration': (1e-6, 1e4, 'must be > 0'),
    'collision_capsule_radius': (1e-6, 10.0, 'must be > 0'),
    'target_timeout_s': (1e-6, 3600.0, 'must be > 0'),
    'twist_timeout_s': (0.0, 3600.0, 'must be >= 0 (0: target_timeout_s)'),
    'joint_state_timeout_s': (1e-6, 3600.0, 'must be > 0'),
    'twist_max_lead_m': (1e-6, 10.0, 'must be > 0'),
    'max_lead_s': (0.0, 60.0, 'must be in [0, 60] (0: no bound)'),
    'settle_gain': (0.0, 1000.0, 'must be in [0, 1000] (0: off)'),
    'anticipate_s': (0.0, 10.0, 'must be in [0, 10] (0: off)'),
    'diagnostics_period_s': (0.0, 3600.0, 'must be >= 0 (0: off)'),
    'tau_s': (1e-6, 60.0, 'must be > 0'),
    'latency_s': (0.0, 60.0, 'must be >= 0'),
    'record_split_mb': (0.0, 1e6, 'must be >= 0 (0: never)'),
    'record_split_s': (0.0, 1e7, 'must be >= 0 (0: never)'),
    'speed_scale': (0.0, 1.0, 'must be in (0, 1]'),
    'motion_scale': (1e-6, 1e3, 'must be > 0'),
    'rotation_scale': (0.0, 1e3, 'must be >= 0'),
    'joy.deadband': (0.0, 0.99, 'must be in [0, 0.99]'),
}
#: The parameters that can be set while the node runs (the rest are read at start-up).
RUNTIME = frozenset({'speed_scale'})
TYPES = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
         float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING}


def descriptions(node: str) -> dict[str, str]:
    """Return each parameter's comment in config/<node>.yaml, by its flattened name."""
    out: dict[str, str] = {}
    stack: list[tuple[int, str]] = []
    for line in (config_dir() / f'{node}.yaml').read_text().splitlines():
        m = re.match(r'^(\s*)([A-Za-z_][\w]*):\s*(.*?)\s*(?:#\s*(.*))?$', line)
        if not m:
            continue
        indent, key, value, comment = len(m[1]), m[2], m[3], m[4] or ''
        while stack and stack[-1][0] >= indent:
            stack.pop()
        if not value or value.startswith('{'):
            group = [k for _, k in stack if k not in (node, 'ros__parameters')]
            prefix = '.'.join(group + [key])
            stack.append((indent, key))
            if value.startswith('{'):  # joy.axis_linear: {x: 1, ...}: one comment for all
                for part in re.findall(r'(\w+):', value):
                    out[f'{prefix}.{part}'] = comment
            continue
        group = [k for _, k in stack if k not in (node, 'ros__parameters')]
        out['.'.join(group + [key])] = comment
    return out


def _descriptor(name: str, default: Any, description: str) -> ParameterDescriptor:
    """Return the typed, read-only descriptor of a parameter."""
    if isinstance(default, list):
        kind = ParameterType.PARAMETER_STRING_ARRAY if name in STRING_LISTS else \
            ParameterType.PARAMETER_DOUBLE_ARRAY
    else:
        kind = TYPES[type(default)]
    if name in SWITCHES or name in NUMBER_OR_AUTO:  # a string or a bool; a number or 'auto'
        return ParameterDescriptor(name=name, dynamic_typing=True, description=description,
                                   read_only=name not in RUNTIME)
    d = ParameterDescriptor(name=name, type=kind, description=description,
                            read_only=name not in RUNTIME)
    if name in RANGES:
        low, high, _ = RANGES[name]
        if kind == ParameterType.PARAMETER_INTEGER:
            d.integer_range = [IntegerRange(from_value=int(low), to_value=int(high))]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(low),
                                                         to_value=float(high))]
    return d


def declare_parameters(node: Node, node_name: str, defaults: dict[str, Any]) -> dict[str, Any]:
    """Declare every parameter of defaults on node; return their values.

    Raises:
        ConfigError: a value of the wrong type or out of range, naming it.

    """
    notes = descriptions(node_name)
    values = {}
    for name, default in defaults.items():
        d = _descriptor(name, default, notes.get(name, ''))
        initial: Any = default
        if isinstance(default, list) and not default:  # an empty list has no type of its own
            initial = Parameter.Type.STRING_ARRAY if name in STRING_LISTS else \
                Parameter.Type.DOUBLE_ARRAY
        try:
            node.declare_parameter(name, initial, d)
            values[name] = node.get_parameter(name).value
        except ParameterUninitializedException:
            values[name] = default
        except InvalidParameterTypeException as exc:
            raise ConfigError(f'parameter {name}: {exc.args[0] if exc.args else exc} '
                              f'(default {default!r})') from None
        except InvalidParameterValueException as exc:
            why = RANGES[name][2] if name in RANGES else 'is not valid'
            given = re.search(r'value \((.*?)\)', str(exc))  # rclpy names the value there
            raise ConfigError(f'parameter {name} = {given[1] if given else "?"} {why}') from None
    return values


class RuntimeParameters:
    """The parameters of :data:`RUNTIME`, which a running node takes; it refuses the rest.

    Registers rclpy's three callbacks: before validation a whole number given for a float
    becomes one (``ros2 param set /fikm_node speed_scale 1``); validation refuses every other
    parameter and a value outside its range, naming the range (the descriptor's range is
    closed, and (0, 1] is not); after a change, ``apply(name, value)``.
    """

    def __init__(self, node: Node, apply: Callable[[str, Any], None]) -> None:
        """Register the callbacks on node."""
        self.apply = apply
        node.add_pre_set_parameters_callback(self.pre_set)
        node.add_on_set_parameters_callback(self.validate)
        node.add_post_set_parameters_callback(self.post_set)

    @staticmethod
    def pre_set(params: list[Parameter]) -> list[Parameter]:
        """Return params with a whole number for a run-time float as a float."""
        return [Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
                if p.name in RUNTIME and p.type_ == Parameter.Type.INTEGER else p
                for p in params]

    @staticmethod
    def validate(params: list[Parameter]) -> SetParametersResult:
        """Accept only RUNTIME parameters, within their range."""
        for p in params:
            if p.name not in RUNTIME:
                return SetParametersResult(
                    successful=False, reason=f'{p.name}: the node reads it at start-up; '
                                             'restart it with the new value')
            low, high, why = RANGES[p.name]
            if not (isinstance(p.value, float) and low < p.value <= high):
                return SetParametersResult(successful=False,
                                           reason=f'{p.name} = {p.value!r} {why}')
        return SetParametersResult(successful=True)

    def post_set(self, params: list[Parameter]) -> None:
        """Apply each accepted change."""
        for p in params:
            self.apply(p.name, p.value)
