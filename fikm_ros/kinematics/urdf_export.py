"""Write a chain as URDF (for tools that take URDF only: Pinocchio in the benchmark, MuJoCo).

With ``radius`` each link is also given a body: a solid cylinder of that radius along the
segment the view draws (joint origin to the next joint's), of water's density
(:data:`DENSITY`), as its ``<collision>`` and its ``<inertial>``, so that a DH robot can be
simulated (:mod:`fikm_ros.sim.physics`).
"""
import math

import numpy as np

from fikm_ros.kinematics.chain import PRISMATIC, Chain
from fikm_ros.kinematics.transforms import Array


def matrix_to_rpy(r: Array) -> tuple[float, float, float]:
    """Return URDF roll, pitch, yaw [rad] of the rotation r (3, 3) (R = Rz(y) Ry(p) Rx(r))."""
    pitch = math.asin(-max(-1.0, min(1.0, float(r[2, 0]))))
    if abs(math.cos(pitch)) > 1e-9:
        roll = math.atan2(float(r[2, 1]), float(r[2, 2]))
        yaw = math.atan2(float(r[1, 0]), float(r[0, 0]))
    else:  # gimbal lock: put it all in yaw
        roll = 0.0
        yaw = math.atan2(-float(r[0, 1]), float(r[1, 1]))
    return roll, pitch, yaw


def _origin(t: Array) -> str:
    """Return an <origin> element of the 4x4 transform t."""
    xyz = ' '.join(repr(float(v)) for v in t[:3, 3])
    rpy = ' '.join(repr(v) for v in matrix_to_rpy(t[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


DENSITY = 1000.0  #: [kg/m³] of the links' bodies (water)
EFFORT = 100.0  #: [N m | N] the effort limit written for every joint


def _body(a: Array, b: Array, radius: float) -> str:
    """Return the <collision> and <inertial> of a solid cylinder from a (3,) to b (3,).

    A segment shorter than radius (two joints at one point) is a ball of that radius.
    """
    axis = b - a
    length = float(np.linalg.norm(axis))
    if length < radius:
        mass = DENSITY * 4 / 3 * math.pi * radius ** 3
        i = 0.4 * mass * radius ** 2
        at = f'<origin xyz="{" ".join(repr(float(v)) for v in (a + b) / 2)}"/>'
        return (f'<collision>{at}<geometry><sphere radius="{radius!r}"/></geometry>'
                f'</collision><inertial>{at}<mass value="{mass!r}"/><inertia ixx="{i!r}" '
                f'ixy="0" ixz="0" iyy="{i!r}" iyz="0" izz="{i!r}"/></inertial>')
    z = axis / length
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = np.column_stack([x, np.cross(z, x), z]), (a + b) / 2
    mass = DENSITY * math.pi * radius ** 2 * length
    side = mass * (3 * radius ** 2 + length ** 2) / 12
    return (f'<collision>{_origin(t)}<geometry><cylinder radius="{radius!r}" '
            f'length="{length!r}"/></geometry></collision><inertial>{_origin(t)}'
            f'<mass value="{mass!r}"/><inertia ixx="{side!r}" ixy="0" ixz="0" '
            f'iyy="{side!r}" iyz="0" izz="{mass * radius ** 2 / 2!r}"/></inertial>')


def chain_to_urdf(chain: Chain, radius: float | None = None) -> str:
    """Return a URDF with the chain from base_frame to tip_frame, one link per joint.

    radius [m]: give each link a body (above); None: kinematics only.
    """
    links = [chain.base_frame] + [f'{j.name}_link' for j in chain.joints] + [chain.tip_frame]
    bodies = [''] * len(links)
    if radius is not None:
        ends = [j.origin[:3, 3] for j in chain.joints[1:]] + [chain.tip[:3, 3]]
        for k, end in enumerate(ends):
            bodies[k + 1] = _body(np.zeros(3), np.asarray(end, dtype=float), radius)
    parts = [f'<robot name="{chain.name}">'] + [
        f'  <link name="{name}">{body}</link>' if body else f'  <link name="{name}"/>'
        for name, body in zip(links, bodies)]
    for k, j in enumerate(chain.joints):
        kind = 'prismatic' if j.kind == PRISMATIC else 'revolute'
        axis = ' '.join(repr(float(v)) for v in j.axis)
        lower, upper = (float(np.clip(v, -1e6, 1e6)) for v in (j.lower, j.upper))
        parts.append(f'  <joint name="{j.name}" type="{kind}"><parent link="{links[k]}"/>'
                     f'<child link="{links[k + 1]}"/>{_origin(j.origin)}<axis xyz="{axis}"/>'
                     f'<limit lower="{lower!r}" upper="{upper!r}" effort="{EFFORT!r}" '
                     f'velocity="{j.velocity!r}"{_acceleration(j.acceleration)}/></joint>')
    parts.append(f'  <joint name="tip" type="fixed"><parent link="{links[-2]}"/>'
                 f'<child link="{links[-1]}"/>{_origin(chain.tip)}</joint>')
    parts.append('</robot>')
    return '\n'.join(parts) + '\n'


def _acceleration(value: float | None) -> str:
    """Return the non-standard acceleration attribute of a limit ('' when none)."""
    return '' if value is None else f' acceleration="{value!r}"'
