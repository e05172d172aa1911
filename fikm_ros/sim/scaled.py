"""The paper's 7-DOF scenarios scaled to a manufacturer arm's workspace, at Table III's speeds.

Beyond the paper: the lag matrix on the Panda and the UR5 of example-robot-data (a test
dependency). The 7-DOF arm's line (Eq. 40-41) and half circle (Eq. 38-39) are taken about
its shoulder (the second joint's origin at home) and scaled by the ratio of the two arms'
workspace radii (the farthest the tip gets from the shoulder, over random joints within the
limits): a point p of the 7-DOF scenario becomes shoulder + s (p - shoulder_7dof). Speeds
stay Table III's (9.35, 18.7 and 46.8 cm/s for the line, 7.9 cm/s for the circle), so the
durations scale by s. The tip's rotation is held at the start's (the ``pose`` task, as a
teleop pose target carries it); the errors are of the position.
"""
from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np

from fikm_ros.errors import ConfigError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import Array
from fikm_ros.robots import load_robot
from fikm_ros.sim.scenario import Scenario, load_scenario
from fikm_ros.sim.simulate import Prepared, prepare

#: The scaled scenarios: the 7-DOF scenario each is made from.
SOURCES = {'line_10s': 'arm7_line_10s', 'line_5s': 'arm7_line_5s',
           'line_2s': 'arm7_line_2s', 'curve': 'arm7_curve'}
SAMPLES = 4000  #: random joint vectors for the workspace radius


def workspace(chain: Chain) -> tuple[Array, float]:
    """Return the shoulder (3,) [m] and the workspace radius about it [m].

    The shoulder is the second joint's origin at home; the radius the largest distance of the
    tip from it over SAMPLES random joint vectors within the limits (a fixed draw).
    """
    kin = Kinematics(chain)
    shoulder = kin.frames(chain.home)[1][min(1, chain.n - 1)]
    low = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    high = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    rng = np.random.default_rng(0)
    radius = max(float(np.linalg.norm(kin.fk(rng.uniform(low, high)).position - shoulder))
                 for _ in range(SAMPLES))
    return shoulder, radius


@cache
def _arm7() -> tuple[Chain, Array, float]:
    """Return the 7-DOF arm, its shoulder and its workspace radius."""
    chain = load_robot('arm_7dof')
    return (chain, *workspace(chain))


def scaled(source: str, chain: Chain, urdf: Path | str) -> Scenario:
    """Return the 7-DOF scenario ``source`` (a name of SOURCES' values) scaled to chain's arm.

    urdf: the robot file the scenario names (its ``robot``).
    """
    arm7, shoulder7, radius7 = _arm7()
    home7 = Kinematics(arm7).fk(arm7.home).position
    sc = load_scenario(source, home7)
    if sc.kind != 'track':
        raise ConfigError(f'{source}: only a path scales (this is a {sc.kind})')
    shoulder, radius = workspace(chain)
    s = radius / radius7
    points = shoulder + s * (sc.points - shoulder7)
    name = next(k for k, v in SOURCES.items() if v == source)
    return Scenario(
        name=f'{chain.name}_{name}', robot=str(urdf), kind='track', start_q=None,
        seed_q=None, points=points, duration=sc.duration * s, settle=sc.settle,
        rate_hz=sc.rate_hz, paper=dict.fromkeys(sc.paper),
        description=f'{source} scaled by {s:.3f} about the shoulder, at its speed '
                    f'({sc.length / sc.duration * 100:.2f} cm/s)')


def scaled_key(name: str) -> str | None:
    """Return the key of SOURCES that scenario name is or ends in, None for another name.

    ``line_5s``, or ``panda_line_5s`` as a scaled scenario is named.
    """
    return next((k for k in SOURCES if name == k or name.endswith('_' + k)), None)


def resolve_arm(robot: str, base_link: str | None = None,
                tip_link: str | None = None) -> tuple[Path, str, str, Array | None]:
    """Return a robot's URDF, base and tip links and a start to solve from (None: home).

    robot: ``panda`` or ``ur5`` (example-robot-data's, with the collision study's links and
    start; the same by their file path), or another URDF path (links default to base_link
    and tool0, the start to home). The start decides the solved one, and with it the held
    rotation: each process that prepares the scenario (fikm demo, target_player) gets the
    same.
    """
    from fikm_ros.sim.obstacles import ARMS
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    if robot in ARMS:
        path, base, tool, seed, _ = ARMS[robot]
        if not EXAMPLE_ROBOTS.exists():
            raise ConfigError(f'robot {robot}: needs example-robot-data (make setup)')
        return EXAMPLE_ROBOTS / path, base_link or base, tip_link or tool, np.array(seed)
    if not robot.endswith(('.urdf', '.xml')):
        raise ConfigError(f'robot {robot!r}: a scaled scenario needs a URDF (panda, ur5 or '
                          'a .urdf path)')
    for path, base, tool, seed, _ in ARMS.values():  # the same arm by its file: its start
        if Path(robot).resolve() == (EXAMPLE_ROBOTS / path).resolve():
            return Path(robot), base_link or base, tip_link or tool, np.array(seed)
    return Path(robot), base_link or 'base_link', tip_link or 'tool0', None


def prepare_scaled(robot: str, name: str, base_link: str | None = None,
                   tip_link: str | None = None) -> Prepared:
    """Return scenario ``name`` (a SOURCES key, or ending in one) on robot, ready to simulate.

    robot, base_link, tip_link: as :func:`resolve_arm`. The start configuration is solved
    from the arm's start (the collision study's, elbow up; home for another URDF) to the
    path's first point, the rotation there held; the robot file rides along for the physics
    arm.
    """
    from fikm_ros.kinematics.urdf import load_urdf
    from fikm_ros.sim.solve import solve
    key = scaled_key(name)
    if key is None:
        raise ConfigError(f'no scaled scenario {name!r}: use one of {", ".join(SOURCES)}')
    urdf, base, tool, seed = resolve_arm(robot, base_link, tip_link)
    chain = load_urdf(urdf, base, tool)
    sc = scaled(SOURCES[key], chain, urdf)
    q0 = solve(replace(chain, task='xyz'), sc.points[0], seed=seed).q
    return Prepared(sc, chain, q0, Kinematics(chain).fk(q0).rotation, urdf)


def prepare_any(name: str, robot: str | None = None, base_link: str | None = None,
                tip_link: str | None = None) -> Prepared:
    """Return a bundled scenario (robot None), or a scaled one on robot."""
    if robot is None:
        return prepare(name)
    return prepare_scaled(robot, name, base_link, tip_link)
