"""The scene: boxes, spheres and cylinders around the arm, as ``visualization_msgs/Marker``.

An object is what RViz and Foxglove draw for the same marker: CUBE (``scale`` the sides),
SPHERE (``scale`` x = y = z, the diameter) or CYLINDER (``scale`` x = y the diameter, z the
height, along the marker's z), at its ``pose`` in ``frame_id`` (empty: the base), keyed by
(``ns``, ``id``). ADD and MODIFY (the same action) put an object, DELETE takes one away,
DELETEALL empties the scene. A marker whose frame moves with the arm is placed where that
frame is when it arrives, and stays there: the scene is the world, not a tool.

A marker that cannot be used (an unknown frame, a NaN, a size <= 0, another type) is refused
with a reason; the rest are still taken. The scene file (``collision_scene_file``) holds the
same objects in YAML: ``objects: [{ns, id, type, frame_id, position, orientation, scale}]``.
"""
from collections.abc import Callable
import math
from pathlib import Path
from typing import Any, NamedTuple

import coal
import numpy as np
import yaml

from fikm_ros.collision.shapes import primitive
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.transforms import Array
from fikm_ros.paths import load_yaml, yaml_problem

CUBE, SPHERE, CYLINDER = 1, 2, 3  #: visualization_msgs/Marker types
ADD, DELETE, DELETEALL = 0, 2, 3  #: and actions (MODIFY is ADD)
TYPES = {'CUBE': CUBE, 'SPHERE': SPHERE, 'CYLINDER': CYLINDER}
ACTIONS = {'ADD': ADD, 'MODIFY': ADD, 'DELETE': DELETE, 'DELETEALL': DELETEALL}


class SceneObject(NamedTuple):
    """One object of the scene, in the base frame."""

    name: str  # 'ns/id'
    kind: str  # box, sphere or cylinder
    size: tuple[float, ...]  # box: sides; sphere: (r,); cylinder: (r, height) [m]
    transform: Array  # (4, 4) in the base frame
    geometry: coal.CollisionGeometry
    points: Array  # (p, 3) in its frame
    radius: float  # every point within this of its origin [m]
    half: Array | None  # a box's half sides (3,), else None
    coal: coal.Transform3s  # transform, as coal takes it


def quaternion_matrix(x: float, y: float, z: float, w: float) -> Array:
    """Return the rotation (3, 3) of a unit quaternion."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _numbers(marker: dict[str, Any], key: str, count: int) -> list[float]:
    """Return marker[key] as count finite floats; raise ValueError naming the field."""
    value = marker.get(key)
    try:
        out = [float(v) for v in value]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ValueError(f'{key} must be {count} numbers, not {value!r}') from None
    if len(out) != count or not all(math.isfinite(v) for v in out):
        raise ValueError(f'{key} must be {count} finite numbers, not {value!r}')
    return out


def make_object(marker: dict[str, Any],
                frame_pose: Callable[[str], Array | None]) -> SceneObject:
    """Return the object of one ADD marker (plain dict); raise ValueError with the reason.

    frame_pose(name) gives a frame's pose (4, 4) in the base frame, None for an unknown one.
    """
    kind = TYPES.get(str(marker.get('type')).upper(), marker.get('type'))
    if kind not in (CUBE, SPHERE, CYLINDER):
        raise ValueError(f'type {marker.get("type")!r} is not supported (CUBE, SPHERE or '
                         'CYLINDER)')
    frame = str(marker.get('frame_id') or '')
    where = frame_pose(frame)
    if where is None:
        raise ValueError(f'frame_id {frame!r} is not a frame of the robot')
    px, py, pz = _numbers(marker, 'position', 3)
    qx, qy, qz, qw = _numbers(marker, 'orientation', 4)
    sx, sy, sz = _numbers(marker, 'scale', 3)
    if not min(sx, sy, sz) > 0:
        raise ValueError(f'scale {[sx, sy, sz]} must be > 0 in every axis')
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not norm > 0:
        raise ValueError('orientation is all zeros, not a rotation')
    local = np.eye(4)
    local[:3, :3] = quaternion_matrix(qx / norm, qy / norm, qz / norm, qw / norm)
    local[:3, 3] = px, py, pz
    transform = where @ local
    size: tuple[float, ...]
    if kind == CUBE:
        name, size = 'box', (sx, sy, sz)
    elif kind == SPHERE:
        if not sx == sy == sz:
            raise ValueError(f'a SPHERE needs scale x = y = z (an ellipsoid {[sx, sy, sz]} '
                             'is not supported)')
        name, size = 'sphere', (sx / 2,)
    else:
        if not sx == sy:
            raise ValueError(f'a CYLINDER needs scale x = y (an elliptic one {[sx, sy]} is '
                             'not supported)')
        name, size = 'cylinder', (sx / 2, sz)
    geometry, points = primitive(name, size)
    half = np.array([sx, sy, sz]) / 2 if kind == CUBE else None
    return SceneObject(key(marker), name, size, transform, geometry, points,
                       float(np.linalg.norm(points, axis=1).max()), half,
                       coal.Transform3s(transform[:3, :3], transform[:3, 3]))


def key(marker: dict[str, Any]) -> str:
    """Return the object's name: ``ns/id``."""
    return f'{marker.get("ns") or ""}/{marker.get("id", 0)}'


