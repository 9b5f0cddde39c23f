"""Who may change a session: the client that opened it.

A session opened by ``POST /api/sessions`` belongs to whoever holds the token that
answer carries (sent back as ``Authorization: Bearer <token>``); one opened by a lab
page belongs to the browser that opened it, known by the HttpOnly cookie `COOKIE`
that the page route sets (``SameSite=Lax``: a form on another site cannot send it
along). The session id is in the page URL and may be shared: it lets anyone read
the session (GET), not change it (but for a credential-less script at the address that
opened an API session: `app.web.gate.Gate.check`). Tokens and cookies are kept and compared as
SHA-256 digests, in constant time (`hmac.compare_digest`).

`Owners` also answers how many sessions a browser or an address holds, and which
page sessions are still waiting for their first tab (`app.web.gate` decides with it).
"""

from __future__ import annotations

import hashlib
import hmac
import itertools
import re
import secrets
from collections.abc import Container
from dataclasses import dataclass

from starlette.requests import HTTPConnection

__all__ = ["COOKIE", "COOKIE_MAX_AGE", "Credentials", "NotOwnerError", "Owner", "Owners",
           "digest", "new_secret", "valid_secret"]

COOKIE = "armlab_browser"  # the browser's id: HttpOnly, SameSite=Lax, Path=/
COOKIE_MAX_AGE = 24 * 3600  # [s] a day: a lecture, with a reload the morning after
_SECRET = re.compile(r"[A-Za-z0-9_-]{16,128}")


class NotOwnerError(PermissionError):
    """The request would change a session its sender does not own (HTTP 403)."""


def new_secret() -> str:
    """A fresh token or browser id: 192 random bits, URL-safe (32 characters)."""
    return secrets.token_urlsafe(24)


def valid_secret(value: str | None) -> bool:
    """True if ``value`` looks like a secret this server hands out (else it is ignored).

    >>> valid_secret(new_secret()), valid_secret("x"), valid_secret(None)
    (True, False, False)
    """
    return value is not None and _SECRET.fullmatch(value) is not None


def digest(secret: str) -> bytes:
    """What is kept of a secret: its SHA-256 digest (32 bytes)."""
    return hashlib.sha256(secret.encode("utf-8", "replace")).digest()


@dataclass(frozen=True)
class Credentials:
    """What a request offers: a bearer token and the browser cookie (each may be None)."""

    token: str | None = None
    browser: str | None = None

    @classmethod
    def of(cls, conn: HTTPConnection) -> Credentials:
        """From an HTTP request or a websocket upgrade: ``Authorization: Bearer`` and
        the `COOKIE` cookie, each kept only if it is well formed."""
        scheme, _, value = conn.headers.get("authorization", "").partition(" ")
        token = value.strip() if scheme.lower() == "bearer" else None
        browser = conn.cookies.get(COOKIE)
        return cls(token if valid_secret(token) else None,
                   browser if valid_secret(browser) else None)


@dataclass(eq=False)
class Owner:
    """Who opened a session, and how it stands.

    kind:     "page" (a lab page opened it for a browser) or "api" (POST /api/sessions).
    address:  the client address it was opened from.
    browser:  digest of the opening browser's cookie, or None.
    token:    digest of the API token, or None.
    born:     when it was opened (monotonic s).
    attached: a tab's websocket has come for it (page sessions wait for one).
    """

    kind: str
    address: str
    browser: bytes | None
    token: bytes | None
    born: float
    attached: bool = False

    def allows(self, creds: Credentials) -> bool:
        """True if ``creds`` carry this session's token or its browser's cookie.

        >>> token, browser = new_secret(), new_secret()
        >>> o = Owner("api", "10.0.0.7", digest(browser), digest(token), 0.0)
        >>> o.allows(Credentials(token=token)), o.allows(Credentials(browser=browser))
        (True, True)
        >>> o.allows(Credentials(token=new_secret(), browser=new_secret())), o.allows(Credentials())
        (False, False)
        """
        ok = False
        # both compared whatever the first gave: the time taken says nothing either way
        if creds.token is not None and self.token is not None:
            ok |= hmac.compare_digest(digest(creds.token), self.token)
        if creds.browser is not None and self.browser is not None:
            ok |= hmac.compare_digest(digest(creds.browser), self.browser)
        return ok

    @property
    def pending(self) -> bool:
        """A page session whose tab has not come (yet)."""
        return self.kind == "page" and not self.attached


class Owners:
    """The owner of every open session, by session id, and of openings under way.

    An opening is reserved (`reserve`) before its worker is asked, so that concurrent
    openings count against the limits at once, then `settle`\\ d under its session id
    (or `cancel`\\ led). Sessions that ended elsewhere (reaped, lost with their worker)
    are dropped by `prune`.
    """

    def __init__(self) -> None:
        self.by_sid: dict[str, Owner] = {}
        self._keys = itertools.count(1)

    def __len__(self) -> int:
        return len(self.by_sid)

    def get(self, sid: str) -> Owner | None:
        return self.by_sid.get(sid)

    def reserve(self, owner: Owner) -> str:
        key = f"?{next(self._keys)}"  # never a session id (those are URL-safe base64)
        self.by_sid[key] = owner
        return key

    def settle(self, key: str, sid: str) -> None:
        self.by_sid[sid] = self.by_sid.pop(key)

    def cancel(self, key: str) -> None:
        self.by_sid.pop(key, None)

    def pop(self, sid: str) -> Owner | None:
        return self.by_sid.pop(sid, None)

    def prune(self, alive: Container[str]) -> None:
        """Forget the sessions not in ``alive`` (reservations stay)."""
        for sid in [s for s in self.by_sid if not s.startswith("?") and s not in alive]:
            del self.by_sid[sid]

    def of_browser(self, browser: bytes) -> list[tuple[str, Owner]]:
        """The page sessions of one browser (by cookie digest), oldest first."""
        return sorted(((s, o) for s, o in self.by_sid.items()
                       if o.kind == "page" and o.browser == browser), key=lambda x: x[1].born)

    def api_count(self, address: str) -> int:
        """API sessions opened from ``address`` (and openings under way)."""
        return sum(1 for o in self.by_sid.values() if o.kind == "api" and o.address == address)

    def pending(self) -> list[tuple[str, Owner]]:
        """Page sessions no tab has come for (settled ones only), oldest first."""
        return sorted(((s, o) for s, o in self.by_sid.items()
                       if o.pending and not s.startswith("?")), key=lambda x: x[1].born)

    def pending_count(self) -> int:
        """Page sessions waiting for their first tab, openings under way included."""
        return sum(1 for o in self.by_sid.values() if o.pending)
