"""The FastAPI app: REST API, pages, websocket relay and static files on one port.

`create_app` builds it; the lifespan starts the simulation workers
(`app.web.pool.WorkerPool`) and stops them again. Settings come from
`app.web.settings.get_settings` unless given (``armlab serve`` gives them
from its command line); either way the app's routes see the same object.
"""

from __future__ import annotations

from contextlib import asynccontextmanager

from fastapi import FastAPI
from fastapi.responses import JSONResponse
from fastapi.staticfiles import StaticFiles

from app.web import compat, errors
from app.web.gate import Gate
from app.web.guard import BodyGuard
from app.web.pool import WorkerPool
from app.web.routes import docs, labs, pages, relay, sessions
from app.web.routes.pages import STATIC
from app.web.schemas import Health
from app.web.settings import Settings, get_settings

__all__ = ["create_app"]

DESCRIPTION = """\
The Session API over HTTP (one private simulation per session id).

**Ownership.** `POST /api/sessions` answers with the session's `id` and its `token`
(given once). Every call that changes the session (`PATCH .../params`, `POST .../run`,
`.../reset`, `.../act`, `DELETE`) sends `Authorization: Bearer <token>`; a lab page's
session is owned by the browser that opened it (an HttpOnly cookie). Anyone else gets
403. Reading (`GET` a session, its history, its CSV) needs only the id.

**Answers.** Bad input answers 422 naming the parameter and its range, and changes
nothing (request bodies are strict JSON: numbers are numbers, at most 32 levels deep);
a body past the size limit 413, one that is not JSON 415; an unknown lab or session 404;
a client past its share of sessions or runs 429 (with `Retry-After`); a full server
or a restarting worker 503. Every error body is `{"detail": "..."}` (with `"param"`
for 413, 415 and 422).
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    """The app; its workers start when the app does (uvicorn, or ``with TestClient(app)``)."""
    chosen = settings if settings is not None else get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        app.state.compat = compat.check(chosen, front=True)  # may this front hand tabs over
        pool = WorkerPool(chosen)
        await pool.start()
        app.state.pool = pool
        app.state.gate = Gate(chosen, pool)
        try:
            yield
        finally:
            await pool.stop()

    app = FastAPI(title="armlab", version="0.1.0", description=DESCRIPTION,
                  docs_url=None, redoc_url=None, lifespan=lifespan)
    app.state.settings = chosen
    if settings is not None:
        app.dependency_overrides[get_settings] = lambda: chosen
    errors.install(app)
    app.add_middleware(BodyGuard, limit=chosen.max_body_bytes)

    @app.get("/api/health", tags=["health"], summary="Liveness: workers up, sessions open",
             response_model=Health, responses={503: {
                 "model": Health, "description": "no worker serves (all down or restarting)"}})
    async def health() -> JSONResponse:
        """HTTP 200 while at least one worker serves (``status`` "ok", or "degraded" while
        one is down or restarting), 503 when none does."""
        pool: WorkerPool = app.state.pool
        alive = [w.alive for w in pool.workers]
        status = "ok" if all(alive) else "degraded" if any(alive) else "down"
        body = {"ok": any(alive), "status": status,
                "workers": [{"index": w.index, "alive": w.alive, "pid": w.pid}
                            for w in pool.workers],
                "sessions": len(pool.where), "max_sessions": chosen.session_limit,
                "restarts": pool.restarts, "streams": dict(pool.streams)}
        return JSONResponse(body, status_code=200 if any(alive) else 503)

    @app.get("/api/stats", tags=["health"],
             summary="Load per worker: sessions, tabs, real-time factor, CPU by thread, memory")
    async def stats() -> list[dict]:
        pool: WorkerPool = app.state.pool
        out = []
        for w in await pool.stats():
            sessions = w.pop("sessions", {})  # the ids are secrets: report aggregates only
            rtf = sorted(x["rtf"] for x in sessions.values() if x["playing"])
            w.update(n_sessions=len(sessions),
                     n_tabs=sum(x["clients"] for x in sessions.values()),
                     n_playing=len(rtf), rtf_min=rtf[0] if rtf else None)
            out.append(w)
        return out

    app.include_router(labs.router)
    app.include_router(sessions.router)
    app.include_router(docs.router)
    app.include_router(pages.router)
    app.include_router(relay.router)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    return app
