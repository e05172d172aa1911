"""Write a chain as URDF (for tools that take URDF only, such as Pinocchio in the benchmark)."""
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


def chain_to_urdf(chain: Chain) -> str:
    """Return a URDF with the chain from base_frame to tip_frame, one link per joint."""
    links = [chain.base_frame] + [f'{j.name}_link' for j in chain.joints] + [chain.tip_frame]
    parts = [f'<robot name="{chain.name}">'] + [f'  <link name="{name}"/>' for name in links]
    for k, j in enumerate(chain.joints):
        kind = 'prismatic' if j.kind == PRISMATIC else 'revolute'
        axis = ' '.join(repr(float(v)) for v in j.axis)
        lower, upper = (float(np.clip(v, -1e6, 1e6)) for v in (j.lower, j.upper))
        parts.append(f'  <joint name="{j.name}" type="{kind}"><parent link="{links[k]}"/>'
                     f'<child link="{links[k + 1]}"/>{_origin(j.origin)}<axis xyz="{axis}"/>'
                     f'<limit lower="{lower!r}" upper="{upper!r}" effort="100" '
                     f'velocity="{j.velocity!r}"{_acceleration(j.acceleration)}/></joint>')
    parts.append(f'  <joint name="tip" type="fixed"><parent link="{links[-2]}"/>'
                 f'<child link="{links[-1]}"/>{_origin(chain.tip)}</joint>')
    parts.append('</robot>')
    return '\n'.join(parts) + '\n'


def _acceleration(value: float | None) -> str:
    """Return the non-standard acceleration attribute of a limit ('' when none)."""
    return '' if value is None else f' acceleration="{value!r}"'
