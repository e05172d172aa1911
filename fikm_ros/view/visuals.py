"""A URDF's visuals as meshes, loaded by trimesh; ``package://`` resolved as ROS does.

(:func:`fikm_ros.paths.resolve`, which the collision shapes share.)
"""
from pathlib import Path
from typing import NamedTuple

from lxml import etree
import trimesh

from fikm_ros.kinematics.transforms import Array, origin_matrix
from fikm_ros.paths import resolve

GREY = (180, 180, 190)


class Visual(NamedTuple):
    """One visual of a link: its mesh in the link's frame."""

    link: str
    origin: Array  # (4, 4) the visual in the link frame
    mesh: trimesh.Trimesh
    color: tuple[int, int, int]


class Visuals(NamedTuple):
    """What :func:`load_visuals` found: the meshes, and what did not resolve or load."""

    meshes: list[Visual]
    missing: list[str]  # 'link: uri (why)'


def _color(visual: etree._Element, named: dict[str, tuple[int, int, int]]) -> tuple[int, int, int]:
    """Return a visual's material colour (RGB 0-255), by value or by name; grey otherwise."""
    m = visual.find('material')
    if m is None:
        return GREY
    c = m.find('color')
    if c is not None and c.get('rgba'):
        r, g, b = (int(255 * float(v)) for v in c.get('rgba', '').split()[:3])
        return (r, g, b)
    return named.get(m.get('name', ''), GREY)


def _geometry(g: etree._Element, base_dir: Path | None) -> tuple[trimesh.Trimesh | None, str]:
    """Return a <geometry>'s mesh, or None and why not."""
    if (e := g.find('box')) is not None:
        return trimesh.creation.box([float(v) for v in e.get('size', '0 0 0').split()]), ''
    if (e := g.find('cylinder')) is not None:
        return trimesh.creation.cylinder(float(e.get('radius', 0)),
                                         float(e.get('length', 0))), ''
    if (e := g.find('sphere')) is not None:
        return trimesh.creation.icosphere(2, float(e.get('radius', 0))), ''
    if (e := g.find('mesh')) is None:
        return None, 'no geometry'
    uri = e.get('filename', '')
    path = resolve(uri, base_dir)
    if path is None:
        return None, f'{uri} (not found)'
    try:
        mesh = trimesh.load(str(path), force='mesh')
    except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds; report which
        return None, f'{uri} ({type(exc).__name__}: {exc})'
    if not isinstance(mesh, trimesh.Trimesh) or mesh.is_empty:
        return None, f'{uri} (no triangles)'
    if e.get('scale'):
        mesh.apply_scale([float(v) for v in e.get('scale', '1 1 1').split()])
    return mesh, ''


def load_visuals(urdf_text: str, links: set[str], base_dir: Path | None = None) -> Visuals:
    """Return the visual meshes of the given links of a URDF (XML text)."""
    root = etree.fromstring(urdf_text.encode())
    named: dict[str, tuple[int, int, int]] = {}
    for m in root.findall('material'):
        c = m.find('color')
        if c is not None and c.get('rgba'):
            r, g, b = (int(255 * float(v)) for v in c.get('rgba', '').split()[:3])
            named[m.get('name', '')] = (r, g, b)
    meshes, missing = [], []
    for link in root.iter('link'):
        name = link.get('name', '')
        if name not in links:
            continue
        for visual in link.findall('visual'):
            g = visual.find('geometry')
            mesh, why = _geometry(g, base_dir) if g is not None else (None, 'no geometry')
            if mesh is None:
                missing.append(f'{name}: {why}')
                continue
            meshes.append(Visual(name, origin_matrix(visual), mesh, _color(visual, named)))
    return Visuals(meshes, missing)
