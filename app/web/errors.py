"""How failures answer over HTTP: always a status and a message, never a dead server.

| failure                                  | status | body                              |
|------------------------------------------|--------|-----------------------------------|
| bad parameter / seconds / signal / body  | 422    | {"detail": msg, "param": name}    |
| unknown lab or session                   | 404    | {"detail": msg}                   |
| server full (max_sessions)               | 503    | {"detail": msg}                   |
| worker crashed / restarting / timed out  | 503    | {"detail": msg}                   |
| a bug in a lab (reported by the worker)  | 500    | {"detail": msg}                   |
"""

from __future__ import annotations

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from app.web.pool import PoolFullError, RemoteError, UnknownSessionError, WorkerDownError

__all__ = ["install", "validation_message"]

_REMOTE_STATUS = {"param": 422, "session": 404, "busy": 503, "internal": 500}


def validation_message(errors: list[dict]) -> tuple[str, str]:
    """(parameter, message) for FastAPI's request validation errors."""
    parts, first = [], ""
    for e in errors:
        loc = [str(x) for x in e.get("loc", ()) if x not in ("body", "query", "path")]
        name = ".".join(loc) or "body"
        first = first or name
        parts.append(f"{name}: {e.get('msg', 'invalid')}")
    return first, "; ".join(parts)


def install(app: FastAPI) -> None:
    @app.exception_handler(RemoteError)
    async def remote(_: Request, exc: RemoteError) -> JSONResponse:
        body = {"detail": exc.msg}
        if exc.kind == "param":
            body["param"] = exc.name or ""
        return JSONResponse(body, status_code=_REMOTE_STATUS.get(exc.kind, 500))

    @app.exception_handler(UnknownSessionError)
    async def unknown(_: Request, exc: UnknownSessionError) -> JSONResponse:
        return JSONResponse({"detail": str(exc.args[0] if exc.args else exc)}, status_code=404)

    @app.exception_handler(WorkerDownError)
    async def down(_: Request, exc: WorkerDownError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=503, headers={"Retry-After": "5"})

    @app.exception_handler(PoolFullError)
    async def full(_: Request, exc: PoolFullError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=503, headers={"Retry-After": "60"})

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        name, msg = validation_message(list(exc.errors()))
        return JSONResponse({"detail": msg, "param": name}, status_code=422)
