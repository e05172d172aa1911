"""The collision stage of the controller: a step in, the step that keeps clear out.

:class:`Guard` holds the arm's shapes, the pairs the matrix keeps, the scene and the law's
options; :meth:`Guard.limit` is called by :meth:`fikm_ros.controller.Controller.step` on the
loop's step, before the command is sent (:mod:`fikm_ros.collision.damper` for the laws).
"""
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any

from lxml import etree
import numpy as np

from fikm_ros.collision import broad, damper, matrix
from fikm_ros.collision.distances import Hits, Measure
from fikm_ros.collision.report import FREE, Report
from fikm_ros.collision.scene import Scene, SceneObject
from fikm_ros.collision.shapes import Shape, load_shapes
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.frames import Frames
from fikm_ros.kinematics.transforms import Array

APPROACH, SCALE = 'approach', 'scale'
MODES = (APPROACH, SCALE)


@dataclass(frozen=True)
class CollisionConfig:
    """Options of the collision stage (the node's ``collision_*`` parameters).

    Attributes:
        mode: ``approach`` (ours: only motion toward an obstacle is limited) or ``scale``
            (MoveIt Servo's: the whole motion is slowed near one).
        detection_distance: Pairs nearer than this are checked [m].
        scene_min_distance: The arm keeps this far from scene objects [m].
        self_min_distance: And its links this far from each other [m].
        gain: k of the velocity damper [1/s].
        deceleration: a of the braking bound [m/s²].

    """

    mode: str = APPROACH
    detection_distance: float = 0.1
    scene_min_distance: float = 0.02
    self_min_distance: float = 0.01
    gain: float = 10.0
    deceleration: float = 2.0

    def validate(self) -> None:
        """Raise ConfigError naming the first bad value."""
        if self.mode not in MODES:
            raise ConfigError(f'collision_mode {self.mode!r}: use one of {", ".join(MODES)}')
        for name in ('scene_min_distance', 'self_min_distance', 'gain', 'deceleration'):
            if not 0 < getattr(self, name) < math.inf:
                raise ConfigError(f'collision_{name.removeprefix("collision_")} = '
                                  f'{getattr(self, name)!r} must be > 0')
        if not max(self.scene_min_distance, self.self_min_distance) \
                < self.detection_distance < math.inf:
            raise ConfigError(f'collision_detection_distance = {self.detection_distance!r} '
                              'must be larger than scene_min_distance and self_min_distance')


