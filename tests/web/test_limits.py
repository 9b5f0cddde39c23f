"""Limits per client on a live ``armlab serve``: no one browser or script takes the class's
places (`app.web.gate`).

One small server for the module (10 places, pending page sessions released after 2 s,
3 sessions a browser, 3 API sessions an address, 40 new sessions at once per
address, then one a minute). Each test comes from its own client address (``X-Forwarded-For``, which
uvicorn takes from a proxy on the loopback), so their rate buckets are their own.
"""

from __future__ import annotations

import asyncio
import time

import httpx
import pytest

from app.web.probe import ViserProbe

pytestmark = pytest.mark.server

PENDING_S = 2.0


@pytest.fixture(scope="module")
def live(live_factory):
    return live_factory("--workers", "1", "--max-sessions", "10", "--pending-seconds",
                        str(PENDING_S), "--browser-sessions", "3", "--api-sessions-per-address",
                        "3", "--open-burst", "40", "--open-per-minute", "1")


def client(live, address: str) -> httpx.Client:
    return httpx.Client(base_url=live.url, timeout=30, headers={"X-Forwarded-For": address})


def wait_for(fn, timeout: float = 20.0):
    end = time.monotonic() + timeout
    while not (value := fn()) and time.monotonic() < end:
        time.sleep(0.2)
    return value


def test_tab_less_page_loads_hold_a_quarter_of_the_places_never_play_and_are_released(live):
    seen, statuses, first = [], [], None
    for _ in range(30):  # a crawler: no cookies, a new "browser" per request
        with client(live, "10.0.0.9") as crawler:
            r = crawler.get("/labs/reference-model/", follow_redirects=False)
        statuses.append(r.status_code)
        first = first or r.headers["location"].rstrip("/").rsplit("/", 1)[-1]
        seen.append(live.health()["sessions"])
    assert statuses == [303] * 30
    assert max(seen) <= 4  # pending_limit: a quarter of the places, at least 4
    # a student still gets in, and plays
    with client(live, "10.0.0.10") as student:
        page = student.get("/labs/euler-angles/", follow_redirects=False).headers["location"]

        async def attach() -> None:
            tab = await ViserProbe().open(live.ws + page.rstrip("/"), headers={
                "Cookie": f"armlab_browser={student.cookies['armlab_browser']}",
                "X-Forwarded-For": "10.0.0.10"})
            await tab.drain(1.0)
            await tab.close()

        asyncio.run(attach())
        sid = page.rstrip("/").rsplit("/", 1)[-1]
        info = student.get(f"/api/sessions/{sid}").json()
        assert info["pending"] is False and info["playing"] is True
    # the crawler's last pages never played, and are released after pending_s
    assert live.http.get("/api/stats").json()[0]["n_playing"] == 1  # the student's only
    assert wait_for(lambda: live.health()["sessions"] == 1), live.health()
    assert live.http.get(f"/api/sessions/{first}").status_code == 404
    assert "released: no tab attached within 2 s" in live.log.read_text()
    live.http.delete(f"/api/sessions/{sid}")  # not ours: refused, the session stays
    assert live.health()["sessions"] == 1


def test_one_browser_holds_at_most_its_share_and_is_told_so(live):
    with client(live, "10.0.0.11") as browser:
        pages = [browser.get("/labs/euler-angles/", follow_redirects=False).headers["location"]
                 for _ in range(3)]
        headers = {"Cookie": f"armlab_browser={browser.cookies['armlab_browser']}",
                   "X-Forwarded-For": "10.0.0.11"}

        async def three_tabs() -> tuple[httpx.Response, httpx.Response]:
            tabs = [await ViserProbe().open(live.ws + p.rstrip("/"), headers=headers)
                    for p in pages]
            for tab in tabs:
                await tab.drain(0.5)
            refused = await asyncio.to_thread(browser.get, "/labs/euler-angles/",
                                              follow_redirects=False)
            await tabs[0].close()  # the student closes one tab ...
            first = pages[0].rstrip("/").rsplit("/", 1)[-1]
            await asyncio.to_thread(wait_for, lambda: browser.get(
                f"/api/sessions/{first}").json()["clients"] == 0)
            admitted = await asyncio.to_thread(browser.get, "/labs/euler-angles/",
                                               follow_redirects=False)
            for tab, p in zip(tabs[1:], pages[1:], strict=True):
                await tab.close()
                sid = p.rstrip("/").rsplit("/", 1)[-1]
                await asyncio.to_thread(wait_for, lambda s=sid: browser.get(
                    f"/api/sessions/{s}").json()["clients"] == 0)
            return refused, admitted

        refused, admitted = asyncio.run(three_tabs())
        assert refused.status_code == 429 and "text/html" in refused.headers["content-type"]
        assert int(refused.headers["retry-after"]) >= 1
        assert "already has 3 lab sessions open, each in a tab" in refused.text
        assert admitted.status_code == 303  # ... and its session made room for the new one
        first = pages[0].rstrip("/").rsplit("/", 1)[-1]
        assert browser.get(f"/api/sessions/{first}").status_code == 404
        # pages without tabs never block the browser: the oldest tab-less one is released
        for _ in range(4):
            assert browser.get("/labs/euler-angles/", follow_redirects=False).status_code == 303
    assert "refused 10.0.0.11 GET /labs/euler-angles/: 429" in live.log.read_text()


def test_an_address_holds_at_most_its_api_sessions_others_are_not_affected(live):
    with client(live, "10.0.0.12") as script, client(live, "10.0.0.13") as other:
        from app.web.client import SessionTokens

        script.auth = SessionTokens()
        sids = [script.post("/api/sessions", json={"lab": "euler-angles"}).json()["id"]
                for _ in range(3)]
        r = script.post("/api/sessions", json={"lab": "euler-angles"})
        assert r.status_code == 429 and int(r.headers["retry-after"]) >= 1
        assert "10.0.0.12 already holds 3 API sessions (at most 3)" in r.json()["detail"]
        mine = other.post("/api/sessions", json={"lab": "euler-angles"})
        assert mine.status_code == 201  # another address is not held back
        assert script.delete(f"/api/sessions/{sids[0]}").status_code == 200
        again = script.post("/api/sessions", json={"lab": "euler-angles"})
        assert again.status_code == 201
        for sid in sids[1:] + [again.json()["id"]]:
            script.delete(f"/api/sessions/{sid}")
        other.delete(f"/api/sessions/{mine.json()['id']}",
                     headers={"Authorization": f"Bearer {mine.json()['token']}"})


def test_session_creation_is_rate_limited_per_address_with_retry_after(live):
    with client(live, "10.0.0.14") as flood:
        statuses = [flood.get("/labs/euler-angles/", follow_redirects=False).status_code
                    for _ in range(41)]
        assert statuses[:40] == [303] * 40  # the burst passes (a class's first minute)
        assert statuses[40] == 429
        r = flood.get("/labs/euler-angles/", follow_redirects=False)
        assert r.status_code == 429 and 1 <= int(r.headers["retry-after"]) <= 60
        assert "too many new sessions from 10.0.0.14" in r.text
    with client(live, "10.0.0.15") as neighbour:  # another address: its own bucket
        assert neighbour.get("/labs/euler-angles/", follow_redirects=False).status_code == 303
