"""The lab pages in real headless Chromium (Debian's, driven by Playwright).

One live server and one browser for the module. For every lab: the page
opens from its URL, the 3D canvas renders, a slider moved in the page sets
the session's parameter (read back over REST) and changes the rendered
scene, and the plots draw points. A reload re-attaches to the same session;
two tabs get two sessions.
Screenshots of every lab land in ``artifacts/screenshots/``.
"""

from __future__ import annotations

import time

import httpx
import numpy as np
import pytest

from app.session import lab_ids, lab_spec
from app.web.panel import param_label
from tests.web.conftest import SCREENSHOTS, chromium_or_skip

pytestmark = pytest.mark.browser

# The slider each lab page moves, and where to: one that changes the picture.
MOVES = {"euler-angles": ("A", 75.0), "dh-kinematics": ("q1", 60.0),
         "reference-model": ("amplitude", -40.0), "mrac": ("amplitude", 70.0),
         "frames": ("angle2", 80.0), "jacobian-statics": ("q2", 45.0)}


def move_for(lab: str) -> tuple[str, float]:
    """The lab's slider to move: from MOVES, else its first plain float slider at 80 %."""
    if lab in MOVES:
        return MOVES[lab]
    p = next(p for p in lab_spec(lab).params if p.kind == "float" and not p.rebuild)
    value = p.min + 0.8 * (p.max - p.min)
    return p.name, round(value / p.step) * p.step if p.step > 0 else value


@pytest.fixture(scope="module")
def server(live_factory):
    return live_factory("--workers", "2", "--max-sessions", "40")


@pytest.fixture(scope="module")
def browser():
    executable = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
        yield b
        b.close()


@pytest.fixture
def page(browser, server):
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    pg = context.new_page()
    outside: list[str] = []
    pg.on("request", lambda r: None if r.url.startswith((server.url, server.ws, "blob:",
                                                         "data:")) else outside.append(r.url))
    yield pg
    context.close()
    assert outside == [], f"the page loaded from outside the server: {outside}"


def session_of(pg) -> str:
    return pg.url.split("/s/", 1)[1].split("/", 1)[0].split("?", 1)[0]


def wait_for_panel(pg, lab: str) -> None:
    """Canvas up, websocket connected, the lab's widgets built."""
    pg.wait_for_selector("canvas", timeout=30_000)
    first = lab_spec(lab).params[0]
    pg.locator("label", has_text=param_label(first)).first.wait_for(timeout=30_000)


def close_notices(pg) -> None:
    for button in pg.locator(".mantine-Notification-closeButton").all():
        try:
            button.click(timeout=1000)
        except Exception:  # already gone
            pass


def scene_shot(pg) -> np.ndarray:
    """Pixels of the 3D view (the largest canvas; the plots are canvases too)."""
    box = pg.evaluate("""() => {
        let best = null;
        for (const c of document.querySelectorAll('canvas')) {
            const r = c.getBoundingClientRect();
            if (!best || r.width * r.height > best.width * best.height)
                best = {x: r.x, y: r.y, width: r.width, height: r.height};
        }
        return best;
    }""")
    from io import BytesIO

    from PIL import Image

    png = pg.screenshot(clip=box)
    return np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.int16)


def plot_points(pg) -> list[int]:
    """Per uPlot chart, the pixels drawn in its first series' colour (#1c7ed6)."""
    return pg.evaluate("""() => [...document.querySelectorAll('.uplot canvas')].map(c => {
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 4)
            if (Math.abs(d[i] - 28) < 30 && Math.abs(d[i+1] - 126) < 30
                && Math.abs(d[i+2] - 214) < 30 && d[i+3] > 0) n++;
        return n;
    })""")


def set_slider(pg, lab: str, name: str, value: float) -> None:
    """Type into the number box of a slider, as a student does, and confirm."""
    label = pg.locator("label", has_text=param_label(lab_spec(lab).param(name))).first
    target = label.get_attribute("for")
    box = pg.locator(f"[id='{target}'] ~ div input").first
    box.fill(f"{value:g}")
    box.press("Enter")


def wait_until(fn, timeout: float = 10.0, every: float = 0.2):
    end = time.monotonic() + timeout
    while True:
        value = fn()
        if value or time.monotonic() > end:
            return value
        time.sleep(every)


def test_landing_page_shows_a_card_per_lab_linking_to_its_page(page, server):
    page.goto(server.url + "/")
    page.wait_for_selector(".card")
    cards = page.locator(".card")
    assert cards.count() == len(lab_ids())
    for lab in lab_ids():
        card = page.locator(f".card[data-lab='{lab}']")
        assert card.get_attribute("href") == f"/labs/{lab}/"
        assert lab_spec(lab).title in card.inner_text()
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / "landing.png"))


