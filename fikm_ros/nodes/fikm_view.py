"""fikm_view: the arm live in the browser (viser), and teleoperation by dragging a gizmo.

It draws the arm from ``joint_states``, fikm_node's ``~/target`` and the tip's trail, shows
``~/status`` (the state, why, live plots of the error and the gain), and publishes
``target_pose`` while the operator drags the gizmo at the tip, as RViz users do with an
interactive marker. Its buttons call fikm_node's ``~/pause`` and ``~/reset``.
"""
import math
from pathlib import Path
import sys
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
import viser
from visualization_msgs.msg import MarkerArray

from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Pose
from fikm_ros.kinematics.transforms import quat_to_matrix
from fikm_ros.msgs import convert
from fikm_ros.nodes.description import LATCHED, RobotDescription
from fikm_ros.nodes.parameters import declare_parameters
from fikm_ros.nodes.run import parameter_help, spin_node, wants_help
from fikm_ros.teleop.params import coerce, default_parameters, load_chain
from fikm_ros.view.obstacles import Obstacles
from fikm_ros.view.panel import Panel
from fikm_ros.view.scene import RobotScene, camera
from fikm_ros.view.visuals import Visuals, load_visuals


def urdf_source(params: dict[str, Any], offered: str | None) -> tuple[str, Path | None] | None:
    """Return the URDF text the robot came from and its directory (None: a DH robot)."""
    if params['robot_description']:
        return str(params['robot_description']), None
    robot = str(params['robot'])
    if robot.endswith('.urdf'):
        path = Path(robot)
        return path.read_text(), path.parent
    return (offered, None) if offered and not robot else None


