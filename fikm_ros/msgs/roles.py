"""The topic roles of fikm_node: one table for the node, the recorder, replay, play and sim.

Each role has its default name (relative, ``~/`` for the node's own), its message type as
recorded, its direction, and its conversion: for an input, of its message into the core's
event; for an output, of a cycle's outcome into its message. A new input is one
:class:`Role` here, plus its event and its handler in the core; a new output, one role and
its builder.
"""
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import Any

from fikm_ros.msgs import layouts
from fikm_ros.msgs.convert import (
    OutputContext,
    OutputValues,
    array_out,
    clutch_in,
    collision_objects_in,
    commands_values,
    device_pose_in,
    device_pose_in_values,
    device_twist_in,
    ee_pose_values,
    joint_state_in,
    joint_state_in_values,
    joy_in,
    pose_in,
    pose_in_values,
    speed_scale_in,
    target_values,
    trajectory_out,
    twist_in,
)
from fikm_ros.msgs.layouts import JOINT_STATE, POSE_STAMPED
from fikm_ros.teleop.inputs import Event, PauseIn, ResetIn
from fikm_ros.teleop.output import CycleOutput

NODE = '/fikm_node'  #: the node's default fully qualified name


class Direction(StrEnum):
    """Which way a role's messages go, seen from fikm_node."""

    IN = 'in'  # a topic it subscribes to
    SERVICE = 'service'  # a service; recorded as a message of the role's type
    PARAMETER = 'parameter'  # a parameter set at run time; recorded as a message
    OUT = 'out'  # a topic it publishes


@dataclass(frozen=True)
class Role:
    """One topic (or service) role.

    Attributes:
        name: The role's name (the key of a bag's ``topics`` metadata).
        topic: Its default name before remapping; ``~/`` is the node's namespace, '' one
            set by a parameter (``commands_topic``).
        schema: The message type as recorded, ``pkg/msg/Type``.
        direction: IN, SERVICE or OUT.
        to_event: For inputs: the core's event of a message received at ns [ns].
        from_values: For inputs read by layout: the same event made from the message's
            kept layout's (shape, numbers) (:func:`fikm_ros.msgs.layouts.values`), without
            building the message; None for the others.
        from_output: For outputs: the message of a cycle's outcome (None: none this cycle);
            None for one the node builds itself (``status``).
        values_out: For the outputs of :data:`fikm_ros.msgs.layouts.VALUES`'s types: their
            values (shape, numbers), which ``from_output`` builds the message of, fikm_node
            packs as CDR and replay compares; None for the others.
        view: An output built only while something listens or the run is recorded.
        played: Whether ``fikm play`` republishes it by default (the operator's inputs).
        recorded: Whether a recording keeps it (replay needs every input, and the outputs
            it compares).
        latched: An input subscribed transient local and reliable: a late joiner gets the
            last message (the scene, as RViz's markers are published).

    """

    name: str
    topic: str
    schema: str
    direction: Direction
    to_event: Callable[[Any, int], Event] | None = None
    from_values: Callable[[tuple[Any, ...], tuple[Any, ...], int], Event] | None = None
    from_output: Callable[[CycleOutput, OutputContext], Any] | None = None
    values_out: OutputValues | None = None
    view: bool = False
    played: bool = False
    recorded: bool = True
    latched: bool = False

    def resolved(self, node: str = NODE) -> str:
        """Return the role's default fully qualified name for a node of that name."""
        if self.topic.startswith('~/'):
            return f'{node}/{self.topic[2:]}'
        if self.topic.startswith('/'):
            return self.topic
        return f'/{self.topic}' if self.topic else ''


def _by_values(role: Role, values_out: OutputValues) -> Role:
    """Return the output role whose message is built of values_out's values."""
    def from_output(out: CycleOutput, ctx: OutputContext) -> Any:
        return layouts.message(role.schema, values_out(out, ctx), ctx.kinds)
    return replace(role, from_output=from_output, values_out=values_out)


