"""viser 1.1.1 internals behind its message queue, each with its public fallback.

A handle's property setter sends one message per property and type-checks the
value through ``typing`` on every call (for a uPlot's data, more than the data).
At 30 frames per second for dozens of sessions that is the budget, so with the
``fused`` fast path the streaming code queues the very messages the setters
would queue, directly:

- `update_node`: ONE ``SceneNodeUpdateMessage`` carrying several properties of a
  node (positions, orientations, scales of a batched mesh), through the scene
  API's owner-stamping ``SceneApi._queue_scene_message``;
- `update_gui`: ONE ``GuiUpdateMessage`` for a GUI element (a plot's data), through
  the GUI API's ``_websock_interface``;
- `set_pose`: a ``SetPositionMessage`` or ``SetOrientationMessage`` of a node (a
  label, a single node): viser's client moves a node only through these.

Each message serialises itself with `wire_dict` (viser's generic
``as_serializable_dict`` walks the type hints of every field; these carry only
strings, numbers and arrays): the same dict, field for field (`check_fused`
compares them at start-up). The server-side props of those handles are not kept
in step: armlab never reads them back. Without the fast path each function sets
the handle's properties one by one (viser's public API).

Also here: `client_path` (a tab's request path, from ``WebsockServer.
_live_connections``: which session it is), `thread_safe_message_events` (viser's
per-tab ``message_event`` made safe to set from other threads, `LoopEvent`) and
`tolerant_message_consumer` (an unreadable frame from a tab is a dropped frame,
not the end of its connection). Each has a ``check_*`` that `app.web.compat.check`
runs once; nothing here is used where its check failed.
"""

from __future__ import annotations

import asyncio
import logging
from functools import partial
from typing import Any

import numpy as np

from app.web.compat.paths import active

__all__ = ["LoopEvent", "check_consumer", "check_events", "check_fused", "check_path",
           "client_path", "gui_uuid", "set_pose", "thread_safe_message_events",
           "tolerant_message_consumer", "update_gui", "update_node", "wire_dict"]

_log = logging.getLogger("armlab.worker")


def _wire(value: Any, buffers: list | None) -> Any:
    """A value as viser's wire format has it: an array as a reference {"__binary_index",
    "dtype"} into the frame's raw buffers (or inline)."""
    if isinstance(value, np.ndarray):
        data = value.data if value.flags.c_contiguous else value.copy().data
        if buffers is None:
            return data
        buffers.append(data)
        return {"__binary_index": len(buffers) - 1, "dtype": value.dtype.str}
    if isinstance(value, (tuple, list)):
        return type(value)(_wire(v, buffers) for v in value)
    return value


def wire_dict(message: Any, fields: tuple[str, ...], buffers: list | None = None) -> dict:
    """``message.as_serializable_dict(buffers)`` for a message of plain fields and arrays."""
    out = {}
    for name in fields:
        value = getattr(message, name)
        out[name] = ({k: _wire(v, buffers) for k, v in value.items()}
                     if isinstance(value, dict) else _wire(value, buffers))
    out["type"] = type(message).__name__
    return out


def _fields(cls: Any) -> tuple[str, ...]:
    from viser.infra._messages import wire_field_names

    return wire_field_names(cls)


def _messages() -> Any:
    from viser import _messages

    return _messages


# ---------------------------------------------------------------- fused messages
def update_node(scene: Any, handle: Any, updates: dict[str, Any]) -> None:
    """Send new properties of the scene node of ``handle`` (in ``scene``, a ClientHandle's
    SceneApi): one fused message, or (public) one property setter each."""
    if active().fused:
        _fused_node(scene, handle.name, updates)
        return
    for prop, value in updates.items():
        setattr(handle, prop, value)


def _fused_node(scene: Any, name: str, updates: dict[str, Any]) -> None:
    m = _messages()
    msg = m.SceneNodeUpdateMessage(name, updates)
    msg.as_serializable_dict = partial(wire_dict, msg, _fields(m.SceneNodeUpdateMessage))
    scene._queue_scene_message(msg)


