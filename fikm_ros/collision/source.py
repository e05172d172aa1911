"""Where the collision stage's geometry comes from, and whether the stage is asked for.

Light on purpose (no coal, no trimesh: 0.5 s to import): fikm_node reads it before it
imports the stage (:mod:`fikm_ros.collision.load`), which a DH robot at the default never
needs.
"""
from pathlib import Path
from typing import Any

SWITCH = ('auto', 'true', 'false')
URDF_SUFFIXES = ('.urdf', '.xml')  #: what ``robot`` names a URDF file by


def is_urdf(p: dict[str, Any]) -> bool:
    """Return whether the parameters' robot is a URDF (``robot_description`` or a file)."""
    return bool(p['robot_description']) or Path(str(p['robot'])).suffix in URDF_SUFFIXES


def urdf_source(p: dict[str, Any]) -> tuple[str, Path | None, str] | None:
    """Return the URDF text, its folder and its name, or None for a DH robot."""
    if p['robot_description']:
        return str(p['robot_description']), None, 'robot_description'
    if is_urdf(p):
        path = Path(str(p['robot']))
        return path.read_text(), path.resolve().parent, str(path)
    return None


def wanted(p: dict[str, Any]) -> bool:
    """Return whether the stage may be on: ``collision`` not false, and a URDF.

    Or ``collision: true`` (capsules on a DH robot). A bad switch also says yes: the stage
    itself refuses it, naming it (:func:`fikm_ros.collision.load.collision_guard`).
    """
    switch = str(p['collision']).lower()
    return switch != 'false' and (is_urdf(p) or switch != 'auto')
