"""Every rendered piece in real headless Chromium, on the fixture lab (tests/web/fixture_lab).

One in-process worker (its viser server is what the front relays to) hosts fixture
sessions; Chromium opens viser's page on the worker's port with the session's
websocket path, as the front's page would. What the client holds is read from
viser's own test hooks: ``window.__viserTestpoints.uplots`` (every chart and its
data), ``window.__viserMutable.nodePoseData`` (every node's position as the client
has it: a label is drawn there) and ``window.__viserSceneTree`` (every node's
message and props).
"""

from __future__ import annotations

import asyncio
import json
import math
import time

import numpy as np
import pytest

from app.web.host import HostedSession
from app.web.scene import LABEL_LIFT_M, SceneLayout
from app.web.settings import Settings
from app.web.worker import Worker
from tests.web.conftest import chromium_or_skip
from tests.web.fixture_lab import LINK, FixtureSession

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def worker():
    w = Worker(Settings())
    w.start()
    yield w
    w.shutdown()


@pytest.fixture(scope="module")
def browser():
    executable = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
        yield b
        b.close()


class Tab:
    """A fixture session hosted by the worker and its page in Chromium."""

    def __init__(self, worker: Worker, browser, **initial) -> None:
        s = worker.settings
        self.session = FixtureSession.open_fixture(**initial)
        self.h = HostedSession(self.session, live=True, wake=worker.wake, post=worker.post,
                               plot_window_s=s.plot_window_s, plot_points=s.plot_points)
        worker.sessions[self.h.id] = self.h
        self.context = browser.new_context(viewport={"width": 1440, "height": 900})
        self.page = self.context.new_page()
        base = f"127.0.0.1:{worker.port}"
        self.outside: list[str] = []
        self.page.on("request", lambda r: None if r.url.startswith(
            (f"http://{base}", f"ws://{base}", "blob:", "data:")) else self.outside.append(r.url))
        self.page.goto(f"http://{base}/?websocket=ws://{base}/s/{self.h.id}")
        self.page.wait_for_selector("canvas", timeout=30_000)
        self.page.locator("label", has_text="q1 [deg]").first.wait_for(timeout=30_000)
        assert wait_until(lambda: self.h.views)

    def close(self) -> None:
        self.context.close()
        assert self.outside == [], f"the page loaded from outside the server: {self.outside}"

    def eval(self, js: str):
        return json.loads(self.page.evaluate(f"() => JSON.stringify(({js})())"))


@pytest.fixture
def tab(worker, browser):
    t = Tab(worker, browser)
    yield t
    t.close()


def wait_until(fn, timeout: float = 15.0, every: float = 0.2):
    end = time.monotonic() + timeout
    while True:
        value = fn()
        if value or time.monotonic() > end:
            return value
        time.sleep(every)


CHARTS = """() => Object.values(window.__viserTestpoints?.uplots ?? {}).map(({chart: u}) => ({
    title: u.root.querySelector('.u-title')?.textContent ?? '',
    mode: u.mode,
    labels: u.series.map(s => s.label),
    finite: u.series.map((s, i) => {
        if (i == 0) return 0;
        const col = u.mode == 2 ? u.data[i][1] : u.data[i];
        return Array.from(col ?? []).filter(v => v != null && Number.isFinite(v)).length;
    }),
    x: [u.scales.x.min, u.scales.x.max], y: [u.scales.y.min, u.scales.y.max],
    bbox: [u.bbox.width / devicePixelRatio, u.bbox.height / devicePixelRatio]}))"""

POSES = """() => { const out = {};
    for (const [k, v] of Object.entries(window.__viserMutable.nodePoseData))
        out[k] = Array.from(v.position).map(Number);
    return out; }"""

NODE = """() => { const st = window.__viserSceneTree.getState(); const out = {};
    for (const [k, v] of Object.entries(st)) if (v && v.message)
        out[k] = {type: v.message.type, text: v.message.props?.text,
                  visible: v.visibility ?? true,
                  points: v.message.props?.points ? v.message.props.points.length : null};
    return out; }"""


