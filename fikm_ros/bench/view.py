"""fikm_view under load: its CPU with a browser watching the arm move at 50 Hz joint states.

sim_arm_node publishes joint states at 50 Hz, fikm_node tracks a moving target_pose, and
fikm_view serves the page to headless chromium (Debian's, through playwright, as the tests
drive it). Measured over the run: fikm_view's and fikm_node's CPU, fikm_node's command rate
(the loop must not feel the view), and the page's frame rate (requestAnimationFrame).
"""
import os
from pathlib import Path
import re
import shutil
import time
from typing import Any
import urllib.request

import numpy as np

from fikm_ros.bench.live import cpu_seconds
from fikm_ros.errors import FikmError

#: The port asked for (the tests' views ask for 18000 to 19499): where fikm_view serves is
#: what it logs (:func:`served_url`).
PORT = 19600 + os.getpid() % 100
#: Headless chromium's flags for WebGL without a GPU (SwiftShader); the browser tests use them.
CHROMIUM_ARGS = ('--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                 '--no-sandbox')


#: How long fikm_view may take to serve its page [s]: about 2 s idle, far more with both cores
#: busy besides (the browser tests allow the same).
SERVE_TIMEOUT_S = 180.0


def chromium_path() -> str:
    """Return Debian's chromium executable (which make setup installs with apt)."""
    return shutil.which('chromium') or '/usr/bin/chromium'


def wait_http(url: str, timeout: float = 30.0) -> None:
    """Wait until url answers 200; raise TimeoutError naming it if it never does."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError(f'{url} did not answer in {timeout:g} s')


def served_url(procs: Any, timeout: float = SERVE_TIMEOUT_S) -> str:
    """Return the URL fikm_view serves at (its log says; viser may move off a busy port).

    Once that URL answers. procs: the :class:`fikm_ros.live.processes.Processes` it runs in.
    """
    deadline = time.monotonic() + timeout
    while True:
        found = re.search(r'serving the view at (\S+)', procs.log('fikm_view'))
        if found:
            break
        if procs.procs['fikm_view'].poll() is not None or time.monotonic() > deadline:
            raise FikmError(f'bench view: fikm_view served nothing ({procs.alive()}; '
                            f'waited at most {timeout:g} s):\n{procs.log("fikm_view")[-2000:]}')
        time.sleep(0.2)
    url = found.group(1).replace('0.0.0.0', '127.0.0.1')
    try:
        wait_http(url, max(1.0, deadline - time.monotonic()))
    except TimeoutError as e:
        raise FikmError(f'bench view: {e} ({procs.alive()})') from e
    return url


def bench_view(seconds: float, domain_id: int) -> dict[str, Any]:
    """Return the view's figures, or {'skipped': why} without chromium or playwright."""
    chromium = chromium_path()
    if not Path(chromium).exists():
        return {'skipped': 'chromium is not installed (make setup installs it as root)'}
    try:
        from playwright.sync_api import Error as PlaywrightError
        from playwright.sync_api import sync_playwright
    except ImportError:
        return {'skipped': 'playwright is not installed (make setup)'}
    from geometry_msgs.msg import PoseStamped

    from fikm_ros.bench.live import circling_target
    from fikm_ros.live.session import LiveRun
    from fikm_ros.sim.simulate import ArmModel, prepare
    prep = prepare('arm7_line_10s')
    start = prep.scenario.points[0]
    with LiveRun(prep, domain_id, arm=ArmModel(rate_hz=50.0), view_port=PORT) as run:
        run.wait_ready()
        url = served_url(run.procs)  # under load, well after fikm_node is ready
        m = run.monitor
        m.only_commands()
        pub = m.publisher(PoseStamped, 'target_pose')
        target = circling_target(m, start, 0.1)

        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=list(CHROMIUM_ARGS))
            page = browser.new_page(viewport={'width': 1200, 'height': 800})
            page.goto(url, timeout=60_000)
            m.stream(pub, target, 2.0)
            page.evaluate('() => { window.__frames = 0; const tick = () => { '
                          'window.__frames++; requestAnimationFrame(tick); }; '
                          'requestAnimationFrame(tick); }')
            # The window opens once the page draws (SwiftShader's first frames can take
            # seconds on a loaded machine): a rate, not a start-up, is measured.
            try:
                page.wait_for_function('() => window.__frames >= 2', polling=100,
                                       timeout=60_000)
            except PlaywrightError as e:
                raise FikmError('bench view: the page drew no frame in 60 s') from e
            pids = {name: run.procs.procs[name].pid for name in ('fikm_view', 'fikm_node')}
            cpu0 = {name: cpu_seconds(pid) for name, pid in pids.items()}
            m.commands.clear()
            frames0 = float(page.evaluate('() => window.__frames'))
            since = int(m.get_clock().now().nanoseconds)  # commands queued before: not counted
            wall0 = time.monotonic()
            m.stream(pub, target, seconds)
            wall = time.monotonic() - wall0
            cpu = {name: (cpu_seconds(pid) - cpu0[name]) / wall for name, pid in pids.items()}
            # The page's rate over a window that holds a frame: a loaded machine's
            # SwiftShader can take seconds for one.
            page.wait_for_function(f'() => window.__frames > {frames0}', polling=100,
                                   timeout=60_000)
            frames = float(page.evaluate('() => window.__frames')) - frames0
            fps = frames / (time.monotonic() - wall0)
            browser.close()
    stamps = np.array(sorted(c[1] for c in m.commands if c[1] >= since), dtype=np.int64)
    rate = float((len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9))

    return {'seconds': seconds, 'joint_states_hz': 50.0,
            'view_cpu_pct_of_core': cpu['fikm_view'] * 100,
            'node_cpu_pct_of_core': cpu['fikm_node'] * 100,
            'node_rate_hz': rate, 'page_fps': fps}