def set_pose(scene: Any, handle: Any, prop: str, value: np.ndarray) -> None:
    """Send a node's new position (``prop`` "position", (3,)) or orientation ("wxyz",
    (4,)): a SetPositionMessage / SetOrientationMessage (public: the handle's setter,
    which sends the same message after its type checks)."""
    if active().fused:
        _fused_pose(scene, handle.name, prop, value)
        return
    setattr(handle, prop, value)


def _fused_pose(scene: Any, name: str, prop: str, value: np.ndarray) -> None:
    m = _messages()
    cls = {"position": m.SetPositionMessage, "wxyz": m.SetOrientationMessage}[prop]
    msg = cls(name, value)
    msg.as_serializable_dict = partial(wire_dict, msg, _fields(cls))
    scene._queue_scene_message(msg)


def update_gui(handle: Any, updates: dict[str, Any]) -> None:
    """Send new properties of the GUI element behind ``handle`` (e.g. {"data": arrays}):
    one fused GuiUpdateMessage, or (public) one property setter each."""
    if active().fused:
        _fused_gui(handle, updates)
        return
    for prop, value in updates.items():
        setattr(handle, prop, value)


def _fused_gui(handle: Any, updates: dict[str, Any]) -> None:
    m = _messages()
    impl = handle._impl
    msg = m.GuiUpdateMessage(impl.uuid, updates)
    msg.as_serializable_dict = partial(wire_dict, msg, _fields(m.GuiUpdateMessage))
    impl.gui_api._websock_interface.queue_message(msg)


def gui_uuid(handle: Any) -> str:
    """The uuid viser's client knows a GUI element by (for a direct GUI message)."""
    return handle._impl.uuid


def check_fused() -> None:
    """Raise unless the fused messages are what viser itself would send: the message
    classes take (name | uuid, updates) and (name, value), carry an ``owner``, the
    queues exist, and `wire_dict` equals ``as_serializable_dict`` with and without
    binary buffers."""
    from viser._gui_api import GuiApi
    from viser._gui_handles import _GuiHandleState
    from viser._scene_api import SceneApi

    m = _messages()
    assert callable(getattr(SceneApi, "_queue_scene_message", None)), \
        "SceneApi._queue_scene_message is gone"
    assert "_websock_interface" in GuiApi.__init__.__code__.co_names, \
        "GuiApi keeps no _websock_interface"
    assert {"uuid", "gui_api"} <= set(_GuiHandleState.__dataclass_fields__), \
        "a GUI handle's state has no uuid / gui_api"
    rng = np.random.default_rng(0)
    scene = m.SceneNodeUpdateMessage("/n", {"batched_positions": rng.random((3, 3)).astype(
        np.float32), "batched_wxyzs": rng.random((3, 4)).astype(np.float32)})
    pos = m.SetPositionMessage("/l", np.ones(3, np.float32))
    turn = m.SetOrientationMessage("/g", np.ones(4, np.float32))
    for msg in (scene, pos, turn):
        msg.owner = "7"
    plot = m.GuiUpdateMessage("u", {"data": (np.arange(3.0), rng.random(3)), "content": "x"})
    for msg in (scene, pos, turn, plot):
        fields = _fields(type(msg))
        for ours, theirs in (([], []), (None, None)):
            got = wire_dict(msg, fields, ours)
            want = type(msg).as_serializable_dict(msg, theirs)
            assert got == want and ours == theirs, \
                f"{type(msg).__name__}: wire dict {got} != viser's {want}"


# ---------------------------------------------------------------- the tab's path
def client_path(server: Any, client: Any) -> str:
    """The request path of ``client``'s websocket (a ClientHandle of the ViserServer
    ``server``): viser 1.1.1 keeps the raw connection in
    ``WebsockServer._live_connections[client_id]`` while the connect callbacks run.
    "" if it is not (or no longer) there."""
    conn = server._websock_server._live_connections.get(client.client_id)
    request = getattr(conn, "request", None)
    return request.path if request is not None else ""


def check_path() -> None:
    """Raise unless viser's websocket server keeps its live connections by client id."""
    from viser._viser import ViserServer
    from viser.infra import WebsockServer

    assert "_live_connections" in WebsockServer.__init__.__code__.co_names, \
        "WebsockServer keeps no _live_connections"
    assert "_websock_server" in ViserServer.__init__.__code__.co_names, \
        "ViserServer keeps no _websock_server"


