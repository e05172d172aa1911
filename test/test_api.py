"""The public API: what fikm_ros exports, and the README's example, run as written."""
import contextlib
import io
from pathlib import Path
import re
import subprocess
import sys

import fikm_ros

README = Path(__file__).parent.parent / 'doc' / 'running.md'


def _in_new_python(code: str, timeout: float) -> subprocess.CompletedProcess:
    """Run code in a new interpreter (nothing imported yet); its output, or raise if it fails."""
    return subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          check=True, timeout=timeout)


def test_exports_resolve():
    """Every name in __all__ imports, and importing the package imports no rclpy."""
    for name in fikm_ros.__all__:
        assert getattr(fikm_ros, name) is not None, name
    done = _in_new_python('import sys, fikm_ros; fikm_ros.Controller; fikm_ros.read_messages; '
                          'print("rclpy" in sys.modules)', timeout=60)
    assert done.stdout.strip() == 'False'


def test_readme_example_runs():
    """The README's 'use the core from Python' example converges to its target."""
    text = README.read_text()
    section = text[text.index('## Use the core from Python'):]
    code = re.search(r'```python\n(.*?)```', section, re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, 'README example', 'exec'), {})  # noqa: S102 - our own README
    assert out.getvalue().startswith('CONVERGED'), out.getvalue()
    assert len(code.strip().splitlines()) <= 12


def test_kernels_need_no_scipy():
    """The Panda jogged onto a table with collision checking imports no scipy.

    numba imports scipy.linalg to find BLAS (0.1 to 0.35 s of a node's start-up here); the
    kernels use none (fikm_ros.small_linalg), and fikm_ros.compiled loads numba without it.
    The jog runs the convergence loop, the collision stage's frames and its damper's solve.
    """
    code = (
        'import sys\n'
        'import fikm_ros.nodes.fikm_node\n'
        'from fikm_ros.sim import obstacles\n'
        'run = obstacles.setup("panda")\n'
        'obstacles.add_table(run)\n'
        'obstacles.jog(run, (0.0, 0.0, -obstacles.SPEED), 4.0, judge=False)\n'
        'print(run.guard.last is not None, "scipy" in sys.modules)\n')
    done = _in_new_python(code, timeout=300)
    assert done.stdout.split()[-2:] == ['True', 'False'], done.stdout + done.stderr


def test_no_collision_stage_no_coal():
    """fikm_node's module and a loop without collision checking, cycled, import no coal.

    coal and the collision stage's lxml cost 60 ms of fikm_node's start-up on this machine:
    only a node with ``collision: true`` pays them.
    """
    code = (
        'import sys\n'
        'import fikm_ros.nodes.fikm_node\n'
        'from fikm_ros.robots import load_robot\n'
        'from fikm_ros.teleop.params import default_parameters, teleop_config\n'
        'from fikm_ros.teleop.session import Teleop\n'
        'chain = load_robot("arm_7dof")\n'
        'p = default_parameters("fikm_node")\n'
        'teleop = Teleop(chain, teleop_config(p, chain))\n'
        'teleop.controller.warm_up()\n'
        'print(teleop.cycle(1.0).state, "coal" in sys.modules)\n')
    done = _in_new_python(code, timeout=120)
    assert done.stdout.split() == ['NO_JOINT_STATES', 'False'], done.stdout + done.stderr
