"""The HTML side: landing page, lab pages (viser's client), clear error pages.

``/labs/<id>/`` opens a fresh session and redirects to its own page
``/labs/<id>/s/<session id>/``: viser's ``index.html``, served here. The
client then opens its websocket at that URL without the trailing slash,
which `app.web.routes.relay` hands (or relays) to the session's worker. Reloading
the page keeps the URL and so re-attaches to the same session; a URL whose
session has ended redirects to a fresh one.

The session belongs to the browser that opened it: the first lab page a browser
opens sets the HttpOnly cookie `app.web.owners.COOKIE` (SameSite=Lax, Path=/), and
a session page is served to that browser (a reload, the URL pasted into
another tab of it). Any other browser that opens the URL is sent to a fresh
session of its own: a shared link gives the lab, not someone's sliders (a browser
new to the server, without the cookie yet, too). A client that keeps no cookies
(``curl -L``, a link preview) and follows the redirect to the session it just opened
(from its address, no tab yet) gets that page itself, not a redirect it would follow
round in a loop opening a session a lap: the page's websocket is the owner's only
(`app.web.routes.relay` says why to a tab without the cookie), and the session it
opened is released after ``pending_s``. A page
opened but never attached to does not play and is released after ``pending_s``;
who may open how many is `app.web.gate`'s to say (429 with a page saying why).
"""

from __future__ import annotations

import gzip
import html
import logging
from functools import lru_cache
from pathlib import Path

from fastapi import APIRouter, Request
from fastapi.responses import FileResponse, HTMLResponse, RedirectResponse, Response

from app.web.deps import GateDep, PoolDep, client_address
from app.web.gate import RefusedError
from app.web.owners import COOKIE, COOKIE_MAX_AGE, Credentials, new_secret
from app.web.pool import PoolFullError, RemoteError, UnknownSessionError, WorkerDownError
from app.web.routes.labs import catalogue, known

log = logging.getLogger("armlab.http")

router = APIRouter(tags=["pages"], include_in_schema=False)

STATIC = Path(__file__).resolve().parents[3] / "static"


@lru_cache(maxsize=1)
def viser_index() -> bytes:
    """viser's self-contained client page (the websocket URL is derived from the page URL)."""
    import viser

    return (Path(viser.__file__).parent / "client" / "build" / "index.html").read_bytes()


@lru_cache(maxsize=64)
def lab_page(title: str) -> tuple[bytes, bytes]:
    """(plain, gzipped) client page titled for one lab."""
    page = viser_index().replace(b"<title>Viser</title>",
                                 f"<title>{html.escape(title)} · armlab</title>".encode(), 1)
    return page, gzip.compress(page, compresslevel=6)


def message_page(title: str, body: str, status: int, retry_after: str = "30") -> HTMLResponse:
    """A small self-contained page for 404 / 429 / 503 answers."""
    doc = f"""<!doctype html><html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)} · armlab</title><link rel="stylesheet" href="/static/style.css">
</head><body><main class="narrow"><h1>{html.escape(title)}</h1><p>{body}</p>
<p><a href="/">All labs</a> · <a href="/static/about.html">Running armlab for a class</a></p>
</main></body></html>"""
    headers = {"Retry-After": retry_after} if status in (429, 503) else None
    return HTMLResponse(doc, status_code=status, headers=headers)


def unknown_lab(lab_id: str) -> HTMLResponse:
    labs = ", ".join(f'<a href="/labs/{i}/">{html.escape(i)}</a>' for i in catalogue())
    return message_page("No such lab", f"There is no lab called <code>{html.escape(lab_id)}"
                        f"</code>. The labs are: {labs}.", 404)


@router.get("/")
def landing() -> FileResponse:
    return FileResponse(STATIC / "index.html")


@router.get("/about")
def about() -> RedirectResponse:
    return RedirectResponse("/static/about.html", status_code=307)


@router.get("/labs/{lab_id}")
def lab_no_slash(lab_id: str) -> RedirectResponse:
    return RedirectResponse(f"/labs/{lab_id}/", status_code=307)


@router.get("/labs/{lab_id}/")
async def open_lab(lab_id: str, request: Request, gate: GateDep) -> Response:
    """A new private session of the lab for this browser (its cookie), then its own page."""
    if not known(lab_id):
        return unknown_lab(lab_id)
    browser = Credentials.of(request).browser or new_secret()
    try:
        info = await gate.open_page(lab_id, client_address(request), browser)
    except RefusedError as exc:
        log.warning("refused %s GET %s: %d %s", client_address(request),
                    request.url.path[:80], exc.status, exc.detail)
        return message_page("Too many lab sessions from here", html.escape(exc.detail) +
                            ". Please wait a moment and reload this page.", exc.status,
                            exc.retry_header)
    except PoolFullError as exc:
        log.warning("full: GET %s from %s", request.url.path[:80], client_address(request))
        return message_page("The lab server is full", html.escape(str(exc)) +
                            ". Every place is taken by another student's session; idle ones "
                            "close after a few minutes. Please try again shortly, or ask the "
                            "instructor to start the server with a larger "
                            "<code>--max-sessions</code>.", 503)
    except (WorkerDownError, RemoteError) as exc:
        return message_page("The lab could not start", html.escape(str(exc)) +
                            ". Please try again in a few seconds.", 503)
    out = RedirectResponse(f"/labs/{lab_id}/s/{info['id']}/", status_code=303)
    out.set_cookie(COOKIE, browser, max_age=COOKIE_MAX_AGE, path="/", httponly=True,
                   samesite="lax")
    return out


@router.get("/labs/{lab_id}/s/{sid}")
def session_no_slash(lab_id: str, sid: str) -> RedirectResponse:
    return RedirectResponse(f"/labs/{lab_id}/s/{sid}/", status_code=307)


@router.get("/labs/{lab_id}/s/{sid}/")
async def session_page(lab_id: str, sid: str, request: Request, pool: PoolDep,
                       gate: GateDep) -> Response:
    """The session's page (viser's client) for the browser that owns it; an ended session,
    or another browser's, sends you to a fresh one of your own."""
    if not known(lab_id):
        return unknown_lab(lab_id)
    creds = Credentials.of(request)
    if not gate.owns(sid, creds) and (creds.browser is not None or
                                      not gate.waits_for(sid, client_address(request))):
        return RedirectResponse(f"/labs/{lab_id}/", status_code=303)
    try:
        touched = await pool.call(sid, "touch")
        if touched.get("lab") != lab_id:
            raise UnknownSessionError(sid)
    except (UnknownSessionError, RemoteError, WorkerDownError):
        return RedirectResponse(f"/labs/{lab_id}/", status_code=303)
    plain, zipped = lab_page(catalogue()[lab_id]["title"])
    headers = {"Cache-Control": "no-store"}
    if "gzip" in request.headers.get("accept-encoding", ""):
        headers["Content-Encoding"] = "gzip"
        return Response(zipped, media_type="text/html; charset=utf-8", headers=headers)
    return Response(plain, media_type="text/html; charset=utf-8", headers=headers)
