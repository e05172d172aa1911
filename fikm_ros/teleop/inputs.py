"""The inputs of a teleoperation cycle, as plain values, and their validation.

The node turns each received message into one of these events; a recording holds the same
messages, so replaying it rebuilds the same events. Times are seconds on the node's clock,
always derived from integer nanoseconds as ``ns * 1e-9`` so that a replay gets the same floats.
"""
import math
from typing import Any, NamedTuple

import numpy as np

from fikm_ros.errors import InputError
from fikm_ros.kinematics.transforms import Array


class JointStateIn(NamedTuple):
    """A sensor_msgs/JointState: names and positions, any order, extra joints allowed."""

    t: float  # receive time [s]
    names: tuple[str, ...]
    positions: tuple[float, ...]  # [rad] or [m]


class PoseIn(NamedTuple):
    """A geometry_msgs/PoseStamped absolute target."""

    t: float  # receive time [s]
    stamp: float  # header stamp [s]; 0 means "now"
    frame: str
    position: tuple[float, float, float]  # [m]
    orientation: tuple[float, float, float, float]  # quaternion (x, y, z, w)


class TwistIn(NamedTuple):
    """A geometry_msgs/TwistStamped Cartesian velocity of the end-effector."""

    t: float
    stamp: float
    frame: str
    linear: tuple[float, float, float]  # [m/s]
    angular: tuple[float, float, float]  # [rad/s]


class JoyIn(NamedTuple):
    """A sensor_msgs/Joy."""

    t: float
    stamp: float
    axes: tuple[float, ...]
    buttons: tuple[int, ...]


class DeviceTwistIn(NamedTuple):
    """A geometry_msgs/Twist, unstamped, as spacenav_node publishes it: in ``joy.frame``."""

    t: float
    linear: tuple[float, float, float]  # [m/s]
    angular: tuple[float, float, float]  # [rad/s]


class DevicePoseIn(NamedTuple):
    """A geometry_msgs/PoseStamped of an absolute pose device (VR controller, stylus)."""

    t: float
    stamp: float
    frame: str
    position: tuple[float, float, float]  # [m]
    orientation: tuple[float, float, float, float]  # quaternion (x, y, z, w)


class ClutchIn(NamedTuple):
    """The clutch (std_msgs/Bool, or the joystick's clutch button): engaged or released."""

    t: float
    engaged: bool


class SpeedScaleIn(NamedTuple):
    """The ``speed_scale`` parameter, set at run time (0 < scale <= 1)."""

    t: float
    scale: float


class PauseIn(NamedTuple):
    """The ``~/pause`` service: True holds, False resumes."""

    t: float
    paused: bool


class ResetIn(NamedTuple):
    """The ``~/reset`` service: target := current pose, filters cleared."""

    t: float


class CollisionObjectsIn(NamedTuple):
    """A visualization_msgs/MarkerArray of scene objects (fikm_ros.collision.scene)."""

    t: float
    markers: tuple[dict[str, Any], ...]  # ns, id, type, action, frame_id, position, ...


Event = (JointStateIn | PoseIn | TwistIn | JoyIn | DeviceTwistIn | DevicePoseIn | ClutchIn
         | SpeedScaleIn | PauseIn | ResetIn | CollisionObjectsIn)


def check_finite(what: str, values: tuple[float, ...] | Array) -> Array:
    """Return values as an array; raise InputError naming what if any is NaN or infinite."""
    a = np.asarray(values, dtype=float)
    listed = a.ravel().tolist()
    if not all(map(math.isfinite, listed)):
        i = next(i for i, v in enumerate(listed) if not math.isfinite(v))
        raise InputError(f'{what} has a non-finite value at index {i}: {listed[i]}')
    return a


def unit_quaternion(q: tuple[float, float, float, float], what: str = 'target_pose') -> Array:
    """Return q (x, y, z, w) normalised; raise InputError for a (near) zero quaternion."""
    x, y, z, w = q.tolist() if isinstance(q, np.ndarray) else map(float, q)
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(w)):
        check_finite(f'{what} orientation', (x, y, z, w))  # raises, naming the value
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm < 1e-6:
        raise InputError(f'{what} orientation is a zero quaternion')
    return np.array((x / norm, y / norm, z / norm, w / norm))


def check_joint_state(msg: JointStateIn) -> None:
    """Raise InputError for a names/positions length mismatch or a non-finite position."""
    if len(msg.names) != len(msg.positions):
        raise InputError(f'joint_states has {len(msg.names)} names but '
                         f'{len(msg.positions)} positions')
    if not all(map(math.isfinite, msg.positions)):
        name, p = next((n, p) for n, p in zip(msg.names, msg.positions) if not math.isfinite(p))
        raise InputError(f'joint_states position of {name!r} is {p}')


def stamp_or(t: float, stamp: float) -> float:
    """Return the message stamp, or the receive time t for a zero stamp."""
    return stamp if stamp > 0.0 else t
