"""The arm's collision shapes: every ``<collision>`` of a URDF, or capsules along a DH chain.

Each shape is fixed to one of the chain's frames (k, T), the way
:mod:`fikm_ros.kinematics.frames` names them: the frame after the k-th joint's motion (0: the
base), offset by T (4, 4). Links on the chain, links fixed to one of them (a hand, a camera
mount) and links off the chain below them (a gripper's fingers, taken at joint position 0)
are all covered.

Boxes, spheres and cylinders are coal's primitives. A mesh (STL, DAE, OBJ, read by coal's
assimp loader, as RViz reads it; ``package://`` resolved as
:func:`fikm_ros.paths.resolve` does) is replaced by its convex hull, which is what the
GJK distance of coal works on; :func:`hull_gap` measures how far the hull is from the mesh
(``fikm collisions`` prints it).
"""
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any

import coal
from lxml import etree
import numpy as np

from fikm_ros.errors import RobotFileError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array, origin_matrix
from fikm_ros.paths import resolve


@dataclass
class Shape:
    """One convex collision shape of the arm.

    Attributes:
        link: The link it belongs to.
        k: It moves with the frame after the k-th joint (0: fixed to the base).
        offset: (4, 4) the shape's frame in frame k.
        geometry: coal's shape.
        points: (p, 3) points whose convex hull is the shape (in its frame) [m]: a mesh's
            hull vertices, a box's corners; a sphere, cylinder or capsule is sampled.
        center: (3,) the middle of the points' bounding box, in the shape's frame [m].
        radius: Every point of the shape is within this of ``center`` [m].
        kind: ``box``, ``sphere``, ``cylinder``, ``capsule`` or ``mesh``.
        mesh: The file and scale (3,) a ``mesh`` shape is the hull of, else None.

    """

    link: str
    k: int
    offset: Array
    geometry: coal.CollisionGeometry
    points: Array
    center: Array
    radius: float
    kind: str
    mesh: tuple[Path, Array] | None = None


def bounding(points: Array) -> tuple[Array, float]:
    """Return a sphere (center (3,), radius) around points (p, 3)."""
    center = (points.min(axis=0) + points.max(axis=0)) / 2
    return center, float(np.linalg.norm(points - center, axis=1).max())


def _circle(radius: float, z: float, count: int = 16) -> Array:
    """Return count points (count, 3) on a circle of radius in the plane at height z."""
    a = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(count, z)])


def primitive(kind: str, size: tuple[float, ...]) -> tuple[coal.CollisionGeometry, Array]:
    """Return coal's shape and points (p, 3) of a primitive centred on its frame.

    A box (x, y, z full sides), a sphere (r,), a cylinder (r, length) or a capsule (r, length
    of its segment), the cylinder and capsule along z.
    """
    if kind == 'box':
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return coal.Box(*size), corners * np.asarray(size) / 2
    if kind == 'sphere':
        return coal.Sphere(size[0]), size[0] * sphere_points()
    r, length = size
    if kind == 'cylinder':
        return coal.Cylinder(r, length), np.vstack([_circle(r, -length / 2),
                                                    _circle(r, length / 2)])
    if kind == 'capsule':
        ends = [_circle(r, z) for z in (-length / 2, length / 2)]
        return coal.Capsule(r, length), np.vstack(
            [*ends, [[0, 0, length / 2 + r], [0, 0, -length / 2 - r]]])
    raise ValueError(f'unknown primitive {kind!r}')


def sphere_points(count: int = 42) -> Array:
    """Return count points (count, 3) spread over the unit sphere (a Fibonacci lattice)."""
    i = np.arange(count) + 0.5
    z = 1 - 2 * i / count
    a = math.pi * (1 + 5 ** 0.5) * i
    r = np.sqrt(1 - z * z)
    return np.column_stack([r * np.cos(a), r * np.sin(a), z])


def convex(points: Array) -> coal.Convex:
    """Return coal's convex hull of points (p, 3)."""
    vec = coal.StdVec_Vec3s()
    for p in np.asarray(points, dtype=float):
        vec.append(p)
    return coal.Convex.convexHull(vec, False, None)


