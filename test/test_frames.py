"""Commands in the robot model's frames: the tool, a link, a world above the base (frames.py)."""
from pathlib import Path
import sysconfig

import numpy as np
import pytest
import yourdfpy

from fikm_ros.kinematics.frames import Frames
from fikm_ros.kinematics.transforms import matrix_to_quat, quat_to_matrix, rotation_vector
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.robots import load_robot
from fikm_ros.teleop.inputs import JointStateIn, JoyIn, PoseIn, TwistIn
from fikm_ros.teleop.params import default_parameters, teleop_config
from fikm_ros.teleop.session import Teleop

URDF = Path(__file__).parent / 'data' / 'ur_style_arm.urdf'
#: Manufacturer URDFs of example-robot-data (a test dependency; package:// meshes).
ROBOTS = Path(sysconfig.get_paths()['purelib']) / 'cmeel.prefix' / 'share' / \
    'example-robot-data' / 'robots'
ARMS = {  # file, base, tip, a start away from singularities
    'ur_style': (URDF, 'base_link', 'tool0', [0.2, -1.2, 1.4, -1.6, -1.5, 0.3]),
    'ur5': (ROBOTS / 'ur_description/urdf/ur5_robot.urdf', 'base_link', 'tool0',
            [0.2, -1.2, 1.4, -1.6, -1.5, 0.3]),
    'panda': (ROBOTS / 'panda_description/urdf/panda.urdf', 'panda_link0', 'panda_hand',
              [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]),
    'kinova': (ROBOTS / 'kinova_description/robots/kinova.urdf', 'base',
               'j2s6s200_end_effector', [4.8, 2.9, 1.0, 4.2, 1.4, 1.3]),  # Jaco2, continuous
    'pendulum': (ROBOTS / 'double_pendulum_description/urdf/double_pendulum_continuous.urdf',
                 'base_link', 'link2', [0.3, 0.5]),  # continuous joints
}
JOGGED = ('kinova', 'panda', 'ur5', 'ur_style')  # the arms with six or more joints
DT = 0.02
TOOL = {'ur_style': 'tool0', 'ur5': 'tool0', 'panda': 'panda_hand',
        'kinova': 'j2s6s200_end_effector'}


def _truth(q, arm='ur_style'):
    """Return the tip's pose (4, 4) in the base by yourdfpy's own FK of the same file."""
    path, base, tip, _ = ARMS[arm]
    robot = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    chain = load_urdf(path, base, tip)
    robot.update_cfg(dict(zip(chain.joint_names, q)))
    return robot.get_transform(tip, base)


def _teleop(arm='ur_style', **params):
    """fikm_node's loop on an arm's URDF (task pose) at its defaults."""
    path, base, tip, _ = ARMS[arm]
    chain = load_urdf(path, base, tip)
    p = {**default_parameters('fikm_node'), 'robot': str(path), 'base_link': base,
         'tip_link': tip, **params}
    return chain, Teleop(chain, teleop_config(p, chain))


def _run(teleop, chain, q, events, seconds):
    """Cycle the loop on the ideal arm, sending events(t) each cycle; return the joints."""
    names = tuple(chain.joint_names)
    for k in range(int(seconds / DT)):
        t = 1.0 + k * DT
        teleop.handle(JointStateIn(t, names, tuple(q)))
        for event in events(t):
            assert teleop.handle(event) is None
        out = teleop.cycle(t)
        if out.command is not None:
            q = out.command
    return q


Q0 = np.array([0.2, -1.2, 1.4, -1.6, -1.5, 0.3])


@pytest.mark.parametrize('arm', sorted(ARMS))
def test_every_frame_matches_an_independent_fk(arm):
    """Every frame of a manufacturer URDF is where yourdfpy's own FK of the file puts it."""
    path, base, tip, q0 = ARMS[arm]
    chain = load_urdf(path, base, tip)
    robot = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    robot.update_cfg(dict(zip(chain.joint_names, q0)))
    frames = Frames(chain)
    assert len(frames.names) > chain.n
    if arm == 'pendulum':
        assert np.all(np.isinf(chain.lower)) and np.all(np.isinf(chain.upper))
    for name in frames.names:
        pose = frames.pose(name, np.array(q0))
        truth = robot.get_transform(name, base)
        np.testing.assert_allclose(pose.position, truth[:3, 3], atol=1e-9, err_msg=name)
        np.testing.assert_allclose(pose.rotation, truth[:3, :3], atol=1e-9, err_msg=name)


