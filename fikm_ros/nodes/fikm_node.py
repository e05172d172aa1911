"""fikm_node: FIKM teleoperation IK at rate_hz over ROS 2, a thin shell over Teleop.

Subscribes target_pose, target_twist, joy and joint_states (taken by the cycle); publishes
joint_commands every cycle, and ~/ee_pose, ~/target and ~/status to their listeners; serves
~/pause and ~/reset. All decisions are the core's (:class:`fikm_ros.teleop.session.Teleop`);
this file only translates messages.
"""
import math
import sys
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.subscription import Subscription
from std_msgs.msg import Bool, Empty, Float64
from std_srvs.srv import SetBool, Trigger

from fikm_ros import native
from fikm_ros.collision.source import wanted as collision_wanted
from fikm_ros.errors import FikmError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.mapping import rulebases_for
from fikm_ros.msgs import convert, layouts
from fikm_ros.msgs.roles import (
    BY_PARAMETER,
    ROLES,
    TOPIC_INPUTS,
    Direction,
    event,
    layout_event,
)
from fikm_ros.nodes.description import RobotDescription
from fikm_ros.nodes.diagnostics import Diagnostics
from fikm_ros.nodes.events import PolledInputs, output_events
from fikm_ros.nodes.faults import FaultLog
from fikm_ros.nodes.outputs import CycleOutputs
from fikm_ros.nodes.parameters import RuntimeParameters, declare_parameters
from fikm_ros.nodes.realtime import log_fifo
from fikm_ros.nodes.recording import RunRecording
from fikm_ros.nodes.run import parameter_help, spin_node, wants_help
from fikm_ros.nodes.ticker import Ticker
from fikm_ros.record.bag import message_type
from fikm_ros.record.context import run_metadata
from fikm_ros.teleop.inputs import Event, PauseIn, ResetIn, SpeedScaleIn
from fikm_ros.teleop.params import (
    coerce,
    command_order,
    default_parameters,
    load_chain,
    teleop_config,
)
from fikm_ros.teleop.session import CycleOutput, Teleop

QOS_DEPTH = 10
INPUT_DEPTH = 1000  #: inputs may come in bursts (1 kHz joint states): queue 1 s of them
#: The scene (collision_objects): a late joiner gets the last array, as RViz's markers.
LATCHED = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     reliability=ReliabilityPolicy.RELIABLE)


def _taken_by_the_cycle(msg: Any) -> None:
    """The inputs' subscription callback, never called: the cycle takes them (PolledInputs)."""


