"""fikm_node in a ros2_control stack, real processes: controller order, trajectory, diagnostics."""
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from live_helpers import DOMAIN_ID, pose_msg, stream
import numpy as np
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from fikm_ros.live.processes import private_env
from fikm_ros.live.session import LiveRun, ros_args
from fikm_ros.sim.simulate import prepare

ORDER = ['joint7', 'joint3', 'joint1', 'joint2', 'joint4', 'joint6', 'joint5']
PARAMS = {'commands_topic': 'position_controller/commands',
          'command_joint_names': '[' + ', '.join(ORDER) + ']',
          'trajectory_topic': 'arm_controller/joint_trajectory', 'diagnostics_period_s': 0.5}


def test_controller_outputs_and_diagnostics():
    """Commands in the controller order, a trajectory point a cycle ahead, and diagnostics."""
    prep = prepare('arm7_line_10s')
    with LiveRun(prep, DOMAIN_ID, dict(PARAMS)) as run:
        run.wait_ready()
        m = run.monitor
        arrays, trajectories, diagnostics = [], [], []
        m.create_subscription(Float64MultiArray, 'position_controller/commands',
                              arrays.append, 10)
        m.create_subscription(JointTrajectory, 'arm_controller/joint_trajectory',
                              trajectories.append, 10)
        m.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        pub = m.publisher(PoseStamped, 'target_pose')
        goal = np.array([0.35, -0.5, 0.45])
        m.clear()
        stream(m, pub, lambda: pose_msg(m, goal), 3.0)
        commands = {tuple(c[3]): c for c in m.commands}
    assert all(code in (0, -2) for code in run.codes.values()), run.codes
    names = prep.chain.joint_names
    assert arrays and trajectories and diagnostics
    # Each array is a joint_commands' positions in the controller's order.
    chain_order = [names.index(n) for n in ORDER]
    reordered = {tuple(np.array(q)[chain_order]) for q in commands}
    matched = [a for a in arrays if tuple(a.data) in reordered]
    assert len(matched) >= 0.9 * len(arrays)
    t = trajectories[-1]
    assert list(t.joint_names) == ORDER and len(t.points) == 1
    assert tuple(t.points[0].positions) in reordered
    ahead = t.points[0].time_from_start
    assert ahead.sec == 0 and ahead.nanosec == 20_000_000
    status = diagnostics[-1].status[0]
    values = {kv.key: kv.value for kv in status.values}
    assert status.name == 'fikm_node: IK loop' and status.hardware_id == 'arm_7dof'
    assert status.level == b'\x00' and status.message.startswith(('TRACKING', 'CONVERGED'))
    assert abs(float(values['rate_hz']) - 50.0) < 2.0
    assert float(values['joint_states_age_s']) < 0.1 and float(values['target_pose_age_s']) < 0.1
    assert float(values['cycle_time_p99_us']) > 0 and values['error_m'] and values['gain']


def test_unknown_controller_joint_stops_the_node_naming_it():
    """A command_joint_names entry that is not a joint: one line naming it, exit 1."""
    done = subprocess.run(
        [sys.executable, '-m', 'fikm_ros.nodes.fikm_node',
         *ros_args({'robot': 'arm_7dof', 'command_joint_names': '[joint1, elbow]'})],
        env=private_env(DOMAIN_ID), capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "'elbow' is not a joint of arm_7dof" in done.stderr
    assert 'Traceback' not in done.stderr
