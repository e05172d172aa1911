"""fikm_view beside nothing else: a manufacturer's URDF drawn with its meshes, and
``fikm demo --view``.

Apart from test_view_live.py, whose page of the 7-DOF arm, drawn by SwiftShader on the CPU
at every frame, and whose three nodes made the UR5's first frame take 45 to 150 s (11 s
alone). Neither test judges a time (each waits for a condition), so ``make test`` runs them
beside the unit layer (``BESIDE`` in conftest.py).
"""
import os
from pathlib import Path
import subprocess
import sys

import pytest

pytest.importorskip('rclpy')

from browser import chromium, open_page, wait_picture  # noqa: E402
from live_helpers import DOMAIN_ID, SECOND_DOMAIN_ID  # noqa: E402

from fikm_ros.bench.view import wait_http  # noqa: E402
from fikm_ros.live.processes import Processes, private_env  # noqa: E402
from fikm_ros.live.session import ros_args  # noqa: E402
from fikm_ros.sim.singularity import EXAMPLE_ROBOTS  # noqa: E402

PORT = 18900 + (os.getpid() % 300) * 2  # two ports a worker: the UR5's view, the demo's
SIZE = (1200, 800)
PREFIX = EXAMPLE_ROBOTS.parents[2]  # the install prefix whose share/ holds the meshes


def test_a_manufacturer_urdf_is_drawn_with_its_meshes(tmp_path):
    """UR5 of example-robot-data: package:// meshes through AMENT_PREFIX_PATH, drawn."""
    env = private_env(DOMAIN_ID)
    env['AMENT_PREFIX_PATH'] = str(PREFIX)
    port = PORT
    urdf = EXAMPLE_ROBOTS / 'ur_description/urdf/ur5_robot.urdf'
    with Processes(env) as procs:
        procs.start('fikm_view', ['fikm_view', *ros_args(
            {'robot': str(urdf), 'base_link': 'base_link', 'tip_link': 'tool0',
             'port': port})])
        wait_http(f'http://127.0.0.1:{port}/')
        with chromium() as browser:
            page = open_page(browser, f'http://127.0.0.1:{port}/', SIZE)

            def drawn(image):  # pixels that are not the white background
                count = int((image.astype(int).sum(axis=2) < 600).sum())
                return count > 3000, f'{count} drawn px'
            # 11 s idle; 180 s for a machine whose both cores are busy besides
            wait_picture(page, tmp_path / 'ur5.png', drawn, 'the UR5 drawn', timeout=180.0)
        log = procs.log('fikm_view')
    assert 'drawn with meshes' in log, log


def test_demo_view_prints_the_url_and_ends(tmp_path):
    """fikm demo --view starts fikm_view beside the demo and prints where to look."""
    domain = SECOND_DOMAIN_ID
    port = PORT + 1
    out = subprocess.run(
        [str(Path(sys.executable).parent / 'fikm'), 'demo', '--scenario', 'planar2_step',
         '--view', '--view-port', str(port), '--view-hold', '2', '--domain-id', str(domain)],
        capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert f'fikm_view: open http://127.0.0.1:{port}/ in a browser' in out.stdout
    assert f'the view stays at http://127.0.0.1:{port}/ for 2 s' in out.stdout
