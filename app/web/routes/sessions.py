"""``/api/sessions``: the Session API over HTTP, one route per Session method.

Every call is forwarded to the worker that hosts the session; bad input is
refused there by the Session itself (all-or-nothing) and answers 422 with a
message naming the parameter and its range.

A session belongs to the client that opened it (`app.web.owners`): the routes that
change it (params, run, reset, act, DELETE) need its token (``Authorization: Bearer``,
from the answer of ``POST /api/sessions``) or the cookie of the browser that opened
its page, else 403; a request with neither, from the address that opened an API
session, may change it too (a ``curl`` script: `app.web.gate.Gate.check`,
``Settings.script_address``). Reading (GET: info, history, CSV) is open to anyone with
the id.
"""

from __future__ import annotations

import csv
import io
from typing import Annotated, Any

from fastapi import APIRouter, Body, Depends, Query, Request, Response
from fastapi.security import APIKeyCookie, HTTPBearer

from app.web.deps import GateDep, PoolDep, SettingsDep, client_address
from app.web.owners import COOKIE, Credentials
from app.web.pool import RemoteError
from app.web.routes.labs import catalogue
from app.web.schemas import (
    ActBody,
    Closed,
    OpenBody,
    Opened,
    RunBody,
    SessionInfo,
    State,
    answers,
)

router = APIRouter(prefix="/api/sessions", tags=["sessions"])

_bearer = HTTPBearer(auto_error=False, scheme_name="token",
                     description="the token POST /api/sessions answered with")
_cookie = APIKeyCookie(name=COOKIE, auto_error=False, scheme_name="browser",
                       description="set by the lab page for the browser that opened it")


def owned(sid: str, request: Request, gate: GateDep,
          _token: Annotated[Any, Depends(_bearer)] = None,
          _browser: Annotated[Any, Depends(_cookie)] = None) -> str:
    """The session id, if the request carries its owner's token or browser cookie
    (404 / 503 first if there is no such session, else 403)."""
    gate.check(sid, Credentials.of(request), client_address(request))
    return sid


Owned = Annotated[str, Depends(owned)]

_LINKS = {  # OpenAPI links: what a client (or schemathesis) does next with a new session
    name: {"operationId": op, "parameters": {"sid": "$response.body#/id"}}
    for name, op in (("info", "get_session"), ("set", "set_params"), ("run", "run"),
                     ("reset", "reset"), ("act", "act"), ("history", "history"),
                     ("csv", "history_download"), ("close", "close"))}


def _signals(signals: str | None) -> list[str] | None:
    if signals is None or signals.strip() == "":
        return None
    return [s.strip() for s in signals.split(",") if s.strip()]


@router.post("", status_code=201, summary="Open a session of a lab", operation_id="open_session",
             response_model=Opened,
             responses={201: {"links": _LINKS}, **answers(404, 413, 415, 422, 429, 503)})
async def open_session(body: OpenBody, request: Request, gate: GateDep) -> dict[str, Any]:
    """A new headless session (it advances only when asked: ``run``). The answer carries
    the session's ``token``, once: every call that changes the session sends it as
    ``Authorization: Bearer <token>``."""
    if body.lab not in catalogue():
        raise RemoteError("session", f"unknown lab {body.lab[:40]!r}; labs: "
                                     f"{sorted(catalogue())}")
    return await gate.open_api(body.lab, body.params, client_address(request),
                               Credentials.of(request))


@router.get("/{sid}", summary="Lab, params, state, paused, recent events",
            operation_id="get_session", response_model=SessionInfo,
            responses=answers(404, 503))
async def get_session(sid: str, pool: PoolDep) -> dict[str, Any]:
    """Open to anyone with the session id (it is in the page URL): reading changes nothing."""
    return await pool.call(sid, "info")


@router.patch("/{sid}/params", summary="Set parameters (all or nothing)",
              operation_id="set_params", response_model=SessionInfo,
              responses=answers(403, 404, 413, 415, 422, 503))
async def set_params(sid: Owned, pool: PoolDep,
                     changes: Annotated[dict[str, Any], Body(
                         examples=[{"T": 0.2, "d": 1.0}])]) -> dict[str, Any]:
    return await pool.call(sid, "set", changes=changes)


@router.post("/{sid}/run", summary="Advance simulated time headless, as fast as possible",
             operation_id="run", response_model=State,
             responses=answers(403, 404, 413, 415, 422, 429, 503))
