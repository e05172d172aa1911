"""``fikm sim --record``: the offline simulator's run written as a bag like the node's.

The scenario is driven through the same :class:`Teleop` the node runs, fed the messages the
node would receive (joint states of the ideal arm, the desired point as target_pose), and
every message is written as the node writes it. ``fikm replay`` reproduces it exactly.
"""
from dataclasses import replace
from pathlib import Path
from typing import Any

from fikm_ros.controller import ControllerConfig
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.mapping import method_spec, rulebases_for
from fikm_ros.msgs import convert
from fikm_ros.msgs.convert import OutputContext
from fikm_ros.msgs.roles import cycle_messages, default_topics, event
from fikm_ros.record.context import run_metadata
from fikm_ros.record.recorder import Recorder
from fikm_ros.sim.simulate import IDEAL, ArmModel, Prepared
from fikm_ros.teleop.params import default_parameters
from fikm_ros.teleop.session import Teleop, TeleopConfig

START_NS = 1_000_000_000  #: log time of the first cycle [ns]
TOPICS = default_topics()  #: each role's name, as fikm_node's under its default name


def sim_parameters(prep: Prepared, config: ControllerConfig) -> dict[str, object]:
    """Return the fikm_node parameters equivalent to a simulation's options."""
    mode = method_spec(config.method).mode
    return {**default_parameters('fikm_node'), 'robot': prep.scenario.robot, 'mode': mode,
            'rate_hz': prep.scenario.rate_hz, 'feedforward': config.feedforward,
            'anticipate_s': config.anticipate_s, 'adaptive_gain': config.gain.adaptive_gain,
            'oscillation_suppression': config.gain.oscillation,
            'filters': config.gain.filters, 'gain_reading': config.gain.reading,
            'max_error_m': config.max_error or 0.0,
            'stall_cycles': config.stall_cycles or 0, 'loop': config.loop,
            'max_lead_s': config.max_lead_s,
            'acceleration_limits': list(config.acceleration or []),
            'iterations': config.iterations, 'settle_gain': config.settle_gain}


PHYSICS_METADATA = 'physics'  #: the metadata record of a run on the physics arm


def record_scenario(prep: Prepared, config: ControllerConfig, path: str | Path,
                    arm: ArmModel = IDEAL) -> int:
    """Simulate the scenario through Teleop and write it to path; return the cycles run.

    Each cycle takes the joint states the arm model last published (stamped when they were
    measured, ``arm.latency_s`` before they arrive), as the node takes sim_arm_node's.
    """
    sc, chain = prep.scenario, prep.chain
    if config.gain.peaks is not None:
        raise ConfigError("gain peaks other than the reading's own are not a fikm_node "
                          'parameter: such a run cannot be recorded and replayed')
    config = replace(config, rate_hz=sc.rate_hz, task=chain.task)
    teleop = Teleop(chain, TeleopConfig(controller=config, base_frame=chain.base_frame),
                    rulebases_for(chain, chain.task, config.method))
    rotation = Kinematics(chain).fk(prep.q0).rotation
    dt_ns = int(round(1e9 / sc.rate_hz))
    cycles = int(round((sc.duration + arm.settle_s(sc)) * sc.rate_hz)) + 1
    kind = 'physics' if arm.physics else f'lag tau {arm.tau_s:g} s'
    source = 'fikm sim' if arm.ideal else (f'fikm sim (arm: {kind}, '
                                           f'latency {arm.latency_s:g} s)')
    meta = run_metadata(chain.name, sim_parameters(prep, config), source, TOPICS, chain.task)
    model = arm.build(chain, prep.q0.astype(float), prep.urdf)
    late_ns = int(round(arm.latency_s * 1e9))
    contacts = Contacts()
    with Recorder(path, meta) as rec:
        for k in range(cycles):
            ns = START_NS + k * dt_ns
            q = model.measured(k * dt_ns * 1e-9)
            for role, msg in (
                    ('joint_states', convert.joint_state(chain.joint_names, q, None,
                                                         ns - late_ns)),
                    ('target_pose', convert.pose_stamped(
                        (sc.desired(k * (1.0 / sc.rate_hz)), rotation), chain.base_frame, ns))):
                rec.write(TOPICS[role], msg, ns)
                teleop.handle(event(role, msg, ns))
            out = teleop.cycle(ns * 1e-9)
            msgs = cycle_messages(out, OutputContext(chain.joint_names, chain.base_frame, ns,
                                                     convert.ROS))
            msgs['status'] = convert.status(out, '/fikm_node', chain.name, 0.0)
            for role, msg in msgs.items():
                rec.write(TOPICS[role], msg, ns)
            if out.command is not None:
                model.arm.command(k * dt_ns * 1e-9, chain.joint_names, list(out.command))
            if model.arm.physics is not None:
                contacts.add(model.arm.physics)
        if model.arm.physics is not None:
            rec.add_metadata(PHYSICS_METADATA, contacts.record())
    return cycles


class Contacts:
    """The physics arm's contacts and saturated servos over a run, as its metadata says."""

    def __init__(self) -> None:
        """Start with none."""
        self.scene = self.own = self.saturated = 0
        self.scene_depth = self.own_depth = 0.0

    def add(self, body: Any) -> None:
        """Count one cycle of body (:class:`~fikm_ros.sim.physics.PhysicsArm`)."""
        scene, scene_depth, own, own_depth = body.contacts()
        self.scene, self.own = max(self.scene, scene), max(self.own, own)
        self.scene_depth = max(self.scene_depth, scene_depth)
        self.own_depth = max(self.own_depth, own_depth)
        self.saturated += bool(body.saturated())

    def record(self) -> dict[str, str]:
        """Return the metadata record: the most contacts at once, the deepest penetrations."""
        return {'scene_contacts_max': str(self.scene),
                'scene_penetration_max_m': f'{self.scene_depth:.6g}',
                'self_contacts_max': str(self.own),
                'self_penetration_max_m': f'{self.own_depth:.6g}',
                'saturated_cycles': str(self.saturated)}

