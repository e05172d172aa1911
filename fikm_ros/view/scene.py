"""The 3D scene of fikm_view: the arm, its target, the tip's trail and a gizmo to drag.

ROS-free: it draws a :class:`~fikm_ros.kinematics.chain.Chain` at given joints on a viser
server. The arm is drawn with the URDF's visual meshes when every one of them resolved
(:mod:`fikm_ros.view.visuals`), and otherwise, as for a DH robot, with link shapes: an
orange cylinder from each joint to the next and a grey ball at each joint. Positions are in
the robot's base frame, which is the scene's world frame (z up).
"""
from collections import deque
from collections.abc import Callable

import numpy as np
import trimesh
import viser

from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, Pose
from fikm_ros.kinematics.frames import Frames
from fikm_ros.kinematics.transforms import Array, matrix_to_quat, quat_to_matrix
from fikm_ros.view.visuals import GREY, Visuals

LINK = (255, 140, 0)  #: link shapes: orange
JOINT = (90, 90, 100)
TARGET = (40, 200, 60)  #: the target: green
TRAIL = (30, 110, 230)  #: the tip's trail: blue


def camera(size: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Return where the view looks from and at, for an arm of reach size [m].

    From the front right and above (-y, +x), far enough that all of its reach shows.
    """
    return (0.65 * size, -1.45 * size, 0.85 * size), (0.0, 0.0, 0.3 * size)


def wxyz(rotation: Array) -> tuple[float, float, float, float]:
    """Return a rotation (3, 3) as viser's quaternion (w, x, y, z)."""
    x, y, z, w = matrix_to_quat(rotation)
    return (float(w), float(x), float(y), float(z))


def _along(direction: Array) -> tuple[float, float, float, float]:
    """Return the rotation taking z to direction (3,), as (w, x, y, z)."""
    d = direction / np.linalg.norm(direction)
    axis = np.cross([0.0, 0.0, 1.0], d)
    s, c = float(np.linalg.norm(axis)), float(d[2])
    if s < 1e-9:
        return (1.0, 0.0, 0.0, 0.0) if c > 0 else (0.0, 1.0, 0.0, 0.0)
    half = np.arctan2(s, c) / 2
    a = axis / s * np.sin(half)
    return (float(np.cos(half)), float(a[0]), float(a[1]), float(a[2]))


class RobotScene:
    """The arm and what goes with it on one viser server."""

    def __init__(self, server: viser.ViserServer, chain: Chain, visuals: Visuals | None,
                 trail_length: int = 250) -> None:
        """Add the arm at its home, the target marker, the trail and the gizmo."""
        self.server, self.chain = server, chain
        self.kinematics, self.frames = Kinematics(chain), Frames(chain)
        self.size = max(chain.reach_bound, 0.3)
        self.trail: deque[Array] = deque(maxlen=trail_length)
        server.scene.add_grid('/grid', width=2 * self.size, height=2 * self.size,
                              cell_size=self.size / 10)
        self.meshes = visuals is not None and bool(visuals.meshes) and not visuals.missing
        self._links: dict[str, viser.FrameHandle] = {}
        self._segments: list[viser.CylinderHandle] = []
        self._joints: list[viser.IcosphereHandle] = []
        if self.meshes and visuals is not None:
            for i, v in enumerate(visuals.meshes):
                if v.link not in self._links:
                    self._links[v.link] = server.scene.add_frame(f'/robot/{v.link}',
                                                                 show_axes=False)
                mesh = v.mesh.copy()
                visual = mesh.visual  # the URDF's colour, unless the mesh has its own
                if isinstance(visual, trimesh.visual.ColorVisuals) and (
                        v.color != GREY or visual.kind is None):
                    visual.face_colors = (*v.color, 255)
                server.scene.add_mesh_trimesh(f'/robot/{v.link}/visual{i}', mesh,
                                              wxyz=wxyz(v.origin[:3, :3]),
                                              position=tuple(v.origin[:3, 3]))
        else:
            _, points = self._points(chain.home)
            r = self.size / 45
            for k in range(len(points) - 1):
                length = float(np.linalg.norm(points[k + 1] - points[k]))
                self._segments.append(server.scene.add_cylinder(
                    f'/robot/link{k}', radius=r, height=max(length, 1e-4), color=LINK))
            for k in range(len(points) - 1):
                self._joints.append(server.scene.add_icosphere(
                    f'/robot/joint{k}', radius=1.5 * r, color=JOINT))
        self.target = server.scene.add_icosphere('/target', radius=self.size / 40,
                                                 color=TARGET, opacity=0.8, visible=False)
        self.gizmo = server.scene.add_transform_controls(
            '/gizmo', scale=self.size / 4, disable_rotations=chain.task != 'pose',
            depth_test=False)
        self._trail = server.scene.add_line_segments(
            '/trail', np.zeros((1, 2, 3)), TRAIL, thickness=3.0, thickness_units='screen')

    def _points(self, q: Array) -> tuple[Pose, list[Array]]:
        """Return the tip's pose and the base origin, each joint's origin and the tip at q."""
        tip, origins, _ = self.kinematics.frames(q)
        return tip, [np.zeros(3), *origins, tip.position]

    def update(self, q: Array) -> Pose:
        """Draw the arm at the joints q (n,); return the tip's pose."""
        tip, points = self._points(q)  # one chain pass for the tip and the link shapes
        with self.server.atomic():
            if self.meshes:
                for link, handle in self._links.items():
                    pose = self.frames.pose(link, q)
                    handle.position, handle.wxyz = tuple(pose.position), wxyz(pose.rotation)
            else:
                for k, seg in enumerate(self._segments):
                    a, b = points[k], points[k + 1]
                    if np.linalg.norm(b - a) > 1e-9:
                        seg.position, seg.wxyz = tuple((a + b) / 2), _along(b - a)
                for ball, point in zip(self._joints, points):  # the base and each joint
                    ball.position = tuple(point)
        self.trail.append(tip.position.copy())
        return tip

    def draw_trail(self) -> None:
        """Redraw the tip's recent path (a few times a second is enough)."""
        if len(self.trail) >= 2:
            pts = np.array(self.trail)
            self._trail = self.server.scene.add_line_segments(
                '/trail', np.stack([pts[:-1], pts[1:]], axis=1), TRAIL, thickness=3.0,
                thickness_units='screen')

    def show_target(self, position: Array) -> None:
        """Place the target marker."""
        self.target.position, self.target.visible = tuple(position), True

    def place_gizmo(self, pose: Pose) -> None:
        """Put the gizmo at pose (where the target is, while nobody drags it)."""
        self.gizmo.position, self.gizmo.wxyz = tuple(pose.position), wxyz(pose.rotation)

    def on_drag(self, callback: Callable[[Pose], None]) -> None:
        """Call callback with the gizmo's pose each time the operator moves it."""
        @self.gizmo.on_update
        def _(event: viser.TransformControlsEvent) -> None:
            w, x, y, z = event.target.wxyz
            callback(Pose(np.array(event.target.position, dtype=float),
                          quat_to_matrix(np.array([x, y, z, w]))))
