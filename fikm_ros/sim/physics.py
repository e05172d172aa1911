"""A physics arm: the URDF in MuJoCo, each chain joint driven by a position servo.

The URDF's masses, inertias, collision meshes, joint damping and friction (``<dynamics>``)
and effort limits are MuJoCo's, as its URDF importer reads them (``package://`` resolved as
for the view; the visuals dropped). Each chain joint gets a position servo: torque
τ = kp (q_cmd - q) - kd q', limited to the joint's ``effort``; with gravity compensation
(the default, as the Franka and UR controllers run) every body's weight is taken up by a
force MuJoCo applies beside the servo (``gravcomp``). The time step is 1 ms; a call of
:meth:`PhysicsArm.step` runs as many steps as its time holds.

Servo defaults, one per joint: kp = effort / 0.05 rad (the servo saturates at 5 cm/rad
error, 2.9°) and kd critically damping the joint's own inertia at the start configuration,
kd = 2 sqrt(kp M_jj): a joint's bandwidth is then sqrt(kp / M_jj) (:meth:`bandwidth_hz`).
"""
import math
from pathlib import Path
import re
from typing import Any

import mujoco
import numpy as np

from fikm_ros.errors import ConfigError, RobotFileError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array
from fikm_ros.paths import resolve

TIMESTEP = 0.001  #: [s]
DH_RADIUS = 0.04  #: [m] the links' cylinders of a DH robot (:func:`from_dh`)
SATURATION_RAD = 0.05  #: the default kp saturates the servo at this error [rad]
COMPILER = ('<mujoco><compiler strippath="false" discardvisual="true" fusestatic="false" '
            'balanceinertia="true" angle="radian"/></mujoco>')


def mujoco_urdf(text: str, base_dir: Path | None, where: str) -> str:
    """Return a URDF as MuJoCo loads it: mesh files by absolute path, its compiler options.

    Raises RobotFileError naming a collision mesh that does not resolve.
    """
    missing: list[str] = []

    def absolute(match: re.Match[str]) -> str:
        path = resolve(match.group(1), base_dir)
        if path is None:
            missing.append(match.group(1))
            return match.group(0)
        return f'{match.group(0).split("filename=")[0]}filename="{path}"'
    text = re.sub(r'<visual>.*?</visual>', '', text, flags=re.S)
    text = re.sub(r'<gazebo.*?</gazebo>', '', text, flags=re.S)
    text = re.sub(r'<mesh\s[^>]*?filename="([^"]+)"', absolute, text)
    if missing:
        raise RobotFileError(f'{where}: mesh {missing[0]} not found (the physics arm needs it)')
    return text.replace('</robot>', COMPILER + '</robot>', 1)


