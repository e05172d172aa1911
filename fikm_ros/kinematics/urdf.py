"""Robot models from a URDF: the chain from a base link to a tip link.

The URDF is read here with lxml, strictly: links, and joints with their type, parent,
child, ``<origin>``, ``<axis>`` and ``<limit>``. No meshes, so ``package://`` URIs never
need to resolve. (yourdfpy read it until 2026-12: its import brings trimesh, scipy and
networkx, 0.8 s of every node's start-up. The tests keep it as the independent reference:
test_frames.py checks every frame of manufacturer URDFs against yourdfpy's FK.)
"""
import math
from pathlib import Path
from typing import NamedTuple

from lxml import etree
import numpy as np

from fikm_ros.errors import RobotFileError
from fikm_ros.kinematics.chain import PRISMATIC, REVOLUTE, Chain, Joint
from fikm_ros.kinematics.transforms import Array, origin_matrix

#: The URDF joint types, and those a chain can hold.
JOINT_TYPES = ('revolute', 'continuous', 'prismatic', 'fixed', 'floating', 'planar')
CHAIN_TYPES = ('revolute', 'continuous', 'prismatic', 'fixed')


class UrdfJoint(NamedTuple):
    """One ``<joint>`` of a URDF, as the chain needs it.

    origin: parent link to joint frame (4, 4); axis (3,), unit; lower, upper [rad] or [m]
    (0 where the file has none); velocity [rad/s] or [m/s] (0: none given); acceleration
    [/s²] or None (:func:`_limit`).
    """

    name: str
    type: str
    parent: str
    child: str
    origin: Array
    axis: Array
    lower: float
    upper: float
    velocity: float
    acceleration: float | None