async def run(sid: Owned, body: RunBody, pool: PoolDep, settings: SettingsDep) -> dict[str, Any]:
    """Each worker computes ``runs_per_worker`` runs at once and queues ``run_queue`` more;
    past that 429. The answer comes when the run is done (its queueing included)."""
    return await pool.run(sid, body.seconds, timeout=settings.rpc_timeout_s + body.seconds)


@router.post("/{sid}/reset", summary="Back to t = 0 with the current params",
             operation_id="reset", response_model=SessionInfo,
             responses=answers(403, 404, 503))
async def reset(sid: Owned, pool: PoolDep) -> dict[str, Any]:
    return await pool.call(sid, "reset")


@router.post("/{sid}/act", summary="Trigger one of the lab's actions (a button)",
             operation_id="act", response_model=SessionInfo,
             responses=answers(403, 404, 413, 415, 422, 503))
async def act(sid: Owned, body: ActBody, pool: PoolDep) -> dict[str, Any]:
    return await pool.call(sid, "act", name=body.name)


@router.get("/{sid}/history", summary="Recorded signals since the last reset",
            operation_id="history", response_model=dict[str, list[Any]],
            responses=answers(404, 422, 503))
async def history(sid: str, pool: PoolDep,
                  signals: Annotated[str | None, Query(
                      description="comma-separated signal names; all if omitted",
                      max_length=2000)] = None,
                  since: Annotated[float | None, Query(ge=0, allow_inf_nan=False)] = None,
                  max_points: Annotated[int | None, Query(ge=2, le=1_000_000)] = None
                  ) -> dict[str, Any]:
    return await pool.call(sid, "history", names=_signals(signals), since=since,
                           max_points=max_points)


def history_csv(hist: dict[str, Any], units: dict[str, list[str]] | None = None) -> str:
    """The history as CSV: t, then one column per element (q[1], T[1,2], ...), each header
    with its unit where ``units`` gives one per element (`app.session.Session.units`).

    >>> print(history_csv({"t": [0.0, 0.1], "q": [[1.0, 2.0], [3.0, 4.0]], "e": [0.5, None]},
    ...                   {"q": ["rad", "m"], "e": ["rad"]}))
    t [s],q[1] [rad],q[2] [m],e [rad]
    0.0,1.0,2.0,0.5
    0.1,3.0,4.0,
    <BLANKLINE>
    """
    units = units or {}
    t = hist.get("t", [])
    names = [k for k in hist if k != "t"]
    header, getters = ["t [s]" if units else "t"], []

    def with_units(name: str, cols: list[str]) -> list[str]:
        u = units.get(name)
        if not u or len(u) != len(cols):
            return cols
        return [f"{c} [{x}]" if x else c for c, x in zip(cols, u, strict=True)]

    for name in names:
        first = hist[name][0] if hist[name] else None
        if isinstance(first, list) and first and isinstance(first[0], list):
            rows, cols = len(first), len(first[0])
            header += with_units(name, [f"{name}[{r + 1},{c + 1}]" for r in range(rows)
                                        for c in range(cols)])
            getters.append(lambda v, n=rows * cols: [x for row in v for x in row] if v
                           else [None] * n)
        elif isinstance(first, list):
            width = len(first)
            header += with_units(name, [f"{name}[{i + 1}]" for i in range(width)])
            getters.append(lambda v, n=width: list(v) if v is not None else [None] * n)
        else:
            header += with_units(name, [name])
            getters.append(lambda v: [v])
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    for i, ti in enumerate(t):
        row: list[Any] = [ti]
        for name, get in zip(names, getters, strict=True):
            row += get(hist[name][i] if i < len(hist[name]) else None)
        w.writerow(["" if x is None else x for x in row])
    return out.getvalue()


@router.get("/{sid}/history.csv", summary="Recorded signals as a CSV download",
            operation_id="history_download", response_class=Response,
            responses={200: {"content": {"text/csv": {"schema": {"type": "string"}}},
                             "description": "t, then one column per signal element"},
                       **answers(404, 422, 503)})
async def history_download(sid: str, pool: PoolDep,
                           signals: Annotated[str | None, Query(max_length=2000)] = None
                           ) -> Response:
    out = await pool.call(sid, "history", names=_signals(signals), since=None, max_points=None,
                          units=True)
    where = pool.where.get(sid)
    lab = where[1] if where else "session"
    return Response(history_csv(out["history"], out["units"]), media_type="text/csv", headers={
        "Content-Disposition": f'attachment; filename="{lab}-{sid[:8]}.csv"'})


@router.delete("/{sid}", summary="Close the session", operation_id="close",
               response_model=Closed, responses=answers(403, 404, 503))
async def close(sid: Owned, gate: GateDep) -> dict[str, Any]:
    return await gate.close(sid)
