"""A live ``armlab serve``: pages, the websocket relay, capacity, and crash isolation.

A simulated tab (`app.web.probe.ViserProbe`, viser's own wire protocol)
connects through the front's one port exactly as the browser does.
"""

from __future__ import annotations

import asyncio
import os
import re
import signal
import time

import httpx
import numpy as np
import pytest

from app.lab.spec import Param
from app.session import Session, lab_ids, lab_spec
from app.web.panel import param_label
from app.web.probe import ViserProbe

pytestmark = pytest.mark.server


@pytest.fixture(scope="module")
def live(live_factory):
    return live_factory("--workers", "2", "--max-sessions", "6")


def open_page(live, lab: str) -> str:
    """GET /labs/<lab>/ -> the session page path it redirects to."""
    r = live.http.get(f"/labs/{lab}/", follow_redirects=False)
    assert r.status_code == 303, r.text
    return r.headers["location"]


def sid_of(path: str) -> str:
    return path.rstrip("/").rsplit("/", 1)[-1]


def test_landing_page_and_static_files_load_nothing_from_outside(live):
    for path in ("/", "/static/about.html", "/static/app.js", "/static/style.css", "/docs",
                 "/static/figures/model_based_control.svg"):
        r = live.http.get(path)
        assert r.status_code == 200, path
        # every script, style or font reference is a path on this server
        refs = re.findall(r'(?:src|href)="([^"]+)"', r.text) + re.findall(r"url\(([^)]+)\)",
                                                                           r.text)
        assert all(ref.startswith(("/", "#", "data:")) for ref in refs), (path, refs)


def test_docs_page_uses_the_vendored_swagger_ui(live):
    html = live.http.get("/docs").text
    assert "/static/vendor/swagger-ui/swagger-ui-bundle.js" in html
    assert "cdn" not in html.lower() and '"validatorUrl": null' in html
    js = live.http.get("/static/vendor/swagger-ui/swagger-ui-bundle.js")
    assert js.status_code == 200 and len(js.content) > 500_000
    assert live.http.get("/openapi.json").json()["paths"]["/api/sessions/{sid}/params"]


def test_lab_url_opens_a_new_session_and_its_page_is_the_viser_client(live):
    path = open_page(live, "euler-angles")
    assert re.fullmatch(r"/labs/euler-angles/s/[A-Za-z0-9_-]{20,}/", path)
    page = live.http.get(path)
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert "<title>Euler angles · armlab</title>" in page.text
    info = live.http.get(f"/api/sessions/{sid_of(path)}").json()
    # a page session waits for its tab before it plays (a page fetched alone costs no CPU)
    assert info["lab"] == "euler-angles" and info["pending"] is True and info["playing"] is False

    async def attach() -> None:
        probe, _ = await _attach(live, path)
        await probe.close()

    asyncio.run(attach())
    info = live.http.get(f"/api/sessions/{sid_of(path)}").json()
    assert info["pending"] is False and info["playing"] is True  # its first tab started it


def test_two_visits_of_a_lab_url_get_two_sessions(live):
    a, b = open_page(live, "euler-angles"), open_page(live, "euler-angles")
    assert sid_of(a) != sid_of(b)


def test_unknown_lab_page_is_a_404_page_listing_the_labs(live):
    r = live.http.get("/labs/no-such-lab/")
    assert r.status_code == 404 and "text/html" in r.headers["content-type"]
    assert "no-such-lab" in r.text and 'href="/labs/euler-angles/"' in r.text