class Scene:
    """The objects the arm keeps clear of, changed by markers."""

    def __init__(self) -> None:
        """Start empty."""
        self.objects: dict[str, SceneObject] = {}
        #: Bumped at every change (the view redraws on it).
        self.version = 0

    def apply(self, markers: list[dict[str, Any]],
              frame_pose: Callable[[str], Array | None]) -> list[str]:
        """Take an array of markers (plain dicts) in order; return one reason per refusal."""
        refused = []
        for marker in markers:
            action = ACTIONS.get(str(marker.get('action')).upper(), marker.get('action', ADD))
            name = key(marker)
            if action == DELETEALL:
                self.objects.clear()
            elif action == DELETE:
                self.objects.pop(name, None)
            elif action == ADD:
                try:
                    self.objects[name] = make_object(marker, frame_pose)
                except ValueError as exc:
                    refused.append(f'marker {name}: {exc}')
                    continue
            else:
                refused.append(f'marker {name}: action {marker.get("action")!r} is not ADD, '
                               'MODIFY, DELETE or DELETEALL')
                continue
            self.version += 1
        return refused

    def bodies(self) -> list[SceneObject]:
        """Return the objects, by name."""
        return [self.objects[k] for k in sorted(self.objects)]


def load_scene_file(path: str | Path) -> list[dict[str, Any]]:
    """Return the markers (plain dicts) of a scene YAML file.

    Raises ConfigError naming the file when it cannot be read or has no ``objects`` list.
    """
    try:
        data = load_yaml(Path(path).read_text())
    except OSError as exc:
        raise ConfigError(f'collision_scene_file {path}: cannot read ({exc})') from None
    except yaml.YAMLError as exc:
        raise ConfigError(f'collision_scene_file {path}: not valid YAML '
                          f'({yaml_problem(exc)})') from None
    objects = data.get('objects') if isinstance(data, dict) else None
    if not isinstance(objects, list) or not all(isinstance(o, dict) for o in objects):
        raise ConfigError(f'collision_scene_file {path}: needs a list "objects:" of '
                          'markers {ns, id, type, frame_id, position, orientation, scale}')
    out = []
    for i, o in enumerate(objects):
        out.append({'ns': o.get('ns', 'scene'), 'id': o.get('id', i), 'action': ADD,
                    'type': o.get('type'), 'frame_id': o.get('frame_id', ''),
                    'position': o.get('position', [0, 0, 0]),
                    'orientation': o.get('orientation', [0, 0, 0, 1]),
                    'scale': o.get('scale')})
    return out