def test_frames_of_the_model_match_an_independent_fk():
    """Every link and the world have a frame; tool0's pose equals yourdfpy's FK of the file."""
    chain = load_urdf(URDF, 'base_link', 'tool0')
    frames = Frames(chain)
    assert {'world', 'base_link', 'shoulder_link', 'wrist_3_link', 'flange', 'tool0'} <= \
        set(frames.names)
    assert not frames.moving('world') and frames.moving('wrist_3_link')
    tool = frames.pose('tool0', Q0)
    truth = _truth(Q0)
    np.testing.assert_allclose(tool.position, truth[:3, 3], atol=1e-9)
    np.testing.assert_allclose(tool.rotation, truth[:3, :3], atol=1e-9)


def test_dh_robots_name_their_link_frames():
    """A DH robot has base_link, link1..linkN and tool0; linkN is the tip without the tool."""
    chain = load_robot('arm_7dof')
    frames = Frames(chain)
    assert frames.names == ['base_link'] + [f'link{i}' for i in range(1, 8)] + ['tool0']
    np.testing.assert_allclose(frames.pose('link7', chain.home).position,
                               frames.pose('tool0', chain.home).position)  # no tool offset


@pytest.mark.parametrize('arm', JOGGED)
def test_tool_frame_linear_jog_keeps_direction_and_orientation(arm):
    """A twist along the tool's x moves the tip along it within 0.5°, orientation within
    0.01 rad."""
    chain, teleop = _teleop(arm)
    q0 = np.array(ARMS[arm][3])
    start = _truth(q0, arm)
    twist = lambda t: [TwistIn(t, t, TOOL[arm], (0.05, 0.0, 0.0), (0.0, 0.0, 0.0))]  # noqa: E731
    q = _run(teleop, chain, q0, twist, 1.5)
    end = _truth(q, arm)
    moved = end[:3, 3] - start[:3, 3]
    along = start[:3, 0]  # the tool's x axis at the start, in the base frame
    angle = np.degrees(np.arccos(moved @ along / np.linalg.norm(moved)))
    assert np.linalg.norm(moved) > 0.07 and angle <= 0.5, (np.linalg.norm(moved), angle)
    assert np.linalg.norm(rotation_vector(end[:3, :3] @ start[:3, :3].T)) <= 0.01


@pytest.mark.parametrize('arm', JOGGED)
def test_tool_frame_rotation_turns_about_the_tip(arm):
    """A 0.6 rad turn about the tool's z turns the tip about its own origin: it moves < 1 mm."""
    chain, teleop = _teleop(arm)
    q0 = np.array(ARMS[arm][3])
    start = _truth(q0, arm)
    twist = lambda t: [TwistIn(t, t, TOOL[arm], (0.0, 0.0, 0.0), (0.0, 0.0, 0.3))]  # noqa: E731
    q = _run(teleop, chain, q0, twist, 2.0)
    end = _truth(q, arm)
    turned = rotation_vector(end[:3, :3] @ start[:3, :3].T)
    assert np.linalg.norm(turned) > 0.55 and abs(turned @ start[:3, 2]) > 0.99 * \
        np.linalg.norm(turned), turned  # about the tool's z
    assert np.linalg.norm(end[:3, 3] - start[:3, 3]) < 0.001


@pytest.mark.parametrize('arm', JOGGED)
def test_pose_in_the_tool_frame_is_held_in_the_base(arm):
    """A pose 3 cm along the tool's x, given once in the tool frame, is reached, held fixed."""
    chain, teleop = _teleop(arm)
    q = np.array(ARMS[arm][3])
    start = _truth(q, arm)
    goal = start[:3, 3] + 0.03 * start[:3, 0]  # by the independent FK
    names = tuple(chain.joint_names)
    teleop.handle(JointStateIn(1.0, names, tuple(q)))
    assert teleop.handle(PoseIn(1.0, 1.0, TOOL[arm], (0.03, 0.0, 0.0), (0, 0, 0, 1.0))) is None
    for k in range(150):  # then the same target kept fresh, in the base frame, for 3 s
        t = 1.0 + k * DT
        teleop.handle(JointStateIn(t, names, tuple(q)))
        out = teleop.cycle(t)
        np.testing.assert_allclose(out.target.position, goal, atol=1e-9)  # fixed in the base
        np.testing.assert_allclose(out.target.rotation, start[:3, :3], atol=1e-9)
        q = out.command
        teleop.handle(PoseIn(t, t, '', tuple(goal), tuple(matrix_to_quat(start[:3, :3]))))
    assert np.linalg.norm(_truth(q, arm)[:3, 3] - goal) < 1e-3