def test_page_of_an_ended_session_redirects_to_a_fresh_session(live):
    path = open_page(live, "euler-angles")
    live.http.delete(f"/api/sessions/{sid_of(path)}")
    r = live.http.get(path, follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"] == "/labs/euler-angles/"


def test_lab_url_without_slash_redirects(live):
    r = live.http.get("/labs/euler-angles", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/labs/euler-angles/"


async def _attach(live, path: str) -> tuple[ViserProbe, list[dict]]:
    probe = await ViserProbe().open(live.ws + path.rstrip("/"), headers=live.owner_headers())
    messages = await probe.drain(2.5)
    return probe, messages


def test_relay_attaches_a_tab_to_its_session_with_the_generated_panel_and_scene(live):
    path = open_page(live, "dh-kinematics")
    shown = Session.open("dh-kinematics").spec.params  # the page's: no hidden parameter

    async def run():
        probe, messages = await _attach(live, path)
        await probe.close()
        return probe, messages

    probe, messages = asyncio.run(run())
    kinds = {m["type"] for m in messages}
    assert {"BatchedMeshesMessage", "BatchedAxesMessage", "GridMessage", "GuiSliderMessage",
            "GuiUplotMessage", "LabelMessage"} <= kinds
    for p in shown:  # one widget per parameter shown, labelled with symbol and unit
        assert param_label(p) in probe.gui, param_label(p)
    labels = {m["props"]["text"] for m in messages if m["type"] == "LabelMessage"}
    names = {name for text in labels for name in text.split(", ")}  # "K6, TCP": one place
    assert {"K0", "K6", "TCP"} <= names
    assert probe.pose_updates >= 0
    assert live.http.get(f"/api/sessions/{sid_of(path)}").json()["clients"] in (0, 1)


def test_a_slider_moved_in_a_tab_sets_the_param_and_moves_the_scene(live):
    path = open_page(live, "dh-kinematics")
    sid = sid_of(path)
    q1 = lab_spec("dh-kinematics").param("q1")

    async def run():
        probe, _ = await _attach(live, path)
        before = probe.pose_updates
        await probe.move(param_label(q1), 45.0)
        await probe.drain(1.0)
        moved = probe.pose_updates - before
        await probe.close()
        return moved

    moved = asyncio.run(run())
    assert live.http.get(f"/api/sessions/{sid}").json()["params"]["q1"] == 45.0
    assert moved >= 1


def test_a_reconnecting_tab_finds_its_session_as_it_left_it(live):
    path = open_page(live, "euler-angles")
    sid = sid_of(path)
    live.http.patch(f"/api/sessions/{sid}/params", json={"B": 42.0})

    async def run():
        first, _ = await _attach(live, path)
        await first.close()
        second, messages = await _attach(live, path)
        await second.close()
        return second

    second = asyncio.run(run())
    b = lab_spec("euler-angles").param("B")
    assert second.gui[param_label(b)]["value"] == 42.0
    assert live.http.get(f"/api/sessions/{sid}").json()["params"]["B"] == 42.0


def test_websocket_for_an_unknown_session_is_closed_with_a_reason(live):
    async def run():
        try:
            probe = await ViserProbe().open(live.ws + "/labs/euler-angles/s/not-a-session")
            await probe.recv(timeout=5)
        except Exception as exc:  # ConnectionClosed (on the first send or the first read)
            return exc
        return None

    exc = asyncio.run(run())
    assert exc is not None and "unknown session" in str(exc)


def test_full_server_answers_a_clear_page_and_503_json(live_factory):
    small = live_factory("--workers", "1", "--max-sessions", "2")
    paths = [open_page(small, "euler-angles"), open_page(small, "euler-angles")]

    async def full_with_two_tabs() -> tuple[httpx.Response, httpx.Response]:
        tabs = [await ViserProbe().open(small.ws + p.rstrip("/"),
                                        headers=small.owner_headers()) for p in paths]
        try:
            for tab in tabs:
                await tab.drain(1.0)  # attached: the sessions are students', not pending
            async with httpx.AsyncClient(base_url=small.url, timeout=30) as other:
                return (await other.get("/labs/euler-angles/", follow_redirects=False),
                        await other.post("/api/sessions", json={"lab": "euler-angles"}))
        finally:
            for tab in tabs:
                await tab.close()

    page, api = asyncio.run(full_with_two_tabs())
    assert page.status_code == 503 and "text/html" in page.headers["content-type"]
    assert "full" in page.text and "--max-sessions" in page.text
    assert page.headers["retry-after"]
    assert api.status_code == 503 and "full" in api.json()["detail"]
    assert small.health()["sessions"] == 2


def test_a_killed_worker_loses_only_its_sessions_and_is_restarted(live_factory):
    server = live_factory("--workers", "2", "--max-sessions", "10")
    sids = [server.http.post("/api/sessions", json={"lab": "euler-angles"}).json()["id"]
            for _ in range(4)]
    health = server.health()
    pids = [w["pid"] for w in health["workers"]]
    victim = pids[0]
    os.kill(victim, signal.SIGKILL)
    time.sleep(1.0)
    answers = {sid: server.http.post(f"/api/sessions/{sid}/run", json={"seconds": 0.1})
               for sid in sids}
    lost = [sid for sid, r in answers.items() if r.status_code == 503]
    kept = [sid for sid, r in answers.items() if r.status_code == 200]
    assert lost and kept and len(lost) + len(kept) == 4  # sessions are spread over both
    assert all("worker" in answers[sid].json()["detail"] for sid in lost)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        health = server.health()
        if health["restarts"] >= 1 and all(w["alive"] for w in health["workers"]):
            break
        time.sleep(0.5)
    assert health["restarts"] >= 1 and victim not in [w["pid"] for w in health["workers"]]
    fresh = server.http.post("/api/sessions", json={"lab": "euler-angles"})
    assert fresh.status_code == 201
    for sid in kept:
        assert server.http.get(f"/api/sessions/{sid}").status_code == 200
    assert httpx.get(f"{server.url}/api/health", timeout=5).json()["ok"]


def _slider_to_move(lab: str) -> tuple[Param, float]:
    """The lab's first plain float slider and a value at 80 % of its range (on its step)."""
    p = next(p for p in Session.open(lab).spec.params if p.kind == "float" and not p.rebuild)
    value = p.min + 0.8 * (p.max - p.min)
    return p, round(round(value / p.step) * p.step, 9) if p.step > 0 else value


@pytest.mark.parametrize("lab", lab_ids())
def test_every_lab_page_serves_its_panel_scene_and_state_and_follows_a_slider(live, lab):
    """Each lab through the real server: its URL opens a session page titled after the lab,
    a tab gets one widget per shown parameter and the scene, a slider moved in the tab
    reaches the session, and the state over REST has every shown signal, finite."""
    spec = Session.open(lab).spec
    path = open_page(live, lab)
    sid = sid_of(path)
    page = live.http.get(path)
    assert page.status_code == 200 and f"<title>{spec.title} · armlab</title>" in page.text
    p, value = _slider_to_move(lab)

    async def run():
        probe, messages = await _attach(live, path)
        await probe.move(param_label(p), value)
        await probe.drain(1.0)
        await probe.close()
        return probe, messages

    probe, messages = asyncio.run(run())
    try:
        assert [x for x in spec.params if param_label(x) not in probe.gui] == []
        assert {"BatchedMeshesMessage", "GuiUplotMessage"} & {m["type"] for m in messages}
        info = live.http.get(f"/api/sessions/{sid}").json()
        assert info["lab"] == lab and info["params"][p.name] == value
        state = live.http.post(f"/api/sessions/{sid}/run", json={"seconds": 0.1}).json()
        for sig in spec.signals:
            assert sig.name in state, sig.name
            flat = np.asarray(state[sig.name], dtype=object).ravel()
            numbers = [x for x in flat if isinstance(x, float | int)]
            assert all(np.isfinite(numbers)), sig.name
    finally:
        live.http.delete(f"/api/sessions/{sid}")
