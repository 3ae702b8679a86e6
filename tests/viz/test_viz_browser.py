"""fcc_pin.viz in a real headless Chromium: the arm is drawn and the animation moves.

Uses playwright (pip) driving the system Chromium (Debian package ``chromium``); never
``playwright install``. Without a Chromium executable the tests skip on a workstation
and *fail* when the environment variable ``CI`` is set (CI installs Chromium first).
Screenshots go to pytest's tmp_path, and also to ``$FCC_PIN_SCREENSHOT_DIR`` when set.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from fcc_pin import viz

pytestmark = pytest.mark.browser

WIDTH, HEIGHT = 800, 600
LAUNCH_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
DURATION = 2.0  # s of simulated motion
Q1_END = 1.2  # rad: link 1 rises from horizontal to 1.2 rad


def find_browser() -> str | None:
    candidates = [
        os.environ.get("FCC_PIN_CHROMIUM"),
        "/usr/bin/chromium",
        shutil.which("chromium"),
        shutil.which("chromium-browser"),
        shutil.which("google-chrome"),
    ]
    for candidate in candidates:
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


BROWSER = find_browser()
MISSING = ("no Chromium executable found (install the Debian package 'chromium' "
           "or set FCC_PIN_CHROMIUM)")  # fmt: skip


@pytest.fixture(scope="module", autouse=True)
def _require_browser():
    """Skip without Chromium on a workstation; fail in CI (``CI`` set), where it is required."""
    if BROWSER is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI is set but {MISSING}: the browser tests are required in CI")
        pytest.skip(MISSING)

LOADED_JS = """() => {
    let node = window.viewer && viewer.scene_tree;
    for (const key of ["meshcat", "fcc_pin", "robot", "visuals", "link1_0", "<object>"]) {
        node = node && node.children[key];
    }
    return !!node && !!node.object.isMesh && viewer.animator.duration > 0;
}"""

SEEK_JS = """(time) => {
    const animator = viewer.animator;
    animator.pause();
    animator.seek(time);
    viewer.render();
    return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)));
}"""

PROJECT_JS = """([x, y, z]) => {
    // meshcat's scene is rotated (z up); project the point from scene to screen.
    const camera = viewer.camera;
    viewer.scene.updateMatrixWorld();
    camera.updateMatrixWorld();
    const v = viewer.scene.localToWorld(camera.position.clone().set(x, y, z)).project(camera);
    const canvas = viewer.renderer.domElement;
    return [(v.x + 1) / 2 * canvas.clientWidth, (1 - v.y) / 2 * canvas.clientHeight];
}"""


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail(
            "Chromium is installed but the pip package 'playwright' is not: "
            "pip install playwright (no 'playwright install' needed)"
        )
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(profile),
            executable_path=BROWSER,
            headless=True,
            args=LAUNCH_ARGS,
            viewport={"width": WIDTH, "height": HEIGHT},
            device_scale_factor=1,
        )
        try:
            yield context
        finally:
            context.close()


@pytest.fixture(scope="module")
def run():
    t = np.linspace(0.0, DURATION, 1001)
    q = np.c_[Q1_END * t / DURATION, np.zeros_like(t)]
    return t, q, q + np.array([0.25, 0.3])


def link1_centre(arm, q: np.ndarray) -> np.ndarray:
    """World position (m) of the centre of link 1's orange cylinder at ``q``."""
    data = arm.model.createData()
    geometry_data = arm.visual_model.createData()
    pin.forwardKinematics(arm.model, data, q)
    pin.updateGeometryPlacements(arm.model, data, arm.visual_model, geometry_data)
    return geometry_data.oMg[arm.visual_model.getGeometryId("link1_0")].translation.copy()


def orange_mask(png: bytes) -> np.ndarray:
    """Pixels of link 1's colour (rgba 0.95 0.55 0.15, shaded): orange, not red, not blue."""
    from PIL import Image

    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 120) & (r - b > 60) & (g > 0.4 * r) & (g < 0.85 * r)


def screenshot(page, name: str, tmp_path: Path) -> bytes:
    png = page.screenshot()
    (tmp_path / name).write_bytes(png)
    if os.environ.get("FCC_PIN_SCREENSHOT_DIR"):
        target = Path(os.environ["FCC_PIN_SCREENSHOT_DIR"])
        target.mkdir(parents=True, exist_ok=True)
        (target / name).write_bytes(png)
    return png


def orange_near(mask: np.ndarray, pixel, radius: int = 14) -> int:
    u, v = (int(round(c)) for c in pixel)
    window = mask[max(v - radius, 0) : v + radius + 1, max(u - radius, 0) : u + radius + 1]
    return int(window.sum())


def check_arm_moves(page, arm, run, time_scale: float, tmp_path: Path, tag: str) -> None:
    """Seek to the start and the end; link 1 must be drawn where kinematics puts it."""
    t, q, _ = run
    page.wait_for_function(LOADED_JS, timeout=20_000)
    assert page.evaluate("viewer.animator.duration") == pytest.approx(DURATION / time_scale)
    masks, expected = [], []
    for k, index in enumerate((0, len(t) - 1)):
        page.evaluate(SEEK_JS, float(t[index]) / time_scale)
        masks.append(orange_mask(screenshot(page, f"{tag}_{k}.png", tmp_path)))
        expected.append(page.evaluate(PROJECT_JS, link1_centre(arm, q[index]).tolist()))
    for mask, pixel in zip(masks, expected, strict=True):
        assert mask.sum() > 300, "link 1 (orange) is not drawn"
        assert 0 <= pixel[0] < WIDTH and 0 <= pixel[1] < HEIGHT
        assert orange_near(mask, pixel) > 150, f"no orange pixels around {pixel}"
    # The frames differ: link 1 left its start position and the images disagree.
    assert orange_near(masks[1], expected[0]) < 0.2 * orange_near(masks[0], expected[0])
    assert expected[1][1] < expected[0][1] - 50  # it rose on screen
    assert (masks[0] ^ masks[1]).sum() > 500


def test_static_html_plays_offline(browser, arm, run, tmp_path):
    t, q, q_des = run
    path = viz.export_html(arm, t, q, q_des, path=tmp_path / "run.html", time_scale=0.5)
    requests: list[str] = []
    browser.set_offline(True)
    page = browser.new_page()
    try:
        page.on("request", lambda request: requests.append(request.url))
        page.goto(path.as_uri())
        check_arm_moves(page, arm, run, 0.5, tmp_path, "static")
    finally:
        page.close()
        browser.set_offline(False)
    assert all(url.startswith(("file:", "data:")) for url in requests), requests


def test_live_server_page(browser, arm, run, tmp_path):
    t, q, q_des = run
    with viz.start_server() as viewer:
        viz.animate(arm, t, q, q_des, viewer=viewer, time_scale=2.0)
        page = browser.new_page()
        try:
            page.goto(viewer.url)
            assert page.url.startswith("http://127.0.0.1:")
            page.wait_for_function(LOADED_JS, timeout=20_000)
            assert page.evaluate("viewer.num_messages_received") > 0  # via the websocket
            viewer.wait(timeout=10)
            assert viewer.browsers() == 1
            # Playback runs by itself: the animation time advances.
            page.evaluate("viewer.animator.reset(); viewer.animator.play()")
            first = page.evaluate("viewer.animator.time")
            page.wait_for_timeout(300)
            assert page.evaluate("viewer.animator.time") > first
            check_arm_moves(page, arm, run, 2.0, tmp_path, "live")
        finally:
            page.close()
