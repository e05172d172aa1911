"""Jogs in the tool frame, as an operator makes them, on manufacturer URDFs.

fikm_node's loop (:class:`~fikm_ros.teleop.session.Teleop`, with its parameters) on the
ideal arm at 50 Hz, given a twist stream in the tool's own frame: a linear jog along the
tool's x (5 cm/s for 1.5 s) and a turn about the tool's z (0.3 rad/s for 2 s, 0.6 rad).
A linear jog should move the tip along its axis; a turn should leave the tip where it is.
"""
from typing import Any

import numpy as np

from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import Array, rotation_vector
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
from fikm_ros.teleop.inputs import JointStateIn, TwistIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop

DT = 0.02  #: [s] (50 Hz)
#: name: (URDF under example-robot-data's robots/, base, tool, a start away from
#: singularities)
ARMS = {
    'ur5': ('ur_description/urdf/ur5_robot.urdf', 'base_link', 'tool0',
            (0.2, -1.2, 1.4, -1.6, -1.5, 0.3)),
    'panda': ('panda_description/urdf/panda.urdf', 'panda_link0', 'panda_hand',
              (0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8)),
    'kinova': ('kinova_description/robots/kinova.urdf', 'base', 'j2s6s200_end_effector',
               (4.8, 2.9, 1.0, 4.2, 1.4, 1.3)),
}


def run_twist(arm: str, linear: tuple[float, float, float],
              angular: tuple[float, float, float], seconds: float,
              **params: Any) -> tuple[Array, Array]:
    """Jog arm by a twist in its tool frame; return the tool's start and end poses (4, 4).

    ``params`` are fikm_node parameters that differ from its defaults.
    """
    path, base, tool, q0 = ARMS[arm]
    urdf = str(EXAMPLE_ROBOTS / path)
    chain = load_urdf(urdf, base, tool)
    p = {**default_parameters('fikm_node'), 'robot': urdf, 'base_link': base,
         'tip_link': tool, **params}
    teleop = Teleop(chain, teleop_config(p, chain))
    kin = Kinematics(chain)
    names, q = tuple(chain.joint_names), np.array(q0, dtype=float)
    start = kin.fk(q)
    for k in range(int(round(seconds / DT))):
        t = 1.0 + k * DT
        teleop.handle(JointStateIn(t, names, tuple(q)))
        teleop.handle(TwistIn(t, t, tool, linear, angular))
        out = teleop.cycle(t)
        if out.command is not None:
            q = out.command
    end = kin.fk(q)
    return _matrix(start), _matrix(end)


def _matrix(pose: Any) -> Array:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = pose.rotation, pose.position
    return out


def jog_figures(**params: Any) -> dict[str, dict[str, float]]:
    """Return each arm's jog figures.

    How far off its axis a linear jog went [deg], how far it went [m], how far the tip
    moved in the turn [mm] and how far it turned [rad].
    """
    out = {}
    for arm in ARMS:
        start, end = run_twist(arm, (0.05, 0.0, 0.0), (0.0, 0.0, 0.0), 1.5, **params)
        moved = end[:3, 3] - start[:3, 3]
        cos = float(moved @ start[:3, 0] / max(float(np.linalg.norm(moved)), 1e-12))
        start_t, end_t = run_twist(arm, (0.0, 0.0, 0.0), (0.0, 0.0, 0.3), 2.0, **params)
        turned = rotation_vector(end_t[:3, :3] @ start_t[:3, :3].T)
        out[arm] = {'off_axis_deg': float(np.degrees(np.arccos(min(1.0, max(-1.0, cos))))),
                    'moved_m': float(np.linalg.norm(moved)),
                    'turn_tip_mm': float(np.linalg.norm(end_t[:3, 3] - start_t[:3, 3])) * 1e3,
                    'turned_rad': float(np.linalg.norm(turned))}
    return out
