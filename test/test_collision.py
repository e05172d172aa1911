"""Collisions: the shapes, the distances, the allowed-collision matrix, the scene, the laws."""
import json
import math
import re
import time

import numpy as np
import pytest
from scipy.optimize import minimize

from fikm_ros.collision import damper, matrix
from fikm_ros.collision.guard import CollisionConfig, build_guard
from fikm_ros.collision.load import collision_guard
from fikm_ros.collision.scene import Scene, load_scene_file
from fikm_ros.errors import ConfigError, RobotFileError
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.robots import load_robot
from fikm_ros.sim import obstacles
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
from fikm_ros.teleop.inputs import CollisionObjectsIn
from fikm_ros.teleop.params import default_parameters

PANDA = EXAMPLE_ROBOTS / 'panda_description/urdf/panda.urdf'
UR5 = EXAMPLE_ROBOTS / 'ur_description/urdf/ur5_robot.urdf'


@pytest.fixture(scope='module')
def panda():
    chain = load_urdf(PANDA, 'panda_link0', 'panda_hand')
    guard, dropped = build_guard(chain, PANDA.read_text(), CollisionConfig(), PANDA.parent)
    return chain, guard, dropped


def box(name, position, scale, frame='', kind=1, action=0, orientation=(0, 0, 0, 1)):
    return {'ns': name, 'id': 0, 'type': kind, 'action': action, 'frame_id': frame,
            'position': position, 'orientation': orientation, 'scale': scale}


def hull_distance(a, b):
    """The distance between the convex hulls of point sets a (p, 3) and b (q, 3), by SLSQP
    on the weights of two convex combinations: independent of coal's GJK."""
    p, q = len(a), len(b)

    def f(w):
        d = a.T @ w[:p] - b.T @ w[p:]
        return float(d @ d)

    def grad(w):
        d = a.T @ w[:p] - b.T @ w[p:]
        return np.concatenate([2 * a @ d, -2 * b @ d])
    w0 = np.concatenate([np.full(p, 1 / p), np.full(q, 1 / q)])
    cons = [{'type': 'eq', 'fun': lambda w: w[:p].sum() - 1},
            {'type': 'eq', 'fun': lambda w: w[p:].sum() - 1}]
    res = minimize(f, w0, jac=grad, bounds=[(0, 1)] * (p + q), constraints=cons,
                   method='SLSQP', options={'ftol': 1e-14, 'maxiter': 500})
    return math.sqrt(max(res.fun, 0.0))


def world_points(shape, transform):
    return (transform[:3, :3] @ shape.points.T).T + transform[:3, 3]


def test_panda_shapes_cover_the_chain_the_hand_and_the_fingers(panda):
    _, guard, _ = panda
    links = {s.link for s in guard.shapes}
    assert links == {f'panda_link{i}' for i in range(8)} | {
        'panda_hand', 'panda_leftfinger', 'panda_rightfinger'}
    assert {s.kind for s in guard.shapes} == {'mesh', 'box'}
    # the hand is fixed to the last joint's frame; the fingers too (off the chain, at 0)
    assert {s.k for s in guard.shapes if s.link in ('panda_hand', 'panda_leftfinger')} == {7}


class MujocoDistances:
    """MuJoCo's own GJK on the same hulls, each shape on a mocap body: an independent judge."""

    def __init__(self, shapes):
        import mujoco
        self.mujoco = mujoco
        spec = mujoco.MjSpec()
        for i, shape in enumerate(shapes):
            spec.add_mesh(name=f'm{i}', uservert=np.asarray(shape.points, float).ravel().tolist())
            body = spec.worldbody.add_body(name=f'b{i}', mocap=True)
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f'm{i}', contype=0,
                          conaffinity=0)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)

    def distance(self, i, ti, j, tj):
        """The distance between shapes i and j placed at the 4x4 transforms ti and tj [m]."""
        quat = np.empty(4)
        for k, t in ((i, ti), (j, tj)):
            self.data.mocap_pos[k] = t[:3, 3]
            self.mujoco.mju_mat2Quat(quat, np.ascontiguousarray(t[:3, :3]).ravel())
            self.data.mocap_quat[k] = quat
        self.mujoco.mj_kinematics(self.model, self.data)
        return self.mujoco.mj_geomDistance(self.model, self.data, i, j, 10.0, None)


