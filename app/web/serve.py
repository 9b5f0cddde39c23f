"""``armlab serve``: the lab server for a class on one port.

    armlab serve [--host 127.0.0.1] [--port 8000] [--workers N] [--max-sessions M]
                 [--idle-minutes 10] [--open-burst 120] [--open-per-minute 120]
                 [--browser-sessions 6] [--api-sessions-per-address 16]
                 [--pending-seconds 60] [--runs-per-worker 2] [--compat auto|public]

One uvicorn process serves the landing page, REST API, lab pages and the
websocket handoff; N simulation worker processes (default: one per CPU this process
may use, a container's CPU quota included) run the sessions. ``--host 0.0.0.0``
makes it reachable from the room (Docker).
The limits per client (`app.web.gate`) are options too; every setting is also an
``ARMLAB_<FIELD>`` environment variable (`app.web.settings.Settings`).
"""

from __future__ import annotations

import argparse

from app.web.logs import configure_logging
from app.web.settings import COMPAT_MODES, Settings, get_settings

# option -> (Settings field, type, what it sets): the limits per client
_LIMITS = {
    "--open-burst": ("open_burst", int, "new sessions one client address opens at once"),
    "--open-per-minute": ("open_per_minute", float,
                          "... and per minute after that"),
    "--browser-sessions": ("browser_sessions", int, "page sessions one browser holds"),
    "--api-sessions-per-address": ("api_sessions_per_address", int,
                                   "headless API sessions one client address holds"),
    "--pending-seconds": ("pending_s", float,
                          "a page session no tab attached to is released after this long"),
    "--runs-per-worker": ("runs_per_worker", int,
                          "headless runs a worker computes at once (more queue, then 429)"),
}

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
    for option, (field, kind, what) in _LIMITS.items():
        p.add_argument(option, type=kind, default=getattr(d, field),
                       help=f"{what} (default {getattr(d, field):g})")
    p.add_argument("--compat", choices=COMPAT_MODES, default=d.compat,
                   help="auto: use each private fast path of viser, websockets, uvicorn and "
                        "asyncio whose start-up check passes; public: viser's public API "
                        f"only (the relay, viser's message queue) (default {d.compat}; "
                        "ARMLAB_COMPAT)")
    a = p.parse_args(argv)
    if a.workers < 0 or a.max_sessions < 0 or not 0 < a.port < 65536 or a.idle_minutes <= 0:
        p.error("--workers/--max-sessions must be >= 0, --port in 1..65535, "
                "--idle-minutes > 0")
    limits = {field: getattr(a, option[2:].replace("-", "_"))
              for option, (field, _, _) in _LIMITS.items()}
    if any(v <= 0 for v in limits.values()):
        p.error(f"{', '.join(_LIMITS)} must be > 0")
    return d.replace(host=a.host, port=a.port, workers=a.workers or d.workers,
                     max_sessions=a.max_sessions or d.max_sessions, idle_minutes=a.idle_minutes,
                     compat=a.compat, **limits)


def main(argv: list[str] | None = None) -> int:
    import uvicorn

    from app.web.main import create_app

    settings = parse(list(argv or []))
    configure_logging("front")
    print(f"armlab: http://{'localhost' if settings.host == '0.0.0.0' else settings.host}:"
          f"{settings.port}/  ({settings.n_workers} workers, up to {settings.session_limit} "
          "sessions)", flush=True)
    uvicorn.run(create_app(settings), host=settings.host, port=settings.port,
                ws_per_message_deflate=False,
                # what a tab sends (camera, widget values) is small; a relayed tab's larger
                # message is refused (viser's own limit applies to handed-over tabs)
                ws_max_size=1024 * 1024,
                log_level="warning", timeout_graceful_shutdown=5)
    return 0
