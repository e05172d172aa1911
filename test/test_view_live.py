"""fikm_view in a real browser (headless chromium): the arm drawn, live, and draggable.

A manufacturer's meshes and ``fikm demo --view``: test_view_meshes_live.py.
"""
import os

import numpy as np
import pytest

pytest.importorskip('rclpy')

from browser import (  # noqa: E402
    chromium,
    open_page,
    orange,
    project,
    screenshot,
    wait_picture,
    wait_text,
)
from geometry_msgs.msg import PoseStamped  # noqa: E402
from live_helpers import DOMAIN_ID, ee_now, pose_msg, stream  # noqa: E402

from fikm_ros.bench.view import wait_http  # noqa: E402
from fikm_ros.kinematics.fk import Kinematics  # noqa: E402
from fikm_ros.live.session import LiveRun, ros_args  # noqa: E402
from fikm_ros.robots import load_robot  # noqa: E402
from fikm_ros.sim.simulate import prepare  # noqa: E402
from fikm_ros.view.scene import camera  # noqa: E402

#: A port a worker (test_view_meshes_live.py asks for 18900 on, the benchmark 19600 on).
PORT = 18000 + os.getpid() % 300
URL = f'http://127.0.0.1:{PORT}/'
SIZE = (1200, 800)
ARM = load_robot('arm_7dof')
REACH = max(ARM.reach_bound, 0.3)
CAMERA, LOOK_AT = camera(REACH)


@pytest.fixture(scope='module')
def live():
    """sim_arm_node, fikm_node and fikm_view for arm_7dof; the page open in chromium."""
    with LiveRun(prepare('arm7_line_10s'), DOMAIN_ID) as run:
        run.procs.start('fikm_view', ['fikm_view', *ros_args({'robot': 'arm_7dof',
                                                               'port': PORT})])
        run.wait_ready()
        assert run.monitor.spin_until(lambda: bool(run.monitor.ee), 10.0), \
            f'no end-effector pose in 10 s, state {run.monitor.last_state()!r}'
        wait_http(URL)
        with chromium() as browser:
            run.browser, run.page = browser, open_page(browser, URL, SIZE)
            yield run
    assert all(code in (0, -2) for code in run.codes.values()), run.codes


def hold_at(live, position, seconds=1.5):
    m = live.monitor
    pub = m.publisher(PoseStamped, 'target_pose')
    stream(m, pub, lambda: pose_msg(m, position), seconds)


def on_the_arm(live):
    """Return a check of a screenshot: over 500 orange pixels, 90 % of them within 40 px of
    the arm's joints (at the newest joint states) as the camera sees them."""
    def check(image):
        mask = orange(image)
        _, names, q = live.monitor.states[-1]
        q = np.array([q[names.index(n)] for n in ARM.joint_names])
        tip, origins, _ = Kinematics(ARM).frames(q)
        joints = np.array([project(p, CAMERA, LOOK_AT, SIZE)
                           for p in [np.zeros(3), *origins, tip.position]])
        ys, xs = np.nonzero(mask)
        if not xs.size:
            return False, 'no orange pixel'
        near = np.min(np.hypot(xs[:, None] - joints[:, 0], ys[:, None] - joints[:, 1]), axis=1)
        share = float(np.mean(near < 40))
        return xs.size > 500 and share > 0.9, f'{xs.size} orange px, {share:.0%} on the joints'
    return check


def drawn_on_the_arm(live, path):
    """Return the orange of the first screenshot that shows the links where the arm is."""
    image = wait_picture(live.page, path, on_the_arm(live), 'the links drawn where the arm is',
                         before=lambda: live.monitor.spin_for(0.1))
    return orange(image)


def test_the_arm_is_drawn(live, tmp_path):
    """A screenshot shows the arm's orange links where the camera sees them."""
    hold_at(live, ee_now(live.monitor))
    mask = drawn_on_the_arm(live, tmp_path / 'drawn.png')
    assert mask.sum() > 500, mask.sum()
    wait_text(live.page, 'fikm_node')


def test_the_picture_follows_the_arm(live, tmp_path):
    """While the arm moves, the drawn links move with it."""
    start = ee_now(live.monitor)
    before = drawn_on_the_arm(live, tmp_path / 'before.png')
    hold_at(live, start + np.array([0.0, 0.25, -0.15]), 2.5)
    after = drawn_on_the_arm(live, tmp_path / 'after.png')
    assert np.linalg.norm(ee_now(live.monitor) - start) > 0.2, ee_now(live.monitor) - start
    changed = np.logical_xor(before, after).sum()
    assert changed > 0.2 * before.sum(), (changed, before.sum())


def test_dragging_the_gizmo_moves_the_arm(live, tmp_path):
    """CDP mouse events drag the gizmo's x arrow; fikm_view publishes target_pose and the
    arm follows it."""
    m = live.monitor
    here = ee_now(m)
    hold_at(live, here, 1.5)  # the gizmo sits at fikm_node's ~/target
    drawn_on_the_arm(live, tmp_path / 'grip.png')  # the page shows the arm at rest
    scale = REACH / 4
    moved = None
    for along in (0.85, 0.7, 0.95, 0.6):
        grip = here + [along * scale, 0.0, 0.0]
        x0, y0 = project(grip, CAMERA, LOOK_AT, SIZE)
        x1, y1 = project(grip + [0.15, 0.0, 0.0], CAMERA, LOOK_AT, SIZE)
        page = live.page
        page.mouse.move(x0, y0)
        page.mouse.down()
        for k in range(1, 21):
            page.mouse.move(x0 + (x1 - x0) * k / 20, y0 + (y1 - y0) * k / 20)
            page.wait_for_timeout(25)
            m.spin_for(0.01)
        page.mouse.up()
        m.spin_for(2.5)
        moved = ee_now(m) - here
        if moved[0] > 0.05:
            break
    assert moved is not None and moved[0] > 0.1, moved  # about the 0.15 m dragged
    assert abs(moved[1]) < 0.03 and abs(moved[2]) < 0.03, moved
    live.page.wait_for_timeout(600)
    screenshot(live.page, tmp_path / 'fikm_view.png')  # the README's: the arm after a drag


def test_the_buttons_call_pause_resume_and_reset(live):
    m = live.monitor
    page = live.page
    page.get_by_role('button', name='Pause').click()
    assert m.spin_until(lambda: m.last_state() == 'PAUSED', 5.0), m.last_state()
    page.get_by_role('button', name='Resume').click()
    assert m.spin_until(lambda: m.last_state() != 'PAUSED', 5.0), 'still PAUSED after Resume'
    page.get_by_role('button', name='Reset').click()
    assert m.spin_until(lambda: m.status and 'reset' in m.status[-1][2]['detail'], 5.0), \
        m.status[-1][2].get('detail') if m.status else 'no status'
    wait_text(page, 'target set to the current pose')  # the service's answer shown
    wait_text(page, 'CONVERGED', 'TRACKING')
