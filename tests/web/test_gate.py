"""Admission rules (`app.web.gate`) and owners (`app.web.owners`) over a stand-in pool.

The stand-in keeps the pool's bookkeeping (``where``, ``count``, open, close, peek)
without worker processes, so each rule is checked on its own: who is released to
make room, who is refused, and that concurrent openings count at once.
"""

from __future__ import annotations

import asyncio
import itertools

import pytest

from app.web import gate as gate_mod
from app.web.gate import Buckets, Gate, RefusedError
from app.web.owners import Credentials, NotOwnerError, new_secret
from app.web.pool import PoolFullError, UnknownSessionError
from app.web.settings import Settings


class StandInPool:
    """`WorkerPool`'s session bookkeeping, with tabs set by hand (``clients``)."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.where: dict[str, tuple[object, str]] = {}
        self.clients: dict[str, int] = {}
        self.closed: list[str] = []
        self._ids = itertools.count(1)
        self._opening = 0

    @property
    def count(self) -> int:
        return len(self.where) + self._opening

    async def open(self, lab, params=None, live=False):
        if self.count >= self.limit:
            raise PoolFullError(f"the server is full: all {self.limit} sessions are in use")
        self._opening += 1
        await asyncio.sleep(0)  # another opening may run meanwhile, as with a real worker
        self._opening -= 1
        sid = f"s{next(self._ids)}"
        self.where[sid] = (object(), lab)
        self.clients[sid] = 0
        return {"id": sid, "lab": lab}

    def route(self, sid):
        if sid not in self.where:
            raise UnknownSessionError(f"unknown session {sid!r}")
        return self.where[sid]

    async def call(self, sid, op, **_):
        self.route(sid)
        assert op == "peek"
        return {"clients": self.clients[sid]}

    async def close(self, sid):
        self.route(sid)
        del self.where[sid]
        self.closed.append(sid)
        return {"id": sid, "closed": True}


def make(limit: int = 8, **settings) -> tuple[Gate, StandInPool]:
    pool = StandInPool(limit)
    return Gate(Settings(max_sessions=limit, **settings), pool), pool


def run(coro):
    return asyncio.run(coro)


def test_a_token_bucket_refills_at_its_rate_and_tells_how_long_to_wait():
    b = Buckets(3, 0.5)
    assert [b.take("a", now=0.0) for _ in range(4)] == [0.0, 0.0, 0.0, 2.0]
    assert b.take("a", now=1.0) == pytest.approx(1.0)  # half a token back, half to go
    assert b.take("a", now=2.0) == 0.0
    assert b.take("b", now=2.0) == 0.0  # each key its own bucket


def test_only_the_opener_s_token_or_cookie_may_change_a_session():
    gate, _ = make()
    browser = new_secret()
    opened = run(gate.open_api("euler-angles", None, "10.0.0.1", Credentials(browser=browser)))
    sid, token = opened["id"], opened["token"]
    gate.check(sid, Credentials(token=token))
    gate.check(sid, Credentials(browser=browser))  # the browser that sent the POST
    for creds in (Credentials(), Credentials(token=new_secret()),
                  Credentials(token=new_secret(), browser=new_secret())):
        with pytest.raises(NotOwnerError, match="belongs to the client that opened it"):
            gate.check(sid, creds)
    with pytest.raises(UnknownSessionError):  # an unknown session is 404 first, not 403
        gate.check("nope", Credentials(token=token))


def test_a_script_without_credentials_changes_only_the_api_sessions_of_its_own_address():
    """``Settings.script_address``: an empty request from the opening address may change an
    API session (a curl one-liner); another address, a wrong token, a page session, or the
    setting off: 403."""
    gate, _ = make()
    sid = run(gate.open_api("euler-angles", None, "10.0.0.1", Credentials()))["id"]
    gate.check(sid, Credentials(), "10.0.0.1")
    for creds, address in ((Credentials(), "10.0.0.9"), (Credentials(), None),
                           (Credentials(token=new_secret()), "10.0.0.1"),
                           (Credentials(browser=new_secret()), "10.0.0.1")):
        with pytest.raises(NotOwnerError):
            gate.check(sid, creds, address)
    page = run(gate.open_page("euler-angles", "10.0.0.1", new_secret()))["id"]
    with pytest.raises(NotOwnerError):  # a browser's session: its cookie or nothing
        gate.check(page, Credentials(), "10.0.0.1")
    strict, _ = make(script_address=False)
    sid = run(strict.open_api("euler-angles", None, "10.0.0.1", Credentials()))["id"]
    with pytest.raises(NotOwnerError):
        strict.check(sid, Credentials(), "10.0.0.1")


def test_pending_page_sessions_are_bounded_and_the_oldest_goes_first():
    gate, pool = make(limit=8)  # pending_limit: max(4, 8 // 4) = 4
    sids = [run(gate.open_page("euler-angles", "10.0.0.2", new_secret()))["id"]
            for _ in range(6)]
    assert len(pool.where) == 4 and pool.closed == sids[:2]
    gate.attached(sids[2])  # a tab came: no longer pending, never released for room
    run(gate.open_page("euler-angles", "10.0.0.2", new_secret()))  # 4 pending again
    assert pool.closed == sids[:2]
    run(gate.open_page("euler-angles", "10.0.0.2", new_secret()))
    assert sids[2] in pool.where and pool.closed == sids[:2] + [sids[3]]


def test_a_full_server_releases_a_pending_session_only_once_it_has_waited(monkeypatch):
    gate, pool = make(limit=4, max_pending=4)
    clock = [1000.0]
    monkeypatch.setattr(gate_mod.time, "monotonic", lambda: clock[0])
    crawled = [run(gate.open_page("euler-angles", "10.0.0.3", new_secret()))["id"]
               for _ in range(4)]
    with pytest.raises(PoolFullError):  # all just opened: their tabs may be on their way
        run(gate.open_api("euler-angles", None, "10.0.0.4", Credentials()))
    clock[0] += gate_mod.PENDING_GRACE_S
    opened = run(gate.open_api("euler-angles", None, "10.0.0.4", Credentials()))
    assert pool.closed == crawled[:1] and opened["id"] in pool.where


def test_a_browser_past_its_share_loses_a_tab_less_session_or_is_refused():
    gate, pool = make(limit=20, browser_sessions=2)
    browser = new_secret()
    a, b = (run(gate.open_page("euler-angles", "10.0.0.5", browser))["id"] for _ in range(2))
    pool.clients[a] = pool.clients[b] = 1
    gate.attached(a)
    gate.attached(b)
    with pytest.raises(RefusedError, match="already has 2 lab sessions open, each in a tab"):
        run(gate.open_page("euler-angles", "10.0.0.5", browser))
    pool.clients[a] = 0  # its tab closed
    c = run(gate.open_page("euler-angles", "10.0.0.5", browser))["id"]
    assert pool.closed == [a] and {b, c} <= set(pool.where)
    run(gate.open_page("euler-angles", "10.0.0.5", new_secret()))  # another browser: free


def test_concurrent_api_openings_count_against_the_address_at_once():
    gate, pool = make(limit=20, api_sessions_per_address=3)

    async def burst():
        return await asyncio.gather(
            *(gate.open_api("euler-angles", None, "10.0.0.6", Credentials()) for _ in range(5)),
            return_exceptions=True)

    out = run(burst())
    assert sum(isinstance(x, dict) for x in out) == 3
    assert sum(isinstance(x, RefusedError) and x.status == 429 for x in out) == 2
    assert len(pool.where) == 3


def test_the_creation_rate_refuses_past_the_burst_with_a_retry_time():
    gate, _ = make(limit=50, open_burst=3, open_per_minute=6.0)
    for _ in range(3):
        run(gate.open_api("euler-angles", None, "10.0.0.7", Credentials()))
    with pytest.raises(RefusedError, match="too many new sessions from 10.0.0.7") as refused:
        run(gate.open_api("euler-angles", None, "10.0.0.7", Credentials()))
    assert refused.value.status == 429 and 9 <= refused.value.retry_after <= 10
    assert refused.value.retry_header == "10"
    run(gate.open_api("euler-angles", None, "10.0.0.8", Credentials()))  # another address