# ---------------------------------------------------------------- thread-safe events
class LoopEvent(asyncio.Event):
    """An asyncio.Event whose ``set`` from another thread is handed to its event loop.

    viser's message buffer sets its ``message_event`` directly from whichever thread
    queues a message (the tab-connect thread pool builds a whole lab page that way)
    and again through ``call_soon_threadsafe``. asyncio events are not thread-safe:
    a direct ``set`` iterates the waiters while the loop thread adds or removes one,
    and under load it raised "deque mutated during iteration" in a connecting tab's
    page build (the tab then got no stream). Here a foreign thread only schedules
    the set; on the loop thread it is the plain set.
    """

    def __init__(self, loop: asyncio.AbstractEventLoop) -> None:
        super().__init__()
        self._owner_loop = loop

    def set(self) -> None:
        try:
            here = asyncio.get_running_loop()
        except RuntimeError:
            here = None
        if here is self._owner_loop:
            super().set()
            return
        try:
            self._owner_loop.call_soon_threadsafe(super().set)
        except RuntimeError:  # the loop is closed: nobody is waiting any more
            pass


def thread_safe_message_events() -> None:
    """Give every viser message buffer made from now on a `LoopEvent` (idempotent).

    Installed before the ViserServer is created, so the buffer of every tab (and the
    broadcast buffer) has it before its producer first waits on it."""
    from viser.infra._async_message_buffer import AsyncMessageBuffer

    if getattr(AsyncMessageBuffer, "_armlab_loop_event", False):
        return
    init = AsyncMessageBuffer.__init__

    def init_with_loop_event(self, *args: Any, **kwargs: Any) -> None:
        init(self, *args, **kwargs)
        self.message_event = LoopEvent(self.event_loop)

    AsyncMessageBuffer.__init__ = init_with_loop_event
    AsyncMessageBuffer._armlab_loop_event = True


def check_events() -> None:
    """Raise unless a viser message buffer keeps ``event_loop`` and ``message_event``."""
    from viser.infra._async_message_buffer import AsyncMessageBuffer

    loop = asyncio.new_event_loop()
    try:
        buf = AsyncMessageBuffer(loop, persistent_messages=False)
        assert buf.event_loop is loop, "AsyncMessageBuffer keeps no event_loop"
        assert isinstance(buf.message_event, asyncio.Event), \
            "AsyncMessageBuffer.message_event is not an asyncio.Event"
    finally:
        loop.close()


async def _tolerant_consumer(websocket: Any, handle_message: Any, message_class: Any) -> None:
    """viser's ``_message_consumer`` loop, except that a frame it cannot read (text, not
    msgpack, not a message) is dropped with one debug line: viser's own asserts and
    raises, which ends the tab's connection with a traceback in the log."""
    dropped = 0
    while True:
        raw = await websocket.recv()
        try:
            if not isinstance(raw, bytes):
                raise TypeError("a text frame (viser speaks binary msgpack)")
            message = message_class.deserialize(raw)
        except Exception as exc:
            dropped += 1
            _log.debug("dropped a websocket frame from a tab (%d on this connection): %s: %s",
                       dropped, type(exc).__name__, str(exc)[:80])
            continue
        handle_message(message)


def tolerant_message_consumer() -> None:
    """Install `_tolerant_consumer` as viser's per-connection reader (idempotent; viser's
    connection handler looks the function up when a tab connects)."""
    from viser.infra import _infra

    _infra._message_consumer = _tolerant_consumer


def check_consumer() -> None:
    """Raise unless viser's connection handler reads a tab through the module-level
    ``_message_consumer(websocket, handle_message, message_class)``."""
    import inspect

    from viser.infra import _infra

    params = list(inspect.signature(_infra._message_consumer).parameters)
    assert len(params) == 3, f"_message_consumer takes {params}"
    assert "_message_consumer(" in inspect.getsource(_infra.WebsockServer._background_worker), \
        "viser's connection handler does not call _message_consumer"
