import os
from pathlib import Path
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parent.parent


def test_colcon_build_installs_what_ros2_run_needs(tmp_path):
    """colcon builds it: ament index entry, package.xml and lib/fikm_ros executables exist."""
    src = tmp_path / 'ws' / 'src' / 'fikm_ros'
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'build', 'install', 'log', '*.egg-info', '__pycache__'))
    colcon = Path(sys.executable).parent / 'colcon'
    env = dict(os.environ, COLCON_HOME=str(tmp_path / 'colcon_home'))
    done = subprocess.run([str(colcon), 'build', '--event-handlers', 'console_direct-'],
                          cwd=tmp_path / 'ws', env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    install = tmp_path / 'ws' / 'install' / 'fikm_ros'
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages' /
            'fikm_ros').exists()
    assert (install / 'share' / 'fikm_ros' / 'package.xml').exists()
    assert (install / 'share' / 'fikm_ros' / 'config' / 'robots' / 'arm_7dof.yaml').exists()
    for exe in ('fikm', 'fikm_node', 'sim_arm_node', 'target_player'):
        assert os.access(install / 'lib' / 'fikm_ros' / exe, os.X_OK), exe
    assert (install / 'share' / 'fikm_ros' / 'config' / 'fikm_node.yaml').exists()
    assert (install / 'share' / 'fikm_ros' / 'bags' / 'arm7_line_5s.mcap').exists()
