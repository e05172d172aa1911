from pathlib import Path

import numpy as np
import pytest

from fikm_ros.errors import RobotFileError
from fikm_ros.fuzzy.robot_rules import row_bounds
from fikm_ros.kinematics.dh import load_dh
from fikm_ros.kinematics.fk import Kinematics, PoseAt, task_error
from fikm_ros.kinematics.transforms import (
    axis_angle_matrix,
    matrix_to_quat,
    norm,
    quat_to_matrix,
    rotation_vector,
)
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.robots import load_robot

DATA = Path(__file__).parent / 'data'


def numeric_jacobian(kin, q, task, h=1e-6):
    pose0 = kin.fk(q)
    cols = []
    for j in range(len(q)):
        dq = np.zeros(len(q))
        dq[j] = h
        pose = kin.fk(q + dq)
        cols.append(task_error(pose, pose0.position, pose0.rotation, 'pose') * -1 / h)
    full = np.array(cols).T
    rows = {'xy': [0, 1], 'xyz': [0, 1, 2], 'pose': list(range(6))}[task]
    return full[rows]


@pytest.mark.parametrize('task', ['xy', 'xyz', 'pose'])
def test_jacobian_matches_finite_differences(chain, task):
    """J(Θ) of Eq. 1 equals finite differences of FK on random configurations."""
    kin = Kinematics(chain)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, chain.n)
        _, jac = kin.jacobian(q, task)
        np.testing.assert_allclose(jac, numeric_jacobian(kin, q, task), atol=2e-5)


def test_eq8_bound_holds(chain):
    """Every |J_ij| stays within its Eq. 8 bound on random configurations."""
    kin = Kinematics(chain)
    bounds = np.array(row_bounds(chain, 'pose'))
    rng = np.random.default_rng(3)
    for _ in range(50):
        _, jac = kin.jacobian(rng.uniform(-3, 3, chain.n), 'pose')
        assert np.all(np.abs(jac) <= bounds[:, None] + 1e-9)


def test_arm_7dof_home_is_papers_point():
    """arm_7dof has its end-effector at (0.2, -0.6, 0.6) m at zero joint angles (Sec. IV-D.3)."""
    chain = load_robot('arm_7dof')
    np.testing.assert_allclose(Kinematics(chain).fk(np.zeros(7)).position, [0.2, -0.6, 0.6],
                               atol=1e-8)


def test_pose_at_runs_its_fk_once_and_only_when_read():
    """A cycle's measured end-effector (PoseAt) is the FK at its joints, computed when read."""
    chain = load_robot('arm_7dof')
    calls = []

    class Counted(Kinematics):
        def fk(self, q):
            calls.append(q)
            return super().fk(q)
    q = chain.home + 0.1
    at, want = PoseAt(Counted(chain), q), Kinematics(chain).fk(q)
    assert calls == []
    np.testing.assert_array_equal(at.position, want.position)
    np.testing.assert_array_equal(at.rotation, want.rotation)
    assert len(calls) == 1 and at.get() is at.get()
    assert PoseAt(Counted(chain), q, want).get() is want and len(calls) == 1


def test_norm_and_the_log_map_keep_numpys_arithmetic():
    """transforms.norm is np.linalg.norm bit for bit, and rotation_vector's clip np.clip's."""
    rng = np.random.default_rng(7)
    for k in (2, 3, 6, 7):
        for _ in range(200):
            v = rng.normal(size=k) * 10.0 ** float(rng.integers(-8, 3))
            assert norm(v) == float(np.linalg.norm(v))
    for _ in range(200):
        axis = rng.normal(size=3)
        r = axis_angle_matrix(axis / np.linalg.norm(axis), float(rng.uniform(0.0, np.pi)))
        cos_angle = np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)  # as it was
        angle = float(np.arccos(cos_angle))
        w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
        if 1e-9 <= angle and np.pi - angle >= 1e-6:
            want = w * (angle / (2.0 * np.sin(angle)))
            np.testing.assert_array_equal(rotation_vector(r), want)
    np.testing.assert_array_equal(rotation_vector(np.eye(3) * (1.0 + 4e-16)), np.zeros(3))


def test_planar_reach():
    """The planar robots reach 1.5 m stretched at home (Sec. IV-C)."""
    for name in ('planar_2dof', 'planar_4dof'):
        chain = load_robot(name)
        np.testing.assert_allclose(Kinematics(chain).fk(chain.home).position, [1.5, 0, 0])
        assert chain.reach_bound == pytest.approx(1.5)


def test_urdf_and_dh_give_same_fk_and_jacobian():
    """A manufacturer-style URDF (package:// meshes) and its DH table agree on FK and J."""
    urdf = load_urdf(DATA / 'ur_style_arm.urdf', 'base_link_inertia', 'tool0')
    dh = load_dh(DATA / 'ur_style_arm_dh.yaml')
    ku, kd = Kinematics(urdf), Kinematics(dh)
    assert urdf.joint_names == dh.joint_names
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = rng.uniform(-3, 3, 6)
        pu, ju = ku.jacobian(q, 'pose')
        pd, jd = kd.jacobian(q, 'pose')
        np.testing.assert_allclose(pu.position, pd.position, atol=1e-8)
        np.testing.assert_allclose(pu.rotation, pd.rotation, atol=1e-8)
        np.testing.assert_allclose(ju, jd, atol=1e-8)


def test_urdf_limits_and_fixed_joints():
    """URDF limits are read and fixed joints folded in (6 actuated joints of 10)."""
    chain = load_urdf(DATA / 'ur_style_arm.urdf', 'world', 'tool0')
    assert chain.n == 6
    assert chain.upper[2] == pytest.approx(np.pi)
    assert chain.velocity[5] == pytest.approx(6.28)


