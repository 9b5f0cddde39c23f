"""The lab pages in real headless Chromium (Debian's, driven by Playwright).

One live server and one browser for the module. For every lab: the page
opens from its URL, the 3D canvas renders, a slider moved in the page sets
the session's parameter (read back over REST) and changes the rendered
scene, and the plots draw points; the 3D view, the controls and the plots are
on screen together at 1440 x 900 and no plot series is blank (on any catalogue
robot of a lab with a robot choice). The frame labels follow their frames, a
preset sets its whole situation and the preset box shows it, a change after a
divergence runs again, the flexible-joint root locus is drawn with its current
poles, the CSV link downloads the whole run since the reset with units. A reload
re-attaches to the same session; two tabs get two sessions.
Screenshots of every lab at 1440 x 900 land in ``artifacts/screenshots/<lab>.png``.
"""

from __future__ import annotations

import json
import time

import httpx
import numpy as np
import pytest

from app.session import Session, lab_ids, lab_spec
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


VIEWPORT = {"width": 1440, "height": 900}

CHARTS = """() => Object.values(window.__viserTestpoints?.uplots ?? {}).map(({chart: u}) => ({
    title: u.root.querySelector('.u-title')?.textContent ?? '', mode: u.mode,
    labels: u.series.map(s => s.label),
    finite: u.series.map((s, i) => i == 0 ? 0 : Array.from(
        (u.mode == 2 ? u.data[i][1] : u.data[i]) ?? []).filter(
            v => v != null && Number.isFinite(v)).length),
    box: (r => [r.x, r.y, r.width, r.height])(u.root.getBoundingClientRect())}))"""


def charts(pg) -> list[dict]:
    return json.loads(pg.evaluate(f"() => JSON.stringify(({CHARTS})())"))


@pytest.fixture
def page(browser, server):
    context = browser.new_context(viewport=VIEWPORT)
    pg = context.new_page()
    outside: list[str] = []
    pg.on("request", lambda r: None if r.url.startswith((server.url, server.ws, "blob:",
                                                         "data:")) else outside.append(r.url))
    yield pg
    if "/s/" in pg.url:  # done with it: the session stops costing the server CPU
        pg.evaluate("sid => fetch(`/api/sessions/${sid}`, {method: 'DELETE'})", session_of(pg))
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
    """Close the page's notifications (viser's note on software WebGL comes a moment
    after the page: try a few times)."""
    for _ in range(4):
        buttons = pg.locator(".mantine-Notification-closeButton").all()
        for button in buttons:
            try:
                button.click(timeout=1000)
            except Exception:  # already gone
                pass
        time.sleep(0.4)
        if not buttons and not pg.locator(".mantine-Notification-closeButton").count():
            return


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
    save_screenshot(page, "landing")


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

    def changed() -> float:  # a new set point shows at the motion's next step (P = 2 s)
        return float(np.mean(np.abs(scene_shot(page) - before).sum(axis=2) > 30))

    assert wait_until(lambda: changed() > 0.001, timeout=6.0, every=0.5), \
        f"{lab}: the 3D view did not change after moving {name}"

    if lab_spec(lab).plots:
        assert wait_until(lambda: max(plot_points(page), default=0) > 20), \
            f"{lab}: no plot drew any point"
    close_notices(page)
    # headless Chromium's "software WebGL" notice comes back: not what a student sees
    page.add_style_tag(content=".mantine-Notification-root{display:none}")
    time.sleep(3.0)  # a few seconds of motion: the plots have a history to show
    save_screenshot(page, lab)
    api.close()


def save_screenshot(pg, name: str) -> None:
    """The page as it is, in ``artifacts/screenshots/<name>.png`` (256 colours: committed)."""
    from io import BytesIO

    from PIL import Image

    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    image = Image.open(BytesIO(pg.screenshot())).convert("RGB")
    image.quantize(256, method=Image.Quantize.FASTOCTREE).save(SCREENSHOTS / f"{name}.png",
                                                              optimize=True)


def _inside(box, area) -> bool:
    x, y, w, h = box
    return x >= area[0] - 1 and y >= area[1] - 1 and x + w <= area[2] + 1 and y + h <= area[3] + 1


