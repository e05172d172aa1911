"""The collision study: jogs into, along and off a table, and poses that fold the arm.

On the Panda and the UR5 of example-robot-data, through the one :class:`Teleop` (the node's
defaults plus the collision stage), on the ideal arm and on one that lags (τ 0.15 s) and
answers late (0.05 s). The figures (``fikm collisions --study``, ``make bench``, the tests):

- ``table``: jog down at 5 cm/s onto a box under the hand; the least distance of the arm (at
  the measured joints, and at the commands) to it, and where it stopped;
- ``along``, ``off``: then 2 s along the table's top and up from it; the speed kept, as a
  share of the commanded one;
- ``fold``: pose targets into the arm's base and upper arm; the least distance of the pairs
  the matrix checks.
"""
from collections.abc import Callable
from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from fikm_ros.collision.distances import frame_poses
from fikm_ros.collision.guard import Guard
from fikm_ros.collision.load import collision_guard
from fikm_ros.kinematics.transforms import Array, matrix_to_quat
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.sim.arm import SimArm
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
from fikm_ros.teleop.inputs import CollisionObjectsIn, JointStateIn, PoseIn, TwistIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop

DT = 0.02  #: [s] (50 Hz)
SPEED = 0.05  #: the jogs' speed [m/s]
TABLE_GAP = 0.06  #: the table's top starts this far below the arm's lowest point [m]
#: name: (URDF under example-robot-data's robots/, base, tool, start, fold targets [m])
ARMS = {
    'panda': ('panda_description/urdf/panda.urdf', 'panda_link0', 'panda_hand',
              (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8),
              {'base': (0.12, 0.0, 0.12), 'upper arm': (0.0, 0.05, 0.45)}),
    'ur5': ('ur_description/urdf/ur5_robot.urdf', 'base_link', 'tool0',
            (0.2, -1.2, 1.4, -1.6, -1.5, 0.3),
            {'base': (0.05, 0.1, 0.05), 'upper arm': (-0.2, 0.12, 0.35)}),
}
LAG_TAU_S, LAG_LATENCY_S = 0.15, 0.05  #: the lagging arm [s]


@dataclass
class Run:
    """One arm, its loop, its simulated arm and what was measured."""

    teleop: Teleop
    guard: Guard
    arm: SimArm
    tool: str
    t: float = 1.0


def setup(arm: str, mode: str = 'approach', lag: bool = False, physics: bool = False,
          **params: Any) -> Run:
    """Return a run of arm at its start, collision_mode mode, on the ideal or lagging arm.

    ``physics``: on the MuJoCo arm (:mod:`fikm_ros.sim.physics`), late too with ``lag``.
    """
    path, base, tool, q0, _ = ARMS[arm]
    urdf = str(EXAMPLE_ROBOTS / path)
    chain = load_urdf(urdf, base, tool)
    p = {**default_parameters('fikm_node'), 'robot': urdf, 'base_link': base,
         'tip_link': tool, 'collision_mode': mode, **params}
    guard = collision_guard(p, chain)
    assert guard is not None, f'{arm}: no collision shapes'
    teleop = Teleop(chain, teleop_config(p, chain), None, guard)
    if physics:
        from fikm_ros.sim.physics import PhysicsArm
        file = EXAMPLE_ROBOTS / path
        body = PhysicsArm(chain, file.read_text(), file.parent, np.array(q0))
        sim = SimArm(chain, np.array(q0), 'physics', 0.05, LAG_LATENCY_S if lag else 0.0, body)
    elif lag:
        sim = SimArm(chain, np.array(q0), 'lag', LAG_TAU_S, LAG_LATENCY_S)
    else:
        sim = SimArm(chain, np.array(q0))
    return Run(teleop, guard, sim, tool)


def add_table(run: Run) -> None:
    """Put a 0.6 x 0.6 x 0.1 m box under the hand, TABLE_GAP below the hand's lowest point."""
    g, q = run.guard, run.arm.q
    placed = g.measure.place(*_frames(g, q))
    lowest = min(float((t[:3, :3] @ s.points.T).T[:, 2].min() + t[2, 3])
                 for s, t in zip(g.shapes, placed) if s.k == len(q))
    tip = run.teleop.kinematics.fk(q).position
    top = lowest - TABLE_GAP
    marker = {'ns': 'table', 'id': 0, 'type': 1, 'action': 0, 'frame_id': '',
              'position': (tip[0], tip[1], top - 0.05), 'orientation': (0, 0, 0, 1),
              'scale': (0.6, 0.6, 0.1)}
    run.teleop.handle(JointStateIn(run.t, tuple(run.teleop.chain.joint_names), tuple(q)))
    refused = run.teleop.handle(CollisionObjectsIn(run.t, (marker,)))
    assert refused is None, refused


def _frames(g: Guard, q: Array) -> tuple[Array, Array]:
    """Return the frames' rotations and positions at q."""
    rots, ps, _, _ = frame_poses(np.asarray(q, dtype=float), *g._arrays)
    return rots, ps


def scene_distance(g: Guard, q: Array) -> float:
    """Return the least distance [m] of the arm's moving shapes to the scene at q (n,)."""
    placed = g.measure.place(*_frames(g, q))
    best = math.inf
    for body in g.scene.bodies():
        for s, t in zip(g.shapes, placed):
            if s.k > 0:
                best = min(best, g.measure.pair(s.geometry, t, body.geometry,
                                                body.transform)[0])
    return best


