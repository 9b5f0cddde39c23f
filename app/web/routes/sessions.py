"""``/api/sessions``: the Session API over HTTP, one route per Session method.

Every call is forwarded to the worker that hosts the session; bad input is
refused there by the Session itself (all-or-nothing) and answers 422 with a
message naming the parameter and its range.
"""

from __future__ import annotations

import csv
import io
import math
from typing import Annotated, Any

from fastapi import APIRouter, Body, Query, Response
from fastapi.responses import PlainTextResponse
from pydantic import BaseModel, Field

from app.web.deps import PoolDep, SettingsDep
from app.web.pool import RemoteError
from app.web.routes.labs import catalogue

router = APIRouter(prefix="/api/sessions", tags=["sessions"])


class OpenBody(BaseModel):
    lab: str = Field(description="a lab id from GET /api/labs", examples=["reference-model"])
    params: dict[str, Any] | None = Field(
        default=None, description="initial parameter values {name: value} (spec units)")


class RunBody(BaseModel):
    seconds: float = Field(description="simulated seconds to advance, 0 < seconds <= 600")


class ActBody(BaseModel):
    name: str = Field(description="one of the lab's actions (spec.actions[].name)")


def _signals(signals: str | None) -> list[str] | None:
    if signals is None or signals.strip() == "":
        return None
    return [s.strip() for s in signals.split(",") if s.strip()]


@router.post("", status_code=201, summary="Open a session of a lab")
async def open_session(body: OpenBody, pool: PoolDep) -> dict[str, Any]:
    if body.lab not in catalogue():
        raise RemoteError("session", f"unknown lab {body.lab!r}; labs: {sorted(catalogue())}")
    return await pool.open(body.lab, body.params, live=False)


@router.get("/{sid}", summary="Lab, params, state, paused, recent events")
async def get_session(sid: str, pool: PoolDep) -> dict[str, Any]:
    return await pool.call(sid, "info")


@router.patch("/{sid}/params", summary="Set parameters (all or nothing)")
async def set_params(sid: str, pool: PoolDep,
                     changes: Annotated[dict[str, Any], Body(
                         examples=[{"T": 0.2, "d": 1.0}])]) -> dict[str, Any]:
    return await pool.call(sid, "set", changes=changes)


@router.post("/{sid}/run", summary="Advance simulated time headless, as fast as possible")
async def run(sid: str, body: RunBody, pool: PoolDep, settings: SettingsDep) -> dict[str, Any]:
    seconds = body.seconds
    budget = settings.rpc_timeout_s + (min(abs(seconds), 600.0) if math.isfinite(seconds) else 0)
    return await pool.call(sid, "run", timeout=budget, seconds=seconds)


@router.post("/{sid}/reset", summary="Back to t = 0 with the current params")
async def reset(sid: str, pool: PoolDep) -> dict[str, Any]:
    return await pool.call(sid, "reset")


@router.post("/{sid}/act", summary="Trigger one of the lab's actions (a button)")
async def act(sid: str, body: ActBody, pool: PoolDep) -> dict[str, Any]:
    return await pool.call(sid, "act", name=body.name)


@router.get("/{sid}/history", summary="Recorded signals since the last reset")
async def history(sid: str, pool: PoolDep,
                  signals: Annotated[str | None, Query(
                      description="comma-separated signal names; all if omitted")] = None,
                  since: Annotated[float | None, Query(ge=0)] = None,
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


@router.get("/{sid}/history.csv", response_class=PlainTextResponse,
            summary="Recorded signals as a CSV download")
async def history_download(sid: str, pool: PoolDep,
                           signals: Annotated[str | None, Query()] = None) -> Response:
    out = await pool.call(sid, "history", names=_signals(signals), since=None, max_points=None,
                          units=True)
    info = pool.where.get(sid)
    lab = info[1] if info else "session"
    return Response(history_csv(out["history"], out["units"]), media_type="text/csv", headers={
        "Content-Disposition": f'attachment; filename="{lab}-{sid[:8]}.csv"'})


@router.delete("/{sid}", summary="Close the session")
async def close(sid: str, pool: PoolDep) -> dict[str, Any]:
    return await pool.close(sid)
