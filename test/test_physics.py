"""The physics arm: the URDF in MuJoCo, its servos, gravity, torque limits and contacts."""
import math

import numpy as np
import pytest

from fikm_ros.errors import ConfigError, RobotFileError
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.nodes.sim_arm_node import physics_arm
from fikm_ros.robots import load_robot
from fikm_ros.sim import obstacles
from fikm_ros.sim.arm import SimArm
from fikm_ros.sim.physics import SATURATION_RAD, PhysicsArm
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
from fikm_ros.teleop.inputs import JointStateIn, PoseIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop


def arm(name, **kw):
    path, base, tool, q0, _ = obstacles.ARMS[name]
    file = EXAMPLE_ROBOTS / path
    chain = load_urdf(file, base, tool)
    return chain, PhysicsArm(chain, file.read_text(), file.parent, np.array(q0), **kw), \
        np.array(q0)


@pytest.mark.parametrize('name', ['panda', 'ur5'])
def test_servos_hold_and_step(name):
    chain, body, q0 = arm(name)
    efforts = body._efforts()
    assert np.allclose(body.kp, efforts / SATURATION_RAD)
    assert np.all(body.bandwidth_hz() > 3.0) and np.all(body.kd > 0)
    body.step(1.0)
    assert np.abs(body.q - q0).max() < 1e-6  # gravity compensated: it holds
    target = q0 + 0.05
    body.set_target(target)
    body.step(1.0)
    assert np.abs(body.q - target).max() < 0.01
    assert np.all(np.abs(body.effort) <= efforts + 1e-9)  # torque limited by <limit effort>


def test_without_gravity_compensation_the_servos_sag():
    _, body, q0 = arm('panda', gravity_compensation=False)
    body.step(2.0)
    assert 0.002 < np.abs(body.q - q0).max() < 0.1


def test_the_loop_settles_on_the_measured_pose_despite_the_sag():
    """gravity_compensation false: a held pose target settles within 1 mm (settle_gain)."""
    chain, body, q0 = arm('panda', gravity_compensation=False)
    sim = SimArm(chain, q0, 'physics', physics=body)
    p = {**default_parameters('fikm_node'), 'collision': 'false'}
    teleop = Teleop(chain, teleop_config(p, chain))
    goal = Kinematics(chain).fk(q0)
    goal_pos = goal.position + [0.05, 0.0, -0.05]
    from fikm_ros.kinematics.transforms import matrix_to_quat
    quat = tuple(float(v) for v in matrix_to_quat(goal.rotation))
    names = tuple(chain.joint_names)
    t = 1.0
    for _ in range(400):  # 8 s
        t += 0.02
        q = sim.advance(t)
        teleop.handle(JointStateIn(t, names, tuple(q)))
        teleop.handle(PoseIn(t, t, chain.base_frame, tuple(goal_pos), quat))
        out = teleop.cycle(t)
        if out.command is not None:
            sim.command(t, list(names), list(out.command))
    tip = Kinematics(chain).fk(sim.q).position
    assert np.linalg.norm(tip - goal_pos) < 1e-3


def test_the_table_is_physical_and_the_collision_stage_never_touches_it():
    """Driven into a static box the arm stops on it (contacts); jogged onto it by fikm_node
    it stops 2 cm above, with no contact: MuJoCo as the independent judge."""
    chain, body, q0 = arm('panda')
    run = obstacles.setup('panda')
    obstacles.add_table(run)
    body.set_scene(run.guard.scene.bodies())
    target = q0.copy()
    target[1] += 0.6
    target[3] += 0.3
    body.set_target(target)
    body.step(2.0)
    scene, depth, _, _ = body.contacts()
    assert scene > 0 and depth < 0.01  # on the table (MuJoCo's soft contact), not through it
    for name in ('panda', 'ur5'):
        run = obstacles.setup(name, physics=True)
        obstacles.add_table(run)
        run.arm.physics.set_scene(run.guard.scene.bodies())
        touches = []
        advance = run.arm.advance

        def watched(t, advance=advance, run=run, touches=touches):
            q = advance(t)
            touches.append(run.arm.physics.contacts()[0])
            return q
        run.arm.advance = watched
        down = obstacles.jog(run, (0.0, 0.0, -obstacles.SPEED), 4.0)
        along = obstacles.jog(run, (obstacles.SPEED, 0.0, 0.0), 2.0)
        assert max(touches) == 0, name
        assert down['scene_arm'].min() >= 0.02
        moved = np.linalg.norm(along['tip'][-1] - along['tip'][-51])
        assert moved >= 0.9 * obstacles.SPEED