class FikmView(Node):
    """The viser server and the ROS side of it."""

    def __init__(self) -> None:
        """Declare the parameters, serve the page, and draw the robot once it is known."""
        super().__init__('fikm_view')
        defaults = default_parameters('fikm_view')
        self.params = coerce(declare_parameters(self, 'fikm_view', defaults), defaults)
        p = self.params
        if not 0 < int(p['port']) < 65536:
            raise ConfigError(f'parameter port = {p["port"]} must be in 1..65535')
        if not p['view_rate_hz'] > 0:
            raise ConfigError(f'parameter view_rate_hz = {p["view_rate_hz"]} must be > 0')
        self.server = viser.ViserServer(host=str(p['host']), port=int(p['port']), verbose=False)
        self.server.gui.configure_theme(control_width='medium')
        self.url = f'http://{p["host"]}:{self.server.get_port()}/'
        self.scene: RobotScene | None = None
        self._lock = threading.Lock()
        self._q: dict[str, float] = {}
        self._dragging = False
        node = str(p['fikm_node']).rstrip('/')
        self.pub_target = self.create_publisher(PoseStamped, 'target_pose', 10)
        self.pause = self.create_client(SetBool, f'{node}/pause')
        self.reset = self.create_client(Trigger, f'{node}/reset')
        self.panel = Panel(self.server, self._call_pause, self._call_reset)
        self.create_subscription(JointState, 'joint_states', self._on_joints, 10)
        self.create_subscription(PoseStamped, f'{node}/target', self._on_target, 10)
        self.create_subscription(DiagnosticStatus, f'{node}/status', self._on_status, 10)
        self.obstacles: Obstacles | None = None
        self._markers: list[Any] = []  # the scene's markers, kept until the robot is known
        self.create_subscription(MarkerArray, 'collision_objects', self._on_markers, LATCHED)
        self.description = RobotDescription(self, p, self._start)
        if self.description.topic is None:
            self._start(load_chain(p))
        self.create_timer(1.0 / float(p['view_rate_hz']), self._on_timer)
        self.create_timer(0.25, self._on_slow_timer)
        self.get_logger().info(f'serving the view at {self.url}')

    def _start(self, chain: Chain) -> None:
        """Draw the robot: the URDF's meshes where they all resolve, link shapes otherwise."""
        visuals: Visuals | None = None
        source = urdf_source(self.params, self.description.offered)
        if source is not None:
            links = set(chain.frames) | {chain.base_frame, chain.tip_frame}
            visuals = load_visuals(source[0], links, source[1])
            for missing in visuals.missing:
                self.get_logger().warning(f'mesh not drawn: {missing}')
        self.chain = chain
        scene = RobotScene(self.server, chain, visuals, int(self.params['trail_length']))
        scene.on_drag(self._on_drag)
        scene.gizmo.on_drag_start(lambda _: self._set_dragging(True))
        scene.gizmo.on_drag_end(lambda _: self._set_dragging(False))
        scene.place_gizmo(scene.update(chain.home))
        self._set_camera(scene)
        self.obstacles = Obstacles(self.server, scene.frames)
        self._take_markers()
        how = 'meshes' if scene.meshes else 'link shapes'
        self.get_logger().info(f'{chain.name}: {chain.n} joints, drawn with {how}')
        self.scene = scene

    def _set_camera(self, scene: RobotScene) -> None:
        """Look at the arm from the side, far enough to see all of its reach."""
        position, look_at = camera(scene.size)
        self.server.initial_camera.position = position
        self.server.initial_camera.look_at = look_at

    def _set_dragging(self, on: bool) -> None:
        self._dragging = on

    # -- ROS in ----------------------------------------------------------------------------

    def _on_joints(self, msg: JointState) -> None:
        with self._lock:
            for name, value in zip(msg.name, msg.position):
                if math.isfinite(value):
                    self._q[name] = float(value)

    def _on_target(self, msg: PoseStamped) -> None:
        if self.scene is None:
            return
        p, o = msg.pose.position, msg.pose.orientation
        position = np.array([p.x, p.y, p.z])
        if not np.all(np.isfinite(position)):
            return
        self.scene.show_target(position)
        if not self._dragging:
            rotation = quat_to_matrix(np.array([o.x, o.y, o.z, o.w]))
            self.scene.place_gizmo(Pose(position, rotation))

    def _on_markers(self, msg: MarkerArray) -> None:
        self._markers.extend(convert.collision_objects_in(msg, 0).markers)
        self._take_markers()

    def _take_markers(self) -> None:
        """Draw the markers received (once the robot is known), at the newest joints."""
        if self.obstacles is None or not self._markers:
            return
        with self._lock:
            q = np.array([self._q[n] for n in self.chain.joint_names]) if all(
                n in self._q for n in self.chain.joint_names) else None
        markers, self._markers = self._markers, []
        for why in self.obstacles.apply(markers, q):
            self.get_logger().warning(f'collision_objects: {why}')

    def _on_status(self, msg: DiagnosticStatus) -> None:
        values = convert.status_values(msg)
        if self.obstacles is not None:
            try:
                nearest = float(values.get('nearest_m') or 'nan')
            except ValueError:
                nearest = math.nan
            with self._lock:
                q = np.array([self._q[n] for n in self.chain.joint_names]) if all(
                    n in self._q for n in self.chain.joint_names) else None
            self.obstacles.nearest(values.get('nearest_pair', '') if math.isfinite(nearest)
                                   else '', nearest, q)

        def number(key: str) -> float:
            try:
                return float(values.get(key, 'nan'))
            except ValueError:
                return math.nan
        self.panel.status(time.monotonic(), msg.message, int(msg.level[0]) if msg.level else 2,
                          values.get('detail', ''), number('error_m'), number('gain'))

    # -- the operator ----------------------------------------------------------------------

    def _on_drag(self, pose: Pose) -> None:
        """Publish the dragged gizmo as target_pose (in the base frame)."""
        self._dragging = True
        ns = self.get_clock().now().nanoseconds
        self.pub_target.publish(convert.pose_stamped((pose.position, pose.rotation),
                                                     self.chain.base_frame, ns))

    def _call_pause(self, paused: bool) -> None:
        self._call(self.pause, SetBool.Request(data=paused), '~/pause')

    def _call_reset(self) -> None:
        self._call(self.reset, Trigger.Request(), '~/reset')

    def _call(self, client: Any, request: Any, what: str) -> None:
        """Call a fikm_node service; show its answer (or that it is not there) in the panel."""
        if not client.service_is_ready():
            self.panel.said(f'{what}: fikm_node does not answer ({client.srv_name})')
            return
        future = client.call_async(request)
        future.add_done_callback(lambda f: self.panel.said(
            f'{what}: {f.result().message}' if f.result() else f'{what}: failed'))

    # -- drawing ---------------------------------------------------------------------------

    def _on_timer(self) -> None:
        """Redraw the arm at the newest joint states (at most view_rate_hz)."""
        if self.scene is None:
            return
        with self._lock:
            if not all(n in self._q for n in self.chain.joint_names):
                return
            q = np.array([self._q[n] for n in self.chain.joint_names])
        self.scene.update(q)

    def _on_slow_timer(self) -> None:
        """Redraw the trail and the panel."""
        if self.scene is not None:
            self.scene.draw_trail()
        self.panel.draw()

    def close(self) -> None:
        """Stop the web server."""
        self.server.stop()


def main(argv: list[str] | None = None) -> int:
    """Run fikm_view."""
    argv = sys.argv if argv is None else argv
    if wants_help(argv):
        print(parameter_help('fikm_view', 'The arm live in the browser (viser): joint_states, '
                             "fikm_node's ~/target and ~/status in; drag the gizmo to publish "
                             'target_pose.', default_parameters('fikm_view')))
        return 0
    return spin_node('fikm_view', FikmView, argv)


if __name__ == '__main__':
    sys.exit(main())
