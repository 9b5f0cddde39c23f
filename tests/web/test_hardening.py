"""No client can break a live ``armlab serve`` for the others (issue 13's probe, as tests).

Odd bodies get a 4xx JSON answer naming what is wrong and never reach a traceback;
request bodies are strict; a session changes only for its owner (token or browser
cookie) while anyone may read it; a websocket's garbage frames are dropped without a
traceback while the other tabs stream on; refusals and divergences are logged.
One server for the module (default limits per client).
"""

from __future__ import annotations

import asyncio
import time

import httpx
import msgspec
import pytest

from app.session import lab_spec
from app.web.probe import ViserProbe

pytestmark = pytest.mark.server

LAB = "reference-model"


@pytest.fixture(scope="module")
def live(live_factory):
    return live_factory("--workers", "1", "--max-sessions", "80")


@pytest.fixture(scope="module")
def sid(live):
    r = live.http.post("/api/sessions", json={"lab": LAB})
    assert r.status_code == 201, r.text
    return r.json()["id"]


def _state(live, sid: str) -> dict:
    body = live.http.get(f"/api/sessions/{sid}").json()
    return {"params": body["params"], "t": body["state"]["t"]}


JSON = {"content-type": "application/json"}
DEEP = 600  # between the ~500 that pickling survives and the 989 that broke it


@pytest.mark.parametrize(("body", "headers", "status", "words"), [
    ('{"T": 1' + "0" * 400 + "}", JSON, 422, "T: expected a finite number"),
    ('{"T": 1' + "0" * 5000 + "}", JSON, 422, "body"),  # past Python's int-parsing limit
    ("[" * DEEP + "]" * DEEP, JSON, 422, f"nested {DEEP} deep"),
    ('{"T": ' + "[" * 989 + "]" * 989 + "}", JSON, 422, "nested 990 deep"),
    ("[" * 20000 + "]" * 20000, JSON, 422, "nested 20000 deep"),
    ("[0.2]", JSON, 422, "body"), ("7", JSON, 422, "body"), ('"T"', JSON, 422, "body"),
    ("null", JSON, 422, "body"),
    (b'{"T": "\xff\xfe"}', JSON, 422, "not UTF-8"),
    ('{"T": 0.2', JSON, 422, "invalid JSON at line 1 column 10"),
    ('{"T": 0.2}', {"content-type": "text/plain"}, 415, "application/json"),
    ("T=0.2", {"content-type": "application/x-www-form-urlencoded"}, 415, "JSON"),
    ('{"T": "' + "x" * 60_000 + '"}', JSON, 422, "T: expected a finite number"),
])
def test_every_odd_params_body_gets_a_4xx_json_answer_naming_it_and_changes_nothing(
        live, sid, body, headers, status, words):
    before = _state(live, sid)
    r = live.http.patch(f"/api/sessions/{sid}/params", content=body, headers=headers)
    assert r.status_code == status, r.text[:300]
    assert r.headers["content-type"] == "application/json"
    detail = r.json()["detail"]
    assert words in detail
    assert len(r.content) < 1000  # a short excerpt of the value, never the value
    assert _state(live, sid) == before


@pytest.mark.parametrize(("path", "body", "name"), [
    ("/run", {"seconds": "1"}, "seconds"), ("/run", {"seconds": True}, "seconds"),
    ("/run", {"seconds": [1]}, "seconds"), ("/run", {"seconds": 10 ** 400}, "seconds"),
    ("/run", {"seconds": 1, "speed": 2}, "speed"), ("/act", {"name": 3}, "name"),
    ("/act", {"name": ["drop"]}, "name"), ("", {"lab": 5}, "lab"),
    ("", {"lab": [LAB]}, "lab"), ("", {"lab": LAB, "params": "T=1"}, "params"),
])
def test_request_bodies_are_strict_numbers_are_numbers_and_ids_are_strings(live, sid, path,
                                                                           body, name):
    before = _state(live, sid)
    url = "/api/sessions" + (f"/{sid}{path}" if path else "")
    r = live.http.post(url, json=body)
    assert r.status_code == 422, r.text
    assert r.json()["param"] == name and name in r.json()["detail"]
    assert _state(live, sid) == before


def test_a_body_past_the_limit_is_refused_with_413_by_length_and_while_streaming(live, sid):
    big = b'{"T": "' + b"x" * 1_000_000 + b'"}'
    r = live.http.patch(f"/api/sessions/{sid}/params", content=big, headers=JSON)
    assert r.status_code == 413 and "at most 65536" in r.json()["detail"]

    def chunks():  # no Content-Length: httpx sends it chunked
        yield b'{"T": "'
        for _ in range(100):
            yield b"x" * 10_000
        yield b'"}'

    r = live.http.patch(f"/api/sessions/{sid}/params", content=chunks(), headers=JSON)
    assert r.status_code == 413 and len(r.content) < 300
    assert "413" in live.log.read_text()  # logged with the client's address