def self_distance(g: Guard, q: Array) -> float:
    """Return the least distance [m] of the self pairs the matrix checks at q (n,)."""
    placed = g.measure.place(*_frames(g, q))
    return min((g.measure.pair(g.shapes[a].geometry, placed[a], g.shapes[b].geometry,
                               placed[b])[0] for a, b in g.pairs), default=math.inf)


def jog(run: Run, linear: tuple[float, float, float], seconds: float,
        judge: bool = True) -> dict[str, Array]:
    """Jog the run by a base-frame twist for seconds; return time series per cycle.

    ``tip`` (k, 3) at the measured joints, ``scene_arm`` and ``scene_command`` the least
    scene distance of the arm and of the command [m], ``self_arm`` the self pairs' [m],
    ``states``. Without ``judge`` the distances are not measured (inf), as for the
    benchmark, which times the loop alone.
    """
    base = run.teleop.chain.base_frame
    return _drive(run, seconds, judge,
                  lambda t: TwistIn(t, t, base, linear, (0.0, 0.0, 0.0)))


def reach(run: Run, position: tuple[float, float, float], seconds: float) -> dict[str, Array]:
    """Send a pose target (the start's orientation) for seconds; time series as :func:`jog`."""
    tp = run.teleop
    quat = tuple(float(v) for v in matrix_to_quat(tp.kinematics.fk(run.arm.q).rotation))
    return _drive(run, seconds, True,
                  lambda t: PoseIn(t, t, tp.chain.base_frame, position, quat))  # type: ignore


def _drive(run: Run, seconds: float, judge: bool,
           target: Callable[[float], Any]) -> dict[str, Array]:
    """Run the cycles of seconds, each with the arm's joint states and target(t)."""
    tp, names = run.teleop, tuple(run.teleop.chain.joint_names)
    out: dict[str, list[Any]] = {k: [] for k in ('tip', 'scene_arm', 'scene_command',
                                                  'self_arm', 'states')}
    for _ in range(int(round(seconds / DT))):
        run.t += DT
        q = run.arm.advance(run.t)
        tp.handle(JointStateIn(run.t, names, tuple(q)))
        tp.handle(target(run.t))
        _step(run, out, q, judge)
    return {k: np.array(v) for k, v in out.items()}


def _step(run: Run, out: dict[str, list[Any]], q: Array, judge: bool = True) -> None:
    """Run one cycle, send its command to the arm and measure (``judge``)."""
    tp, g = run.teleop, run.guard
    result = tp.cycle(run.t)
    judge_scene = judge and bool(g.scene.objects)
    if result.command is not None:
        run.arm.command(run.t, list(tp.chain.joint_names), list(result.command))
        out['scene_command'].append(scene_distance(g, result.command) if judge_scene
                                    else math.inf)
    else:
        out['scene_command'].append(math.inf)
    out['tip'].append(tp.kinematics.fk(q).position)
    out['scene_arm'].append(scene_distance(g, q) if judge_scene else math.inf)
    out['self_arm'].append(self_distance(g, q) if judge else math.inf)
    out['states'].append(str(result.state))


def table_study(arm: str, mode: str = 'approach', lag: bool = False) -> dict[str, float]:
    """Return the table, along and off figures of one arm, mode and arm dynamics.

    ``least_arm_m``, ``least_command_m``: the least distance to the table of the arm and of
    the commands over the three jogs; ``stop_m`` where the jog down stopped; ``along`` and
    ``off``: the speed over the last second of each as a share of SPEED.
    """
    run = setup(arm, mode, lag)
    add_table(run)
    down = jog(run, (0.0, 0.0, -SPEED), 4.0)
    along = jog(run, (SPEED, 0.0, 0.0), 2.0)
    off = jog(run, (0.0, 0.0, SPEED), 2.0)

    def speed(series: dict[str, Array]) -> float:
        tip = series['tip'][-int(1.0 / DT) - 1:]
        return float(np.linalg.norm(tip[-1] - tip[0])) / 1.0 / SPEED

    scenes = [s for s in (down, along, off)]
    return {'least_arm_m': float(min(s['scene_arm'].min() for s in scenes)),
            'least_command_m': float(min(s['scene_command'].min() for s in scenes)),
            'stop_m': float(down['scene_arm'][-1]), 'along': speed(along), 'off': speed(off)}


def fold_study(arm: str, lag: bool = False) -> dict[str, float]:
    """Return, per fold target, the least distance [m] of the checked self pairs (4 s)."""
    out = {}
    for name, target in ARMS[arm][4].items():
        run = setup(arm, lag=lag)
        series = reach(run, target, 4.0)
        out[name] = float(series['self_arm'].min())
    return out


def study(progress: Any = None) -> list[dict[str, Any]]:
    """Return one row per arm, mode and arm dynamics: the table figures, and the folds'.

    The folds are run in the ``approach`` mode (the default) only.
    """
    rows = []
    for arm in ARMS:
        for lag in (False, True):
            for mode in ('approach', 'scale'):
                if progress:
                    progress(f'{arm} {mode} {"lagging" if lag else "ideal"} arm')
                row: dict[str, Any] = {'arm': arm, 'mode': mode,
                                       'dynamics': 'lag' if lag else 'ideal',
                                       **table_study(arm, mode, lag)}
                if mode == 'approach':
                    row.update({f'fold {k}': v for k, v in fold_study(arm, lag).items()})
                rows.append(row)
    return rows
