"""How failures answer over HTTP: always a status and a message, never a dead server.

| failure                                       | status | body                           |
|-----------------------------------------------|--------|--------------------------------|
| bad parameter / seconds / signal / body       | 422    | {"detail": msg, "param": name} |
| body too long (`app.web.guard`)               | 413    | {"detail": msg, "param": body} |
| body not JSON (`app.web.guard`)               | 415    | {"detail": msg, "param": body} |
| changing a session one does not own           | 403    | {"detail": msg}                |
| unknown lab or session                        | 404    | {"detail": msg}                |
| too many sessions / runs from a client        | 429    | {"detail": msg} + Retry-After  |
| server full (max_sessions)                    | 503    | {"detail": msg} + Retry-After  |
| worker crashed / restarting / timed out       | 503    | {"detail": msg} + Retry-After  |
| a bug in a lab (reported by the worker)       | 500    | {"detail": msg}                |

A message is at most `MAX_DETAIL` characters (values in it are excerpts already,
`app.lab.spec.excerpt`); every 403 and 429 is logged with the client's address.
"""

from __future__ import annotations

import logging

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from app.web.deps import client_address
from app.web.gate import RefusedError
from app.web.owners import NotOwnerError
from app.web.pool import (
    PoolFullError,
    RemoteError,
    RunsBusyError,
    UnknownSessionError,
    WorkerDownError,
)

__all__ = ["MAX_DETAIL", "install", "short", "validation_message"]

log = logging.getLogger("armlab.http")

MAX_DETAIL = 600  # characters of a message (a lab list or a parameter list fits)
_REMOTE_STATUS = {"param": 422, "session": 404, "busy": 503, "internal": 500}


def short(msg: str, limit: int = MAX_DETAIL) -> str:
    """``msg`` cut to ``limit`` characters.

    >>> short("abc", 5), short("abcdefgh", 5)
    ('abc', 'ab...')
    """
    return msg if len(msg) <= limit else msg[:limit - 3] + "..."


def validation_message(errors: list[dict]) -> tuple[str, str]:
    """(parameter, message) for FastAPI's request validation errors.

    >>> validation_message([{"loc": ("body", "seconds"), "msg": "Input should be a valid number"}])
    ('seconds', 'seconds: Input should be a valid number')
    """
    parts, first = [], ""
    for e in errors[:5]:
        loc = [short(str(x), 40) for x in e.get("loc", ()) if x not in ("body", "query", "path")]
        name = ".".join(loc) or "body"
        first = first or name
        parts.append(f"{name}: {e.get('msg', 'invalid')}")
    if len(errors) > 5:
        parts.append(f"and {len(errors) - 5} more")
    return first, short("; ".join(parts))


def _refused(request: Request, status: int, detail: str) -> None:
    log.warning("refused %s %s %s: %d %s", client_address(request), request.method,
                request.url.path[:80], status, short(detail, 200))


def install(app: FastAPI) -> None:
    @app.exception_handler(RemoteError)
    async def remote(_: Request, exc: RemoteError) -> JSONResponse:
        body = {"detail": short(exc.msg)}
        if exc.kind == "param":
            body["param"] = short(exc.name or "", 60)
        return JSONResponse(body, status_code=_REMOTE_STATUS.get(exc.kind, 500))

    @app.exception_handler(UnknownSessionError)
    async def unknown(_: Request, exc: UnknownSessionError) -> JSONResponse:
        return JSONResponse({"detail": short(str(exc.args[0] if exc.args else exc))},
                            status_code=404)

    @app.exception_handler(WorkerDownError)
    async def down(_: Request, exc: WorkerDownError) -> JSONResponse:
        return JSONResponse({"detail": short(str(exc))}, status_code=503,
                            headers={"Retry-After": "5"})

    @app.exception_handler(PoolFullError)
    async def full(request: Request, exc: PoolFullError) -> JSONResponse:
        log.warning("full: %s %s from %s", request.method, request.url.path[:80],
                    client_address(request))
        return JSONResponse({"detail": short(str(exc))}, status_code=503,
                            headers={"Retry-After": "60"})

    @app.exception_handler(NotOwnerError)
    async def not_owner(request: Request, exc: NotOwnerError) -> JSONResponse:
        _refused(request, 403, str(exc))
        return JSONResponse({"detail": short(str(exc))}, status_code=403)

    @app.exception_handler(RefusedError)
    async def refused(request: Request, exc: RefusedError) -> JSONResponse:
        _refused(request, exc.status, exc.detail)
        return JSONResponse({"detail": short(exc.detail)}, status_code=exc.status,
                            headers={"Retry-After": exc.retry_header})

    @app.exception_handler(RunsBusyError)
    async def busy(request: Request, exc: RunsBusyError) -> JSONResponse:
        _refused(request, 429, str(exc))
        return JSONResponse({"detail": short(str(exc))}, status_code=429,
                            headers={"Retry-After": "5"})

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        name, msg = validation_message(list(exc.errors()))
        return JSONResponse({"detail": msg, "param": name}, status_code=422)