def test_a_dh_robot_loads_and_a_missing_mesh_is_refused(tmp_path, monkeypatch):
    """A DH robot: cylinders of water along its links (4 cm), not touching each other."""
    monkeypatch.setenv('ROS_PACKAGE_PATH', str(EXAMPLE_ROBOTS.parent))
    p = {**default_parameters('sim_arm_node'), 'robot': 'arm_7dof', 'dynamics': 'physics'}
    chain = load_robot('arm_7dof')
    body = physics_arm(p, chain, chain.home, None)
    masses = [body.model.body(f'{j}_link').mass[0] for j in chain.joint_names]
    assert min(masses) > 0.1  # a ball where two joints meet, a cylinder along a link
    body.step(0.5)
    assert body.contacts()[2] == 0 and np.abs(body.q - chain.home).max() < 1e-6
    text = (EXAMPLE_ROBOTS / 'ur_description/urdf/ur5_robot.urdf').read_text()
    bad = tmp_path / 'ur5.urdf'
    bad.write_text(text.replace('upperarm.stl', 'nope.stl'))
    chain = load_urdf(bad, 'base_link', 'tool0')
    with pytest.raises(RobotFileError, match='nope.stl not found'):
        PhysicsArm(chain, bad.read_text(), tmp_path, chain.home)
    with pytest.raises(ConfigError, match='servo_kp'):
        PhysicsArm(chain, text, (EXAMPLE_ROBOTS / 'ur_description/urdf'), chain.home,
                   kp=(1.0, 2.0))
    assert math.isfinite(SATURATION_RAD)


def test_a_dh_robot_on_physics_meets_the_lag_targets():
    """fikm lag --arm physics: the DH robots with bodies from their links, each cell judged
    with the arm's lag fitted from a step response."""
    from fikm_ros.sim.lag import matrix, physics_lag
    from fikm_ros.sim.simulate import prepare
    cells = matrix(('arm7_line_2s', 'planar2_step'), physics=True)
    assert len(cells) == 6
    assert all(all(c.ok.values()) for c in cells), [c for c in cells if not all(c.ok.values())]
    assert 0.03 < physics_lag(prepare('arm7_line_2s')) < 0.2


def test_fikm_sim_on_physics(capsys):
    from fikm_ros.cli.main import main
    assert main(['sim', '--scenario', 'arm7_line_5s', '--arm', 'physics', '--loop',
                 'commanded', '--iterations', '50', '--json']) == 0
    row = __import__('json').loads(capsys.readouterr().out)
    row = row[0] if isinstance(row, list) else row
    assert row['e_avg_cm'] < 1.5 and row['e_ss_cm'] < 0.1, row  # it tracks, and settles


@pytest.mark.parametrize('robot', ['panda', 'ur5'])
def test_the_lag_matrix_on_the_physics_panda_and_ur5(robot):
    """fikm lag --arm physics --robot: Table III's line at its three speeds and the half
    circle, scaled to the arm; every cell meets the targets with the node's defaults, and
    the node's arm_latency_s is the transport both ways, its arm_lag_s most of the lag
    fitted from a step response (the servo is of second order)."""
    from fikm_ros.sim.lag import matrix
    cells = matrix(physics=True, robot=robot)
    assert len(cells) == 12
    assert all(all(c.ok.values()) for c in cells), [c for c in cells if not all(c.ok.values())]
    for c in cells[1::3] + cells[2::3]:  # the physics arms, latency 0 and 0.05 s
        assert 0.03 < c.tau_s < 0.12, c
        assert abs(c.arm_latency_s - 2 * c.latency_s) < 0.005, c
        assert 0.5 * c.tau_s < c.arm_lag_s < c.tau_s, c