@pytest.mark.parametrize("lab", lab_ids())
def test_the_scene_the_controls_and_the_plots_are_on_screen_together(page, server, lab):
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    screen = (0, 0, VIEWPORT["width"], VIEWPORT["height"])
    first = lab_spec(lab).params[0]
    control = page.locator("label", has_text=param_label(first)).first.bounding_box()
    assert wait_until(lambda: len(charts(page)) >= min(2, len(lab_spec(lab).plots)))

    def placed():  # the panels dock as their messages arrive: the canvas then resizes
        canvas = page.evaluate("""() => { let best = null;
            for (const c of document.querySelectorAll('canvas')) {
                const r = c.getBoundingClientRect();
                if (!best || r.width * r.height > best[2] * best[3])
                    best = [r.x, r.y, r.width, r.height]; }
            return best; }""")
        chart = min((c["box"] for c in charts(page)), key=lambda b: b[1])  # the top one
        # the controls docked left, the plots docked right, the 3D view between them
        ok = control["x"] + control["width"] <= canvas[0] + 1 and \
            canvas[0] + canvas[2] <= chart[0] + 1 and canvas[2] >= 550 and canvas[3] >= 750
        return (canvas, chart) if ok else None

    got = wait_until(placed)
    assert got, (control, placed.__name__)
    canvas, chart = got
    assert _inside((control["x"], control["y"], control["width"], control["height"]), screen)
    assert _inside(chart, screen), chart  # a whole plot, no scrolling needed


def awaiting_action(lab: str) -> set[str]:
    """Labels of the series that show an action's result (`Signal.made_by`: the sine
    sweep's points), empty until the student presses it (tested with the action)."""
    spec = lab_spec(lab)
    return {x.label for p in spec.plots for x in p.series
            if any(spec.signal(pick.signal).made_by for pick in (getattr(x, "x", None),
                                                                  getattr(x, "y", None))
                   if pick is not None and hasattr(pick, "signal"))}


def all_filled(chart: dict, waiting: set[str]) -> bool:
    return all(n > 0 for label, n in zip(chart["labels"][1:], chart["finite"][1:], strict=True)
               if label not in waiting)


@pytest.mark.parametrize("lab", lab_ids())
def test_no_plot_series_stays_blank(page, server, lab):
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    shaped = Session.open(lab)  # the page shows the defaults' shaped spec (mrac: no twin)
    want = len(shaped.spec.plots)
    shaped.close()
    waiting = awaiting_action(lab)

    def filled():
        got = charts(page)
        return got if len(got) >= want and all(all_filled(c, waiting) for c in got) else None

    got = wait_until(filled, timeout=20.0)
    assert got, [(c["title"], dict(zip(c["labels"][1:], c["finite"][1:], strict=True)))
                 for c in charts(page) if min(c["finite"][1:]) == 0]


ROBOT_LABS = [lab for lab in lab_ids() if "robot" in [p.name for p in lab_spec(lab).params]]


@pytest.mark.parametrize("lab", ROBOT_LABS)
def test_no_plot_series_stays_blank_on_any_catalogue_robot(page, server, lab):
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    api = httpx.Client(base_url=server.url, timeout=30)
    blank, waiting = {}, awaiting_action(lab)
    for robot in lab_spec(lab).param("robot").options:
        choose(page, "Robot", robot)
        assert wait_until(lambda r=robot: api.get(f"/api/sessions/{sid}").json()["params"][
            "robot"] == r, timeout=20.0)
        time.sleep(1.0)  # the panel and the plots follow the robot's shaped spec

        def filled():
            got = charts(page)
            return got if got and all(all_filled(c, waiting) for c in got) else None

        if not wait_until(filled, timeout=15.0):
            blank[robot] = [(c["title"], [label for label, n in zip(
                c["labels"][1:], c["finite"][1:], strict=True) if n == 0])
                for c in charts(page) if min(c["finite"][1:]) == 0]
    api.close()
    assert blank == {}, blank


def test_the_flexible_joint_root_locus_is_drawn_with_its_current_poles(page, server):
    lab = "flexible-joint"
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)

    def locus():
        return next((c for c in charts(page) if c["mode"] == 2 and "locus" in c["title"].lower()
                     and min(c["finite"][1:]) > 0), None)

    chart = wait_until(locus, timeout=20.0)
    assert chart is not None, [(c["title"], c["finite"]) for c in charts(page)]
    assert len(chart["labels"]) >= 3 and sum(chart["finite"][1:]) > 100  # branches, markers


