"""Transforms and rotations: 4x4 matrices [m], angles [rad], quaternions (x, y, z, w)."""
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


def rotation_vector(r: Array) -> Array:
    """Return the rotation vector (3,) [rad] of the 3x3 rotation r (the log map)."""
    cos_angle = np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)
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
    """Return the 3x3 rotation of the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(r: Array) -> Array:
    """Return the unit quaternion (x, y, z, w) of the 3x3 rotation r, with w >= 0."""
    m = r
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s,
                      (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = np.array([0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s,
                      (m[2, 1] - m[1, 2]) / s])
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = np.array([(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s,
                      (m[0, 2] - m[2, 0]) / s])
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = np.array([(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s,
                      (m[1, 0] - m[0, 1]) / s])
    q = q / np.linalg.norm(q)
    return q if q[3] >= 0 else -q