def test_scaled_scenarios_keep_table_iii_speeds():
    from fikm_ros.kinematics.fk import Kinematics
    from fikm_ros.sim.scaled import SOURCES, prepare_scaled
    speeds = {'line_10s': 0.0935, 'line_5s': 0.187, 'line_2s': 0.4675, 'curve': 0.0789}
    for name in SOURCES:
        prep = prepare_scaled('panda', name)
        sc = prep.scenario
        assert sc.length / sc.duration == pytest.approx(speeds[name], rel=0.01), name
        tip = Kinematics(prep.chain).fk(prep.q0)
        assert np.linalg.norm(tip.position - sc.points[0]) < 1e-3
        assert np.allclose(tip.rotation, prep.rotation)
    with pytest.raises(ConfigError, match='no scaled scenario'):
        prepare_scaled('panda', 'planar2_step')


def test_torque_saturation_does_not_make_the_loop_oscillate():
    """fikm payload: a fast line with a payload the controller does not know. At the rated
    3 kg no servo saturates and the tip closes in; at 15 kg the servos saturate and the arm
    cannot hold it, but the loop's commands stay steady (it does not oscillate)."""
    from fikm_ros.sim.payload import payload_run
    rated, heavy = payload_run(3.0), payload_run(15.0)
    n = 7
    assert rated.saturated_cycles == 0 and rated.e_end < 0.005 and rated.arm_turns <= 2
    assert heavy.saturated_cycles > 200 and heavy.e_end > 0.1
    assert rated.command_reversals <= 2 * n and heavy.command_reversals <= 2 * n


def test_the_saturated_servos_are_named():
    from fikm_ros.sim.payload import payload_urdf
    path, base, tool, q0, _ = obstacles.ARMS['panda']
    file = EXAMPLE_ROBOTS / path
    chain = load_urdf(file, base, tool)
    body = PhysicsArm(chain, payload_urdf(file.read_text(), tool, 30.0), file.parent,
                      np.array(q0), gravity_compensation=False)
    assert body.saturated() == []  # at rest at the start, before a step
    body.step(0.05)
    assert 'panda_joint2' in body.saturated()


def test_fikm_payload_and_lag_robot(capsys):
    import json

    from fikm_ros.cli.main import main
    assert main(['payload', '--mass', '3', '--json']) == 0
    row, = json.loads(capsys.readouterr().out)
    assert row['mass_kg'] == 3.0 and row['saturated_cycles'] == 0
    assert main(['payload', '--mass', '0']) == 2
    assert '--mass 0: a payload is > 0 kg' in capsys.readouterr().err
    assert main(['lag', '--robot', 'ur5', '--scenario', 'curve', '--json']) == 0
    cells = json.loads(capsys.readouterr().out)
    assert [c['scenario'] for c in cells] == ['ur5_curve'] * 5 and all(
        all(c['ok'].values()) for c in cells)


def test_target_player_prepares_what_the_demo_prepares():
    """By name or by the URDF's path (as LiveRun hands it on), the same start and rotation."""
    from fikm_ros.sim.scaled import prepare_any
    by_name = prepare_any('line_5s', 'panda')
    by_path = prepare_any(by_name.scenario.name, str(by_name.urdf),
                          by_name.chain.base_frame, by_name.chain.tip_frame)
    assert np.array_equal(by_name.q0, by_path.q0)
    assert np.array_equal(by_name.rotation, by_path.rotation)


def test_a_recorded_physics_run_carries_its_contacts(tmp_path):
    """fikm sim --arm physics --record: the contacts and saturation in a metadata record;
    the run replays exactly."""
    from fikm_ros.cli.main import main
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.sim_record import PHYSICS_METADATA
    path = tmp_path / 'physics.mcap'
    assert main(['sim', '--scenario', 'planar2_step', '--arm', 'physics', '--loop',
                 'commanded', '--record', str(path)]) == 0
    record = read_bag(path).metadata[PHYSICS_METADATA]
    assert record['scene_contacts_max'] == '0' and record['self_contacts_max'] == '0'
    assert int(record['saturated_cycles']) >= 0 and float(record['scene_penetration_max_m']) == 0
    assert main(['replay', str(path)]) == 0
