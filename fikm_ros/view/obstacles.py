"""The scene's objects in fikm_view, and the nearest pair fikm_node's collision stage names.

The markers of ``collision_objects`` are read by the very :class:`Scene` fikm_node uses
(:mod:`fikm_ros.collision.scene`), so what the page shows is what the node keeps clear of:
boxes, spheres and cylinders in translucent grey. The object of the nearest pair turns red
while it is nearer than the detection distance, with a label giving the pair and the
distance (from ``~/status``: ``nearest_pair``, ``nearest_m``).
"""
from typing import Any

import numpy as np
import viser

from fikm_ros.collision.scene import Scene, SceneObject
from fikm_ros.kinematics.frames import Frames
from fikm_ros.kinematics.transforms import Array
from fikm_ros.view.scene import wxyz

OBJECT = (150, 150, 160)  #: scene objects: grey
NEAREST = (230, 40, 40)  #: the nearest pair's object: red


class Obstacles:
    """The scene's objects on a viser server."""

    def __init__(self, server: viser.ViserServer, frames: Frames) -> None:
        """Draw nothing until markers come."""
        self.server, self.frames = server, frames
        self.scene = Scene()
        self._handles: dict[str, Any] = {}
        self._nearest = ''
        self.label = server.scene.add_label('/nearest', '', visible=False)

    def apply(self, markers: list[dict[str, Any]], q: Array | None) -> list[str]:
        """Take markers (plain dicts) at the arm's joints q (None: home); return refusals."""
        q = self.frames.chain.home if q is None else q
        refused = self.scene.apply(markers, self.frames.lookup(q))
        self._redraw()
        return refused

    def _redraw(self) -> None:
        """Draw the objects there are, take away the ones that went."""
        for name in set(self._handles) - set(self.scene.objects):
            self._handles.pop(name).remove()
        for name, o in self.scene.objects.items():
            if name in self._handles:
                self._handles.pop(name).remove()
            self._handles[name] = self._add(o, NEAREST if name == self._nearest else OBJECT)

    def _add(self, o: SceneObject, color: tuple[int, int, int]) -> Any:
        """Add one object's shape."""
        path = f'/obstacles/{o.name.replace("/", "_")}'
        position, turn = o.transform[:3, 3], wxyz(o.transform[:3, :3])
        api = self.server.scene
        if o.kind == 'box':
            return api.add_box(path, color, np.array(o.size),
                               opacity=0.6, position=position, wxyz=turn)
        if o.kind == 'sphere':
            return api.add_icosphere(path, o.size[0], color, opacity=0.6, position=position,
                                     wxyz=turn)
        return api.add_cylinder(path, o.size[0], o.size[1], color, opacity=0.6,
                                position=position, wxyz=turn)

    def nearest(self, pair: str, distance: float, q: Array | None = None) -> None:
        """Mark the pair fikm_node names ('link - ns/id' or 'link - link'; '' none).

        distance [m]; q (n,): the arm's joints, where a pair of two links is labelled at the
        first one's frame.
        """
        name = pair.rsplit(' - ', 1)[-1] if pair else ''
        name = name if name in self.scene.objects else ''
        if name != self._nearest:
            self._nearest = name
            self._redraw()
        if pair:
            link = pair.split(' - ', 1)[0]
            if name:
                where = self.scene.objects[name].transform[:3, 3]
            elif link in self.frames:
                where = self.frames.pose(link, self.frames.chain.home if q is None else q).position
            else:
                where = np.zeros(3)
            self.label.text = f'{pair}: {distance * 100:.1f} cm'
            self.label.position, self.label.visible = tuple(where), True
        else:
            self.label.visible = False