ROLES: dict[str, Role] = {role.name: role for role in (
    Role('target_pose', 'target_pose', 'geometry_msgs/msg/PoseStamped', Direction.IN, pose_in,
         pose_in_values, played=True),
    Role('target_twist', 'target_twist', 'geometry_msgs/msg/TwistStamped', Direction.IN,
         twist_in, played=True),
    Role('joy', 'joy', 'sensor_msgs/msg/Joy', Direction.IN, joy_in, played=True),
    Role('device_twist', 'spacenav/twist', 'geometry_msgs/msg/Twist', Direction.IN,
         device_twist_in, played=True),
    Role('device_pose', 'device_pose', 'geometry_msgs/msg/PoseStamped', Direction.IN,
         device_pose_in, device_pose_in_values, played=True),
    Role('clutch', 'clutch', 'std_msgs/msg/Bool', Direction.IN, clutch_in, played=True),
    Role('joint_states', 'joint_states', 'sensor_msgs/msg/JointState', Direction.IN,
         joint_state_in, joint_state_in_values),
    Role('collision_objects', 'collision_objects', 'visualization_msgs/msg/MarkerArray',
         Direction.IN, collision_objects_in, latched=True),
    Role('pause', '~/pause', 'std_msgs/msg/Bool', Direction.SERVICE,
         lambda msg, ns: PauseIn(ns * 1e-9, bool(msg.data))),
    Role('reset', '~/reset', 'std_msgs/msg/Empty', Direction.SERVICE,
         lambda _msg, ns: ResetIn(ns * 1e-9)),
    Role('speed_scale', '~/speed_scale', 'std_msgs/msg/Float64', Direction.PARAMETER,
         speed_scale_in),
    _by_values(Role('joint_commands', 'joint_commands', JOINT_STATE, Direction.OUT),
               commands_values),
    Role('commands_topic', '', 'std_msgs/msg/Float64MultiArray', Direction.OUT,
         from_output=array_out),
    _by_values(Role('ee_pose', '~/ee_pose', POSE_STAMPED, Direction.OUT, view=True),
               ee_pose_values),
    _by_values(Role('target', '~/target', POSE_STAMPED, Direction.OUT, view=True),
               target_values),
    Role('trajectory', '', 'trajectory_msgs/msg/JointTrajectory', Direction.OUT,
         from_output=trajectory_out, recorded=False),
    Role('status', '~/status', 'diagnostic_msgs/msg/DiagnosticStatus', Direction.OUT),
    Role('diagnostics', '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', Direction.OUT,
         recorded=False),
)}

#: The roles whose topic a parameter names (off while it is empty).
BY_PARAMETER = {'commands_topic': 'commands_topic', 'trajectory': 'trajectory_topic'}

#: The roles whose messages become the core's events (topics and services), in table order.
INPUT_ROLES = tuple(name for name, role in ROLES.items() if role.to_event is not None)
#: The input roles that are topics: fikm_node subscribes to each.
TOPIC_INPUTS = tuple(name for name in INPUT_ROLES if ROLES[name].direction == Direction.IN)
#: What ``fikm play`` republishes when no topics are named.
PLAYED = tuple(name for name, role in ROLES.items() if role.played)


#: The outputs built from a cycle's outcome, in table order.
CYCLE_OUTPUTS = tuple(name for name, role in ROLES.items() if role.from_output is not None)


def cycle_messages(out: CycleOutput, ctx: OutputContext, enabled: Iterable[str] = (),
                   views: bool = True, as_values: bool = False) -> dict[str, Any]:
    """Return one cycle's messages by role, as fikm_node publishes them and replay rebuilds them.

    Every role with a ``from_output``: those of :data:`BY_PARAMETER` only when ``enabled``,
    the views only with ``views``; none built from a non-finite value (the core never gives
    one). With ``as_values``, a role with ``values_out`` gives its values instead of its
    message: what :func:`fikm_ros.msgs.cdr.pack` writes and replay compares.
    """
    on = set(enabled)
    msgs: dict[str, Any] = {}
    for name in CYCLE_OUTPUTS:
        role = ROLES[name]
        if (role.view and not views) or (name in BY_PARAMETER and name not in on):
            continue
        build = role.values_out if as_values and role.values_out is not None else \
            role.from_output
        msg = build(out, ctx)  # type: ignore[misc]
        if msg is not None:
            msgs[name] = msg
    return msgs


def event(role: str, msg: Any, ns: int) -> Event:
    """Return the core's event of an input role's message received at ns [ns]."""
    to_event = ROLES[role].to_event
    if to_event is None:
        raise KeyError(f'{role} is not an input role')
    return to_event(msg, ns)


def layout_event(role: str, schema: str, data: bytes, ns: int) -> Event | None:
    """Return the core's event of an input role's CDR data received at ns [ns], by layout.

    Made from the message's kept layout's values (the role's ``from_values``), without
    building the message: the event ``event(role, layouts.read(schema, data), ns)`` gives.
    None when the role has no ``from_values``, schema is not its type or the data has no
    kept layout: read the message then (which keeps its layout for the next).
    """
    r = ROLES[role]
    if r.from_values is None or schema != r.schema:
        return None
    kept = layouts.values(schema, data)
    return None if kept is None else r.from_values(*kept, ns)


def default_topics(node: str = NODE) -> dict[str, str]:
    """Return every role's default resolved name, as a bag's ``topics`` metadata has them."""
    return {name: role.resolved(node) for name, role in ROLES.items() if role.topic}