def test_distances_agree_with_an_independent_computation(panda):
    """coal's distances against MuJoCo's on the same hulls (40 random configurations, a pair
    and a shape to the table each) and, on three, against SLSQP on the hull vertices, to 1 mm."""
    chain, guard, _ = panda
    rng = np.random.default_rng(3)
    scene = Scene()
    scene.apply([box('table', (0.5, 0.0, 0.05), (0.6, 0.8, 0.1))], lambda f: np.eye(4))
    table = scene.bodies()[0]
    judge = MujocoDistances(list(guard.shapes) + [table])
    checked = 0
    while checked < 40:
        q = rng.uniform(chain.lower, chain.upper)
        placed = guard.measure.place(*obstacles._frames(guard, q))
        a, b = guard.pairs[rng.integers(len(guard.pairs))]
        sa, sb = guard.shapes[a], guard.shapes[b]
        d, pa, pb, normal = guard.measure.pair(sa.geometry, placed[a], sb.geometry, placed[b])
        if not 0.0 < d < 0.3:
            continue
        assert abs(d - judge.distance(a, placed[a], b, placed[b])) < 1e-3, (sa.link, sb.link)
        if checked < 3:
            want = hull_distance(world_points(sa, placed[a]), world_points(sb, placed[b]))
            assert abs(d - want) < 1e-3, (sa.link, sb.link, d, want)
        assert abs(np.linalg.norm(pb - pa) - d) < 1e-6 and abs(np.linalg.norm(normal) - 1) < 1e-9
        s = int(rng.integers(len(guard.shapes)))
        d, *_ = guard.measure.pair(guard.shapes[s].geometry, placed[s], table.geometry,
                                   table.transform)
        if d > 0:
            want = judge.distance(s, placed[s], len(guard.shapes), table.transform)
            assert abs(d - want) < 1e-3, (guard.shapes[s].link, d, want)
        checked += 1


def test_broad_phase_never_drops_a_pair_that_needs_measuring(panda):
    """Every pair the broad phase leaves out is farther than detection, or cannot come within
    its bound with the step."""
    chain, guard, _ = panda
    rng = np.random.default_rng(5)
    guard.scene.apply([box('t', (0.4, 0.0, 0.1), (0.6, 0.8, 0.1)),
                       box('w', (0.0, 0.5, 0.5), (1.0, 0.05, 1.0))],
                      guard.frames.lookup(chain.home))
    try:
        for _ in range(40):
            q = rng.uniform(chain.lower, chain.upper)
            step = rng.normal(0, 0.01, chain.n)
            hits, origins, axes, least = guard._candidates(q, step, 0.02)
            measured = set() if hits is None else set(zip(hits.a.tolist(), hits.b.tolist()))
            for n in guard.measure.near(guard.measure.place(*obstacles._frames(guard, q)),
                                        guard.scene.bodies(), 0.1):
                if (n.a, n.b) not in measured:
                    gap = n.distance - (0.02 if n.b >= len(guard.shapes) else 0.01) - 1e-3
                    allowed = damper.allowed_approach(gap, 10.0, 2.0, 0.02)
                    rows = guard.measure.rate_row(n, origins, axes, guard._prismatic)
                    assert rows @ step >= -allowed - 1e-12
    finally:
        guard.scene.apply([{'action': 3}], guard.frames.lookup(chain.home))