def charts(tab: Tab) -> list[dict]:
    return tab.eval(CHARTS)


def widget_input(page, label: str):
    """The input of the panel row labelled ``label`` (text box, number box, dropdown)."""
    row = page.locator("label", has_text=label).first.locator(
        "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
    return row.locator("input:not([type=hidden])").last


def choose(page, label: str, option: str) -> None:
    """Pick ``option`` in the dropdown labelled ``label``, as a student does."""
    widget_input(page, label).click()
    page.get_by_role("option", name=option, exact=True).click()


def test_an_xy_chart_draws_every_branch_and_rings_the_current_poles_on_equal_axes(tab):
    def locus():  # drawn, with its data, at its size in the panel
        return next((c for c in charts(tab) if c["title"] == "Root locus"
                     and min(c["finite"][1:]) > 0 and c["bbox"][0] > 100), None)

    chart = wait_until(locus)
    assert chart is not None, charts(tab)
    assert chart["mode"] == 2 and chart["labels"][1:] == ["branch 1", "branch 2", "poles"]
    assert chart["finite"][1] == chart["finite"][2] == 40  # every gain of the locus
    assert chart["finite"][3] == 2 * 19  # two rings of 19 points (once round and a half)
    (x0, x1), (y0, y1), (w, h) = chart["x"], chart["y"], chart["bbox"]
    assert x1 > x0 and y1 > y0, chart
    assert (x1 - x0) / w == pytest.approx((y1 - y0) / h, rel=0.03)  # a unit as long on both


def test_every_chart_of_the_fixture_has_data_in_every_series(tab):
    tab.page.get_by_text("Tip path").first.wait_for()
    got = wait_until(lambda: (lambda cs: cs if len(cs) == 3 and all(
        min(c["finite"][1:]) > 0 for c in cs) else None)(charts(tab)))
    assert got, charts(tab)


def test_a_matrix_panel_is_a_table_with_headers_and_no_rounding_noise_inside_the_panel(tab):
    table = tab.page.locator(".al-mx table").first
    table.wait_for()
    text = table.inner_text()
    assert "e-17" not in text and "Rotation R" in text
    assert [c.strip() for c in table.locator("tr").first.locator("th").all_inner_texts()] == [
        "", "l", "m", "n"]
    box = tab.page.locator(".al-mx").first.bounding_box()
    assert box["x"] + box["width"] <= 1440 + 0.5  # inside the page, never cut at the right


def test_an_image_panel_shows_its_raster_with_its_overlays(tab):
    # the occupancy raster (24 x 36, scaled by 8 to 192 x 288) with the path drawn in blue
    js = """() => [...document.querySelectorAll('img')].filter(i => i.naturalWidth == 288)
        .map(i => { const c = document.createElement('canvas');
            c.width = i.naturalWidth; c.height = i.naturalHeight;
            const g = c.getContext('2d'); g.drawImage(i, 0, 0);
            const d = g.getImageData(0, 0, c.width, c.height).data;
            let blue = 0, dark = 0;
            for (let k = 0; k < d.length; k += 4) {
                if (d[k] < 60 && d[k + 1] > 100 && d[k + 2] > 180) blue++;
                if (d[k] < 90 && d[k + 1] < 90 && d[k + 2] < 100) dark++; }
            return [i.naturalHeight, blue, dark]; })"""
    got = wait_until(lambda: tab.page.evaluate(js))
    assert got, tab.page.evaluate("() => [...document.querySelectorAll('img')].map(i => "
                                  "[i.naturalWidth, i.naturalHeight])")
    height, blue, dark = got[0]
    assert height == 192 and blue > 300 and dark > 1000  # the path, the obstacle disc


def test_labels_move_with_their_frames_in_the_client(tab):
    version, nodes = tab.session.scene_nodes()
    lay = SceneLayout(version, nodes)
    k2 = lay.label_name(lay.names.index("K2"))

    def at(q1: float):
        want = np.array([LINK * math.cos(math.radians(q1)),
                         LINK * math.sin(math.radians(q1)), LABEL_LIFT_M])
        return lambda: k2 in (p := tab.eval(POSES)) and np.allclose(p[k2], want, atol=1e-4)

    assert wait_until(at(30.0)), tab.eval(POSES).get(k2)
    tab.h.gui_set({"q1": 120.0})
    assert wait_until(at(120.0)), tab.eval(POSES).get(k2)


def test_coinciding_labels_show_as_one_in_the_client(tab):
    version, nodes = tab.session.scene_nodes()
    lay = SceneLayout(version, nodes)
    k0, k1 = (lay.label_name(lay.names.index(n)) for n in ("K0", "K1"))

    def merged():
        st = tab.eval(NODE)
        return st.get(k0, {}).get("text") == "K0, K1" and st.get(k1, {}).get("visible") is False

    assert wait_until(merged), {k: tab.eval(NODE).get(k) for k in (k0, k1)}


def test_dynamic_scene_data_reaches_the_client(tab):
    version, nodes = tab.session.scene_nodes()
    lay = SceneLayout(version, nodes)
    trail = lay.single_name(lay.names.index("trail"))
    assert wait_until(lambda: tab.eval(NODE).get(trail, {}).get("points") == 11 * 2 * 3)


def test_the_lecture_typesets_maths_with_the_equation_number_visible(tab):
    tab.page.get_by_role("tab", name="Lecture").click()
    number = tab.page.locator(".al-eqn", has_text="(5.11)")
    number.wait_for()
    assert tab.page.locator("math").count() >= 3
    panel = tab.page.locator(".al-text").first.bounding_box()
    nb = number.bounding_box()
    assert nb["width"] > 0 and panel["x"] <= nb["x"] and nb["x"] + nb["width"] <= \
        panel["x"] + panel["width"] + 0.5  # beside the equation, inside the panel
    eq = tab.page.locator(".al-eqm").first
    wide = eq.evaluate("e => [e.scrollWidth, e.clientWidth, getComputedStyle(e).overflowX]")
    assert wide[2] == "auto" and wide[0] > wide[1]  # too wide: it scrolls in its own box
    mrow = tab.page.locator("math mfrac").first.bounding_box()
    assert mrow["height"] > 15  # a fraction typeset as a fraction, not a line of text


def test_a_log_slider_shows_the_real_value_and_takes_a_typed_one(tab):
    box = widget_input(tab.page, "K [N m/A]")
    assert float(box.input_value()) == pytest.approx(0.01)
    box.fill("2.5e-3")
    box.press("Enter")
    assert wait_until(lambda: tab.session.params["gain"] == pytest.approx(0.0025))
    decade = widget_input(tab.page, "log₁₀")  # the slider's own number box: log10 K
    assert wait_until(lambda: float(decade.input_value()) == pytest.approx(
        math.log10(0.0025), abs=0.02))
    decade.fill("-1")
    decade.press("Enter")
    assert wait_until(lambda: tab.session.params["gain"] == pytest.approx(0.1))
    assert wait_until(lambda: box.input_value() == "0.1")


def test_a_preset_sets_its_whole_situation_and_the_box_shows_it(tab):
    tab.h.gui_set({"q1": 77.0, "extra": 0.9})
    time.sleep(0.3)
    choose(tab.page, "Preset", "folded")
    assert wait_until(lambda: tab.session.preset_name == "folded")
    p = tab.session.params
    assert (p["q1"], p["q2"], p["gain"], p["extra"]) == (30.0, 150.0, 1.0, 0.5)  # defaults
    assert tab.session.state()["t"] < 1.0  # t = 0 when it was loaded
    assert wait_until(lambda: widget_input(tab.page, "Preset").input_value() == "folded")
    assert wait_until(lambda: "Folded: the links overlap" in tab.page.inner_text("body"))
    tab.h.gui_set({"q1": 10.0})
    assert wait_until(lambda: "not the preset any more" in tab.page.inner_text("body"))
    tab.page.get_by_role("button", name="Load the preset again").click()
    assert wait_until(lambda: tab.session.params["q1"] == 30.0 and not
                      tab.session.preset_modified)


def test_widgets_follow_the_session_s_shaped_spec(tab):
    assert tab.page.locator("label", has_text="extra [s]").count() == 1
    tab.h.gui_set({"mode": "b"})
    assert wait_until(lambda: tab.page.locator("label", has_text="extra [s]").count() == 0)
    assert tab.page.locator("label", has_text="q1 [deg]").count() == 1
    tab.h.gui_set({"mode": "a"})
    assert wait_until(lambda: tab.page.locator("label", has_text="extra [s]").count() == 1)


def test_the_page_keeps_its_panel_order_top_to_bottom(tab):
    y = {t: tab.page.get_by_text(t, exact=True).first.bounding_box()["y"]
         for t in ("Fixture lab", "Simulation", "Preset", "Try this", "Arm", "Target")}
    assert list(y) == sorted(y, key=y.get), y


# ------------------------------------------------------------------ the gizmo, as a tab drags it

def _drag(worker: Worker, sid: str, poses: list[tuple[tuple, tuple]]) -> list[dict]:
    """Drag the fixture's gizmo through ``poses`` ((wxyz), (position)) as a tab does;
    returns what the tab was sent meanwhile."""
    from viser import _messages

    from app.web.probe import ViserProbe

    h = worker.sessions[sid]
    version, nodes = h.s.scene_nodes()
    name = SceneLayout(version, nodes).single_name([n.name for n in nodes].index("target"))

    def send(probe, msg) -> None:
        import msgspec

        return probe.ws.send(msgspec.msgpack.encode(msg.as_serializable_dict()))

    async def run() -> list[dict]:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        first = await probe.drain(1.5)
        owner = next(m["owner"] for m in first if m.get("name") == name
                     and m["type"] == "TransformControlsMessage")  # the tab's own variant
        await send(probe, _messages.TransformControlsDragStartMessage(name, owner))
        for wxyz, pos in poses:
            await send(probe, _messages.TransformControlsUpdateMessage(name, wxyz, pos, owner))
            await probe.drain(0.4)
        await send(probe, _messages.TransformControlsDragEndMessage(name, owner))
        got = await probe.drain(1.5)
        await probe.close()
        return [m for m in got if m.get("name") == name]

    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as pool:  # Playwright's loop runs on this thread
        return pool.submit(asyncio.run, run()).result()


def test_dragging_the_gizmo_is_a_validated_set_and_a_refused_pose_snaps_back(worker):
    s = FixtureSession.open_fixture()
    h = HostedSession(s, live=False, wake=worker.wake, post=worker.post)
    worker.sessions[h.id] = h
    try:
        half = math.radians(15.0)
        turn = (math.cos(half), 0.0, 0.0, math.sin(half))  # 30 deg about z: A = 30
        _drag(worker, h.id, [((1.0, 0.0, 0.0, 0.0), (0.2, -0.35, 0.6)),
                             (turn, (0.2, -0.35, 0.6))])
        p = s.params
        assert (p["x"], p["y"], p["z"]) == pytest.approx((0.2, -35.0, 0.6))  # y in cm
        assert (p["A"], p["B"], p["C"]) == pytest.approx((30.0, 0.0, 0.0), abs=1e-6)
        sent = _drag(worker, h.id, [((1.0, 0.0, 0.0, 0.0), (5.0, 0.0, 0.0))])  # x > 1 m
        assert s.params["x"] == pytest.approx(0.2)  # refused, nothing changed
        back = [m for m in sent if m["type"] == "SetPositionMessage"]
        assert back and np.allclose(np.asarray(back[-1]["position"]), (0.2, -0.35, 0.6),
                                    atol=1e-5), sent
    finally:
        worker.op_close(h.id)
