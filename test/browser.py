"""A real browser for the view's tests: Debian's chromium, headless, driven by playwright.

WebGL renders without a GPU through SwiftShader. ``make setup`` installs chromium with apt
where it is missing (as root); playwright's own browser download is not used.
"""
from contextlib import contextmanager
import os
from pathlib import Path
import shutil
import time
import urllib.request

import numpy as np
from playwright.sync_api import sync_playwright

from fikm_ros.bench.view import CHROMIUM_ARGS, chromium_path

CHROMIUM = chromium_path()
ARGS = list(CHROMIUM_ARGS)
#: viser's default vertical field of view (its camera's fov) [rad].
FOV = np.radians(75.0)
#: Where a test's screenshots are also kept (the README's is one): FIKM_SCREENSHOTS.
KEEP = os.environ.get('FIKM_SCREENSHOTS', '')


def wait_http(url, timeout=30.0):
    """Wait until url answers; raise TimeoutError naming it if it never does."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError(f'{url} did not answer in {timeout:g} s')


@contextmanager
def chromium():
    """Yield a headless chromium (one per test module: playwright's sync API nests not)."""
    assert Path(CHROMIUM).exists(), f'{CHROMIUM} missing: run make setup (as root)'
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            yield browser
        finally:
            browser.close()


def open_page(browser, url, size=(1200, 800)):
    """Open url in a new page; return it once its 3D canvas is there."""
    page = browser.new_page(viewport={'width': size[0], 'height': size[1]})
    page.goto(url)
    page.wait_for_selector('canvas', timeout=30_000)
    page.wait_for_timeout(2500)  # the scene arrives over the WebSocket
    close = page.locator('.mantine-Notification-closeButton')  # "software WebGL"
    if close.count():
        close.first.click()
    return page


def screenshot(page, path):
    """Take a screenshot to path (and to FIKM_SCREENSHOTS, if set); return it as RGB."""
    page.screenshot(path=str(path))
    if KEEP:
        Path(KEEP).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(KEEP) / Path(path).name)
    import matplotlib.image
    return (matplotlib.image.imread(str(path))[..., :3] * 255).astype(np.uint8)


def orange(image):
    """Return the mask of the link shapes' orange (255, 140, 0) as shaded in the scene."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return (r > 150) & (g > 60) & (g < 0.75 * r) & (b < 0.35 * r)


def project(point, camera, look_at, size, fov=FOV):
    """Return the pixel (x, y) where a point (3,) of the scene shows, z up."""
    camera, look_at, point = (np.asarray(v, dtype=float) for v in (camera, look_at, point))
    forward = (look_at - camera) / np.linalg.norm(look_at - camera)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = point - camera
    x, y, z = d @ right, d @ up, d @ forward
    f = 1.0 / np.tan(fov / 2)
    w, h = size
    return ((f * h / w) * x / z + 1) / 2 * w, (1 - f * y / z) / 2 * h