class FikmNode(Node):
    """The teleoperation IK node."""

    def __init__(self) -> None:
        """Declare and validate the parameters, then start: now, or when the robot arrives.

        With ``robot`` and ``robot_description`` both empty, the URDF is taken from the
        ``robot_description_topic`` (as robot_state_publisher publishes it); until then the
        state is NO_ROBOT_DESCRIPTION and nothing is commanded.
        """
        super().__init__('fikm_node')
        defaults = default_parameters('fikm_node')
        self.params = coerce(declare_parameters(self, 'fikm_node', defaults), defaults)
        if not self.params['rate_hz'] > 0:
            raise FikmError(f'parameter rate_hz = {self.params["rate_hz"]} must be > 0')
        self._sim_time = bool(self.get_parameter('use_sim_time').value)
        RuntimeParameters(self, self._apply_parameter)
        self.rec = RunRecording(self.get_logger(), float(self.params['record_split_mb']),
                                float(self.params['record_split_s']))
        self.faults = FaultLog(self.get_logger())
        self._waiting_logged = ''
        self._last_rejection = 0.0
        self._quiet = output_events()
        self.pub_status = self.create_publisher(DiagnosticStatus, '~/status', QOS_DEPTH,
                                                event_callbacks=self._quiet)
        self.teleop: Teleop | None = None
        #: Held by the cycle and by every callback that hands the loop something (the cycle
        #: runs in the ticker's thread, the callbacks in the executor's).
        self.lock = threading.Lock()
        self.description = RobotDescription(self, self.params, self._start)
        if self.description.topic is None:
            self._start(load_chain(self.params))
        period = 1.0 / self.params['rate_hz']
        self.ticker: Ticker | None = None
        if self._sim_time:  # the cycle follows /clock: an rclpy timer
            self.timer = self.create_timer(period, self._on_timer)
        else:  # the system clock: the ticker's thread (fikm_ros.nodes.ticker)
            self.ticker = Ticker(period, self._on_timer, self.faults.report)
            self.ticker.start()
            log_fifo(self.get_logger(), 'the cycle', int(self.params['thread_priority']))

    def _start(self, chain: Chain) -> None:
        """Build the loop for chain and connect everything that depends on it."""
        self.chain = chain
        self.config = teleop_config(self.params, self.chain)
        self._order = command_order(self.params['command_joint_names'], self.chain)
        method = self.config.controller.method
        started = time.perf_counter()
        rulebases = rulebases_for(self.chain, self.chain.task, method, self.params['rules_path'])
        if rulebases is not None:
            self.get_logger().info(f'rule bases ready in {time.perf_counter() - started:.2f} s')
        started = time.perf_counter()
        offered = self.description.offered  # the topic's URDF, when it came from there
        guard = None
        params = {**self.params, 'robot_description': offered} if offered else self.params
        if collision_wanted(params):  # coal and trimesh only then (0.5 s to import)
            from fikm_ros.collision.load import collision_guard
            guard = collision_guard(params, self.chain)
        if guard is not None:
            self.get_logger().info(
                f'collisions: {len(guard.shapes)} shapes, {len(guard.pairs)} self pairs, '
                f'{len(guard.scene.objects)} scene objects, mode {guard.config.mode}, ready in '
                f'{time.perf_counter() - started:.2f} s')
        teleop = Teleop(self.chain, self.config, rulebases, guard)
        teleop.controller.warm_up()
        self.outputs = CycleOutputs(self, self.params, self._quiet, self.pub_status)
        quiet = self._quiet
        self._dt_ns = int(round(1e9 / self.config.controller.rate_hz))
        self._input_ns: dict[str, int] = {}  # the receive time of each input role's last
        self.diagnostics = Diagnostics(self.chain.name)
        period = float(self.params['diagnostics_period_s'])
        if not 0 <= period < math.inf:
            raise FikmError(f'parameter diagnostics_period_s = {period} must be >= 0')
        if period > 0:
            self.pub_diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics',
                                                         QOS_DEPTH, event_callbacks=quiet)
            self.create_timer(period, self._on_diagnostics)
        # The inputs are taken at the start of each cycle, not by the executor (PolledInputs).
        self.inputs = PolledInputs()
        self._input_role: dict[Subscription, str] = {}
        self._input_schema: dict[Subscription, str] = {}
        for role in TOPIC_INPUTS:  # the registry's (fikm_ros.msgs.roles)
            spec = ROLES[role]
            qos = LATCHED if spec.latched else INPUT_DEPTH
            sub = self.create_subscription(message_type(spec.schema), spec.topic,
                                           _taken_by_the_cycle, qos,
                                           callback_group=self.inputs,
                                           event_callbacks=self.inputs.events(), raw=True)
            self.inputs.subscriptions.append(sub)
            self._input_role[sub] = role
            self._input_schema[sub] = spec.schema
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/reset', self._on_reset)
        if self.params['record_path']:
            self.rec.start(self.params['record_path'], run_metadata(
                self.chain.name, self.params, self.get_fully_qualified_name(), self._topics(),
                self.chain.task), self._topics())
        self.get_logger().info(
            f'{self.chain.name}: {self.chain.n} joints {self.chain.joint_names}, task '
            f'{self.chain.task}, mode {self.params["mode"]}, {self.config.controller.rate_hz:g} '
            f"Hz, base frame {self.chain.base_frame!r}, the cycle's Python "
            f'{"compiled" if native.active() else "interpreted (fikm native build compiles it)"}')
        self.teleop = teleop  # the cycle runs from the next timer on, with all of the above

    @property
    def loop(self) -> Teleop:
        """The teleoperation loop (there is one once the robot is known)."""
        if self.teleop is None:
            raise FikmError('fikm_node has no robot yet')
        return self.teleop

    def _topics(self) -> dict[str, str]:
        """Return the resolved name of each topic role of the run."""
        names = {role: self._resolve(role) for role, spec in ROLES.items() if spec.topic}
        for role, parameter in BY_PARAMETER.items():
            if self.params[parameter]:
                names[role] = self._resolve(role)
        return names

    def _resolve(self, role: str) -> str:
        """Return the resolved name of a role's topic (or service, for pause and reset)."""
        spec = ROLES[role]
        name = self.params[BY_PARAMETER[role]] if role in BY_PARAMETER else spec.topic
        if spec.direction in (Direction.SERVICE, Direction.PARAMETER):
            return self.resolve_service_name(name)
        return self.resolve_topic_name(name)

    # -- inputs ----------------------------------------------------------------------------

    def _now_ns(self) -> int:
        """Return the node clock's time in integer nanoseconds.

        Without simulated time the node's clock is the system clock, read here directly:
        rclpy's ``now()`` costs about as much as the control step.
        """
        return int(self.get_clock().now().nanoseconds) if self._sim_time else time.time_ns()

    def _handle(self, event: Event) -> None:
        """Hand an event to the loop; log a rejection (at most once a second)."""
        why = self.loop.handle(event)
        if why is not None and time.monotonic() - self._last_rejection > 1.0:
            self._last_rejection = time.monotonic()
            self.get_logger().warning(f'rejected: {why}')

    def _take_inputs(self) -> None:
        """Hand the loop every input that arrived since the last cycle, in arrival order.

        Each is stamped with its receive time (the middleware's, on the system clock; the
        node clock's now under simulated time), as it would have been in its own callback.
        """
        for received, sub, data in self.inputs.take():
            ns = self._now_ns() if self._sim_time or received <= 0 else received
            role, schema = self._input_role[sub], self._input_schema[sub]
            self._input_ns[role] = ns
            self.rec.record_cdr(role, schema, data, ns)
            taken = layout_event(role, schema, data, ns)  # a stream's layout, kept
            if taken is None:
                try:  # the CDR as it arrived, read into plain objects (rclpy: ~0.1 ms each)
                    msg = layouts.read(schema, data)
                    if msg is None:  # a type plain does not know: rclpy's own
                        msg = deserialize_message(data, message_type(schema))
                except ValueError as exc:  # not from a conforming middleware
                    self.get_logger().error(f'{role}: unreadable message dropped: {exc}')
                    continue
                taken = event(role, msg, ns)
            self._handle(taken)

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> Any:
        with self.lock:
            ns = self._now_ns()
            self.rec.record('pause', Bool(data=bool(request.data)), ns)
            self.loop.handle(PauseIn(ns * 1e-9, bool(request.data)))
        response.success = True
        response.message = 'paused: holding' if request.data else 'resumed'
        self.get_logger().info(response.message)
        return response

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        with self.lock:
            ns = self._now_ns()
            self.rec.record('reset', Empty(), ns)
            self.loop.handle(ResetIn(ns * 1e-9))
        response.success = True
        response.message = 'target set to the current pose; filters and gain history cleared'
        self.get_logger().info(response.message)
        return response

    def _apply_parameter(self, name: str, value: Any) -> None:
        """Apply a validated run-time change (speed_scale) to the loop; record it for replay."""
        if name == 'speed_scale' and self.teleop is not None:
            with self.lock:
                ns = self._now_ns()
                self.rec.record('speed_scale', Float64(data=float(value)), ns)
                self.loop.handle(SpeedScaleIn(ns * 1e-9, float(value)))
            self.get_logger().info(f'speed_scale {value:g}')

    # -- the cycle -------------------------------------------------------------------------

    def _on_timer(self) -> None:
        with self.lock:
            self._cycle()

    def _cycle(self) -> None:
        """Run one cycle: take the inputs, step the loop, publish (or say why not)."""
        if self.teleop is None:  # waiting for the robot
            ns = self._now_ns()
            out = self.description.waiting(ns)
            self.pub_status.publish(convert.status(out, self.get_fully_qualified_name(), '',
                                                   0.0, {'recording': self.rec.recording}))
            if self._waiting_logged != out.state:
                self._waiting_logged = out.state
                self.get_logger().warning(f'{out.state}: {out.detail}')
            return
        ns = self._now_ns()
        started = time.perf_counter()
        try:
            self._take_inputs()
            out = self.loop.cycle(ns * 1e-9)
            cycle_us = (time.perf_counter() - started) * 1e6
            self._publish(out, ns, cycle_us)
        except Exception as exc:  # noqa: BLE001 - the node must outlive any fault in a cycle
            out = self.loop.fault(ns * 1e-9, f'{type(exc).__name__}: {exc}; holding: nothing '
                                  'commanded until a cycle works again')
            cycle_us = (time.perf_counter() - started) * 1e6
            self.faults.report(exc)
            try:  # say so; if saying so fails too, the log above has it
                self._publish(out, ns, cycle_us)
            except Exception as again:  # noqa: BLE001
                self.faults.report(again)
        # The whole cycle for /diagnostics: inputs, step and publishing.
        self.diagnostics.cycle(out, ns, (time.perf_counter() - started) * 1e6)

    def _on_diagnostics(self) -> None:
        with self.lock:
            ticker = self.ticker
            missed = None if ticker is None else ticker.take_period()
            array = self.diagnostics.array(self._now_ns(), self._input_ns, missed)
        self.pub_diagnostics.publish(array)

    def _publish(self, out: CycleOutput, ns: int, cycle_us: float) -> None:
        """Publish one cycle's outputs (:class:`fikm_ros.nodes.outputs.CycleOutputs`)."""
        self.outputs.publish(out, ns, cycle_us, self.chain, self._order, self._dt_ns, self.rec)

    def close(self) -> None:
        """Stop the cycle, then finish the recording (safe to call twice)."""
        if self.ticker is not None:
            self.ticker.stop()
        with self.lock:
            self.rec.close(get_logger(self.get_name()))  # rosout is gone after a shutdown


def main(argv: list[str] | None = None) -> int:
    """Run fikm_node."""
    argv = sys.argv if argv is None else argv
    if wants_help(argv):
        print(parameter_help('fikm_node', 'FIKM teleoperation IK (Xu and Nechyba): target_pose, '
                             'target_twist or joy plus joint_states in, joint_commands out.',
                             default_parameters('fikm_node')))
        return 0
    return spin_node('fikm_node', FikmNode, argv)


if __name__ == '__main__':
    sys.exit(main())