def test_matrix_reasons_and_cache(panda, tmp_path, monkeypatch):
    chain, guard, dropped = panda
    assert dropped[('panda_link0', 'panda_link1')] == 'adjacent'
    assert dropped[('panda_hand', 'panda_link7')] == 'adjacent'  # through link8, no shape
    assert dropped[('panda_leftfinger', 'panda_rightfinger')] == 'default'
    assert set(dropped.values()) <= {'adjacent', 'default', 'never', 'always'}
    # 'never' holds on configurations the matrix did not sample
    never = {p for p, why in dropped.items() if why == 'never'}
    pairs = [(i, j) for i in range(len(guard.shapes)) for j in range(i + 1, len(guard.shapes))
             if matrix._pair(guard.shapes[i].link, guard.shapes[j].link) in never]
    rng = np.random.default_rng(99)
    for q in rng.uniform(chain.lower, chain.upper, size=(300, chain.n)):
        assert not matrix.contacts(chain, guard.shapes, pairs, q)
    # the hand can reach the base: that pair is checked
    assert ('panda_hand', 'panda_link0') not in dropped
    monkeypatch.setenv('XDG_CACHE_HOME', str(tmp_path))
    started = time.perf_counter()
    build_guard(chain, PANDA.read_text(), CollisionConfig(), PANDA.parent)
    first = time.perf_counter() - started
    files = list((tmp_path / 'fikm_ros').glob('acm-*.json'))
    assert len(files) == 1
    cached = {(a, b): why for a, b, why in json.loads(files[0].read_text())}
    assert cached == dropped
    started = time.perf_counter()
    again, _ = build_guard(chain, PANDA.read_text(), CollisionConfig(), PANDA.parent,
                           allow=[('panda_hand', 'panda_link0')])
    assert time.perf_counter() - started < first / 3
    assert ('panda_hand', 'panda_link0') not in {
        matrix._pair(again.shapes[i].link, again.shapes[j].link) for i, j in again.pairs}


def test_missing_collision_mesh_names_link_and_file(tmp_path, monkeypatch):
    monkeypatch.setenv('ROS_PACKAGE_PATH', str(EXAMPLE_ROBOTS.parent))  # the package, by path
    text = PANDA.read_text().replace('collision/link3.stl', 'collision/nope.stl')
    path = tmp_path / 'panda.urdf'
    path.write_text(text)
    p = {**default_parameters('fikm_node'), 'robot': str(path), 'base_link': 'panda_link0',
         'tip_link': 'panda_hand'}
    chain = load_robot(str(path), 'panda_link0', 'panda_hand')
    with pytest.raises(RobotFileError, match=r"link 'panda_link3': collision mesh .*nope.stl "
                                             'not found'):
        collision_guard(p, chain)
    assert collision_guard({**p, 'collision': 'false'}, chain) is None


def test_dh_robots_capsules_only_when_asked():
    chain = load_robot('arm_7dof')
    p = {**default_parameters('fikm_node'), 'robot': 'arm_7dof'}
    assert collision_guard(p, chain) is None  # auto: the paper's robots run as the paper's
    guard = collision_guard({**p, 'collision': 'true'}, chain)
    assert guard is not None and {s.kind for s in guard.shapes} <= {'capsule', 'sphere'}
    assert guard.pairs  # non-adjacent links are checked
    with pytest.raises(ConfigError, match='collision = '):
        collision_guard({**p, 'collision': 'maybe'}, chain)


@pytest.mark.parametrize('marker, why', [
    (box('a', (0, 0, 0), (1, 1, 1), frame='nowhere'), "frame_id 'nowhere' is not a frame"),
    (box('b', (0, math.nan, 0), (1, 1, 1)), 'position must be 3 finite numbers'),
    (box('c', (0, 0, 0), (1, 0, 1)), 'scale .* must be > 0'),
    (box('d', (0, 0, 0), (1, 1, 1), kind=0), 'type 0 is not supported'),
    (box('e', (0, 0, 0), (1, 2, 1), kind=2), 'ellipsoid'),
    (box('f', (0, 0, 0), (1, 1, 1), orientation=(0, 0, 0, 0)), 'all zeros'),
    (box('g', (0, 0, 0), (1, 1, 1), action=7), 'action 7'),
])
def test_bad_markers_are_refused_and_the_rest_taken(marker, why):
    scene = Scene()
    good = box('good', (1, 0, 0), (0.1, 0.1, 0.1))
    refused = scene.apply([marker, good], lambda f: np.eye(4) if f in ('', 'base') else None)
    assert len(refused) == 1 and re.search(why, refused[0]), refused
    assert refused[0].startswith(f'marker {marker["ns"]}/0')
    assert list(scene.objects) == ['good/0']


