"""Admission: who may open a session now, so that no one client takes a class's places.

Every new session passes here (`Gate.open_page` for a lab page, `Gate.open_api` for
``POST /api/sessions``); every request that changes one passes `Gate.check`
(`app.web.owners`: the opener's token or browser cookie). The rules, each a
`app.web.settings.Settings` field (``ARMLAB_<FIELD>``):

- rate: a client address opens at most ``open_burst`` sessions at once, then
  ``open_per_minute`` (a token bucket). A whole class behind one NAT address passes
  (60 students opening two labs each within the first minute); a script looping on
  ``POST /api/sessions`` or a crawler walking the lab pages does not.
- a browser (its cookie) holds at most ``browser_sessions`` page sessions: opening one
  more releases that browser's oldest session with no tab open, and is refused (429)
  only if every one of them has a tab.
- headless sessions: an address holds at most ``api_sessions_per_address`` of them.
- a page session no tab ever came for (a crawler, a link preview, a prefetch) is
  pending: it does not play, the worker releases it after ``pending_s``, at most
  ``pending_limit`` are pending at once (opening one more releases the oldest), and a
  full server makes room by releasing a pending one that has waited `PENDING_GRACE_S`.
  So tab-less page loads can hold a quarter of the places at most, and never keep a
  student out.

A refusal is `RefusedError`: HTTP 429 with ``Retry-After`` (an HTML page on the page
route), and one log line naming the client.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any

from app.web.owners import Credentials, NotOwnerError, Owner, Owners, digest, new_secret
from app.web.pool import RemoteError, UnknownSessionError, WorkerDownError, WorkerPool
from app.web.settings import Settings

__all__ = ["PENDING_GRACE_S", "Buckets", "Gate", "RefusedError"]

log = logging.getLogger("armlab.gate")

PENDING_GRACE_S = 5.0  # [s] a pending session this young is not released to make room


class RefusedError(Exception):
    """A client asked for more than its share (HTTP ``status``, normally 429)."""

    def __init__(self, detail: str, retry_after: float, status: int = 429) -> None:
        super().__init__(detail)
        self.detail, self.retry_after, self.status = detail, retry_after, status

    @property
    def retry_header(self) -> str:
        """``Retry-After`` in whole seconds (at least 1)."""
        return str(max(1, math.ceil(self.retry_after)))


class Buckets:
    """Token buckets by key: ``capacity`` takes at once, refilled at ``rate`` per second.

    >>> b = Buckets(2, 1.0)
    >>> b.take("a", now=0.0), b.take("a", now=0.0), b.take("a", now=0.0)
    (0.0, 0.0, 1.0)
    >>> b.take("a", now=0.5), b.take("b", now=0.5), b.take("a", now=1.0)
    (0.5, 0.0, 0.0)
    """

    MAX_KEYS = 4096  # past this many addresses, the full (idle) buckets are forgotten

    def __init__(self, capacity: int, rate: float) -> None:
        self.capacity, self.rate = float(capacity), float(rate)
        self._level: dict[str, tuple[float, float]] = {}  # key -> (tokens, at [s])

    def _tokens(self, key: str, now: float) -> float:
        tokens, at = self._level.get(key, (self.capacity, now))
        return min(self.capacity, tokens + max(0.0, now - at) * self.rate)

    def take(self, key: str, now: float | None = None) -> float:
        """Take one token: 0.0 if there was one, else the seconds until there is."""
        now = time.monotonic() if now is None else now
        tokens = self._tokens(key, now)
        if tokens >= 1.0:
            self._level[key] = (tokens - 1.0, now)
            if len(self._level) > self.MAX_KEYS:
                self._level = {k: v for k, v in self._level.items()
                               if self._tokens(k, now) < self.capacity}
            return 0.0
        self._level[key] = (tokens, now)
        return (1.0 - tokens) / self.rate if self.rate > 0 else math.inf


class Gate:
    """The admission rules over one `WorkerPool`, and the owners of its sessions."""

    def __init__(self, settings: Settings, pool: WorkerPool) -> None:
        self.settings, self.pool = settings, pool
        self.owners = Owners()
        self.opens = Buckets(settings.open_burst, settings.open_per_minute / 60.0)

    # ------------------------------------------------------------ opening
    async def open_page(self, lab: str, address: str, browser: str) -> dict[str, Any]:
        """A page session for ``browser`` (its cookie): pending until its tab comes."""
        s = self.settings
        self.owners.prune(self.pool.where)
        self._rate(address)
        mine = self.owners.of_browser(digest(browser))
        if len(mine) >= s.browser_sessions:
            await self._release_tabless(mine, len(mine) - s.browser_sessions + 1)
        await self._make_room(pending=True)
        owner = Owner("page", address, digest(browser), None, time.monotonic())
        return await self._open(owner, lab, None, live=True)

    async def open_api(self, lab: str, params: dict[str, Any] | None, address: str,
                       creds: Credentials) -> dict[str, Any]:
        """A headless session; its answer carries the ``token`` that owns it (only here)."""
        s = self.settings
        self.owners.prune(self.pool.where)
        held = self.owners.api_count(address)
        if held >= s.api_sessions_per_address:
            raise RefusedError(
                f"{address} already holds {held} API sessions (at most "
                f"{s.api_sessions_per_address}): close the ones you are done with (DELETE "
                f"/api/sessions/<id>); unused ones close after {s.idle_minutes:g} minutes",
                retry_after=60.0)
        self._rate(address)
        await self._make_room(pending=False)
        token = new_secret()
        owner = Owner("api", address, digest(creds.browser) if creds.browser else None,
                      digest(token), time.monotonic())
        info = await self._open(owner, lab, params, live=False)
        return {**info, "token": token}

    def _rate(self, address: str) -> None:
        s = self.settings
        wait = self.opens.take(address)
        if wait > 0.0:
            raise RefusedError(
                f"too many new sessions from {address}: at most {s.open_burst} at once, then "
                f"{s.open_per_minute:g} a minute; try again in {math.ceil(wait)} s",
                retry_after=wait)

    async def _open(self, owner: Owner, lab: str, params: dict[str, Any] | None,
                    live: bool) -> dict[str, Any]:
        key = self.owners.reserve(owner)  # counts against the limits from now on
        try:
            info = await self.pool.open(lab, params, live=live)
        except BaseException:
            self.owners.cancel(key)
            raise
        self.owners.settle(key, info["id"])
        owner.born = time.monotonic()
        return info

    async def _release(self, sid: str, why: str) -> None:
        self.owners.pop(sid)
        try:
            await self.pool.close(sid)
        except (RemoteError, UnknownSessionError, WorkerDownError):
            return  # gone already
        log.info("session %.8s released: %s", sid, why)

    async def _release_tabless(self, mine: list[tuple[str, Owner]], n: int) -> None:
        """Release ``n`` of a browser's sessions that have no tab open, oldest first."""
        released = 0
        for sid, _ in mine:
            if released >= n:
                return
            if sid.startswith("?"):
                continue  # still opening: its tab is on its way
            try:
                seen = await self.pool.call(sid, "peek")
            except (RemoteError, UnknownSessionError, WorkerDownError):
                self.owners.pop(sid)
                released += 1
                continue
            if seen["clients"] == 0:
                await self._release(sid, "its browser opened another page")
                released += 1
        if released < n:
            cap = self.settings.browser_sessions
            raise RefusedError(
                f"this browser already has {cap} lab sessions open, each in a tab: close a tab "
                "you no longer need (its session is then released for a new one)",
                retry_after=10.0)

    async def _make_room(self, pending: bool) -> None:
        """Release pending sessions: the oldest if ``pending`` and their share is full;
        one that has waited `PENDING_GRACE_S` if the whole server is full."""
        s = self.settings
        waiting = self.owners.pending()
        if pending and waiting and self.owners.pending_count() >= s.pending_limit:
            sid, _ = waiting.pop(0)
            await self._release(sid, f"no tab came, and {s.pending_limit} pages are waiting "
                                     "for theirs")
        if self.pool.count >= s.session_limit:
            now = time.monotonic()
            old = [sid for sid, o in waiting if now - o.born >= PENDING_GRACE_S]
            if old:
                await self._release(old[0], "no tab came, and the server is full")

    # ------------------------------------------------------------ owning
    def check(self, sid: str, creds: Credentials, address: str | None = None) -> None:
        """Nothing if ``creds`` own session ``sid``, or if they are empty and the API
        session was opened from ``address`` (``Settings.script_address``: a script without
        its token, on the machine or address it opened the session from); `NotOwnerError`
        (403) if not. An unknown or lost session raises what `WorkerPool.route` raises
        (404 / 503 first)."""
        self.pool.route(sid)
        owner = self.owners.get(sid)
        if owner is not None and self.settings.script_address and owner.kind == "api" \
                and creds == Credentials() and address is not None and address == owner.address:
            return
        if owner is None or not owner.allows(creds):
            raise NotOwnerError(
                f"session {sid[:8]}... belongs to the client that opened it: send its token "
                "as 'Authorization: Bearer <token>' (from POST /api/sessions), or use the "
                "browser that opened its page")

    def owns(self, sid: str, creds: Credentials) -> bool:
        owner = self.owners.get(sid)
        return owner is not None and owner.allows(creds)

    def waits_for(self, sid: str, address: str) -> bool:
        """True if page session ``sid`` was opened from ``address`` and no tab has come for
        it yet: a cookie-less client following the redirect it was just given."""
        owner = self.owners.get(sid)
        return owner is not None and owner.pending and owner.address == address

    def attached(self, sid: str) -> None:
        """A tab's websocket came for ``sid``: it is no longer pending."""
        owner = self.owners.get(sid)
        if owner is not None:
            owner.attached = True

    async def close(self, sid: str) -> Any:
        out = await self.pool.close(sid)
        self.owners.pop(sid)
        return out