@pytest.mark.parametrize("lab", lab_ids())
def test_lab_page_renders_follows_its_slider_and_plots(page, server, lab):
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    api = httpx.Client(base_url=server.url, timeout=30)
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["clients"] == 1)
    time.sleep(0.7)
    close_notices(page)
    before = scene_shot(page)

    name, value = move_for(lab)
    set_slider(page, lab, name, value)
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"][name] == value), \
        f"{lab}: moving {name} in the page did not reach the session"
    time.sleep(0.7)
    after = scene_shot(page)
    changed = float(np.mean(np.abs(after - before).sum(axis=2) > 30))
    assert changed > 0.001, f"{lab}: the 3D view did not change after moving {name}"

    if lab_spec(lab).plots:
        assert wait_until(lambda: max(plot_points(page), default=0) > 20), \
            f"{lab}: no plot drew any point"
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / f"{lab}.png"))
    api.close()


def test_a_reload_reattaches_to_the_same_session_with_nothing_lost(page, server):
    lab = "dh-kinematics"
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    set_slider(page, lab, "q2", 30.0)
    api = httpx.Client(base_url=server.url, timeout=30)
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["q2"] == 30.0)
    t_before = api.get(f"/api/sessions/{sid}").json()["state"]["t"]
    page.reload()
    wait_for_panel(page, lab)
    assert session_of(page) == sid, "a reload must keep the session"
    after = api.get(f"/api/sessions/{sid}").json()
    assert after["params"]["q2"] == 30.0 and after["state"]["t"] >= t_before
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["clients"] == 1)
    label = page.locator("label", has_text=param_label(lab_spec(lab).param("q2"))).first
    box = page.locator(f"[id='{label.get_attribute('for')}'] ~ div input").first
    assert float(box.input_value()) == pytest.approx(30.0)
    api.close()


def test_two_tabs_from_the_landing_page_get_independent_sessions(browser, server):
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    try:
        tabs = []
        for _ in range(2):
            pg = context.new_page()
            pg.goto(server.url + "/")
            pg.locator(".card[data-lab='euler-angles']").click()
            wait_for_panel(pg, "euler-angles")
            tabs.append(pg)
        a, b = (session_of(pg) for pg in tabs)
        assert a != b
        set_slider(tabs[0], "euler-angles", "B", 35.0)
        api = httpx.Client(base_url=server.url, timeout=30)
        assert wait_until(lambda: api.get(f"/api/sessions/{a}").json()["params"]["B"] == 35.0)
        default = lab_spec("euler-angles").param("B").default
        assert api.get(f"/api/sessions/{b}").json()["params"]["B"] == default
        api.close()
    finally:
        context.close()


def test_a_session_url_drives_only_its_own_browser_s_session(browser, server):
    """The owner's browser keeps its session after a reload and in a new tab with the URL
    pasted; another browser opening the same URL gets a session of its own."""
    lab = "euler-angles"
    api = httpx.Client(base_url=server.url, timeout=30)
    owner = browser.new_context(viewport={"width": 1400, "height": 900})
    other = browser.new_context(viewport={"width": 1400, "height": 900})
    try:
        first = owner.new_page()
        first.goto(f"{server.url}/labs/{lab}/")
        wait_for_panel(first, lab)
        sid, url = session_of(first), first.url
        cookie = next(c for c in owner.cookies() if c["name"] == "armlab_browser")
        assert cookie["httpOnly"] and cookie["sameSite"] == "Lax" and cookie["path"] == "/"
        set_slider(first, lab, "B", 35.0)
        assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["B"] == 35.0)
        first.reload()
        wait_for_panel(first, lab)
        assert session_of(first) == sid  # a reload keeps it
        pasted = owner.new_page()
        pasted.goto(url)
        wait_for_panel(pasted, lab)
        assert session_of(pasted) == sid  # so does the URL in another tab of the browser
        set_slider(pasted, lab, "A", 40.0)
        assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["A"] == 40.0)

        stranger = other.new_page()
        stranger.goto(url)  # a shared link: the lab, not someone's sliders
        wait_for_panel(stranger, lab)
        theirs = session_of(stranger)
        assert theirs != sid
        set_slider(stranger, lab, "B", -20.0)
        assert wait_until(lambda: api.get(f"/api/sessions/{theirs}").json()["params"]["B"]
                          == -20.0)
        mine = api.get(f"/api/sessions/{sid}").json()["params"]
        assert (mine["A"], mine["B"]) == (40.0, 35.0)  # untouched by the other browser
        assert api.patch(f"/api/sessions/{sid}/params", json={"B": 0.0}).status_code == 403
    finally:
        owner.close()
        other.close()
        api.close()
