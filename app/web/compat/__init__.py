"""Every private internal of viser, websockets, uvicorn and asyncio armlab uses, in one place.

armlab's web layer streams dozens of sessions per core by reaching past the public
APIs of the libraries it runs on. Each such reach lives in this package (MuJoCo's
is its sibling `app.sim.compat`: app/sim must not import app/web), has a check of
its assumptions, and a public fallback:

====================  =================================  ==============================
fast path             private pieces (module)             public fallback
====================  =================================  ==============================
``fused``             ``viser._messages``, ``SceneApi.    the handles' property setters
                      _queue_scene_message``, a GUI       (one message per property)
                      handle's ``_impl`` (viser_queue)
``direct``            viser's live connections and        viser's message buffer
                      message buffers, websockets'
                      ``send_data`` (direct)
``path``              ``WebsockServer._live_connections``  the relay introduces each tab
                      (viser_queue)                        (intro)
``events``            ``AsyncMessageBuffer.__init__``      viser's own asyncio events
                      (viser_queue)
``consumer``          ``infra._infra._message_consumer``   viser's own reader
                      (viser_queue)
``adopt``             websockets' ``Server`` and asyncio's  the front's relay
                      ``_protocol_factory`` (sockets)
``hand`` (front)      Starlette's ``WebSocket._receive``,  the front's relay
                      uvicorn's ``transport`` (sockets)
====================  =================================  ==============================

`check` runs once when a process starts (a worker: `app.web.worker.Worker`; the
front: `app.web.main.create_app` with ``front=True``): it verifies each assumption
(the attributes exist, the message classes have the expected fields, `wire_dict`
equals viser's own ``as_serializable_dict`` on sample messages, ...), logs ONE
warning line per fast path it gives up, and returns (and installs, `paths.use`)
the `Fastpaths` in force. The Settings flags ``direct_stream`` and ``handoff``
combine with it: a path is used only where it is both switched on and checked.

Forcing the public API (to measure what the fast paths buy, or where a library
upgrade is not yet pinned): ``ARMLAB_COMPAT=public`` or ``armlab serve --compat
public`` (`app.web.settings.Settings.compat`). Then nothing here is imported but
the public fallbacks: no check runs, every tab is relayed and introduced, every
message goes through viser's own queue. tests/web/test_compat.py runs a page that
way with every private piece made to raise, and tests/web/test_viser_pins.py pins
the assumptions themselves.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

from app.web.compat.paths import PUBLIC, Fastpaths, active, use

__all__ = ["PRIVATE", "PUBLIC", "Fastpaths", "active", "check", "public_forced"]

log = logging.getLogger("armlab.compat")

# Every function (or class) of the compatibility modules that reaches into a private
# internal, as "module:name": with compat="public" none of them is called
# (tests/web/test_compat.py makes each raise and runs a page; tests/test_house.py checks
# that nothing outside these touches a private internal, and that this list is whole).
PRIVATE = (
    "app.web.compat.viser_queue:_fields", "app.web.compat.viser_queue:_messages",
    "app.web.compat.viser_queue:_fused_node", "app.web.compat.viser_queue:_fused_pose",
    "app.web.compat.viser_queue:_fused_gui", "app.web.compat.viser_queue:gui_uuid",
    "app.web.compat.viser_queue:client_path",
    "app.web.compat.viser_queue:thread_safe_message_events",
    "app.web.compat.viser_queue:tolerant_message_consumer",
    "app.web.compat.viser_queue:check_fused", "app.web.compat.viser_queue:check_path",
    "app.web.compat.viser_queue:check_events", "app.web.compat.viser_queue:check_consumer",
    "app.web.compat.direct:DirectStream", "app.web.compat.direct:write_binary",
    "app.web.compat.direct:check_direct",
    "app.web.compat.sockets:transport_of", "app.web.compat.sockets:viser_protocol_factory",
    "app.web.compat.sockets:check_front", "app.web.compat.sockets:check_worker",
    "app.sim.compat:_mjcb_time",
)

# fast path -> (what was checked, what is used instead)
_FALLBACK = {
    "fused": ("viser's message classes and queues", "the handles' property setters "
              "(viser's public message API)"),
    "direct": ("viser's and websockets' connection internals", "viser's public message "
               "API (its message buffer) for every frame"),
    "path": ("viser's live connections", "the relay introduces each tab (public API), "
             "no handoff"),
    "events": ("viser's message buffer", "viser's own message events"),
    "consumer": ("viser's message consumer", "viser's own reader (an unreadable frame "
                 "ends its tab's connection)"),
    "adopt": ("websockets' and asyncio's server internals", "the front's relay"),
    "hand": ("uvicorn's and Starlette's websocket internals", "the front's relay"),
}


def _checks() -> dict[str, Callable[[], None]]:
    from app.web.compat import direct, sockets, viser_queue

    return {"fused": viser_queue.check_fused, "direct": direct.check_direct,
            "path": viser_queue.check_path, "events": viser_queue.check_events,
            "consumer": viser_queue.check_consumer, "adopt": sockets.check_worker,
            "hand": sockets.check_front}


def public_forced(settings: object | None = None) -> bool:
    """True if ``settings`` (default: `app.web.settings.get_settings`) force viser's
    public API (``compat="public"``, e.g. ``ARMLAB_COMPAT=public``)."""
    if settings is None:
        from app.web.settings import get_settings

        settings = get_settings()
    return getattr(settings, "compat", "auto") == "public"


def check(settings: object | None = None, *, front: bool = False) -> Fastpaths:
    """Verify the assumptions of each fast path and install (`paths.use`) and return
    the ones that hold and that ``settings`` switch on (``direct_stream``, ``handoff``).

    ``front``: the front's part only (``hand``); else a worker's (everything else).
    A failed check logs one warning line naming the fast path, what failed and what
    is used instead; ``compat="public"`` checks nothing and uses no fast path.
    """
    if settings is None:
        from app.web.settings import get_settings

        settings = get_settings()
    from app.sim import compat as mujoco_compat

    mujoco_compat.use_public(public_forced(settings))  # MuJoCo's profiler clock: the same
    if public_forced(settings):
        log.info("armlab compat: compat=public: viser's public API only (no fused messages, "
                 "direct stream or handoff; the relay introduces every tab)")
        use(PUBLIC)
        return PUBLIC
    wanted = {"hand"} if front else set(_FALLBACK) - {"hand"}
    ok: dict[str, bool] = {}
    for name, fn in _checks().items():
        if name not in wanted:
            ok[name] = False
            continue
        try:
            fn()
            ok[name] = True
        except Exception as exc:  # any surprise in a library's insides is a failed check
            what, instead = _FALLBACK[name]
            log.warning("armlab compat: %s not as expected (%s: %s): using %s", what,
                        type(exc).__name__, str(exc)[:160], instead)
            ok[name] = False
    on = {"direct": getattr(settings, "direct_stream", True),
          "adopt": getattr(settings, "handoff", True), "hand": getattr(settings, "handoff", True)}
    paths = Fastpaths(
        fused=ok["fused"], path=ok["path"], events=ok["events"], consumer=ok["consumer"],
        # the stream finds its tab by path, and a handle's setter (public) would compare
        # with props the direct frames never updated: the direct stream needs both
        direct=ok["direct"] and ok["path"] and ok["fused"] and on["direct"],
        adopt=ok["adopt"] and ok["path"] and on["adopt"],  # a handed tab is found by path
        hand=ok["hand"] and on["hand"])
    use(paths)
    return paths