@pytest.mark.parametrize('arm', ['ur5', 'panda'])
def test_a_stamped_pose_in_the_tool_frame_sent_again_names_the_same_target(arm):
    """As tf2 resolves a stamped pose: where the tool was at the stamp, from the joint states
    kept. Sent again 0.4 s later, with the same stamp, after the tool has moved 3 cm, the
    message names the same target; one stamped older than the joint states kept is refused."""
    chain, teleop = _teleop(arm)
    q = np.array(ARMS[arm][3])
    start = _truth(q, arm)
    names = tuple(chain.joint_names)
    message = lambda t: PoseIn(t, 1.0, TOOL[arm], (0.03, 0.0, 0.0), (0, 0, 0, 1.0))  # noqa: E731
    targets = []
    for k in range(21):
        t = 1.0 + k * DT
        teleop.handle(JointStateIn(t, names, tuple(q)))
        if k in (0, 20):
            assert teleop.handle(message(t)) is None
        out = teleop.cycle(t)
        targets.append(out.target.position.copy())
        q = out.command
    assert np.linalg.norm(_truth(q, arm)[:3, 3] - start[:3, 3]) > 0.029  # the tool moved
    np.testing.assert_allclose(targets[-1], targets[0], atol=1e-9)
    np.testing.assert_allclose(targets[0], start[:3, 3] + 0.03 * start[:3, 0], atol=1e-9)
    t = 1.0 + 200 * DT  # 4 s on: the stamp is older than the joint states kept
    teleop.handle(JointStateIn(t, names, tuple(q)))
    why = teleop.handle(message(t))
    assert why is not None and 'stamped 4.000 s before the newest joint states' in why, why


def test_joystick_in_the_tool_frame():
    """joy.frame tip: pushing the stick's x moves the tip along the tool's x."""
    chain, teleop = _teleop(**{'joy.frame': 'tip'})
    start = _truth(Q0)
    axes = [0.0] * 8
    axes[1] = 0.5  # joy.axis_linear.x
    buttons = [0, 0, 0, 0, 1, 0]
    q = _run(teleop, chain, Q0, lambda t: [JoyIn(t, t, tuple(axes), tuple(buttons))], 1.0)
    moved = _truth(q)[:3, 3] - start[:3, 3]
    angle = np.degrees(np.arccos(moved @ start[:3, 0] / np.linalg.norm(moved)))
    assert np.linalg.norm(moved) > 0.03 and angle <= 2.0


@pytest.mark.parametrize('frame, words', [
    ('camera', "'camera', which the robot model does not have (frames: base_link"),
])
def test_unknown_frame_names_the_known_ones(frame, words):
    """A frame the model does not have is rejected, naming the frames it has."""
    chain, teleop = _teleop()
    teleop.handle(JointStateIn(1.0, tuple(chain.joint_names), tuple(Q0)))
    why = teleop.handle(TwistIn(1.0, 1.0, frame, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    assert why is not None and words in why and 'tool0' in why


def test_moving_frame_needs_joint_states():
    """A command in a frame that moves with the joints, before any joint states, is refused."""
    _chain, teleop = _teleop()
    why = teleop.handle(PoseIn(1.0, 1.0, 'tool0', (0.03, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
    assert why is not None and 'no joint states yet' in why
    assert teleop.handle(PoseIn(1.0, 1.0, 'world', (0.3, 0.2, 0.4), (0, 0, 0, 1.0))) is None


@pytest.mark.parametrize('arm', ['panda', 'ur5', 'kinova'])
def test_a_pose_in_a_frame_is_taken_to_the_base_as_the_frame_pose_composes(arm):
    """Frames.to_base (one compiled call) is T_frame · T_pose, for every frame of the model."""
    path, base, tip, q0 = ARMS[arm]
    chain = load_urdf(str(path), base, tip)
    frames = Frames(chain)
    q = np.asarray(q0, dtype=float) + 0.1
    rng = np.random.default_rng(3)
    for name in frames.names:
        p = rng.normal(0.0, 0.2, 3)
        r, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        f = frames.pose(name, q if frames.moving(name) else None)
        position, rotation = frames.to_base(name, q if frames.moving(name) else None, p, r)
        assert np.allclose(position, f.rotation @ p + f.position, atol=1e-12), name
        assert np.allclose(rotation, f.rotation @ r, atol=1e-12), name


@pytest.mark.parametrize('arm', ['panda', 'ur5'])
def test_a_quaternion_pose_goes_to_the_base_bit_for_bit_as_its_matrix_does(arm):
    """quaternion_to_base (the matrix made in the compiled call) gives to_base's very bits."""
    path, base, tip, q0 = ARMS[arm]
    frames = Frames(load_urdf(str(path), base, tip))
    rng = np.random.default_rng(5)
    for name in frames.names:
        for _ in range(20):
            q = np.asarray(q0, dtype=float) + rng.normal(0.0, 0.5, len(q0))
            p, u = rng.normal(0.0, 0.3, 3), rng.normal(size=4)
            u /= np.linalg.norm(u)
            at = q if frames.moving(name) else None
            want = frames.to_base(name, at, p, quat_to_matrix(u))
            got = frames.quaternion_to_base(name, at, p, u)
            assert got[0].tobytes() == want[0].tobytes(), name
            assert got[1].tobytes() == want[1].tobytes(), name