def test_rotation_helpers_roundtrip():
    """Quaternion, matrix and rotation-vector conversions invert each other."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, np.pi - 1e-3)
        r = axis_angle_matrix(axis, angle)
        np.testing.assert_allclose(rotation_vector(r), axis * angle, atol=1e-8)
        np.testing.assert_allclose(quat_to_matrix(matrix_to_quat(r)), r, atol=1e-10)


def _two_links(kind, parent='a', origin='', axis='0 0 1', more=''):
    """Return a URDF of links a and b and a joint j of kind between them (for the errors)."""
    return (f'<robot name="x"><link name="a"/><link name="b"/><joint name="j" {kind}>'
            f'<parent link="{parent}"/><child link="b"/>{origin}<axis xyz="{axis}"/>'
            '<limit lower="-1" upper="1" velocity="2"/></joint>' + more + '</robot>')


@pytest.mark.parametrize('text, words', [
    ('<robot name="x"><link name="a"/>', 'malformed XML'),
    ('<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>', 'no <limit'),
    ('<notrobot/>', 'not <robot>'),
    (_two_links('type="banana"'), "type 'banana'"),
    (_two_links('type="revolute"', parent='c'), "parent link 'c'"),
    (_two_links('type="revolute"', origin='<origin xyz="1 2"/>'), 'malformed <origin>'),
    (_two_links('type="revolute"', origin='<origin rpy="0 x 0"/>'), 'malformed <origin>'),
    (_two_links('type="revolute"', axis='0 0 0'), 'malformed <origin> or <axis>'),
    (_two_links('type="floating"'), 'is floating; a chain has only'),
    (_two_links('type="revolute"').replace('lower="-1"', 'lower="x"'), 'non-numeric limit'),
    (_two_links('type="revolute"').replace('lower="-1"', 'lower="1"'), 'lower 1.0 >= upper 1.0'),
    (_two_links('type="revolute"').replace('velocity="2"', 'velocity="2" acceleration="-3"'),
     "acceleration '-3'; it must be a number > 0"),
    (_two_links('type="revolute"', more='<joint name="k" type="fixed"><parent link="a"/>'
                '<child link="b"/></joint>'), "'b' is the child of two joints"),
])
def test_broken_urdf_is_a_clear_error(tmp_path, text, words):
    """A broken URDF raises RobotFileError naming the file and the problem."""
    path = tmp_path / 'bad.urdf'
    path.write_text(text)
    with pytest.raises(RobotFileError, match=words) as info:
        load_urdf(path, 'a', 'b')
    assert 'bad.urdf' in str(info.value)


def test_urdf_acceleration_limits_are_read(tmp_path):
    """A joint's ``<limit acceleration=...>`` is its acceleration limit; none: None."""
    path = tmp_path / 'accel.urdf'
    path.write_text(_two_links('type="revolute"').replace('velocity="2"',
                                                          'velocity="2" acceleration="7.5"'))
    assert load_urdf(path, 'a', 'b').joints[0].acceleration == 7.5
    path.write_text(_two_links('type="revolute"'))
    assert load_urdf(path, 'a', 'b').joints[0].acceleration is None


def test_a_loop_of_joints_is_an_error_not_a_hang(tmp_path):
    """Joints a -> b -> a: a tip on the loop is not below a base outside it."""
    path = tmp_path / 'loop.urdf'
    path.write_text(_two_links('type="revolute"', more='<link name="c"/><joint name="k" '
                               'type="fixed"><parent link="b"/><child link="a"/></joint>'))
    with pytest.raises(RobotFileError, match="'b' is not below base_link 'c'"):
        load_urdf(path, 'c', 'b')


@pytest.mark.parametrize('arm', ['ur5', 'panda', 'kinova', 'pendulum'])
def test_urdf_joints_read_as_yourdfpy_reads_them(arm):
    """Names, axes, limits and velocities of manufacturer URDFs' chains: as yourdfpy's parse."""
    yourdfpy = pytest.importorskip('yourdfpy')
    from test_frames import ARMS
    path, base, tip, _ = ARMS[arm]
    chain = load_urdf(path, base, tip)
    theirs = {j.name: j for j in yourdfpy.URDF.load(str(path), load_meshes=False).robot.joints}
    for joint in chain.joints:
        j = theirs[joint.name]
        np.testing.assert_allclose(joint.axis, np.asarray(j.axis) / np.linalg.norm(j.axis))
        if j.type != 'continuous':
            assert (joint.lower, joint.upper) == (j.limit.lower, j.limit.upper)
        assert joint.velocity == (j.limit.velocity or 2.0)


def test_urdf_link_errors():
    """A missing link, or a tip not below the base, is named."""
    path = DATA / 'ur_style_arm.urdf'
    with pytest.raises(RobotFileError, match="'nope' is not a link"):
        load_urdf(path, 'base_link', 'nope')
    with pytest.raises(RobotFileError, match='not below'):
        load_urdf(path, 'tool0', 'base_link')
    with pytest.raises(RobotFileError, match='cannot read'):
        load_urdf(DATA / 'missing.urdf', 'a', 'b')


def test_dh_wrong_column(tmp_path):
    """A DH table with an unknown column names the column and the valid ones."""
    path = tmp_path / 'bad.yaml'
    path.write_text('joints:\n  - {a: 1.0, alfa: 0.0}\n')
    with pytest.raises(RobotFileError, match='alfa'):
        load_dh(path)


def test_unknown_robot_names_bundled():
    """An unknown robot name lists the bundled ones."""
    with pytest.raises(RobotFileError, match='arm_7dof'):
        load_robot('no_such_robot')
