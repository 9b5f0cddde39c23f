"""Server settings: one frozen object, read once through a cached `get_settings()`.

The embedded defaults, overridable by ``ARMLAB_<FIELD>`` environment variables
(e.g. ``ARMLAB_HANDOFF=0``); ``armlab serve`` applies its command line on top and
hands the result to `app.web.main.create_app`, anything else (a uvicorn factory,
tests) gets `get_settings()`. Nothing is read at import time.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from functools import lru_cache

from app.web.cpus import available_cpus

__all__ = ["COMPAT_MODES", "Settings", "get_settings"]

COMPAT_MODES = ("auto", "public")  # Settings.compat


@dataclass(frozen=True)
class Settings:
    """What the front and its workers need to know.

    host, port:      where the one public port listens.
    workers:         simulation worker processes (default: one per CPU this process may
                     use, `cores`; with the tabs' streams handed to the workers one per
                     core holds more sessions in real time than two per core and uses
                     less CPU: ``armlab bench web`` measured it).
    max_sessions:    sessions the whole server holds (default: 32 per CPU, `cpus`); beyond
                     it new ones get a clear "full" page (HTML) or 503 (API).
    idle_minutes:    a session with no connected tab and no API use for this
                     long is closed (a reload within it re-attaches).
    realtime_hz:     ticks per second of each worker's real-time loop.
    stream_hz:       3D pose frames per second pushed to each tab.
    plot_hz:         plot / live-number refreshes per second.
    plot_window_s:   seconds of signal history a live plot shows.
    plot_points:     most points per curve sent to a plot.
    direct_stream:   write a tab's pose frames straight onto its websocket, one message
                     a frame (`app.web.compat.direct.DirectStream`); off: every group
                     update goes through viser's message buffer.
    handoff:         give a tab's websocket connection to the worker hosting its session
                     (`app.web.handoff`): the front then copies none of the stream;
                     off (or where it cannot be handed, e.g. TLS): the front relays it.
    compat:          "auto": use each private fast path of viser, websockets, uvicorn and
                     asyncio whose start-up check passes (`app.web.compat`); "public":
                     none of them, viser's public API only (``ARMLAB_COMPAT=public``).
                     ``direct_stream`` and ``handoff`` switch their paths off either way.
    rpc_timeout_s:   how long the front waits for a worker's answer.
    worker_start_s:  how long a worker may take to start.

    Limits per client (`app.web.gate`; a refusal is 429 with Retry-After, or 413):

    max_body_bytes:  largest request body; a longer one is refused (413) before parsing.
    open_burst, open_per_minute: new sessions one client address may open at once, and
                     per minute after that (a token bucket: a class of 60 behind one NAT
                     address opening two labs each in the first minute passes).
    browser_sessions: page sessions one browser (its cookie) holds; past it, opening a
                     page releases that browser's oldest session without a tab, or is
                     refused if every one has a tab.
    api_sessions_per_address: headless (API) sessions one client address holds.
    pending_s:       a page session no tab ever attached to (a crawler, a link preview,
                     a prefetch) does not play and is released after this long.
    max_pending:     page sessions waiting for their first tab at once (0: a quarter of
                     the session limit, at least 4); opening one more releases the oldest.
    runs_per_worker: headless ``run`` calls a worker computes at once; run_queue more
                     wait (in the front) for their turn, past that 429.
    script_address:  a request that carries no credentials at all (no token, no cookie: a
                     ``curl`` one-liner) may change an API session opened from its own
                     address (`app.web.gate.Gate.check`); off (``ARMLAB_SCRIPT_ADDRESS=0``,
                     for a server whose students share one NAT address): the token always.
    """

    host: str = "127.0.0.1"
    port: int = 8000
    workers: int = 0
    max_sessions: int = 0
    idle_minutes: float = 10.0
    realtime_hz: float = 30.0
    stream_hz: float = 30.0
    plot_hz: float = 4.0
    plot_window_s: float = 10.0
    plot_points: int = 200
    direct_stream: bool = True
    handoff: bool = True
    compat: str = "auto"
    rpc_timeout_s: float = 30.0
    worker_start_s: float = 60.0
    max_body_bytes: int = 64 * 1024
    open_burst: int = 120
    open_per_minute: float = 120.0
    browser_sessions: int = 6
    api_sessions_per_address: int = 16
    pending_s: float = 60.0
    max_pending: int = 0
    runs_per_worker: int = 2
    run_queue: int = 6
    script_address: bool = True

    def __post_init__(self) -> None:
        if self.compat not in COMPAT_MODES:
            raise ValueError(f"compat must be one of {', '.join(COMPAT_MODES)}, got "
                             f"{self.compat!r}")

    @staticmethod
    def cpus() -> float:
        """The CPUs this process may use: its cores, capped by the CPU quota of its cgroup
        (a container's ``--cpus``), so a container sizes itself by its quota, not by the
        host's cores (`app.web.cpus`)."""
        return available_cpus()

    @staticmethod
    def cores() -> int:
        """Whole CPUs this process may use: `cpus` rounded up (a quota of 0.5 is 1)."""
        return max(1, math.ceil(Settings.cpus()))

    @property
    def n_workers(self) -> int:
        """Worker processes to run: ``workers`` or, if 0, one per CPU (`cores`)."""
        return self.workers if self.workers > 0 else self.cores()

    @property
    def session_limit(self) -> int:
        """``max_sessions`` or, if 0, 32 per CPU (`cpus`; ``armlab bench web`` holds 60
        playing sessions on a 2-core box while its host leaves it its CPUs, plus room for
        held or idle ones; a quota of 0.5 CPUs holds 16)."""
        return self.max_sessions if self.max_sessions > 0 else max(1, round(32 * self.cpus()))

    @property
    def pending_limit(self) -> int:
        """``max_pending`` or, if 0, a quarter of `session_limit` (at least 4): what tab-less
        page loads can hold of the server at most."""
        return self.max_pending if self.max_pending > 0 else max(4, self.session_limit // 4)

    def replace(self, **changes: object) -> Settings:
        return dataclasses.replace(self, **changes)


_ENV = {f.name: f"ARMLAB_{f.name.upper()}" for f in dataclasses.fields(Settings)}


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The embedded defaults, with any ``ARMLAB_<FIELD>`` environment variable applied."""
    changes: dict[str, object] = {}
    for f in dataclasses.fields(Settings):
        raw = os.environ.get(_ENV[f.name])
        if raw is not None:
            kind = type(f.default)
            if kind is bool:
                changes[f.name] = raw.strip().lower() not in ("0", "false", "no", "off", "")
            else:
                changes[f.name] = kind(raw)
    return Settings(**changes)
