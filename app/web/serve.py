"""``armlab serve``: the lab server for a class on one port.

    armlab serve [--host 127.0.0.1] [--port 8000] [--workers N] [--max-sessions M]
                 [--idle-minutes 10]

One uvicorn process serves the landing page, REST API, lab pages and the
websocket handoff; N simulation worker processes (default: one per CPU this process
may use, a container's CPU quota included) run the sessions. ``--host 0.0.0.0``
makes it reachable from the room (Docker).
"""

from __future__ import annotations

import argparse

from app.web.settings import Settings, get_settings

__all__ = ["main"]


def parse(argv: list[str]) -> Settings:
    d = get_settings()  # the embedded defaults and any ARMLAB_* environment variable
    p = argparse.ArgumentParser(prog="armlab serve", description=__doc__.split("\n\n")[0])
    p.add_argument("--host", default=d.host, help=f"interface to listen on (default {d.host}; "
                   "0.0.0.0 for every interface)")
    p.add_argument("--port", type=int, default=d.port, help=f"the one port (default {d.port})")
    p.add_argument("--workers", type=int, default=0,
                   help="simulation worker processes (default: one per CPU, "
                        "within the CPU quota)")
    p.add_argument("--max-sessions", type=int, default=0,
                   help="sessions the server holds before answering 'full' "
                        "(default: 32 per CPU, within the CPU quota)")
    p.add_argument("--idle-minutes", type=float, default=d.idle_minutes,
                   help=f"close sessions unused this long (default {d.idle_minutes:g})")
    a = p.parse_args(argv)
    if a.workers < 0 or a.max_sessions < 0 or not 0 < a.port < 65536 or a.idle_minutes <= 0:
        p.error("--workers/--max-sessions must be >= 0, --port in 1..65535, "
                "--idle-minutes > 0")
    return d.replace(host=a.host, port=a.port, workers=a.workers or d.workers,
                     max_sessions=a.max_sessions or d.max_sessions, idle_minutes=a.idle_minutes)


def main(argv: list[str] | None = None) -> int:
    import uvicorn

    from app.web.main import create_app

    settings = parse(list(argv or []))
    print(f"armlab: http://{'localhost' if settings.host == '0.0.0.0' else settings.host}:"
          f"{settings.port}/  ({settings.n_workers} workers, up to {settings.session_limit} "
          "sessions)", flush=True)
    uvicorn.run(create_app(settings), host=settings.host, port=settings.port,
                ws_per_message_deflate=False, ws_max_size=64 * 1024 * 1024,
                log_level="warning", timeout_graceful_shutdown=5)
    return 0
