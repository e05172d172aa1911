"""A real browser for the view's tests: Debian's chromium, headless, driven by playwright.

WebGL renders without a GPU through SwiftShader. ``make setup`` installs chromium with apt
where it is missing (as root); playwright's own browser download is not used.
"""
from contextlib import contextmanager
import os
from pathlib import Path
import shutil
import time

import numpy as np
from playwright.sync_api import sync_playwright

from fikm_ros.bench.view import CHROMIUM_ARGS, chromium_path

CHROMIUM = chromium_path()
ARGS = list(CHROMIUM_ARGS)
#: viser's default vertical field of view (its camera's fov) [rad].
FOV = np.radians(75.0)
#: Where a test's screenshots are also kept (the README's is one): FIKM_SCREENSHOTS.
KEEP = os.environ.get('FIKM_SCREENSHOTS', '')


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


#: Hides viser's notifications ("Software WebGL rendering detected"): nothing is clicked
#: away, so no click can wait on a navigation, and no toast covers a corner of a picture.
HIDE_NOTIFICATIONS = """
document.addEventListener('DOMContentLoaded', () => {
  const style = document.createElement('style');
  style.textContent = '.mantine-Notifications-root, .mantine-Notification-root '
    + '{ display: none !important; }';
  document.head.appendChild(style);
});
"""


def open_page(browser, url, size=(1200, 800)):
    """Open url in a new page, notifications hidden; return it once it has loaded.

    What the scene shows is waited for by the tests' own conditions (:func:`wait_picture`,
    :func:`wait_text`), not for a time: SwiftShader draws a frame in 0.1 s on an idle machine
    and in seconds on a loaded one.
    """
    page = browser.new_page(viewport={'width': size[0], 'height': size[1]})
    page.set_default_timeout(60_000)
    page.add_init_script(HIDE_NOTIFICATIONS)
    page.goto(url)
    return page


def wait_picture(page, path, check, what, timeout=60.0, before=None):
    """Take screenshots of page to path until check(image) gives (True, figure).

    before() runs ahead of each screenshot (a monitor's spin, say). Return the image;
    raise AssertionError with what and the last figure when timeout [s] runs out.
    """
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    deadline = time.monotonic() + timeout
    while True:
        if before is not None:
            before()
        try:  # a page busy loading (meshes, under load) takes no screenshot: not yet
            image = screenshot(page, path, keep=False,
                               timeout=max(deadline - time.monotonic(), 5.0))
            ok, figure = check(image)
        except PlaywrightTimeout:
            ok, figure = False, 'the page drew no frame to take'
        if ok:
            return image
        if time.monotonic() > deadline:
            raise AssertionError(f'{what}: not seen in {timeout:g} s (last: {figure})')
        page.wait_for_timeout(200)


def wait_text(page, *texts, timeout=30.0):
    """Wait until the page's HTML holds one of texts; raise AssertionError naming them."""
    deadline = time.monotonic() + timeout
    while not any(t in (html := page.content()) for t in texts):
        if time.monotonic() > deadline:
            raise AssertionError(f'none of {texts} on the page in {timeout:g} s '
                                 f'({len(html)} characters of HTML)')
        page.wait_for_timeout(200)


def screenshot(page, path, keep=True, timeout=None):
    """Take a screenshot to path (and, if keep, to FIKM_SCREENSHOTS if set); return it as RGB.

    timeout [s]: how long the page may take to draw the frame (None: the page's default).
    """
    page.screenshot(path=str(path), timeout=None if timeout is None else timeout * 1000)
    if KEEP and keep:
        Path(KEEP).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(KEEP) / Path(path).name)
    import matplotlib.image
    return (matplotlib.image.imread(str(path))[..., :3] * 255).astype(np.uint8)


def orange(image):
    """Return the mask of the link shapes' orange (255, 140, 0) as shaded in the scene."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    # g over 0.4 r: the error plot's red markers (255, 64, 64) are not the links.
    return (r > 150) & (g > 0.4 * r) & (g < 0.75 * r) & (b < 0.35 * r)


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
