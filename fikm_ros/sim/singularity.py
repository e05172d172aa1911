"""The singularity study: the paper's claim, "robust at or near singular configurations".

A ``joint`` path is a joint-space reference q_ref(t) from q_a to q_b at constant joint speed
whose end-effector path FK(q_ref(t)) runs through or near a singular configuration: a path
the arm can follow with finite joint speeds. A ``line`` path goes straight in the task space
from FK(q_a) to FK(q_b), its orientation turning about one axis: near a singularity it can
ask for joint speeds without bound. Every method starts at q_a on the paper's ideal arm (at
its command by the next cycle) at 50 Hz. After the path the run goes on ``SETTLE_S``.
The error is the tip's position error as in :func:`fikm_ros.sim.simulate.simulate`.
"""
from dataclasses import dataclass, replace
from pathlib import Path
import sysconfig
from typing import Any

import numpy as np

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, Pose
from fikm_ros.kinematics.transforms import Array, axis_angle_matrix, rotation_vector
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.mapping import rulebases_for
from fikm_ros.robots import load_robot
from fikm_ros.sim.metrics import compute_metrics
from fikm_ros.sim.simulate import IDEAL

RATE_HZ = 50.0  #: f_c (Eq. 31)
SETTLE_S = 3.0  #: the run goes on this long after the path [s]; not settled by then: null
QUICK_SETTLE_S = 1.0  #: the same in the quick form
#: The methods compared: label, method, DLS damping λ, iterations a cycle (``fikm 50``:
#: FIKM iterated to convergence within the cycle, fikm_ros.converge).
METHODS = (('fikm', 'fikm', 0.05, 1), ('fikm 50', 'fikm', 0.05, 50),
           ('fikm-direct', 'fikm-direct', 0.05, 1), ('dls 0.01', 'dls', 0.01, 1),
           ('dls 0.05', 'dls', 0.05, 1), ('pinv', 'pinv', 0.05, 1),
           ('transpose', 'transpose', 0.05, 1))
#: Where example-robot-data (a test dependency) puts its URDFs.
EXAMPLE_ROBOTS = Path(sysconfig.get_paths()['purelib']) / 'cmeel.prefix' / 'share' / \
    'example-robot-data' / 'robots'


@dataclass(frozen=True)
class SingularPath:
    """A path through or near a singular configuration.

    Attributes:
        robot: A bundled robot name, or ``ur5`` (example-robot-data's URDF).
        name: The path's name.
        description: What is singular on it, and where.
        q_a: Start joints (n,) [rad].
        q_b: End joints (n,) [rad].
        kind: ``joint`` or ``line`` (module docstring).
        duration: Time from q_a to q_b [s].

    """

    robot: str
    name: str
    description: str
    q_a: tuple[float, ...]
    q_b: tuple[float, ...]
    kind: str = 'joint'
    duration: float = 2.0

    def reference(self, kin: Kinematics, s: float) -> Pose:
        """Return the desired pose at path fraction s in [0, 1]."""
        q_a, q_b = np.array(self.q_a), np.array(self.q_b)
        if self.kind == 'joint':
            return kin.fk(q_a + (q_b - q_a) * s)
        a, b = kin.fk(q_a), kin.fk(q_b)
        turn = rotation_vector(a.rotation.T @ b.rotation)
        angle = float(np.linalg.norm(turn))
        rot = a.rotation @ axis_angle_matrix(turn / angle, angle * s) if angle > 0 else \
            a.rotation
        return Pose(a.position + (b.position - a.position) * s, rot)


#: The study's paths (``ur5`` runs only where example-robot-data is installed).
PATHS = (
    SingularPath('planar_2dof', 'stretched', 'q2 through 0: the tip out to the 1.5 m reach '
                 'and back', (0.0, 0.6), (0.8, -0.6)),
    SingularPath('planar_2dof', 'folded', 'q2 through pi: the tip through the base',
                 (0.0, 2.8), (0.6, 2 * np.pi - 2.8)),
    SingularPath('puma560', 'wrist', 'q5 through 0: joints 4 and 6 align (pose task)',
                 (0.3, 0.6, -2.0, 0.4, -0.4, 0.2), (0.5, 0.8, -2.2, 0.9, 0.4, -0.3)),
    SingularPath('puma560', 'wrist line', 'the same poses joined by a straight line and one '
                 'turn', (0.3, 0.6, -2.0, 0.4, -0.4, 0.2), (0.5, 0.8, -2.2, 0.9, 0.4, -0.3),
                 'line'),
    SingularPath('puma560', 'shoulder', 'the wrist centre over the axis of joint 1 at '
                 'q2 0.5 (pose task)', (0.3, 0.2, 0.6, 0.4, 0.6, 0.2),
                 (0.3, 0.8, 0.6, 0.4, 0.6, 0.2)),
    SingularPath('arm_7dof', 'near stretch', 'from home to 95 % of the straight arm, '
                 'sigma_min 0.026', (0.0,) * 7,
                 (0.0, 0.0225, 0.0, -1.6407, 0.0, -0.57, 0.0)),
    SingularPath('ur5', 'wrist', 'q5 through 0: wrist 1 and wrist 3 align (pose task)',
                 (0.2, -1.2, 1.4, -1.6, -0.4, 0.3), (0.4, -1.0, 1.2, -1.4, 0.4, 0.0)),
    SingularPath('ur5', 'wrist line', 'the same poses joined by a straight line and one turn',
                 (0.2, -1.2, 1.4, -1.6, -0.4, 0.3), (0.4, -1.0, 1.2, -1.4, 0.4, 0.0), 'line'),
    SingularPath('planar_2dof', 'folded line', 'a straight line through the base: q1 must '
                 'turn by pi at once', (-np.pi / 2, 2.8), (np.pi / 2, 2.8), 'line'),
)


