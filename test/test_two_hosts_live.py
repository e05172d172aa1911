"""Two hosts: the robot's and the operator's, network namespaces joined by a veth pair.

Needs root and ``ip`` (iproute2), as CI has: without them it skips, naming why; as root a
failure to set the hosts up fails the test.
"""
import json
import os
from pathlib import Path
import select
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from fikm_ros.live.processes import executable

HERE = Path(__file__).parent
TAG = f'{os.getpid() % 10000}'
ROBOT, OPERATOR = f'fikm_robot{TAG}', f'fikm_op{TAG}'
SUBNET = f'10.{200 + os.getpid() % 50}.{os.getpid() % 250}'  # inside our own namespaces only

pytestmark = pytest.mark.skipif(
    os.geteuid() != 0 or shutil.which('ip') is None,
    reason='two hosts need root and iproute2 (ip netns) to make network namespaces')


def ip(*args):
    """Run ip with args; fail the test with its output if it fails."""
    done = subprocess.run(['ip', *args], capture_output=True, text=True, check=False)
    assert done.returncode == 0, f'ip {" ".join(args)}: {done.stderr}'


@pytest.fixture
def hosts():
    """Two namespaces joined by a veth pair, with a route for DDS's multicast discovery."""
    ip('netns', 'add', ROBOT)
    ip('netns', 'add', OPERATOR)
    try:
        ip('link', 'add', f'r{TAG}', 'type', 'veth', 'peer', 'name', f'o{TAG}')
        for ns, dev, host in ((ROBOT, f'r{TAG}', 1), (OPERATOR, f'o{TAG}', 2)):
            ip('link', 'set', dev, 'netns', ns)
            ip('-n', ns, 'addr', 'add', f'{SUBNET}.{host}/24', 'dev', dev)
            ip('-n', ns, 'link', 'set', dev, 'up')
            ip('-n', ns, 'link', 'set', 'lo', 'up')
            ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)
        yield
    finally:
        subprocess.run(['ip', 'netns', 'del', ROBOT], check=False)
        subprocess.run(['ip', 'netns', 'del', OPERATOR], check=False)


def in_host(ns, args, **kwargs):
    """Start args in namespace ns with the two-host ROS environment."""
    env = ['env', f'ROS_DOMAIN_ID={50 + os.getpid() % 50}', 'ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET']
    return subprocess.Popen(['ip', 'netns', 'exec', ns, *env, *args], **kwargs)


def read_until(proc, word, seconds):
    """Read proc's stdout lines until one is word; return whether it came within seconds."""
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        ready, _, _ = select.select([proc.stdout], [], [], left)
        if not ready:
            return False
        line = proc.stdout.readline()
        if not line:
            return False
        if line.strip() == word:
            return True
    return False


def test_link_down_holds_then_resumes(hosts):
    """The operator streams a target over the link; 2 s down: STALE_TARGET, no jump; up: on."""
    procs = [in_host(ROBOT, [executable('sim_arm_node')], stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL),
             in_host(ROBOT, [executable('fikm_node')], stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)]
    # Each step waits on what the observer saw, not on a time: under a 2-core load,
    # discovery, and rediscovery after the link came up, took longer than the times the test
    # had allowed. The operator streams until it is stopped.
    observer = in_host(ROBOT, [sys.executable, str(HERE / 'two_hosts_observer.py'), '120'],
                       stdout=subprocess.PIPE, text=True)
    operator = in_host(OPERATOR, [sys.executable, str(HERE / 'two_hosts_operator.py'), '150'])
    try:
        assert read_until(observer, 'tracking', 60.0), 'fikm_node never tracked the operator'
        time.sleep(1.0)  # a second of tracking
        ip('-n', OPERATOR, 'link', 'set', f'o{TAG}', 'down')
        down = time.monotonic()
        time.sleep(2.0)
        ip('-n', OPERATOR, 'link', 'set', f'o{TAG}', 'up')
        ip('-n', OPERATOR, 'route', 'add', '224.0.0.0/4', 'dev', f'o{TAG}')
        up = time.monotonic()
        out, _ = observer.communicate(timeout=150)
    finally:
        for p in (*procs, operator, observer):
            if p.poll() is None:
                p.terminate()
                p.wait(10)
    out = out.strip().splitlines()[-1]
    seen = json.loads(out)
    states = [s for _t, s in seen['states']]
    assert 'TRACKING' in states or 'CONVERGED' in states, states[:20]
    assert 'STALE_TARGET' in states, 'the link went down: the target must go stale'
    stale = states.index('STALE_TARGET')
    assert any(s in ('TRACKING', 'CONVERGED') for s in states[stale:]), 'it must resume'
    q = np.array([c for _t, c in seen['commands']])
    assert np.max(np.abs(np.diff(q, axis=0))) <= 2.5 * 0.02 + 1e-6  # never a jump
    assert up - down >= 2.0
