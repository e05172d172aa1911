"""The joystick mapping, as teleop_twist_joy does it: axes times scales, with a deadman button.

The default layout is an Xbox-style gamepad under the ``joy`` package's ``joy_node``
(axes: 0 left stick left/right, 1 left stick up/down, 3 right stick left/right,
4 right stick up/down, 6/7 the d-pad; buttons: 4 LB, 5 RB):

- left stick up/down -> x, left stick left/right -> y, right stick up/down -> z;
- right stick left/right -> yaw, d-pad up/down -> pitch, d-pad left/right -> roll;
- hold LB (the deadman) to move, add RB for the turbo scales.

``joy.profile: spacenav`` is a 3D mouse under ``spacenav_node`` (``spacenav/joy``: axes 0-2
x, y, z and 3-5 roll, pitch, yaw, in [-1, 1]; buttons 0 left, 1 right): every axis drives its
own velocity, no deadman (the cap springs back to zero), the right button the turbo, and a
deadband of 0.1 unless ``joy.deadband`` sets one.
"""
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from fikm_ros.errors import ConfigError, InputError, require_positive
from fikm_ros.kinematics.transforms import Array
from fikm_ros.teleop.inputs import JoyIn, check_finite

LINEAR = ('x', 'y', 'z')
ANGULAR = ('roll', 'pitch', 'yaw')


@dataclass(frozen=True)
class JoyConfig:
    """Which axis drives which velocity, how fast, and the buttons.

    Attributes:
        axis_linear: Axis index for x, y, z (-1: not used).
        axis_angular: Axis index for roll, pitch, yaw (-1: not used).
        scale_linear: Speed at full deflection [m/s].
        scale_angular: Rate at full deflection [rad/s].
        scale_linear_turbo: Speed with the turbo button held [m/s].
        scale_angular_turbo: Rate with the turbo button held [rad/s].
        enable_button: The deadman: released means hold (-1: always enabled).
        enable_turbo_button: Held with the deadman: the turbo scales (-1: none).
        frame: The axes the stick moves along: ``base`` or ``tip`` (the tool's own).
        deadband: Deflections below this (of 1) count as zero; above it they are rescaled so
            that full deflection is still full speed.

    """

    axis_linear: tuple[int, int, int] = (1, 0, 4)
    axis_angular: tuple[int, int, int] = (6, 7, 3)
    scale_linear: float = 0.2
    scale_angular: float = 0.5
    scale_linear_turbo: float = 0.6
    scale_angular_turbo: float = 1.5
    enable_button: int = 4
    enable_turbo_button: int = 5
    frame: str = 'base'
    deadband: float = 0.0

    def with_profile(self, profile: str) -> 'JoyConfig':
        """Return this mapping under a profile; raise ConfigError for an unknown one.

        '' is the mapping as given (an Xbox layout by default); ``spacenav`` is a 3D mouse
        (module docstring).
        """
        if profile == '':
            return self
        if profile != 'spacenav':
            raise ConfigError(f'joy.profile {profile!r}: use "" (the joy.* axes and buttons, '
                              'an Xbox layout by default) or spacenav')
        return replace(self, axis_linear=(0, 1, 2), axis_angular=(3, 4, 5), enable_button=-1,
                       enable_turbo_button=1, deadband=self.deadband or 0.1)

    def validate(self) -> None:
        """Raise ConfigError naming the first bad value."""
        require_positive(self, ('scale_linear', 'scale_angular', 'scale_linear_turbo',
                                'scale_angular_turbo'), prefix='joy.')
        for group, names in (('axis_linear', LINEAR), ('axis_angular', ANGULAR)):
            for label, index in zip(names, getattr(self, group)):
                if index < -1:
                    raise ConfigError(f'joy.{group}.{label} = {index} must be >= -1')
        if self.frame not in ('base', 'tip'):
            raise ConfigError(f'joy.frame = {self.frame!r}: use base or tip')
        if not 0.0 <= self.deadband < 1.0:
            raise ConfigError(f'joy.deadband = {self.deadband} must be in [0, 1)')


class JoyTwist(NamedTuple):
    """A joystick message read through the mapping."""

    enabled: bool  # the deadman is pressed
    linear: Array  # (3,) [m/s]
    angular: Array  # (3,) [rad/s]


def button(msg: JoyIn, index: int) -> bool:
    """Return whether button index is pressed (-1: always; missing: not pressed)."""
    return index < 0 or (index < len(msg.buttons) and msg.buttons[index] != 0)


def joy_to_twist(config: JoyConfig, msg: JoyIn) -> JoyTwist:
    """Map axes to a twist; raise InputError for a non-finite or a missing mapped axis."""
    axes = check_finite('joy axes', msg.axes)
    enabled = button(msg, config.enable_button)
    turbo = config.enable_turbo_button >= 0 and button(msg, config.enable_turbo_button)
    lin_scale = config.scale_linear_turbo if turbo else config.scale_linear
    ang_scale = config.scale_angular_turbo if turbo else config.scale_angular

    def read(indices: tuple[int, int, int], labels: tuple[str, ...]) -> Array:
        out = np.zeros(3)
        for k, (index, label) in enumerate(zip(indices, labels)):
            if index < 0:
                continue
            if index >= len(axes):
                raise InputError(f'joy has {len(axes)} axes; {label} is mapped to axis {index}')
            out[k] = _deadband(float(axes[index]), config.deadband)
        return out

    linear = read(config.axis_linear, LINEAR) * lin_scale
    angular = read(config.axis_angular, ANGULAR) * ang_scale
    return JoyTwist(enabled, linear, angular)


def _deadband(a: float, band: float) -> float:
    """Return deflection a with |a| < band as 0 and the rest rescaled onto [0, 1]."""
    if band <= 0.0:
        return a
    if abs(a) < band:
        return 0.0
    return (abs(a) - band) / (1.0 - band) * (1.0 if a > 0 else -1.0)


def twist_to_joy(config: JoyConfig, linear: Array, angular: Array,
                 enabled: bool = True) -> tuple[list[float], list[int]]:
    """Return (axes, buttons) that :func:`joy_to_twist` maps back to linear, angular.

    The inverse of the mapping, for ``target_player --joy``. Raises ConfigError when a
    velocity needs more than full deflection at the normal scales or has no axis.
    """
    n_axes = max(max(config.axis_linear), max(config.axis_angular), 0) + 1
    axes = [0.0] * n_axes
    for indices, labels, values, scale in (
            (config.axis_linear, LINEAR, linear, config.scale_linear),
            (config.axis_angular, ANGULAR, angular, config.scale_angular)):
        for index, label, v in zip(indices, labels, values):
            deflection = float(v) / scale
            if abs(deflection) > 1.0 + 1e-9:
                raise ConfigError(f'{label} velocity {v:.4g} is beyond full deflection '
                                  f'at scale {scale:g}')
            if index < 0:
                if abs(v) > 0:
                    raise ConfigError(f'{label} velocity {v:.4g} has no joystick axis')
                continue
            axes[index] = deflection
    buttons = [0] * (max(config.enable_button, config.enable_turbo_button, 0) + 1)
    if enabled and config.enable_button >= 0:
        buttons[config.enable_button] = 1
    return axes, buttons
