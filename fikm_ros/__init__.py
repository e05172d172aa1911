"""fikm_ros: teleoperation inverse kinematics by the Fuzzy Inverse Kinematic Mapping (FIKM).

The public API, for using the core from Python (each name is imported when first used, so
``import fikm_ros`` stays light and never imports rclpy):

- :class:`Controller`, :class:`ControllerConfig`, :class:`Target`: one FIKM step;
- :class:`Teleop`, :class:`TeleopConfig`: the teleoperation loop the nodes run;
- :func:`load_robot`, :class:`Chain`: robots from a bundled name, a DH file or a URDF;
- :func:`read_messages`: a bag's messages, streamed and filtered by topic and time;
- the errors: :class:`FikmError` and its subclasses.
"""
from importlib import import_module
from typing import Any

from fikm_ros import native as _native
from fikm_ros.version import __version__

_native.guard()  # the compiled modules only when built from the sources as they are

#: Public name -> the module that defines it.
_WHERE = {
    'Controller': 'fikm_ros.controller', 'ControllerConfig': 'fikm_ros.controller',
    'Target': 'fikm_ros.controller', 'StepResult': 'fikm_ros.controller',
    'Teleop': 'fikm_ros.teleop.session', 'TeleopConfig': 'fikm_ros.teleop.output',
    'load_robot': 'fikm_ros.robots', 'Chain': 'fikm_ros.kinematics.chain',
    'read_messages': 'fikm_ros.record.bag', 'BagError': 'fikm_ros.record.bag',
    'FikmError': 'fikm_ros.errors', 'ConfigError': 'fikm_ros.errors',
    'InputError': 'fikm_ros.errors', 'RobotFileError': 'fikm_ros.errors',
    'NotConverged': 'fikm_ros.errors',
}

__all__ = ['__version__', *_WHERE]


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562)."""
    if name not in _WHERE:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(import_module(_WHERE[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """List the public names."""
    return sorted(__all__)