def test_no_odd_body_reached_a_traceback_or_cost_a_worker(live, sid):
    health = live.health()
    assert health["status"] == "ok" and health["restarts"] == 0
    assert live.http.post(f"/api/sessions/{sid}/run", json={"seconds": 0.1}).status_code == 200
    log = live.log.read_text()
    assert "Traceback" not in log and "RecursionError" not in log and "OverflowError" not in log


# ------------------------------------------------------------------ ownership
CHANGES = [("PATCH", "/params", {"T": 0.3}), ("POST", "/run", {"seconds": 0.1}),
           ("POST", "/reset", None), ("POST", "/act", {"name": lab_spec(LAB).actions[0].name}),
           ("DELETE", "", None)]


@pytest.mark.parametrize(("method", "path", "body"), CHANGES)
def test_only_the_token_holder_changes_an_api_session_and_anyone_may_read_it(live, method,
                                                                             path, body):
    opened = live.http.post("/api/sessions", json={"lab": LAB}).json()
    sid, token = opened["id"], opened["token"]
    live.http.post(f"/api/sessions/{sid}/run", json={"seconds": 0.05})
    before = _state(live, sid)
    kw = {"json": body} if body is not None else {}
    # another machine: a client from another address (127.0.0.2 is loopback too); from the
    # opening address only an empty request may (a curl script, `test_gate`)
    elsewhere = httpx.HTTPTransport(local_address="127.0.0.2")
    with httpx.Client(base_url=live.url, timeout=30, transport=elsewhere) as stranger:
        for headers in ({}, {"Authorization": "Bearer " + "A" * 32},
                        {"Authorization": f"Basic {token}"}, {"Cookie": f"armlab_browser={token}"}):
            r = stranger.request(method, f"/api/sessions/{sid}{path}", headers=headers, **kw)
            assert r.status_code == 403, (headers, r.text)
            assert "belongs to the client that opened it" in r.json()["detail"]
        assert _state(live, sid) == before
        assert stranger.get(f"/api/sessions/{sid}").status_code == 200  # reading is open
        assert stranger.get(f"/api/sessions/{sid}/history.csv").status_code == 200
        r = stranger.request(method, f"/api/sessions/{sid}{path}",
                             headers={"Authorization": f"Bearer {token}"}, **kw)
        assert r.status_code == 200, r.text  # the token is the key, whoever sends it
    assert f": 403 session {sid[:8]}" in live.log.read_text()  # one line per refusal


def test_a_page_session_is_its_browser_s_and_another_browser_gets_its_own(live):
    owner = live.http  # its cookie jar is the browser
    r = owner.get("/labs/euler-angles/", follow_redirects=False)
    assert "armlab_browser=" in r.headers["set-cookie"]
    assert "httponly" in r.headers["set-cookie"].lower()
    assert "samesite=lax" in r.headers["set-cookie"].lower()
    page = r.headers["location"]
    sid = page.rstrip("/").rsplit("/", 1)[-1]
    assert owner.get(page).status_code == 200  # the owner's reload
    assert owner.patch(f"/api/sessions/{sid}/params", json={"A": 20.0}).status_code == 200
    stranger_cookie = {"Cookie": f"armlab_browser={'B' * 32}"}
    with httpx.Client(base_url=live.url, timeout=30) as other:
        r = other.get(page, follow_redirects=False, headers=stranger_cookie)
        assert r.status_code == 303 and r.headers["location"] == "/labs/euler-angles/"
        assert other.patch(f"/api/sessions/{sid}/params", json={"A": 0.0}).status_code == 403
    assert owner.get(f"/api/sessions/{sid}").json()["params"]["A"] == 20.0

    async def tabs() -> tuple[list[Exception | None], int]:
        refused: list[Exception | None] = []
        for headers in (stranger_cookie, None):
            try:
                stranger = await ViserProbe().open(live.ws + page.rstrip("/"), headers=headers)
                await stranger.recv(timeout=5)
                refused.append(None)
            except Exception as exc:  # closed with a reason
                refused.append(exc)
        mine = await ViserProbe().open(live.ws + page.rstrip("/"), headers=live.owner_headers())
        await mine.drain(1.5)
        await mine.close()
        return refused, mine.pose_updates + len(mine.gui)

    (other_browser, no_cookie), got = asyncio.run(tabs())
    assert other_browser is not None and "belongs to another browser" in str(other_browser)
    assert no_cookie is not None and "keeps no cookies" in str(no_cookie)
    assert got > 0  # the owner's tab was served