class Guard:
    """The shapes, the checked pairs, the scene and the law."""

    def __init__(self, chain: Chain, shapes: list[Shape], pairs: list[tuple[int, int]],
                 config: CollisionConfig) -> None:
        """Check the pairs (shape indices) of shapes and the scene, by config."""
        config.validate()
        self.chain, self.shapes, self.config = chain, shapes, config
        self.pairs = pairs
        self.measure = Measure(shapes, pairs)
        self.scene = Scene()
        self.frames = Frames(chain)
        self._arrays = Kinematics(chain).arrays
        self._prismatic = self._arrays[4]
        self._scene_cache: tuple[Any, ...] = (-1,)
        #: The broad phase's numbers: within, least self, least scene, margin, gain,
        #: deceleration and dt (set each call).
        self._limits = np.array([config.detection_distance, config.self_min_distance,
                                 config.scene_min_distance, damper.MARGIN, config.gain,
                                 config.deceleration, 0.02])
        #: The pairs measured in the last cycle (for the view).
        self.last: Hits | None = None

    def warm_up(self) -> None:
        """Run the stage once on a box at the tip and forget it: its kernels are loaded.

        Their first call loads them from numba's cache (about 0.1 s each); a node does it at
        start, not in the first cycle near an obstacle.
        """
        q, objects = self.chain.home, dict(self.scene.objects)
        tip = self.frames.pose(self.chain.tip_frame, q).position
        self.scene.apply([{'ns': '_warm_up', 'id': 0, 'type': 1, 'action': 0, 'frame_id': '',
                           'position': tuple(tip), 'orientation': (0, 0, 0, 1),
                           'scale': (0.05, 0.05, 0.05)}], self.frames.lookup(q))
        jac = Kinematics(self.chain).jacobian(q, 'pose')[1]
        self.limit(q, np.full(self.chain.n, 1e-3), jac, self.chain.velocity, 0.02)
        self.scene.objects = objects
        self.scene.version += 1
        self.last = None

    def name(self, index: int) -> str:
        """Return the name of a shape (its link) or of a scene object (index past shapes)."""
        if index < len(self.shapes):
            return self.shapes[index].link
        return self._scene_arrays()[0][index - len(self.shapes)].name

    def apply_markers(self, markers: list[dict[str, Any]], q: Array) -> list[str]:
        """Take markers (plain dicts) into the scene at the arm's joints q; return refusals."""
        return self.scene.apply(markers, self.frames.lookup(q))

    def _scene_arrays(self) -> tuple[list[SceneObject], Array, Array, Array]:
        """Return the scene's objects and their arrays for the broad phase.

        Their transforms (o, 4, 4), half sides (o, 3; -1: not a box) and radii (o,),
        rebuilt when the scene changes.
        """
        if self._scene_cache[0] != self.scene.version:
            bodies = self.scene.bodies()
            o = len(bodies)
            self._scene_cache = (self.scene.version, bodies,
                                 np.array([b.transform for b in bodies]).reshape(o, 4, 4),
                                 np.array([b.half if b.half is not None else [-1.0] * 3
                                           for b in bodies]).reshape(o, 3),
                                 np.array([b.radius for b in bodies]).reshape(o))
        return self._scene_cache[1:]

    def _candidates(self, q: Array, step: Array,
                    dt: float) -> tuple[Hits | None, Array, Array, Array]:
        """Return the pairs measured exactly at q for step, origins, axes and minima (P,).

        The broad phase (:func:`fikm_ros.collision.broad.candidates`) keeps the pairs a step
        could bring within their bound, or (``scale``) those inside their threshold, and the
        pair of least bound (the status names it).
        """
        cfg, m = self.config, self.measure
        bodies, scene_t, scene_half, scene_radius = self._scene_arrays()
        self._limits[6] = dt
        rot, trans, origins, axes, a, b, least = broad.stage(
            q, *self._arrays, m._k, m._offset, m._center, m._radius, m.self_pairs, scene_t,
            scene_half, scene_radius, step, self._limits, cfg.mode == SCALE, m._points,
            m._starts)
        if not len(a):
            return None, origins, axes, least
        return m.measure(rot, trans, a, b, bodies), origins, axes, least

    def limit(self, q: Array, step: Array, jac: Array, vmax: Array,
              dt: float) -> tuple[Array, Report]:
        """Return the step (n,) from q (n,) that keeps clear, and the report.

        jac (m, n): the task's Jacobian at q (the metric of the correction); vmax (n,) [/s]:
        the joints' velocity limits, which the result still keeps.
        """
        cfg = self.config
        step = np.ascontiguousarray(step, dtype=float)
        hits, origins, axes, least = self._candidates(q, step, dt)
        self.last = hits
        if hits is None:
            return step, FREE
        dist = hits.distance
        if cfg.mode == SCALE:
            nearest = int(np.argmin(dist - least))
            if dist[nearest] >= cfg.detection_distance:
                return step, FREE
            s = damper.scale_factor(dist, least)
            return step * s, Report(float(dist[nearest]), self._pair(hits, nearest), s < 1.0,
                                    s < 0.05, s == 0.0)
        out, nearest, limited, blocked, stopping = damper.law(
            step, hits.a, hits.b, dist, least, hits.point_a, hits.point_b, hits.normal,
            self.measure._k, origins, axes, self._prismatic, np.ascontiguousarray(jac), vmax,
            dt, cfg.gain, cfg.deceleration)
        if dist[nearest] >= cfg.detection_distance:
            return step, FREE
        return out, Report(float(dist[nearest]), self._pair(hits, nearest), limited, blocked,
                           stopping)

    def keep_clear(self, cs: Any, before: Array, command: Array, velocity: Array, jac: Array,
                   vmax: Array, dt: float) -> tuple[Array, Array, Report]:
        """Return the command sent (n,) and its velocity, kept clear from the last one (n,).

        The stage limits the loop's step; the command sent follows the loop's joints under
        the acceleration limits (:mod:`fikm_ros.smoother`), and where it lags it takes
        another path, or brakes along one: so that path is limited too. cs: the
        controller's :class:`fikm_ros.loop.CommandState`, updated when limited.
        """
        moved, report = self.limit(before, command - before, jac, vmax, dt)
        if report.limited:
            command = before + moved
            velocity = moved / dt
            cs.command, cs.velocity = command.copy(), velocity.copy()
            cs.virtual = command.copy() if cs.virtual is None else cs.virtual
        return command, velocity, report

    def _pair(self, hits: Hits, i: int) -> str:
        """Return the name of measured pair i: 'link - link' or 'link - ns/id'."""
        return f'{self.name(int(hits.a[i]))} - {self.name(int(hits.b[i]))}'


def adjacent_links(root: etree._Element, with_shapes: set[str]) -> set[matrix.Pair]:
    """Return the link pairs a joint joins, through links without shapes (as MoveIt does)."""
    edges: dict[str, set[str]] = {}
    for j in root.iter('joint'):
        p, c = j.find('parent'), j.find('child')
        if p is None or c is None:
            continue
        a, b = p.get('link', ''), c.get('link', '')
        edges.setdefault(a, set()).add(b)
        edges.setdefault(b, set()).add(a)
    out = set()
    for start in with_shapes:
        seen, todo = {start}, [start]
        while todo:
            for nxt in edges.get(todo.pop(), ()):
                if nxt in seen:
                    continue
                seen.add(nxt)
                if nxt in with_shapes:
                    out.add(matrix._pair(start, nxt))
                else:
                    todo.append(nxt)
    return out


def build_guard(chain: Chain, urdf_text: str, config: CollisionConfig,
                base_dir: Path | None = None, allow: list[matrix.Pair] = (),  # type: ignore
                where: str = 'robot_description',
                progress: bool = False) -> tuple[Guard | None, dict[matrix.Pair, str]]:
    """Return the guard of a URDF's collision shapes (None: it has none) and the matrix."""
    shapes = load_shapes(urdf_text, chain, base_dir, where)
    if not shapes:
        return None, {}
    adjacent = adjacent_links(etree.fromstring(urdf_text.encode()), {s.link for s in shapes})
    dropped = matrix.load_or_generate(chain, shapes, adjacent, progress)
    links = {s.link for s in shapes}
    for a, b in allow:
        for link in (a, b):
            if link not in links:
                raise ConfigError(f'collision_allow: {link!r} is not a link with collision '
                                  f'shapes (those: {", ".join(sorted(links))})')
    return Guard(chain, shapes, matrix.self_pairs(shapes, dropped, list(allow)), config), \
        dropped
