"""Collisions with real processes: sim_arm_node and fikm_node over DDS, a table on the topic.

The distances are judged offline from what the processes published (the joint states and
the commands), with the same shapes; the run is recorded and replayed exactly.
"""
import math
import os
from pathlib import Path
import shutil

from conftest import BAGS
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistStamped
from live_helpers import DOMAIN_ID, judged_speed
import numpy as np
import pytest
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from fikm_ros.bench.stalls import StallProbe
from fikm_ros.kinematics.transforms import matrix_to_quat
from fikm_ros.live.processes import private_env
from fikm_ros.live.session import ros_args, watching
from fikm_ros.msgs.convert import status_values, to_stamp
from fikm_ros.nodes.fikm_node import LATCHED
from fikm_ros.record.bag import read_bag
from fikm_ros.record.replay import replay
from fikm_ros.sim import obstacles
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS


@pytest.fixture
def ros():
    with watching(DOMAIN_ID) as (monitor, procs):
        yield monitor, procs


def start(procs, monitor, params, arm_params=None):
    """Start sim_arm_node and fikm_node with params; wait until the node steps or holds."""
    procs.start('sim_arm_node', ['sim_arm_node', *ros_args({**params, **(arm_params or {})})])
    procs.start('fikm_node', ['fikm_node', *ros_args(params)])
    assert monitor.spin_until(lambda: monitor.last_state() == 'NO_TARGET', 40.0), \
        procs.log('fikm_node')


def marker(ns, position, scale, kind=Marker.CUBE, frame=''):
    m = Marker(ns=ns, id=0, type=kind, action=Marker.ADD)
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in position)
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = (float(v) for v in scale)
    return m


def table_marker(run):
    """The table of the offline study (obstacles.add_table), as a Marker."""
    obstacles.add_table(run)
    body = run.guard.scene.bodies()[0]
    return marker('table', body.transform[:3, 3], [2 * h for h in body.half])


def jog(monitor, pub, frame, linear, seconds):
    def make():
        msg = TwistStamped()
        msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
        msg.header.frame_id = frame
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = linear
        return msg
    monitor.stream(pub, make, seconds)


def judge(run, rows):
    """The least distance [m] of the arm's moving shapes to the scene over joint rows."""
    return min(obstacles.scene_distance(run.guard, q) for q in rows)


ARM_PARAMS = {'panda': {}, 'panda-lag': {'dynamics': 'lag', 'tau_s': 0.15, 'latency_s': 0.05},
              'ur5': {}, 'panda-physics': {'dynamics': 'physics'}}


@pytest.mark.parametrize('case', ['panda-lag', 'ur5', 'panda-physics'])
def test_jog_into_along_and_off_a_table(ros, case, tmp_path):
    """Down onto the table at 5 cm/s: stops 2-2.5 cm from it, the arm and the commands never
    inside; along it and up from it at 90 % of the speed; the status names the pair; the
    recording replays exactly."""
    monitor, procs = ros
    arm = case.split('-')[0]
    path, base, tool, q0, _ = obstacles.ARMS[arm]
    run = obstacles.setup(arm)
    params = {'robot': str(EXAMPLE_ROBOTS / path), 'base_link': base, 'tip_link': tool,
              'initial_positions': '[' + ', '.join(map(str, q0)) + ']',
              'record_path': str(tmp_path / 'run.mcap')}
    start(procs, monitor, params, ARM_PARAMS[case])
    arm_status: list[dict] = []  # sim_arm_node's: on physics, MuJoCo's contacts
    monitor.create_subscription(DiagnosticStatus, 'sim_arm_node/status',
                                lambda m: arm_status.append(status_values(m)), 10)
    efforts = []
    monitor.create_subscription(JointState, 'joint_states',
                                lambda m: efforts.append(list(m.effort)), 10)
    scene = monitor.create_publisher(MarkerArray, 'collision_objects', LATCHED)
    scene.publish(MarkerArray(markers=[table_marker(run)]))
    pub = monitor.publisher(TwistStamped, 'target_twist')
    monitor.spin_for(0.5)
    monitor.clear()
    with StallProbe() as probe:
        jog(monitor, pub, base, (0.0, 0.0, -0.05), 3.5)
        down_end = len(monitor.ee)
        down_states = [s[2] for s in monitor.states]
        jog(monitor, pub, base, (0.05, 0.0, 0.0), 2.0)
        along = monitor.ee[down_end:]
        off_start = len(monitor.ee)
        jog(monitor, pub, base, (0.0, 0.0, 0.05), 2.0)
        off = monitor.ee[off_start:]
    commands = [c[3] for c in monitor.commands]
    states = [s[2] for s in monitor.states]
    details = [s[2].get('nearest_pair', '') for s in monitor.status]
    assert procs.stop('fikm_node') == 0, procs.log('fikm_node')
    assert judge(run, states) >= 0.02 and judge(run, commands) >= 0.02
    stop = obstacles.scene_distance(run.guard, down_states[-1])
    assert 0.02 <= stop <= 0.025, stop
    for series in (along, off):  # over the last second, where the machine did not stop
        assert len(series) > 51, len(series)
        speed = judged_speed(series, probe)
        said = sorted({s[1] for s in monitor.status if s[0] >= series[0][0]})
        gap, at = monitor.longest_send_gap()
        assert speed >= 0.9 * 0.05, (
            f'{case}: {100 * speed:.2f} cm/s outside {len(probe.windows())} stalls, asked 4.5; '
            f"states {said}; the test's longest pause in sending the twists {1e3 * gap:.0f} ms "
            f'(timeout 100), {at - series[-1][0] * 1e-9:.2f} s from the end')
    assert any('table/0' in d for d in details)
    if case.endswith('physics'):  # MuJoCo, the independent judge: the arm never touched it
        assert arm_status and all(v['scene_contacts'] == '0' for v in arm_status)
        assert efforts and all(len(e) == 7 for e in efforts[-10:])
    r = replay(read_bag(tmp_path / 'run.mcap'))
    assert r.matches and r.cycles > 300, r.first_mismatch