def test_a_client_without_cookies_gets_a_lab_page_after_one_redirect(live):
    """curl -L (no cookie jar): /labs/<id>/ -> its session page, 200, no redirect loop;
    a credential-less script from the opening address may run its own API session."""
    def curl(method: str, path: str, **kw) -> httpx.Response:  # no cookie jar at all
        return httpx.request(method, live.url + path, timeout=30, **kw)

    url, hops = "/labs/euler-angles/", []
    for _ in range(5):
        r = curl("GET", url)
        if r.status_code != 303:
            break
        hops.append(url)
        url = r.headers["location"]
    assert r.status_code == 200 and len(hops) == 1, hops
    assert "<title>" in r.text
    # the same link from elsewhere, without a cookie (a browser new to the server): a
    # session of its own, not this page
    elsewhere = httpx.HTTPTransport(local_address="127.0.0.2")
    with httpx.Client(base_url=live.url, timeout=30, transport=elsewhere) as fresh:
        r = fresh.get(url, follow_redirects=False)
        assert r.status_code == 303 and r.headers["location"] == "/labs/euler-angles/"
    sid = curl("POST", "/api/sessions", json={"lab": LAB}).json()["id"]
    assert curl("POST", f"/api/sessions/{sid}/run", json={"seconds": 0.05}).status_code == 200
    assert curl("DELETE", f"/api/sessions/{sid}").status_code == 200


# ------------------------------------------------------------------ websocket garbage
def test_websocket_garbage_is_dropped_without_a_traceback_and_other_tabs_stream_on(live):
    r = live.http.get("/labs/reference-model/", follow_redirects=False)
    page = r.headers["location"].rstrip("/")

    async def run() -> tuple[int, int, int]:
        other = await ViserProbe().open(live.ws + page, headers=live.owner_headers())
        rude = await ViserProbe().open(live.ws + page, headers=live.owner_headers())
        await other.drain(1.5)
        garbage = [b"\x00\x01\x02not msgpack", "a text frame", b"",
                   msgspec.msgpack.encode({"type": "NoSuchMessage", "x": 1}),
                   msgspec.msgpack.encode([1, 2, 3]), b"\xc1" * 64]
        for _ in range(20):
            for g in garbage:
                await rude.ws.send(g)
        before = other.pose_updates
        await other.drain(2.0)
        moved = other.pose_updates - before
        await rude.drain(0.5)  # still connected: it is answered, not dropped
        rude_frames = rude.frames
        await rude.close()
        await other.close()
        return moved, rude_frames, len(garbage) * 20

    moved, rude_frames, sent = asyncio.run(run())
    assert moved >= 20  # 30 Hz for 2 s, with room for a slow box
    assert rude_frames > 0
    log = live.log.read_text()
    assert "Traceback" not in log and "connection handler failed" not in log, log[-3000:]


def test_a_diverged_session_is_logged_once_with_its_id(live):
    preset = dict(lab_spec(LAB).preset("too fast for the sampling (diverges)").values)
    sid = live.http.post("/api/sessions", json={"lab": LAB, "params": preset}).json()["id"]
    state = live.http.post(f"/api/sessions/{sid}/run", json={"seconds": 3.0}).json()
    assert state["paused"] is True
    live.http.post(f"/api/sessions/{sid}/run", json={"seconds": 1.0})  # paused: nothing new
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and sid[:8] not in live.log.read_text():
        time.sleep(0.2)
    lines = [ln for ln in live.log.read_text().splitlines() if sid[:8] in ln and "diverged" in ln]
    assert len(lines) == 1, lines


# ------------------------------------------------------------------ a class behind one NAT
def test_a_class_of_60_behind_one_address_all_get_their_sessions(live):
    nat = {"X-Forwarded-For": "10.20.30.40"}  # uvicorn takes it from a loopback proxy

    async def student(k: int) -> int:
        async with httpx.AsyncClient(base_url=live.url, timeout=60, headers=nat) as browser:
            r = await browser.get("/labs/euler-angles/", follow_redirects=False)
            if r.status_code != 303:
                return r.status_code
            cookie = {"Cookie": f"armlab_browser={browser.cookies['armlab_browser']}"}
            tab = await ViserProbe().open(live.ws + r.headers["location"].rstrip("/"),
                                          headers={**cookie, **nat})
            await tab.drain(0.3)
            await tab.close()
            return 303

    async def lecture() -> list[int]:
        out = []
        for start in range(0, 60, 10):  # ten at a time, as a room does
            out += await asyncio.gather(*(student(k) for k in range(start, start + 10)))
        return out

    assert asyncio.run(lecture()) == [303] * 60
    assert live.health()["sessions"] >= 60
