"""The compiled step is the Python source, compiled: same results, fused or composed."""
from dataclasses import replace
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from fikm_ros import compiled
from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.robots import load_robot
from fikm_ros.sim.simulate import ArmModel, prepare, simulate

CASES = ('arm7_curve', 'planar4_step', 'planar2_curve')
NODE_LIKE = ControllerConfig(feedforward=True, max_error=0.1, stall_cycles=25)
#: fikm_node's loop for a lagging arm, and such an arm.
LAG = ControllerConfig(feedforward=True, max_error=0.1, stall_cycles=25, loop='commanded',
                       acceleration=(10.0,))
ARM = ArmModel(0.15, 0.05)
RUN = f"""
from dataclasses import replace
import json
from fikm_ros.controller import ControllerConfig
from fikm_ros.sim.simulate import ArmModel, prepare, simulate
config = ControllerConfig(feedforward=True, max_error=0.1, stall_cycles=25)
out = {{n: simulate(prepare(n), config).command.tolist() for n in {CASES!r}}}
lag = ControllerConfig(feedforward=True, max_error=0.1, stall_cycles=25, loop='commanded',
                       acceleration=(10.0,))
out['lag'] = simulate(prepare('arm7_line_2s'), lag, None, ArmModel(0.15, 0.05)).command.tolist()
print(json.dumps(out))
"""


def test_uncompiled_source_gives_the_same_commands_bit_for_bit():
    """NUMBA_DISABLE_JIT=1 runs the kernels as Python: the commands are identical."""
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    done = subprocess.run([sys.executable, '-c', RUN], env=env, capture_output=True, text=True,
                          timeout=300, check=True)
    plain = json.loads(done.stdout)
    for name in CASES:
        assert simulate(prepare(name), NODE_LIKE).command.tolist() == plain[name], name
    lag = simulate(prepare('arm7_line_2s'), LAG, None, ARM)
    assert lag.command.tolist() == plain['lag']


@pytest.mark.parametrize('config', [NODE_LIKE, LAG], ids=['paper-loop', 'lag-loop'])
def test_fused_fikm_cycle_equals_the_composed_step(config):
    """The one-call closed-form path gives what gain, mapping and limits give one by one."""
    chain = load_robot('arm_7dof')
    fused = Controller(chain, config)
    composed = Controller(chain, replace(config, fused=False))  # the other methods' path
    rng = np.random.default_rng(3)
    q_a = q_b = chain.home + 0.2
    for k in range(200):
        goal = np.array([0.3, -0.5, 0.5]) + 0.1 * np.sin(0.05 * k + np.arange(3))
        target = Target(goal, None, rng.normal(0.0, 0.1, 3))
        a, b = fused.step(q_a, target), composed.step(q_b, target)
        assert a.command.tolist() == b.command.tolist() and a.state == b.state
        assert (a.gain, a.oscillating) == (b.gain, b.oscillating)
        q_a, q_b = a.command, b.command


def test_the_kernels_cache_follows_every_source_file(tmp_path):
    """An edit of a source that compiles kernels, a kernel's callee's too, moves numba's cache
    to a new directory (a kernel that inlines another never loads with the other's old code);
    an edit elsewhere keeps it."""
    copy = tmp_path / 'fikm_ros'
    shutil.copytree(compiled.PACKAGE, copy, ignore=shutil.ignore_patterns('__pycache__'))
    before = compiled.cache_dir(copy)
    assert compiled.cache_dir(copy) == before and before.parent == copy / '__pycache__'
    node = copy / 'nodes' / 'fikm_node.py'  # no kernel in it
    node.write_text(node.read_text() + '\n# edited\n')
    assert compiled.cache_dir(copy) == before
    fk = copy / 'kinematics' / 'fk.py'
    fk.write_text(fk.read_text() + '\n# edited\n')
    assert compiled.cache_dir(copy) != before
    if 'NUMBA_CACHE_DIR' not in os.environ:
        import numba
        assert numba.config.CACHE_DIR == str(compiled.cache_dir())