def test_markers_add_modify_delete(panda):
    chain, guard, _ = panda
    scene = Scene()
    pose = guard.frames.lookup(chain.home)
    scene.apply([box('t', (0, 0, 0), (1, 1, 1)), box('s', (1, 0, 0), (0.2, 0.2, 0.2), kind=2),
                 box('c', (0, 1, 0), (0.2, 0.2, 0.5), kind=3)], pose)
    assert [o.kind for o in scene.bodies()] == ['cylinder', 'sphere', 'box']
    scene.apply([box('t', (0, 0, 2), (1, 1, 1))], pose)  # ADD again: MODIFY
    assert scene.objects['t/0'].transform[2, 3] == 2
    scene.apply([{'ns': 's', 'id': 0, 'action': 2}], pose)
    assert sorted(scene.objects) == ['c/0', 't/0']
    scene.apply([{'action': 3}], pose)
    assert not scene.objects
    # a frame of the model: the hand, placed where it is now
    scene.apply([box('h', (0, 0, 0.1), (0.1, 0.1, 0.1), frame='panda_hand')], pose)
    hand = guard.frames.pose('panda_hand', chain.home)
    assert np.allclose(scene.objects['h/0'].transform[:3, 3],
                       hand.position + hand.rotation @ [0, 0, 0.1])


def test_scene_file(tmp_path):
    path = tmp_path / 'cell.yaml'
    path.write_text('objects:\n  - {ns: table, type: CUBE, position: [0.5, 0, -0.05], '
                    'scale: [1, 1, 0.1]}\n')
    markers = load_scene_file(path)
    scene = Scene()
    assert scene.apply(markers, lambda f: np.eye(4)) == []
    assert scene.bodies()[0].kind == 'box'
    path.write_text('table: 1\n')
    with pytest.raises(ConfigError, match='needs a list "objects:"'):
        load_scene_file(path)


def test_projection_keeps_along_and_away_and_removes_only_the_approach():
    g = np.array([[0.0, 0.0, 1.0]])  # d' = q3'
    out = np.empty(3)
    wanted = np.array([0.01, 0.02, -0.03])
    damper.project(wanted, g, g.copy(), np.array([0.005]), out)
    assert np.allclose(out, [0.01, 0.02, -0.005])  # only the approach is cut, to its bound
    away = np.array([0.01, 0.0, 0.03])
    damper.project(away, g, g.copy(), np.array([0.0]), out)
    assert np.array_equal(out, away)
    # two constraints: the result is feasible and nearest (KKT)
    rows = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
    damper.project(np.array([-0.02, -0.02, -0.02]), rows, rows.copy(), np.zeros(2), out)
    assert np.all(rows @ out >= -1e-12)
    assert np.linalg.norm(out - [-0.02, -0.02, -0.02]) <= np.linalg.norm(
        np.zeros(3) - [-0.02, -0.02, -0.02]) + 1e-12


def test_inside_the_minimum_the_arm_may_move_out_but_not_in():
    rows = np.array([[0.0, 1.0]])
    jac = np.eye(2)
    out, limited, _, _ = damper.approach_step(np.array([0.0, 0.01]), rows, np.array([-0.005]),
                                              jac, np.ones(2), 0.02, 10.0, 2.0, 1e-4)
    assert not limited and np.allclose(out, [0.0, 0.01])
    out, limited, blocked, _ = damper.approach_step(np.array([0.0, -0.01]), rows,
                                                    np.array([-0.005]), jac, np.ones(2), 0.02,
                                                    10.0, 2.0, 1e-4)
    assert limited and blocked and abs(out[1]) < 1e-12


def test_moveit_scale_law():
    assert damper.scale_factor(np.array([0.02]), np.array([0.02])) == 1.0
    assert damper.scale_factor(np.array([0.0]), np.array([0.02])) == 0.0
    assert math.isclose(damper.scale_factor(np.array([0.01]), np.array([0.02])),
                        math.exp(-math.log(1000) / 2))


