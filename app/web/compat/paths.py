"""Which of viser's private fast paths this process uses (set once by `app.web.compat.check`).

A small module of its own so that every part of the compatibility package can ask
(`active`) without importing the check that sets it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

__all__ = ["PUBLIC", "Fastpaths", "active", "use"]


@dataclass(frozen=True)
class Fastpaths:
    """The private fast paths available (True) or replaced by viser's public API (False).

    fused:    several properties of a node or widget in ONE viser message
              (`app.web.compat.viser_queue`); off: the handles' property setters.
    direct:   a tab's frames written straight onto its websocket
              (`app.web.compat.direct.DirectStream`); off: viser's message buffer.
    path:     a tab's request path read from viser's live connections (which session
              it is); off: the relay introduces each tab (`app.web.compat.intro`).
    events:   thread-safe message events in viser's buffers (`LoopEvent`).
    consumer: an unreadable frame from a tab is dropped, not the end of its connection.
    adopt:    a worker adopts browser connections the front hands it into viser's
              websocket server (`app.web.compat.sockets`); off: the front relays them.
    hand:     the front hands a browser's connection to its worker (the front's part of
              the same handoff); off: it relays them.
    """

    fused: bool = False
    direct: bool = False
    path: bool = False
    events: bool = False
    consumer: bool = False
    adopt: bool = False
    hand: bool = False

    def names(self) -> list[str]:
        """The fast paths in use.

        >>> Fastpaths(fused=True, path=True).names()
        ['fused', 'path']
        """
        return [f.name for f in fields(self) if getattr(self, f.name)]


PUBLIC = Fastpaths()  # viser's public API only
_active: Fastpaths | None = None


def use(paths: Fastpaths) -> None:
    """Make ``paths`` the fast paths of this process (`app.web.compat.check` calls it)."""
    global _active
    _active = paths


def active() -> Fastpaths:
    """The fast paths in use: the last `use` (`app.web.compat.check` at the worker's
    start), or every path `app.web.compat.check` finds working if nothing was set yet."""
    if _active is None:
        from app.web.compat import check

        check()
    assert _active is not None
    return _active