class PhysicsArm:
    """The chain's joints in MuJoCo under position servos.

    Attributes:
        q, qd: The chain's joint positions and velocities now (n,) [rad | m, /s].
        effort: The servo torques of the last step (n,) [N m | N].
        effort_limits: Each servo's torque limit, the URDF's ``effort`` (n,) (inf: none).

    """

    def __init__(self, chain: Chain, urdf_text: str, base_dir: Path | None, q0: Array,
                 kp: tuple[float, ...] = (), kd: tuple[float, ...] = (),
                 gravity_compensation: bool = True, where: str = 'robot_description',
                 self_collision: bool = True) -> None:
        """Load the URDF, add the servos and start at rest at q0 (n,).

        kp, kd: one value for all joints or one per joint (empty: the defaults above).
        self_collision: False: the arm's links touch only the scene, not each other (the
        bodies of a DH robot overlap at its joints).
        """
        try:
            self.spec = mujoco.MjSpec.from_string(mujoco_urdf(urdf_text, base_dir, where))
        except ValueError as exc:
            raise RobotFileError(f'{where}: MuJoCo cannot load it: {exc}') from None
        self.chain = chain
        self.spec.option.timestep = TIMESTEP
        # implicit in the velocity: the servos' damping on coupled joints of little inertia
        # (the Panda's 1 and 3) made the explicit Euler step oscillate at the torque limit
        self.spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        for body in self.spec.bodies:
            body.gravcomp = 1.0 if gravity_compensation else 0.0
        if not self_collision:  # arm geoms (1, 2) touch no arm geom; the scene's (3, 3) do
            for geom in self.spec.geoms:
                geom.contype, geom.conaffinity = 1, 2
        names = {j.name for j in self.spec.joints}
        missing = [j for j in chain.joint_names if j not in names]
        if missing:
            raise RobotFileError(f'{where}: MuJoCo has no joint {missing[0]!r}')
        self.effort_limits = effort = self._efforts()
        self._servos: list[Any] = []
        for name, limit in zip(chain.joint_names, effort):
            a = self.spec.add_actuator(name=f'{name}_servo', target=name,
                                       trntype=mujoco.mjtTrn.mjTRN_JOINT)
            a.gaintype, a.biastype = mujoco.mjtGain.mjGAIN_FIXED, mujoco.mjtBias.mjBIAS_AFFINE
            a.forcelimited, a.forcerange = True, [-limit, limit]
            self._servos.append(a)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self._qadr = np.array([self.model.joint(j).qposadr[0] for j in chain.joint_names])
        self._vadr = np.array([self.model.joint(j).dofadr[0] for j in chain.joint_names])
        self.data.qpos[self._qadr] = q0
        mujoco.mj_forward(self.model, self.data)
        self.kp = self._per_joint(kp, effort / SATURATION_RAD, 'servo_kp')
        inertia = self._inertia()
        self.kd = self._per_joint(kd, 2.0 * np.sqrt(self.kp * inertia), 'servo_kd')
        for a, kp_j, kd_j in zip(self._servos, self.kp, self.kd):  # kept by a recompile
            a.gainprm[0], a.biasprm[1], a.biasprm[2] = kp_j, -kp_j, -kd_j
        self.model.actuator_gainprm[:, 0] = self.kp
        self.model.actuator_biasprm[:, 1] = -self.kp
        self.model.actuator_biasprm[:, 2] = -self.kd
        self.data.ctrl[:] = q0
        self._scene: list[Any] = []
        self._inertia0 = inertia
        self._left = 0.0  # time not yet stepped [s]

    def _efforts(self) -> Array:
        """Return each chain joint's effort limit (n,) [N m | N] from the URDF (inf: none)."""
        out = []
        for name in self.chain.joint_names:
            joint = next(j for j in self.spec.joints if j.name == name)
            r = getattr(joint, 'actfrcrange', None)
            limited = getattr(joint, 'actfrclimited', 0)
            out.append(float(r[1]) if limited and r is not None and r[1] > 0 else math.inf)
        return np.array(out)

    def _per_joint(self, given: tuple[float, ...], default: Array, what: str) -> Array:
        """Return one value per joint: given (one, or n), or the default."""
        if not given:
            if not np.all(np.isfinite(default)):
                raise ConfigError(f'{what}: the URDF gives no effort for every joint; set '
                                  f'{what} (one value, or one per joint)')
            return default.astype(float)
        values = np.broadcast_to(np.asarray(given, dtype=float), self.chain.n) \
            if len(given) in (1, self.chain.n) else None
        if values is None or not np.all(values > 0) or not np.all(np.isfinite(values)):
            raise ConfigError(f'{what} = {list(given)}: give one value > 0 or one per joint '
                              f'({self.chain.n})')
        return values.copy()

    def _inertia(self) -> Array:
        """Return each chain joint's own inertia M_jj at the present configuration (n,)."""
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, full)
        return full[self._vadr, self._vadr] + self.model.dof_armature[self._vadr]

    def bandwidth_hz(self) -> Array:
        """Return each servo's bandwidth sqrt(kp / M_jj) / 2π at the start (n,) [Hz]."""
        return np.sqrt(self.kp / self._inertia0) / (2 * math.pi)

    def set_target(self, q: Array) -> None:
        """Set the servos' position setpoints (n,)."""
        self.data.ctrl[:] = q

    def step(self, dt: float) -> None:
        """Advance dt [s] in steps of TIMESTEP (the remainder carried to the next call)."""
        self._left += dt
        steps = int(self._left / TIMESTEP + 1e-9)
        if steps > 0:
            mujoco.mj_step(self.model, self.data, nstep=steps)
            self._left -= steps * TIMESTEP

    @property
    def q(self) -> Array:
        """The chain's joint positions now (n,)."""
        return self.data.qpos[self._qadr].copy()

    @property
    def qd(self) -> Array:
        """The chain's joint velocities now (n,)."""
        return self.data.qvel[self._vadr].copy()

    @property
    def effort(self) -> Array:
        """The servo torques now (n,)."""
        return self.data.actuator_force.copy()

    def saturated(self) -> list[str]:
        """Return the chain joints whose servo is at its torque limit now."""
        at = np.abs(self.data.actuator_force) >= self.effort_limits * (1 - 1e-6)
        return [name for name, a in zip(self.chain.joint_names, at) if a]

    def set_scene(self, objects: list[Any]) -> None:
        """Make the scene's objects static geoms of the world; the state is kept.

        objects: :class:`fikm_ros.collision.scene.SceneObject`; the arm cannot pass through
        them.
        """
        for geom in self._scene:
            self.spec.delete(geom)
        self._scene = []
        kinds = {'box': mujoco.mjtGeom.mjGEOM_BOX, 'sphere': mujoco.mjtGeom.mjGEOM_SPHERE,
                 'cylinder': mujoco.mjtGeom.mjGEOM_CYLINDER}
        for o in objects:
            size = {'box': [v / 2 for v in o.size], 'sphere': [o.size[0], 0, 0],
                    'cylinder': [o.size[0], o.size[1] / 2, 0]}[o.kind]
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, np.ascontiguousarray(o.transform[:3, :3]).ravel())
            self._scene.append(self.spec.worldbody.add_geom(
                name=f'scene:{o.name}', type=kinds[o.kind], size=size,
                pos=o.transform[:3, 3].tolist(), quat=quat.tolist(), contype=3,
                conaffinity=3))
        ctrl = self.data.ctrl.copy()
        self.model, self.data = self.spec.recompile(self.model, self.data)
        self.data.ctrl[:] = ctrl

    def contacts(self) -> tuple[int, float, int, float]:
        """Return the contacts now: with the scene, and between the arm's own links.

        Each as (count, deepest penetration [m]); 0 where there are none.
        """
        m, d = self.model, self.data
        scene: list[float] = []
        own: list[float] = []
        for c in d.contact[:int(d.ncon)]:
            with_scene = m.geom(c.geom1).name.startswith('scene:') or \
                m.geom(c.geom2).name.startswith('scene:')
            (scene if with_scene else own).append(max(0.0, -float(c.dist)))
        return len(scene), max(scene, default=0.0), len(own), max(own, default=0.0)