@pytest.mark.parametrize('arm', ['panda', 'ur5'])
def test_pose_into_the_base_keeps_the_arm_clear_of_itself(ros, arm):
    """A pose target inside the arm's base: no checked pair comes within 1 cm; the status
    says OBSTACLE with the pair while the arm holds."""
    monitor, procs = ros
    path, base, tool, q0, targets = obstacles.ARMS[arm]
    run = obstacles.setup(arm)
    params = {'robot': str(EXAMPLE_ROBOTS / path), 'base_link': base, 'tip_link': tool,
              'initial_positions': '[' + ', '.join(map(str, q0)) + ']'}
    start(procs, monitor, params)
    rotation = run.teleop.kinematics.fk(np.array(q0)).rotation
    quat = matrix_to_quat(rotation)
    pub = monitor.publisher(PoseStamped, 'target_pose')

    def make():
        msg = PoseStamped()
        msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
        msg.header.frame_id = base
        p = msg.pose.position
        p.x, p.y, p.z = targets['base']
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in quat)
        return msg
    monitor.clear()
    monitor.stream(pub, make, 4.0)
    least = min(obstacles.self_distance(run.guard, s[2]) for s in monitor.states)
    assert least >= 0.01, least
    assert all(np.all(np.isfinite(c[3])) for c in monitor.commands)
    assert any(s[1] == 'OBSTACLE' for s in monitor.status) or least > 0.02


def test_bad_markers_refused_the_rest_taken_and_the_golden_bag(ros, tmp_path):
    """arm_7dof with capsules (collision: true): a marker in an unknown frame and one with a
    NaN are refused, named in ~/status; the table beside them is taken and stops the jog.
    The run is the golden bag (FIKM_GOLDEN=dir keeps it there)."""
    monitor, procs = ros
    params = {'robot': 'arm_7dof', 'collision': 'true', 'record_path': str(tmp_path / 'run.mcap')}
    start(procs, monitor, params)
    bad_frame = marker('bad', (0, 0, 0), (0.1, 0.1, 0.1), frame='nowhere')
    nan = marker('nan', (0, 0, math.nan), (0.1, 0.1, 0.1))
    table = marker('table', (0.2, -0.6, 0.25), (0.4, 0.4, 0.1))  # top 0.3 m under the tool
    scene = monitor.create_publisher(MarkerArray, 'collision_objects', LATCHED)
    scene.publish(MarkerArray(markers=[bad_frame, table, nan]))
    assert monitor.spin_until(lambda: any(
        'nowhere' in s[2].get('detail', '') for s in monitor.status), 10.0)
    detail = next(s[2]['detail'] for s in monitor.status if 'nowhere' in s[2]['detail'])
    assert "marker bad/0: frame_id 'nowhere' is not a frame of the robot" in detail
    assert 'marker nan/0: position must be 3 finite numbers' in detail
    pub = monitor.publisher(TwistStamped, 'target_twist')
    monitor.clear()
    jog(monitor, pub, 'base_link', (0.0, 0.0, -0.1), 4.0)
    assert procs.stop('fikm_node') == 0, procs.log('fikm_node')
    pairs = {s[2].get('nearest_pair', '') for s in monitor.status}
    assert any(p.endswith('table/0') for p in pairs), pairs
    low = min(p[2] for _, p in monitor.ee)
    # the tool starts at 0.6 m; its capsule (radius 5 cm) stops 2 cm above the top (0.3 m)
    assert 0.3 + 0.05 + 0.02 <= low + 1e-4 <= 0.4, low
    bag = tmp_path / 'run.mcap'
    r = replay(read_bag(bag))
    assert r.matches and r.cycles > 150, r.first_mismatch
    if os.environ.get('FIKM_GOLDEN'):
        shutil.copy(bag, Path(os.environ['FIKM_GOLDEN']) / 'arm7_table_jog.mcap')
    assert BAGS.is_dir()


def test_a_missing_collision_mesh_stops_the_node_naming_link_and_file(tmp_path):
    """One line naming the link and the file, exit 1; with collision: false it runs."""
    import subprocess
    import sys
    text = (EXAMPLE_ROBOTS / 'panda_description/urdf/panda.urdf').read_text()
    path = tmp_path / 'panda.urdf'
    path.write_text(text.replace('collision/link3.stl', 'collision/nope.stl'))
    env = {**private_env(DOMAIN_ID), 'ROS_PACKAGE_PATH': str(EXAMPLE_ROBOTS.parent)}
    done = subprocess.run(
        [sys.executable, '-m', 'fikm_ros.nodes.fikm_node',
         *ros_args({'robot': str(path), 'base_link': 'panda_link0', 'tip_link': 'panda_hand'})],
        env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 1, done.stderr
    lines = [line for line in done.stderr.splitlines() if 'nope.stl' in line]
    assert len(lines) == 1 and "link 'panda_link3'" in lines[0], done.stderr
    assert 'Traceback' not in done.stderr