@pytest.mark.parametrize('arm', ['panda', 'ur5'])
@pytest.mark.parametrize('lag', [False, True], ids=['ideal', 'lagging'])
def test_table_along_off(arm, lag):
    """Jogging at 5 cm/s: stops between 2 and 2.5 cm from the table, never inside (arm and
    command), and keeps 90 % of the speed along and off it; MoveIt's law gets stuck."""
    ours = obstacles.table_study(arm, 'approach', lag)
    assert ours['least_arm_m'] >= 0.02 and ours['least_command_m'] >= 0.02, ours
    assert 0.02 <= ours['stop_m'] <= 0.025, ours
    assert ours['along'] >= 0.9 and ours['off'] >= 0.9, ours
    scale = obstacles.table_study(arm, 'scale', lag)
    assert scale['along'] < 0.1 and scale['least_arm_m'] < 0.02  # the reported behaviour


@pytest.mark.parametrize('arm', ['panda', 'ur5'])
def test_pose_that_folds_the_arm_stays_clear_of_itself(arm):
    for name, least in obstacles.fold_study(arm, lag=True).items():
        assert least >= 0.01, (name, least)


def test_an_object_that_appears_in_the_band_stops_the_arm():
    """A box put 3 cm ahead of an arm jogging at 20 cm/s: it stops as its limits allow, says
    so, and never enters the minimum distance."""
    run = obstacles.setup('panda')
    obstacles.jog(run, (0.2, 0.0, 0.0), 0.5)
    tip = run.teleop.kinematics.fk(run.arm.q).position
    g = run.guard
    placed = g.measure.place(*obstacles._frames(g, run.arm.q))
    front = max(float(((t[:3, :3] @ s.points.T).T + t[:3, 3])[:, 0].max())
                for s, t in zip(g.shapes, placed) if s.k == 7)
    wall = box('wall', (front + 0.03 + 0.025, tip[1], tip[2]), (0.05, 0.6, 0.6))
    assert run.teleop.handle(CollisionObjectsIn(run.t, (wall,))) is None
    series = obstacles.jog(run, (0.2, 0.0, 0.0), 1.0)
    assert series['scene_arm'].min() >= 0.02 and series['scene_command'].min() >= 0.02
    assert 'OBSTACLE' in set(series['states'])
    speed = np.linalg.norm(np.diff(series['tip'], axis=0), axis=1)[-10:] / obstacles.DT
    assert speed.max() < 0.005


def test_the_view_draws_the_scene_and_marks_the_nearest_object():
    """fikm_view's obstacles: the node's markers drawn, the nearest pair's object red."""
    import viser

    from fikm_ros.kinematics.frames import Frames
    from fikm_ros.view.obstacles import NEAREST, OBJECT, Obstacles
    server = viser.ViserServer(port=0, verbose=False)
    try:
        view = Obstacles(server, Frames(load_robot('arm_7dof')))
        refused = view.apply([box('table', (0.2, -0.6, 0.25), (0.4, 0.4, 0.1)),
                              box('ball', (0, 0, 1), (0.1, 0.1, 0.1), kind=2),
                              box('bad', (0, 0, 0), (1, 1, 1), frame='nowhere')], None)
        assert len(refused) == 1 and 'nowhere' in refused[0]
        assert sorted(view._handles) == ['ball/0', 'table/0']
        assert tuple(view._handles['table/0'].color) == OBJECT
        view.nearest('link7 - table/0', 0.021)
        assert tuple(view._handles['table/0'].color) == NEAREST
        assert view.label.visible and view.label.text == 'link7 - table/0: 2.1 cm'
        view.apply([{'ns': 'table', 'id': 0, 'action': 2}], None)
        assert sorted(view._handles) == ['ball/0']
        view.nearest('', float('nan'))
        assert not view.label.visible
    finally:
        server.stop()


def test_the_bundled_scene_file_loads_for_the_panda():
    from fikm_ros.paths import config_dir
    chain = load_urdf(PANDA, 'panda_link0', 'panda_hand')
    p = {**default_parameters('fikm_node'), 'robot': str(PANDA), 'base_link': 'panda_link0',
         'tip_link': 'panda_hand',
         'collision_scene_file': str(config_dir() / 'scenes' / 'panda_bench.yaml')}
    guard = collision_guard(p, chain)
    assert sorted(guard.scene.objects) == ['bench/0', 'bin/0', 'wall/0']
    assert guard.scene.objects['bin/0'].kind == 'cylinder'
    with pytest.raises(ConfigError, match='cannot read'):
        collision_guard({**p, 'collision_scene_file': '/nonexistent.yaml'}, chain)