def chain_of(robot: str) -> Chain | None:
    """Return the path's robot, or None for ``ur5`` without example-robot-data."""
    if robot != 'ur5':
        return load_robot(robot)
    urdf = EXAMPLE_ROBOTS / 'ur_description' / 'urdf' / 'ur5_robot.urdf'
    return load_urdf(str(urdf), 'base_link', 'tool0', 'pose') if urdf.exists() else None


def run_path(path: SingularPath, chain: Chain, label: str, method: str, damping: float,
             limits: bool, settle_s: float = SETTLE_S, iterations: int = 1,
             config: ControllerConfig | None = None) -> dict[str, Any]:
    """Track one path with one method, then hold its end for ``settle_s``; return its row.

    ``config`` (fikm_node's loop, say) replaces method, damping and iterations.
    """
    if config is None:
        config = ControllerConfig(method=method, damping=damping, iterations=iterations)
    config = replace(config, task=chain.task, rate_hz=RATE_HZ, position_limits=limits,
                     velocity_limits=limits)
    controller = Controller(chain, config, rulebases_for(chain, chain.task, config.method))
    kin = Kinematics(chain)
    q_a = np.array(path.q_a)
    duration, dt = path.duration, 1.0 / RATE_HZ
    n = int(round((duration + settle_s) * RATE_HZ)) + 1
    t = np.arange(n, dtype=float) * dt
    ref = [path.reference(kin, min(tk / duration, 1.0)) for tk in t]
    model = IDEAL.build(chain, q_a)
    qs = np.empty((n + 1, chain.n))
    for k in range(n + 1):
        qs[k] = model.measured(k * dt)
        if k == n:
            break
        result = controller.step(qs[k], Target(ref[k].position, ref[k].rotation))
        model.arm.command(k * dt, chain.joint_names, list(result.command))
    poses = [kin.fk(q) for q in qs[1:]]
    err = np.array([np.linalg.norm(r.position - p.position) for r, p in zip(ref, poses)])
    m = compute_metrics(t, err, qs[:-1], duration)
    row = {'robot': path.robot, 'path': path.name, 'kind': path.kind, 'method': label,
           'limits': 'on' if limits else 'off',
           'joint_speed_peak': _finite(m.joint_speed_peak, 3),
           'e_max_cm': _finite(m.e_max * 100, 4), 'e_avg_cm': _finite(m.e_avg * 100, 4),
           'settle_1mm_s': m.converge_1mm}
    if chain.task == 'pose':
        row['orientation_max_deg'] = _finite(max(_angle(r.rotation, p.rotation)
                                                 for r, p in zip(ref, poses)), 3)
    return row


def study(quick: bool = False, paths: tuple[SingularPath, ...] = PATHS,
          progress: Any = None) -> list[dict[str, Any]]:
    """Run every path with every method, limits off and on; return the rows.

    ``quick`` (the form ``make test`` runs) holds each path's end for QUICK_SETTLE_S, not
    SETTLE_S: the same figures but the settling times beyond it. A path whose robot is not
    installed (``ur5``) is left out.
    """
    rows = []
    for path in paths:
        chain = chain_of(path.robot)
        if chain is None:
            continue
        if progress:
            progress(f'{path.robot} {path.name} ...')
        for label, method, damping, iterations in METHODS:
            for limits in (False, True):
                rows.append(run_path(path, chain, label, method, damping, limits,
                                     QUICK_SETTLE_S if quick else SETTLE_S, iterations))
    return rows


def _finite(value: float, digits: int) -> float | None:
    """Round a figure; None (JSON null) where a method blew up to inf or NaN."""
    return round(float(value), digits) if np.isfinite(value) else None


def _angle(a: Array, b: Array) -> float:
    """The angle of the rotation between a and b (3, 3) [deg]."""
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


