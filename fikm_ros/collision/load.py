"""The collision stage of a node's parameters: ``collision`` and the ``collision_*`` ones.

``collision``: ``auto`` (the default) checks a URDF's ``<collision>`` shapes and leaves a DH
robot without any, so the paper's robots run as the paper's; ``true`` also gives a DH robot
capsules of ``collision_capsule_radius`` along its links (the segments the view draws);
``false`` is off.
"""
from typing import Any

import numpy as np

from fikm_ros.collision import matrix
from fikm_ros.collision.guard import CollisionConfig, Guard, build_guard
from fikm_ros.collision.scene import load_scene_file
from fikm_ros.collision.shapes import Shape, dh_capsules
from fikm_ros.collision.source import SWITCH, urdf_source
from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics


def collision_config(p: dict[str, Any]) -> CollisionConfig:
    """Return the stage's options from the parameters (ConfigError names a bad one)."""
    config = CollisionConfig(
        str(p['collision_mode']), float(p['collision_detection_distance']),
        float(p['scene_min_distance']), float(p['self_min_distance']),
        float(p['collision_gain']), float(p['collision_deceleration']))
    config.validate()
    return config


def allowed_pairs(values: list[str]) -> list[matrix.Pair]:
    """Return ``collision_allow``'s pairs: each item two link names, 'a b' (or 'a,b')."""
    out = []
    for item in values:
        names = item.replace(',', ' ').split()
        if len(names) != 2:
            raise ConfigError(f'collision_allow item {item!r}: give two link names, "a b"')
        out.append(matrix._pair(names[0], names[1]))
    return out


def dh_segments(chain: Chain) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Return the link segments (k, a, b) the view draws: joint origin to joint origin.

    Frame k = j + 1 (after joint j's motion) has joint j's origin at its own; the segment
    runs to joint j + 1's offset (the tip's after the last joint).
    """
    pos, tip = Kinematics(chain).arrays[0], chain.tip[:3, 3]
    zero = np.zeros(3)
    out = [(0, zero, pos[0].copy())]
    for j in range(chain.n):
        out.append((j + 1, zero, (pos[j + 1] if j + 1 < chain.n else tip).copy()))
    return [s for s in out if np.linalg.norm(s[2] - s[1]) > 1e-3 or s[0] > 0]


def dh_guard(chain: Chain, radius: float, config: CollisionConfig,
             allow: list[matrix.Pair]) -> Guard:
    """Return a guard of capsules along a DH chain's links (consecutive ones adjacent)."""
    if not radius > 0:
        raise ConfigError(f'collision_capsule_radius = {radius!r} must be > 0')
    shapes: list[Shape] = dh_capsules(dh_segments(chain), radius)
    for s in shapes:
        s.link = chain.base_frame if s.k == 0 else f'link{s.k}'
    adjacent = {matrix._pair(a.link, b.link) for a, b in zip(shapes, shapes[1:])}
    dropped = matrix.load_or_generate(chain, shapes, adjacent)
    return Guard(chain, shapes, matrix.self_pairs(shapes, dropped, allow), config)


def collision_guard(p: dict[str, Any], chain: Chain, progress: bool = False) -> Guard | None:
    """Return the collision stage the parameters ask for (None: off), its scene file loaded.

    Raises:
        ConfigError: a bad ``collision_*`` value, a scene file that cannot be used.
        RobotFileError: a URDF collision mesh that is missing, naming the link and file.

    """
    switch = str(p['collision']).lower()
    if switch not in SWITCH:
        raise ConfigError(f'collision = {p["collision"]!r}: use one of {", ".join(SWITCH)}')
    if switch == 'false':
        return None
    config = collision_config(p)
    allow = allowed_pairs(list(p['collision_allow']))
    source = urdf_source(p)
    if source is not None:
        text, folder, where = source
        guard, _ = build_guard(chain, text, config, folder, allow, where, progress)
        if guard is None and switch == 'true':
            raise ConfigError(f'collision: true, but {where} has no <collision> shapes')
    elif switch == 'true':
        guard = dh_guard(chain, float(p['collision_capsule_radius']), config, allow)
    else:
        guard = None
    if guard is not None and p['collision_scene_file']:
        refused = guard.apply_markers(load_scene_file(p['collision_scene_file']), chain.home)
        if refused:
            raise ConfigError(f'collision_scene_file {p["collision_scene_file"]}: '
                              + '; '.join(refused))
    return guard

