"""The inverse-kinematics page in headless Chromium: the target gizmo dragged with the mouse.

The page's target frame is a gizmo bound to x, y, z, A, B, C (`app.lab.target`): the
mouse grabs one of its handles (found on screen by its colour, drei's pivot-control
palette), drags it, and the session's parameters change (read back over REST), the
arm goes to the closed-form solution of the new target (its T_0_6 is the new T_d) and
the 3D view follows. A screenshot of the page after the drag lands in
``artifacts/screenshots/inverse-kinematics-drag.png``.
"""

from __future__ import annotations

import time
from importlib.util import find_spec
from io import BytesIO

import httpx
import numpy as np
import pytest

from app.arm.dh import fkine
from app.lab.target import TARGET, target_pose
from app.robots import load
from tests.web.conftest import SCREENSHOTS, chromium_or_skip

pytestmark = [pytest.mark.browser, pytest.mark.skipif(
    find_spec("app.web.gizmo") is None, reason="the scene's gizmo and label renderers come "
    "with the web branch")]

LAB = "inverse-kinematics"
HANDLES = ((32, 128, 255), (32, 223, 128), (255, 32, 96))  # the gizmo's z, y, x handles
VIEWPORT = {"width": 1440, "height": 900}
VIEW = """() => { let best = null;
    for (const c of document.querySelectorAll('canvas')) {
        const r = c.getBoundingClientRect();
        if (!best || r.width * r.height > best.width * best.height)
            best = {x: r.x, y: r.y, width: r.width, height: r.height}; }
    return best; }"""


def wait_until(fn, timeout: float = 10.0, every: float = 0.2):
    end = time.monotonic() + timeout
    while True:
        value = fn()
        if value or time.monotonic() > end:
            return value
        time.sleep(every)


def session_of(pg) -> str:
    return pg.url.split("/s/", 1)[1].split("/", 1)[0].split("?", 1)[0]


def pixels_of(pg, box) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(BytesIO(pg.screenshot(clip=box))).convert("RGB"), np.int16)


def close_notices(pg) -> None:
    for _ in range(3):
        for button in pg.locator(".mantine-Notification-closeButton").all():
            try:
                button.click(timeout=1000)
            except Exception:  # already gone
                pass
        time.sleep(0.4)


@pytest.fixture(scope="module")
def server(live_factory):
    return live_factory("--workers", "1", "--max-sessions", "8")


@pytest.fixture(scope="module")
def browser():
    executable = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
        yield b
        b.close()


def handle_pixels(pg, box) -> np.ndarray:
    """(k, 2) page coordinates of the pixels in the 3D view drawn in a handle colour."""
    img = pixels_of(pg, box)
    hits = np.zeros(img.shape[:2], bool)
    for colour in HANDLES:
        hits |= np.abs(img - np.array(colour)).max(axis=2) < 18
    ys, xs = np.nonzero(hits)
    return np.column_stack((xs + box["x"], ys + box["y"]))


def test_dragging_the_target_gizmo_sets_the_target_and_the_arm_follows(browser, server):
    context = browser.new_context(viewport=VIEWPORT)
    pg = context.new_page()
    api = httpx.Client(base_url=server.url, timeout=30)
    try:
        pg.goto(f"{server.url}/labs/{LAB}/")
        pg.wait_for_selector("canvas", timeout=30_000)
        pg.get_by_text("random reachable target").first.wait_for(timeout=30_000)
        sid = session_of(pg)
        assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["clients"] == 1)
        time.sleep(1.5)
        close_notices(pg)
        box = pg.evaluate(VIEW)
        first = api.get(f"/api/sessions/{sid}").json()
        before, before_q = first["params"], first["state"]["q"]
        pixels = wait_until(lambda: (lambda p: [p] if len(p) > 30 else None)(
            handle_pixels(pg, box)), timeout=10.0)
        assert pixels, "no gizmo handle on screen"
        pixels = pixels[0]
        shot = pixels_of(pg, box)
        moved = None
        for x, y in pixels[np.random.default_rng(0).permutation(len(pixels))][:12]:
            pg.mouse.move(float(x), float(y))
            pg.mouse.down()
            for k in range(1, 11):   # a slow drag, as a hand does
                pg.mouse.move(float(x) + 6 * k, float(y) - 3 * k)
                time.sleep(0.03)
            pg.mouse.up()
            moved = wait_until(lambda: (lambda p: p if any(
                abs(p[k] - before[k]) > 1e-3 for k in TARGET) else None)(
                api.get(f"/api/sessions/{sid}").json()["params"]), timeout=3.0)
            if moved:
                break
        assert moved, "dragging the gizmo did not reach the session's target"
        now = api.get(f"/api/sessions/{sid}").json()
        state, params = now["state"], now["params"]
        assert state["status"] == "ok", state["message"]
        q = np.array(state["q"])
        assert np.abs(q - np.array(before_q)).max() > 1e-4
        arm = load("articulated-6r")
        assert np.abs(fkine(arm, q) - target_pose(params)).max() < 1e-6  # the arm followed
        assert wait_until(lambda: float(np.mean(np.abs(pixels_of(pg, box) - shot).sum(axis=2)
                                                > 30)) > 0.001, timeout=6.0)
        SCREENSHOTS.mkdir(parents=True, exist_ok=True)
        pg.screenshot(path=str(SCREENSHOTS / f"{LAB}-drag.png"))
    finally:
        api.close()
        if "/s/" in pg.url:
            pg.evaluate("sid => fetch(`/api/sessions/${sid}`, {method: 'DELETE'})",
                        session_of(pg))
        context.close()
