"""Torque saturation on the physics arm: a fast line with a payload the controller does not know.

Beyond the paper. The Panda of example-robot-data (rated for 3 kg) carries a point mass
PAYLOAD_OFFSET_M beyond its hand, a body of the URDF that gravity compensation does not take
up (the controller and the servos' feed-forward do not know it). fikm_node's loop
(:class:`~fikm_ros.teleop.session.Teleop`, its defaults) drives it along a fast line
(LINE_M in LINE_S, then held), on the physics arm at 50 Hz. What is measured: how many cycles
a servo is at its torque limit, the tip's error, and whether the loop oscillates: how often a
commanded joint velocity reverses after the path (the loop's own oscillation), beside how
often the tip's error turns from falling to rising by more than TURN_M (the arm's).
"""
from typing import NamedTuple

import numpy as np

from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import matrix_to_quat
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.sim.arm import SimArm
from fikm_ros.sim.obstacles import ARMS
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
from fikm_ros.teleop.inputs import JointStateIn, PoseIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop

DT = 0.02  #: [s] (50 Hz)
LINE = (0.3, 0.0, -0.2)  #: out and down from the start [m]
LINE_S = 1.0  #: [s] (36 cm/s, near Table III's fastest)
HOLD_S = 4.0  #: the target held after the line [s]
PAYLOAD_OFFSET_M = 0.1  #: the payload's mass centre beyond the hand, along its z [m]
MOVING = 1e-4  #: a commanded joint velocity below this is at rest [rad/s]
TURN_M = 1e-3  #: the error rising by more than this after falling is a turn of the arm [m]
SETTLE_S = 0.5  #: the hold's e_max is taken from this long after the line [s]


class PayloadRun(NamedTuple):
    """One run; errors [m], from the end of the line."""

    mass_kg: float
    saturated_cycles: int  # cycles with a servo at its effort limit
    e_line_end: float  # at the end of the line
    e_max: float  # the largest from SETTLE_S after the line on
    e_end: float  # HOLD_S after the line
    command_reversals: int  # sign changes of commanded joint velocities after the line
    arm_turns: int  # the error's turns from falling to rising by more than TURN_M


def payload_urdf(text: str, link: str, mass: float) -> str:
    """Return the URDF text with a point mass [kg] fixed PAYLOAD_OFFSET_M beyond link."""
    inertia = 'ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"'
    return text.replace('</robot>', (
        f'<link name="payload"><inertial><origin xyz="0 0 {PAYLOAD_OFFSET_M}"/>'
        f'<mass value="{mass}"/><inertia {inertia}/></inertial></link>'
        f'<joint name="payload_joint" type="fixed"><parent link="{link}"/>'
        '<child link="payload"/></joint></robot>'), 1)


def payload_run(mass: float) -> PayloadRun:
    """Drive the Panda with a payload of mass [kg] (> 0) along the line; measure it.

    About 0.2 s of wall time (1 s more the first time: the compiled kernels load).
    """
    from fikm_ros.sim.physics import PhysicsArm
    path, base, tool, start_q, _ = ARMS['panda']
    file = EXAMPLE_ROBOTS / path
    chain = load_urdf(file, base, tool)
    q0 = np.array(start_q)
    body = PhysicsArm(chain, payload_urdf(file.read_text(), tool, mass), file.parent, q0)
    body.model.body_gravcomp[body.model.body('payload').id] = 0.0  # not known
    sim = SimArm(chain, q0, 'physics', physics=body)
    params = {**default_parameters('fikm_node'), 'collision': 'false'}
    teleop = Teleop(chain, teleop_config(params, chain))
    kin = Kinematics(chain)
    start = kin.fk(q0)
    x, y, z, w = (float(v) for v in matrix_to_quat(start.rotation))
    names = tuple(chain.joint_names)
    cycles, line = int(round((LINE_S + HOLD_S) / DT)), int(round(LINE_S / DT))
    errors, commands, saturated = np.empty(cycles), np.empty((cycles, chain.n)), 0
    command = q0
    for k in range(cycles):
        t = 1.0 + k * DT
        goal = start.position + np.array(LINE) * min(k / line, 1.0)
        q = sim.advance(t)
        teleop.handle(JointStateIn(t, names, tuple(q)))
        teleop.handle(PoseIn(t, t, chain.base_frame, tuple(goal), (x, y, z, w)))
        out = teleop.cycle(t)
        if out.command is not None:
            command = out.command
            sim.command(t, list(names), list(command))
        commands[k] = command
        errors[k] = np.linalg.norm(kin.fk(sim.q).position - goal)
        saturated += bool(body.saturated())
    after = errors[line:]
    velocity = np.diff(commands[line:], axis=0) / DT
    signs = np.where(np.abs(velocity) > MOVING, np.sign(velocity), 0.0)
    reversals = sum(_reversals(signs[:, j]) for j in range(chain.n))
    held = after[int(round(SETTLE_S / DT)):]
    return PayloadRun(mass, saturated, float(after[0]), float(held.max()), float(after[-1]),
                      reversals, _turns(after))


def _reversals(signs: np.ndarray) -> int:
    """Return how often a sequence of -1, 0, 1 goes from one sign to the other."""
    moving = signs[signs != 0]
    return int(np.sum(moving[1:] != moving[:-1]))


def _turns(error: np.ndarray) -> int:
    """Return how often error falls and then rises again by more than TURN_M."""
    turns, low, falling = 0, error[0], True
    for e in error[1:]:
        if falling:
            if e > low + TURN_M:
                turns, falling, high = turns + 1, False, e
            low = min(low, e)
        else:
            if e < high - TURN_M:
                falling, low = True, e
            high = max(high, e)
    return turns