def from_dh(chain: Chain, q0: Array, kp: tuple[float, ...] = (), kd: tuple[float, ...] = (),
            gravity_compensation: bool = True) -> PhysicsArm:
    """Return the physics arm of a chain without a URDF (a DH robot).

    Its links are solid cylinders of DH_RADIUS along the segments the view draws
    (:func:`fikm_ros.kinematics.urdf_export.chain_to_urdf`); they overlap at the joints, so
    they touch only the scene.
    """
    from fikm_ros.kinematics.urdf_export import chain_to_urdf
    return PhysicsArm(chain, chain_to_urdf(chain, DH_RADIUS), None, q0, kp, kd,
                      gravity_compensation, f'{chain.name} (from its DH parameters)',
                      self_collision=False)


def effective_lag(body: PhysicsArm, step: float = 0.02, seconds: float = 1.0) -> float:
    """Return the slowest joint's lag [s]: the time to 63 % of a step of ``step`` on all joints.

    A first-order lag reaches 63 % of a step in its time constant; the servos are of second
    order, and this is the time constant of the first-order lag that best stands for them in
    the bound of the lag matrix. The arm is left where the step took it.
    """
    start = body.q
    body.set_target(start + step)
    times = np.full(body.chain.n, math.nan)
    for k in range(int(round(seconds / TIMESTEP))):
        body.step(TIMESTEP)
        reached = np.isnan(times) & (np.abs(body.q - start) >= 0.632 * step)
        times[reached] = (k + 1) * TIMESTEP
    return float(np.nanmax(times)) if np.any(np.isfinite(times)) else math.inf