def test_the_csv_link_downloads_the_whole_run_since_reset_with_units(page, server):
    lab = "euler-angles"
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    for _ in range(2):  # 80 s of simulated time, more than any recent-samples window
        status = page.evaluate("""sid => fetch(`/api/sessions/${sid}/run`, {method: 'POST',
            headers: {'content-type': 'application/json'},
            body: JSON.stringify({seconds: 40})}).then(r => r.status)""", sid)
        assert status == 200
    t_now = json.loads(page.evaluate("sid => fetch(`/api/sessions/${sid}`).then(r => r.text())",
                                     sid))["state"]["t"]
    with page.expect_download() as download:
        page.get_by_text("Download the whole run").first.click()
    text = open(download.value.path(), encoding="utf-8").read()
    header, *rows = [line.split(",") for line in text.strip().splitlines()]
    assert header[0] == "t [s]", header[:3]
    assert any("[deg]" in h for h in header), header  # the recovered angles, in degrees
    times = [float(r[0]) for r in rows]
    assert times[0] == pytest.approx(0.0, abs=0.05) and times[-1] >= min(t_now, 80.0) - 1.0


def test_frame_labels_follow_their_frames(page, server):
    lab = "dh-kinematics"
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    api = httpx.Client(base_url=server.url, timeout=30)

    def labels_on_frames() -> bool:
        frames = np.asarray(api.get(f"/api/sessions/{sid}").json()["state"]["frames"])
        origins = frames[:, :3, 3] + [0.0, 0.0, 0.02]  # a label sits 2 cm above its origin
        got = json.loads(page.evaluate("""() => JSON.stringify(Object.entries(
            window.__viserMutable.nodePoseData).filter(([k]) => k.includes('/label_'))
            .map(([k, v]) => Array.from(v.position).map(Number)))"""))
        return len(got) >= len(origins) and all(
            np.min(np.abs(origins - p).max(axis=1)) < 1e-4 for p in got)

    assert wait_until(labels_on_frames)
    before = page.evaluate("() => JSON.stringify(window.__viserMutable.nodePoseData)")
    set_slider(page, lab, "q1", 75.0)
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["q1"] == 75.0)
    assert wait_until(labels_on_frames)  # moved with the arm, still on the frames
    assert page.evaluate("() => JSON.stringify(window.__viserMutable.nodePoseData)") != before
    api.close()


def choose(pg, label: str, option: str) -> None:
    """Pick ``option`` in the dropdown labelled ``label``, as a student does."""
    row = pg.locator("label", has_text=label).first.locator(
        "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
    row.locator("input:not([type=hidden])").last.click()
    pg.get_by_role("option", name=option, exact=True).click()


def test_a_preset_sets_its_whole_situation_and_the_preset_box_shows_it(page, server):
    lab = "flexible-joint"
    spec = lab_spec(lab)
    preset = spec.preset("link-PD below k (stable)")
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    api = httpx.Client(base_url=server.url, timeout=30)
    set_slider(page, lab, "k", 50.0)  # a situation of the student's own first
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["k"] == 50.0)
    choose(page, "Preset", preset.name)
    # every other value back at its default (a choice brings the values it implies)
    want = spec.validate(dict(preset.values), spec.defaults())

    def whole() -> bool:
        params = api.get(f"/api/sessions/{sid}").json()["params"]
        return all(params[k] == v for k, v in want.items() if k in params) and params["k"] \
            == spec.param("k").default

    assert wait_until(whole), api.get(f"/api/sessions/{sid}").json()["params"]
    row = page.locator("label", has_text="Preset").first.locator(
        "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
    assert wait_until(lambda: row.locator("input:not([type=hidden])").last.input_value()
                      == preset.name)
    assert wait_until(lambda: f"Preset {preset.name}" in page.inner_text("body"))
    api.close()


def test_a_change_after_a_divergence_runs_the_lab_again(page, server):
    lab = "reference-model"
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    api = httpx.Client(base_url=server.url, timeout=30)
    choose(page, "Preset", "too fast for the sampling (diverges)")
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["paused"], timeout=40.0)
    assert wait_until(lambda: "stopped (diverged)" in page.inner_text("body"))
    set_slider(page, lab, "T", 0.1)
    assert wait_until(lambda: not api.get(f"/api/sessions/{sid}").json()["paused"])
    assert wait_until(lambda: "running" in page.inner_text("body")
                      and "stopped (diverged)" not in page.inner_text("body"))
    t0 = api.get(f"/api/sessions/{sid}").json()["state"]["t"]
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["state"]["t"] > t0 + 0.3)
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
    context = browser.new_context(viewport=VIEWPORT)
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