def load_urdf(source: str | Path, base_link: str, tip_link: str, task: str = 'pose',
              from_string: bool = False) -> Chain:
    """Load the chain base_link -> tip_link of a URDF file (or XML string), without meshes.

    Fixed joints are folded into the next joint's origin; revolute, continuous and prismatic
    joints are actuated. ``package://`` mesh URIs are never resolved.

    Raises:
        RobotFileError: missing file, malformed XML (no recovered parse), a malformed
            link or joint (:func:`parse_links_joints`), a link not in the robot, a tip not
            below the base, a joint without limits, a floating or planar joint in the chain.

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
    links, urdf_joints = parse_links_joints(root, name)
    robot = str(root.get('name', ''))
    for what, link in (('base_link', base_link), ('tip_link', tip_link)):
        if link not in links:
            raise RobotFileError(f'{name}: {what} {link!r} is not a link of robot '
                                 f'{robot!r} (links: {sorted(links)})')
    by_child = {j.child: j for j in urdf_joints}
    path: list[UrdfJoint] = []
    link = tip_link
    while link != base_link:
        if link not in by_child or len(path) > len(urdf_joints):  # the root, or a loop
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
        if j.type not in CHAIN_TYPES:
            raise RobotFileError(f'{name}: joint {j.name!r} between {base_link!r} and '
                                 f'{tip_link!r} is {j.type}; a chain has only '
                                 f'{", ".join(CHAIN_TYPES)} joints')
        origin = j.origin
        pending = pending @ origin
        if j.type == 'fixed':
            frames[j.child] = (len(joints), pending.copy())
            if joints:
                bound += float(np.abs(origin[:3, 3]).sum())
            continue
        frames[j.child] = (len(joints) + 1, np.eye(4))
        if joints:
            bound += float(np.abs(origin[:3, 3]).sum())
        if j.type == 'continuous':
            lower, upper = -math.inf, math.inf
        else:
            lower, upper = j.lower, j.upper
        velocity = j.velocity if j.velocity > 0 else 2.0
        kind = PRISMATIC if j.type == 'prismatic' else REVOLUTE
        if kind == PRISMATIC:
            bound += max(abs(lower), abs(upper))
        joints.append(Joint(j.name, kind, pending, j.axis, lower, upper, velocity,
                            j.acceleration))
        pending = np.eye(4)
    if not joints:
        raise RobotFileError(f'{name}: no movable joint between {base_link!r} and {tip_link!r}')
    home = np.clip(np.zeros(len(joints)), [j.lower for j in joints], [j.upper for j in joints])
    return Chain(name=robot, base_frame=base_link, tip_frame=tip_link,
                 joints=tuple(joints), tip=pending, home=home, reach_bound=bound, task=task,
                 frames=_fixed_to(frames, urdf_joints))


def _fixed_to(frames: dict[str, tuple[int, Array]],
              joints: list[UrdfJoint]) -> dict[str, tuple[int, Array]]:
    """Return frames (the chain's links) and every link joined to one by fixed joints only."""
    out = dict(frames)
    fixed = [(j.parent, j.child, j.origin) for j in joints if j.type == 'fixed']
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


def parse_links_joints(root: etree._Element, name: str) -> tuple[set[str], list[UrdfJoint]]:
    """Return the link names and the joints of a parsed ``<robot>`` (name: for errors).

    Raises RobotFileError naming the joint: an unnamed link or joint, a type not in
    :data:`JOINT_TYPES`, a missing parent or child (or one not a link), a link that is the
    child of two joints, a number that is not one, a moving joint's axis of length 0, and
    what :func:`_limit` rejects.
    """
    links = set()
    for link in root.findall('link'):
        if not link.get('name'):
            raise RobotFileError(f'{name}: a <link> has no name')
        links.add(str(link.get('name')))
    joints, children = [], set()
    for e in root.findall('joint'):
        jname = e.get('name')
        if not jname:
            raise RobotFileError(f'{name}: a <joint> has no name')
        kind = e.get('type')
        if kind not in JOINT_TYPES:
            raise RobotFileError(f'{name}: joint {jname!r} has type {kind!r}, not one of '
                                 f'{", ".join(JOINT_TYPES)}')
        ends = []
        for end in ('parent', 'child'):
            tag = e.find(end)
            link = None if tag is None else tag.get('link')
            if link not in links:
                raise RobotFileError(f'{name}: joint {jname!r} has {end} link {link!r}, '
                                     'not a link of the robot')
            ends.append(str(link))
        if ends[1] in children:
            raise RobotFileError(f'{name}: link {ends[1]!r} is the child of two joints')
        children.add(ends[1])
        try:
            origin = origin_matrix(e)
            axis_tag = e.find('axis')
            axis = np.array([float(v) for v in (
                '1 0 0' if axis_tag is None else axis_tag.get('xyz', '1 0 0')).split()])
            bounds = _limit(e, kind, str(jname), name)
        except (ValueError, IndexError):
            raise RobotFileError(f'{name}: joint {jname!r} has a malformed <origin>, <axis> '
                                 'or <limit>') from None
        if kind in ('fixed', 'floating'):  # no axis: a file may write any, even 0 0 0
            axis = np.array([1.0, 0.0, 0.0])
        if axis.shape != (3,) or not np.all(np.isfinite(origin)) or not 0 < np.linalg.norm(
                axis) < math.inf:
            raise RobotFileError(f'{name}: joint {jname!r} has a malformed <origin> or '
                                 f'<axis> ({axis.tolist()})')
        joints.append(UrdfJoint(str(jname), kind, ends[0], ends[1], origin,
                                axis / np.linalg.norm(axis), *bounds))
    return links, joints


def _limit(joint: etree._Element, kind: str, jname: str,
           name: str) -> tuple[float, float, float, float | None]:
    """Return a joint's ``<limit>``: lower, upper, velocity (0 where absent) and acceleration.

    A revolute or prismatic joint must have lower < upper. The acceleration [/s²] (None
    where absent) is not in the URDF specification (urdfdom reads none), but some
    descriptions and ``fikm`` itself write it; it must be a number > 0.

    Raises:
        RobotFileError: as above, naming the joint.
        ValueError: a velocity that is not a number.

    """
    limit = joint.find('limit')
    if kind in ('revolute', 'prismatic'):
        if limit is None or limit.get('lower') is None or limit.get('upper') is None:
            raise RobotFileError(f'{name}: {kind} joint {jname!r} has no <limit lower= upper=>')
        try:
            lower, upper = float(limit.get('lower', '')), float(limit.get('upper', ''))
        except ValueError:
            raise RobotFileError(f'{name}: joint {jname!r} has a non-numeric limit') from None
        if not lower < upper:
            raise RobotFileError(f'{name}: joint {jname!r} has lower {lower} >= upper {upper}')
    elif limit is None:
        return 0.0, 0.0, 0.0, None
    else:
        lower, upper = (float(limit.get(k) or 0.0) for k in ('lower', 'upper'))
    velocity = float(limit.get('velocity') or 0.0)
    text = limit.get('acceleration')
    if text is None:
        return lower, upper, velocity, None
    try:
        acceleration = float(text)
    except ValueError:
        acceleration = math.nan
    if not 0 < acceleration < math.inf:
        raise RobotFileError(f'{name}: joint {jname!r} has acceleration {text!r}; it must be '
                             'a number > 0')
    return lower, upper, velocity, acceleration
