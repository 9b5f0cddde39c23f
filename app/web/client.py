"""A script's side of the REST API: send each session's token back without thinking of it.

``POST /api/sessions`` answers with the session's ``token``; every call that changes
the session must carry it (`app.web.owners`). `SessionTokens` is an httpx auth that
remembers the token of each session the client opened and adds
``Authorization: Bearer <token>`` to that session's requests::

    import httpx
    from app.web.client import SessionTokens
    api = httpx.Client(base_url="http://127.0.0.1:8000", auth=SessionTokens())
    sid = api.post("/api/sessions", json={"lab": "reference-model"}).json()["id"]
    api.patch(f"/api/sessions/{sid}/params", json={"T": 0.2})   # token sent

The tests and ``armlab bench web`` use it; it works with ``httpx.AsyncClient`` too.
"""

from __future__ import annotations

import re
from collections.abc import Generator

import httpx

__all__ = ["SessionTokens", "cookie_header"]

_SESSION = re.compile(r"^/api/sessions/([^/]+)")


class SessionTokens(httpx.Auth):
    """Tokens by session id, learnt from ``POST /api/sessions`` answers (201)."""

    requires_response_body = True

    def __init__(self) -> None:
        self.tokens: dict[str, str] = {}

    def auth_flow(self, request: httpx.Request) -> Generator[httpx.Request, httpx.Response,
                                                              None]:
        hit = _SESSION.match(request.url.path)
        if hit and hit.group(1) in self.tokens and "authorization" not in request.headers:
            request.headers["Authorization"] = f"Bearer {self.tokens[hit.group(1)]}"
        response = yield request
        if (request.method == "POST" and request.url.path.rstrip("/") == "/api/sessions"
                and response.status_code == 201):
            body = response.json()
            self.tokens[body["id"]] = body["token"]


def cookie_header(client: httpx.Client | httpx.AsyncClient) -> dict[str, str]:
    """The client's cookies as a ``Cookie`` header, for a websocket opened beside it (a
    browser sends its cookies with the upgrade; a probe must be given them)."""
    jar = "; ".join(f"{c.name}={c.value}" for c in client.cookies.jar)
    return {"Cookie": jar} if jar else {}