TABLES = """() => [...document.querySelectorAll('.al-mx')].map(box => {
    const t = box.querySelector('table'), r = box.getBoundingClientRect();
    return {caption: t.querySelector('caption')?.textContent ?? '',
            head: [...t.rows[0].cells].map(c => c.textContent),
            rows: [...t.rows].slice(1).map(row => [...row.cells].map(c => c.textContent)),
            right: r.x + r.width, scroll: [box.scrollWidth, box.clientWidth],
            overflow: getComputedStyle(box).overflowX}; })"""


def test_dh_kinematics_on_planar_2r_shows_two_joints_and_whole_tables_in_degrees(page, server):
    """Issue 14's dh-kinematics defects, on the page as a student meets them: on planar-2r
    only q1, q2 (in deg, no "[deg | cm]"), the DH table with headers and units and its angle
    columns in the sliders' degrees (the session's rad values times 180/π, computed here), J
    with two columns, T_0_n and J inside the page (or scrolling in their own box), and no
    rounding noise such as 3.062e-17 where an entry is zero."""
    lab = "dh-kinematics"
    page.goto(f"{server.url}/labs/{lab}/")
    wait_for_panel(page, lab)
    sid = session_of(page)
    api = httpx.Client(base_url=server.url, timeout=30)
    choose(page, "Robot", "planar-2r")
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["robot"]
                      == "planar-2r", timeout=20.0)

    def joint_labels() -> list[str]:
        return [x.strip() for x in page.locator("label").all_inner_texts()
                if x.strip()[:1] == "q" and x.strip()[1:2].isdigit()]

    assert wait_until(lambda: joint_labels() == ["q1 [deg]", "q2 [deg]"], timeout=20.0), \
        joint_labels()
    assert "deg | cm" not in page.inner_text("body")
    set_slider(page, lab, "q1", 0.0)  # cos 90° = 6.1e-17 in T_0_n: rounding noise to hide
    set_slider(page, lab, "q2", 90.0)
    assert wait_until(lambda: api.get(f"/api/sessions/{sid}").json()["params"]["q2"] == 90.0)
    state = api.get(f"/api/sessions/{sid}").json()["state"]
    noise = np.abs(np.asarray(state["T_0_n"], dtype=float))
    assert ((noise > 0) & (noise < 1e-15)).any()  # there is noise to hide


    def tables() -> dict | None:
        got = {t["caption"]: t for t in json.loads(page.evaluate(
            f"() => JSON.stringify(({TABLES})())"))}
        dh = got.get("DH table at q")
        return got if dh and len(dh["rows"]) == 2 and dh["rows"][1][1] == "90" else None

    got = wait_until(tables, timeout=20.0)
    assert got, page.evaluate(f"() => JSON.stringify(({TABLES})())")
    dh, J, T = got["DH table at q"], got["Jacobian J (3.4)"], got["Tool pose T_0_n"]
    assert dh["head"] == ["", "θ [deg]", "d [m]", "a [m]", "α [deg]"], dh["head"]
    assert [r[0] for r in dh["rows"]] == ["link 1", "link 2"]
    shown = np.array([[float(x) for x in r[1:]] for r in dh["rows"]])
    rad = np.asarray(state["dh"], dtype=float)
    np.testing.assert_allclose(shown[:, [0, 3]], np.degrees(rad[:, [0, 3]]), atol=0.01)
    np.testing.assert_allclose(shown[:, [1, 2]], rad[:, [1, 2]], atol=1e-3)
    assert J["head"] == ["", "q1", "q2"] and len(J["rows"]) == 6
    for table in (dh, J, T):
        assert table["right"] <= VIEWPORT["width"] + 0.5, table["caption"]
        assert table["scroll"][0] <= table["scroll"][1] or table["overflow"] == "auto"
        cells = [c for r in table["rows"] for c in r[1:]]
        assert not [c for c in cells if "e-1" in c or "e-2" in c], (table["caption"], cells)
    zeros = [c for r in T["rows"] for c in r[1:] if float(c) == 0.0]
    assert len(zeros) >= 5 and all(c in ("0", "-0", "0.0") for c in zeros), T["rows"]
    api.close()