def _geometry(link: str, g: etree._Element, base_dir: Path | None,
              where: str) -> tuple[str, coal.CollisionGeometry, Array, Any]:
    """Return the kind, coal shape, points and mesh of a ``<geometry>``.

    Raises RobotFileError naming the link and the file of a mesh that is missing or empty.
    """
    def size(e: etree._Element, *names: str) -> tuple[float, ...]:
        values = tuple(float(e.get(n, 'nan')) for n in names)
        if not all(v > 0 for v in values):
            raise RobotFileError(f'{where}: link {link!r}: <{e.tag}> needs {", ".join(names)} '
                                 f'> 0, not {values}')
        return values
    if (e := g.find('box')) is not None:
        sides = tuple(float(v) for v in e.get('size', '').split())
        if len(sides) != 3 or not all(v > 0 for v in sides):
            raise RobotFileError(f'{where}: link {link!r}: <box size> needs 3 sides > 0')
        return ('box', *primitive('box', sides), None)
    if (e := g.find('sphere')) is not None:
        return ('sphere', *primitive('sphere', size(e, 'radius')), None)
    if (e := g.find('cylinder')) is not None:
        return ('cylinder', *primitive('cylinder', size(e, 'radius', 'length')), None)
    if (e := g.find('mesh')) is None:
        raise RobotFileError(f'{where}: link {link!r}: a <collision> without a box, sphere, '
                             'cylinder or mesh')
    uri = e.get('filename', '')
    path = resolve(uri, base_dir)
    if path is None:
        raise RobotFileError(f'{where}: link {link!r}: collision mesh {uri} not found '
                             '(or set collision: false)')
    scale = np.array([float(v) for v in (e.get('scale') or '1 1 1').split()], dtype=float)
    try:
        mesh = coal.MeshLoader().load(str(path), scale)
    except Exception as exc:  # noqa: BLE001 - assimp raises many kinds; report which
        raise RobotFileError(f'{where}: link {link!r}: collision mesh {uri} does not load '
                             f'({type(exc).__name__}: {exc})') from None
    if mesh.num_vertices < 4:
        raise RobotFileError(f'{where}: link {link!r}: collision mesh {uri} has no volume')
    try:
        mesh.buildConvexHull(False, 'Qt')
    except Exception as exc:  # noqa: BLE001 - qhull refuses a flat mesh
        raise RobotFileError(f'{where}: link {link!r}: collision mesh {uri} has no volume '
                             f'({type(exc).__name__}: {exc})') from None
    hull = np.array(mesh.convex.points(), dtype=float)
    return 'mesh', convex(hull), hull, (path, scale)


def attachments(root: etree._Element, chain: Chain) -> dict[str, tuple[int, Array]]:
    """Return every link the chain carries: name -> (k, T), as in :class:`Shape`.

    The chain's own frames (``chain.frames``), then links below them through joints off
    the chain, at joint position 0 (their origin only).
    """
    out = {chain.base_frame: (0, np.eye(4)), **dict(chain.frames)}
    out.setdefault(chain.tip_frame, (chain.n, chain.tip))
    joints = [(j.find('parent').get('link'), j.find('child').get('link'), origin_matrix(j))
              for j in root.iter('joint')
              if j.find('parent') is not None and j.find('child') is not None]
    grown = True
    while grown:
        grown = False
        for parent, child, origin in joints:
            if parent in out and child not in out:
                k, t = out[parent]
                out[child], grown = (k, t @ origin), True
    return out


def load_shapes(urdf_text: str, chain: Chain, base_dir: Path | None = None,
                where: str = 'robot_description') -> list[Shape]:
    """Return the collision shapes of every link the chain carries (see :func:`attachments`).

    Raises:
        RobotFileError: a collision mesh that is missing or broken, naming the link and
            the file; a primitive without a positive size.

    """
    root = etree.fromstring(urdf_text.encode())
    carried = attachments(root, chain)
    shapes = []
    for link in root.iter('link'):
        name = link.get('name', '')
        if name not in carried:
            continue
        k, t = carried[name]
        for c in link.findall('collision'):
            g = c.find('geometry')
            if g is None:
                continue
            kind, geometry, points, mesh = _geometry(name, g, base_dir, where)
            shapes.append(Shape(name, k, t @ origin_matrix(c), geometry, points, *bounding(points),
                                kind, mesh))
    return shapes


def dh_capsules(segments: list[tuple[int, Array, Array]], radius: float) -> list[Shape]:
    """Return capsules of radius [m] along a DH chain's link segments.

    segments: (k, a, b) per link: the segment from a (3,) to b (3,) in frame k, as the view
    draws the link. A segment shorter than 1 mm is a sphere.
    """
    shapes = []
    for i, (k, a, b) in enumerate(segments):
        axis = b - a
        length = float(np.linalg.norm(axis))
        t = np.eye(4)
        t[:3, 3] = (a + b) / 2
        if length < 1e-3:
            geometry, points = primitive('sphere', (radius,))
            kind = 'sphere'
        else:
            z = axis / length
            x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
            x /= np.linalg.norm(x)
            t[:3, :3] = np.column_stack([x, np.cross(z, x), z])
            geometry, points = primitive('capsule', (radius, length))
            kind = 'capsule'
        shapes.append(Shape(f'link{i + 1}', k, t, geometry, points, *bounding(points), kind))
    return shapes


def hull_gap(shape: Shape, samples: int = 2000) -> float:
    """Return how far the hull of a mesh shape reaches beyond its mesh [m] (0: not a mesh).

    The largest distance from points sampled on the hull's surface to the mesh's surface
    (with trimesh: ``fikm collisions`` only, not a node).
    """
    if shape.mesh is None:
        return 0.0
    import trimesh
    path, scale = shape.mesh
    mesh: Any = trimesh.load(str(path), force='mesh')
    mesh.apply_scale(scale)
    points, _ = trimesh.sample.sample_surface(mesh.convex_hull, samples, seed=0)
    _, distance, _ = trimesh.proximity.closest_point(mesh, points)
    return float(np.max(distance))
