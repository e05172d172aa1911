"""fikm_view under load: its CPU with a browser watching the arm move at 50 Hz joint states.

sim_arm_node publishes joint states at 50 Hz, fikm_node tracks a moving target_pose, and
fikm_view serves the page to headless chromium (Debian's, through playwright, as the tests
drive it). Measured over the run: fikm_view's and fikm_node's CPU, fikm_node's command rate
(the loop must not feel the view), and the page's frame rate (requestAnimationFrame).
"""
import os
from pathlib import Path
import shutil
import time
from typing import Any

import numpy as np

from fikm_ros.bench.live import cpu_seconds
from fikm_ros.errors import FikmError

PORT = 18900 + os.getpid() % 100
#: Headless chromium's flags for WebGL without a GPU (SwiftShader); the browser tests use them.
CHROMIUM_ARGS = ('--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                 '--no-sandbox')


def chromium_path() -> str:
    """Return Debian's chromium executable (which make setup installs with apt)."""
    return shutil.which('chromium') or '/usr/bin/chromium'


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
        m = run.monitor
        m.only_commands()
        pub = m.publisher(PoseStamped, 'target_pose')
        target = circling_target(m, start, 0.1)

        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=list(CHROMIUM_ARGS))
            page = browser.new_page(viewport={'width': 1200, 'height': 800})
            page.goto(f'http://127.0.0.1:{PORT}/', timeout=60_000)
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
