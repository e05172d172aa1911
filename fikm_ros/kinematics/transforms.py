"""Transforms and rotations: 4x4 matrices [m], angles [rad], quaternions (x, y, z, w)."""
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def translation(x: float, y: float, z: float) -> Array:
    """Return the 4x4 transform of a pure translation [m]."""
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def rot_x(a: float) -> Array:
    """Return the 4x4 transform of a rotation by a [rad] about x."""
    c, s = np.cos(a), np.sin(a)
    t = np.eye(4)
    t[1:3, 1:3] = ((c, -s), (s, c))
    return t


def rot_z(a: float) -> Array:
    """Return the 4x4 transform of a rotation by a [rad] about z."""
    c, s = np.cos(a), np.sin(a)
    t = np.eye(4)
    t[0:2, 0:2] = ((c, -s), (s, c))
    return t


def rpy_matrix(roll: float, pitch: float, yaw: float) -> Array:
    """Return the 3x3 rotation of URDF roll-pitch-yaw [rad]: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def xyz_rpy(xyz: tuple[float, float, float], rpy: tuple[float, float, float]) -> Array:
    """Return the 4x4 transform of a URDF-style origin: translation xyz [m], rotation rpy [rad]."""
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def axis_angle_matrix(axis: Array, angle: float) -> Array:
    """Return the 3x3 rotation by angle [rad] about the unit axis (3,) (Rodrigues' formula)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def norm(v: Array) -> float:
    """Return |v| of a float vector (k,): ``np.linalg.norm``'s own arithmetic, sqrt(v . v).

    Without its Python wrapper, which costs a 50 Hz cycle about 50 µs with the caches cold
    (2026-12-25); the same value, bit for bit.
    """
    v = v.ravel()
    return math.sqrt(float(v.dot(v)))


def rotation_vector(r: Array) -> Array:
    """Return the rotation vector (3,) [rad] of the 3x3 rotation r (the log map).

    cos(angle) is clipped to [-1, 1] on a Python float, as ``np.clip`` would (alone after
    20 ms asleep, ``np.clip`` took 109 µs, 4 hot, through its Python wrapper).
    """
    cos_angle = min(max((float(r.trace()) - 1.0) / 2.0, -1.0), 1.0)
    angle = float(np.arccos(cos_angle))
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if angle < 1e-9:
        return w / 2.0
    if np.pi - angle < 1e-6:
        # Near pi: the axis is the column of (r + I) / 2 with the largest diagonal.
        b = (r + np.eye(3)) / 2.0
        k = int(np.argmax(np.diag(b)))
        axis = b[:, k] / np.sqrt(b[k, k])
        return axis * angle
    return w * (angle / (2.0 * np.sin(angle)))


def quat_to_matrix(q: Array) -> Array:
    """Return the 3x3 rotation of the unit quaternion q = (x, y, z, w).

    On Python floats (numpy's scalars cost several times as much per operation), the same
    operations in the same order: the same bits.
    """
    x, y, z, w = q.tolist() if isinstance(q, np.ndarray) else (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion(r: Array) -> tuple[float, float, float, float]:
    """Return the unit quaternion (x, y, z, w) of the 3x3 rotation r, with w >= 0, as floats."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = np.asarray(r, dtype=float).tolist()
    tr = m00 + m11 + m22
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        x, y, z, w = (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2
        x, y, z, w = 0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2
        x, y, z, w = (m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2
        x, y, z, w = (m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    sign = 1.0 if w >= 0 else -1.0
    return sign * x / norm, sign * y / norm, sign * z / norm, sign * w / norm


def matrix_to_quat(r: Array) -> Array:
    """Return the unit quaternion (x, y, z, w) (4,) of the 3x3 rotation r, with w >= 0."""
    return np.array(quaternion(r))


def origin_matrix(element: Any) -> Array:
    """Return a URDF (lxml) element's ``<origin xyz rpy>`` as 4x4; identity without one."""
    o = element.find('origin')
    if o is None:
        return np.eye(4)
    xyz = [float(v) for v in (o.get('xyz') or '0 0 0').split()]
    rpy = [float(v) for v in (o.get('rpy') or '0 0 0').split()]
    return xyz_rpy((xyz[0], xyz[1], xyz[2]), (rpy[0], rpy[1], rpy[2]))
