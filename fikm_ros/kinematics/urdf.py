"""Robot models from a URDF (via yourdfpy): the chain from a base link to a tip link.

yourdfpy is imported where a URDF is read, not with this module: it brings trimesh and
scipy (0.8 s here), which a node on a DH robot never needs.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from lxml import etree
import numpy as np

from fikm_ros.errors import RobotFileError
from fikm_ros.kinematics.chain import PRISMATIC, REVOLUTE, Chain, Joint
from fikm_ros.kinematics.transforms import Array

if TYPE_CHECKING:
    import yourdfpy


def load_urdf(source: str | Path, base_link: str, tip_link: str, task: str = 'pose',
              from_string: bool = False) -> Chain:
    """Load the chain base_link -> tip_link of a URDF file (or XML string), without meshes.

    Fixed joints are folded into the next joint's origin; revolute, continuous and prismatic
    joints are actuated. ``package://`` mesh URIs are never resolved.

    Raises:
        RobotFileError: missing file, malformed XML (yourdfpy's recovered parse is not
            accepted), a link not in the robot, a tip not below the base, a joint without limits.

    """
    name = 'robot_description' if from_string else str(source)
    if from_string:
        text = str(source)
    else:
        try:
            text = Path(source).read_text()
        except OSError as exc:
            raise RobotFileError(f'{name}: cannot read URDF ({exc.strerror})') from None
    try:
        root = etree.fromstring(text.encode(), etree.XMLParser(recover=False))
    except etree.XMLSyntaxError as exc:
        raise RobotFileError(f'{name}: malformed XML: {exc}') from None
    if root.tag != 'robot':
        raise RobotFileError(f'{name}: root element is <{root.tag}>, not <robot>')
    _check_limits(root, name)
    accelerations = _accelerations(root, name)
    import yourdfpy  # here: see the module's docstring
    try:
        urdf = yourdfpy.URDF(robot=parse_robot(root), build_scene_graph=False,
                             load_meshes=False, build_collision_scene_graph=False,
                             load_collision_meshes=False)
    except Exception as exc:  # noqa: BLE001 - yourdfpy raises many kinds; report which
        raise RobotFileError(f'{name}: not a valid URDF ({type(exc).__name__}: {exc})') from None
    links = {link.name for link in urdf.robot.links}
    for what, link in (('base_link', base_link), ('tip_link', tip_link)):
        if link not in links:
            raise RobotFileError(f'{name}: {what} {link!r} is not a link of robot '
                                 f'{urdf.robot.name!r} (links: {sorted(links)})')
    by_child = {j.child: j for j in urdf.robot.joints}
    path = []
    link = tip_link
    while link != base_link:
        if link not in by_child:
            raise RobotFileError(f'{name}: tip_link {tip_link!r} is not below base_link '
                                 f'{base_link!r}')
        path.append(by_child[link])
        link = by_child[link].parent
    path.reverse()
    joints: list[Joint] = []
    pending = np.eye(4)
    bound = 0.0
    frames: dict[str, tuple[int, Array]] = {base_link: (0, np.eye(4))}
    for j in path:
        origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
        pending = pending @ origin
        if j.type == 'fixed':
            frames[j.child] = (len(joints), pending.copy())
            if joints:
                bound += float(np.abs(origin[:3, 3]).sum())
            continue
        frames[j.child] = (len(joints) + 1, np.eye(4))
        if joints:
            bound += float(np.abs(origin[:3, 3]).sum())
        axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=float)
        axis = axis / np.linalg.norm(axis)
        lim = j.limit
        if j.type == 'continuous':
            lower, upper = -math.inf, math.inf
        else:
            lower, upper = float(lim.lower or 0.0), float(lim.upper or 0.0)
        velocity = float(lim.velocity) if lim is not None and lim.velocity else 2.0
        kind = PRISMATIC if j.type == 'prismatic' else REVOLUTE
        if kind == PRISMATIC:
            bound += max(abs(lower), abs(upper))
        joints.append(Joint(j.name, kind, pending, axis, lower, upper, velocity,
                            accelerations.get(j.name)))
        pending = np.eye(4)
    if not joints:
        raise RobotFileError(f'{name}: no movable joint between {base_link!r} and {tip_link!r}')
    home = np.clip(np.zeros(len(joints)), [j.lower for j in joints], [j.upper for j in joints])
    return Chain(name=urdf.robot.name, base_frame=base_link, tip_frame=tip_link,
                 joints=tuple(joints), tip=pending, home=home, reach_bound=bound, task=task,
                 frames=_fixed_to(frames, urdf.robot.joints))


def _fixed_to(frames: dict[str, tuple[int, Array]],
              joints: list[yourdfpy.Joint]) -> dict[str, tuple[int, Array]]:
    """Return frames (the chain's links) and every link joined to one by fixed joints only."""
    out = dict(frames)
    fixed = [(j.parent, j.child, np.eye(4) if j.origin is None else np.asarray(j.origin, float))
             for j in joints if j.type == 'fixed']
    grown = True
    while grown:
        grown = False
        for parent, child, origin in fixed:
            if parent in out and child not in out:
                k, t = out[parent]
                out[child], grown = (k, t @ origin), True
            elif child in out and parent not in out:
                k, t = out[child]
                out[parent], grown = (k, t @ np.linalg.inv(origin)), True
    return out


def parse_robot(root: etree._Element) -> yourdfpy.Robot:
    """Return yourdfpy's model of a parsed ``<robot>`` element.

    The one use of yourdfpy's private ``URDF._parse_robot``: its public loaders read a file
    and recover from malformed XML, where fikm_ros parses strictly first. A test
    (test_private_apis.py) fails loudly if yourdfpy changes it.
    """
    import yourdfpy
    parse = getattr(yourdfpy.URDF, '_parse_robot', None)
    if parse is None:
        raise RobotFileError(f'yourdfpy {getattr(yourdfpy, "__version__", "?")} has no '
                             'URDF._parse_robot; install the pinned yourdfpy==0.0.60')
    return parse(root)


def _check_limits(root: etree._Element, name: str) -> None:
    """Reject revolute/prismatic joints without a <limit> with lower < upper."""
    for joint in root.iter('joint'):
        kind = joint.get('type')
        if kind not in ('revolute', 'prismatic'):
            continue
        limit = joint.find('limit')
        jname = joint.get('name')
        if limit is None or limit.get('lower') is None or limit.get('upper') is None:
            raise RobotFileError(f'{name}: {kind} joint {jname!r} has no <limit lower= upper=>')
        try:
            lower, upper = float(limit.get('lower', '')), float(limit.get('upper', ''))
        except ValueError:
            raise RobotFileError(f'{name}: joint {jname!r} has a non-numeric limit') from None
        if not lower < upper:
            raise RobotFileError(f'{name}: joint {jname!r} has lower {lower} >= upper {upper}')


def _accelerations(root: etree._Element, name: str) -> dict[str, float]:
    """Return the joints' ``<limit acceleration=...>`` [/s²], where a joint has one.

    Not in the URDF specification (urdfdom reads none), but written by some descriptions
    and by ``fikm`` itself; yourdfpy drops it, so it is read from the XML here.
    """
    out = {}
    for joint in root.iter('joint'):
        limit = joint.find('limit')
        text = None if limit is None else limit.get('acceleration')
        if text is None:
            continue
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not 0 < value < math.inf:
            raise RobotFileError(f'{name}: joint {joint.get("name")!r} has acceleration '
                                 f'{text!r}; it must be a number > 0')
        out[str(joint.get('name'))] = value
    return out
