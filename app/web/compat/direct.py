"""The viser 1.1.1 internals armlab streams through (pinned by tests/web/test_viser_pins.py).

A handle's property setter sends one message per property and type-checks
the value through ``typing`` on every call (for a uPlot's data, more than the data).
At 30 frames per second for dozens of sessions that is the budget, so the
streaming path queues the very messages the setters would queue, directly:

- `update_scene_node`: ONE ``SceneNodeUpdateMessage`` carrying several
  properties of a node (positions, orientations, scales of a batched mesh),
  through the scene API's owner-stamping ``_queue_scene_message``;
- `update_gui`: ONE ``GuiUpdateMessage`` for a GUI element (a plot's data);
- `set_pose`: a ``SetPositionMessage`` or ``SetOrientationMessage`` of a node (a
  label, a single node): viser's client moves a node only through these (a
  position inside a props update is ignored).

The server-side props of those handles are not kept in step: armlab never
reads them back, and client-scoped elements are not replayed by viser.

Both messages also serialise themselves (`wire_dict`): viser's generic
``as_serializable_dict`` walks the type hints of every field (for every
message: most of a frame's cost on the event loop); these carry only
strings, numbers and contiguous arrays, so the wire dict is built directly:
the same dict, field for field (pinned against viser's own output).

The pose frames themselves bypass viser's message buffer: `DirectStream`
writes a tab's whole frame as one websocket message in viser's wire format
(see the section below), and `Outbox` writes a batch of them (`write_binary`).
So does a tab's plot-rate refresh (`gui_message`: the plots' data, the live
numbers and the status line as GuiUpdateMessages in one websocket message).

`thread_safe_message_events` makes viser's per-tab message event safe to set from the
threads that build pages and queue updates (`LoopEvent`); `tolerant_message_consumer`
makes a tab's unreadable frame a dropped frame (one debug line), not the end of its
connection with a traceback in the server log.
"""

from __future__ import annotations

import asyncio
import logging
import time
from functools import partial
from typing import Any

import msgspec
import numpy as np
from viser import _messages
from viser.infra._infra import _append_aligned_buffers
from viser.infra._messages import wire_field_names
from websockets.protocol import State

__all__ = ["DirectStream", "LoopEvent", "Outbox", "frame_message", "gui_message",
           "plan_message", "scene_message", "set_pose", "thread_safe_message_events",
           "tolerant_message_consumer", "update_gui", "update_scene_node", "wire_dict",
           "write_binary", "zstd_stored"]

_log = logging.getLogger("armlab.worker")

_OPEN = State.OPEN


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


_SCENE_FIELDS = wire_field_names(_messages.SceneNodeUpdateMessage)  # name, updates, owner
_GUI_FIELDS = wire_field_names(_messages.GuiUpdateMessage)  # uuid, updates
_POSE = {"position": (_messages.SetPositionMessage,
                      wire_field_names(_messages.SetPositionMessage)),  # name, position, owner
         "wxyz": (_messages.SetOrientationMessage,
                  wire_field_names(_messages.SetOrientationMessage))}  # name, wxyz, owner


def update_scene_node(scene: Any, name: str, updates: dict[str, Any]) -> None:
    """Queue one update of scene node ``name`` on ``scene`` (a ClientHandle's SceneApi)."""
    msg = _messages.SceneNodeUpdateMessage(name, updates)
    msg.as_serializable_dict = partial(wire_dict, msg, _SCENE_FIELDS)
    scene._queue_scene_message(msg)


def set_pose(scene: Any, name: str, prop: str, value: np.ndarray) -> None:
    """Queue a node's new position (``prop`` "position", (3,)) or orientation ("wxyz",
    (4,)) on ``scene``: one SetPositionMessage / SetOrientationMessage."""
    cls, fields = _POSE[prop]
    msg = cls(name, value)
    msg.as_serializable_dict = partial(wire_dict, msg, fields)
    scene._queue_scene_message(msg)


def update_gui(handle: Any, updates: dict[str, Any]) -> None:
    """Queue one update of the GUI element behind ``handle`` (e.g. {"data": arrays})."""
    impl = handle._impl
    msg = _messages.GuiUpdateMessage(impl.uuid, updates)
    msg.as_serializable_dict = partial(wire_dict, msg, _GUI_FIELDS)
    impl.gui_api._websock_interface.queue_message(msg)


# ---------------------------------------------------------------- the direct stream
# Through viser's buffer every pose message pays its bookkeeping (redundancy keys,
# locks, a window loop that awaits a timer per window, a task per window, then a
# serialise-compress-send): per tab and frame about as much of the event loop as the
# physics of the session costs. A frame's pose updates are all of one kind
# (SceneNodeUpdateMessage, arrays of one float32 vector), so `DirectStream` writes
# them as ONE websocket message in viser's own wire format (8-byte sizes, zstd
# msgpack (stored, `zstd_stored`), 8-byte aligned raw buffers, as viser's own
# `_append_aligned_buffers` lays them out),
# straight onto the tab's connection; a refresh's GUI updates likewise (`gui_message`).
# Everything else (creating and removing nodes and widgets, widget values,
# notifications) still goes through viser, in order: after
# queueing such messages a view calls `DirectStream.hold`, and the direct path waits
# until viser's producer has taken them.

_SCENE_UPDATE = _messages.SceneNodeUpdateMessage.__name__
_GUI_UPDATE = _messages.GuiUpdateMessage.__name__
_ZSTD_MAGIC = (0xFD2FB528).to_bytes(4, "little")
_ZSTD_BLOCK = 128 * 1024  # Block_Maximum_Size
_PADDING = tuple(b"\0" * i for i in range(8))


def zstd_stored(data: bytes) -> bytes:
    """``data`` as a zstd frame of raw (stored) blocks (RFC 8878 §3.1.1).

    viser's client zstd-decodes every message. A pose frame's msgpack part is
    about a kilobyte of names and buffer references: compressing it would
    save little, and the compressor releases the GIL, which on a worker
    sharing its GIL with the physics thread costs a hand-over per call. A
    stored frame is a 9-byte header and 3 bytes per block: single segment,
    4-byte content size (descriptor 0xA0), no checksum.

    >>> import zstandard
    >>> zstandard.ZstdDecompressor().decompress(zstd_stored(b"pose" * 3))
    b'poseposepose'
    """
    out = [_ZSTD_MAGIC, b"\xa0", len(data).to_bytes(4, "little")]
    n = len(data)
    start = 0
    while True:
        block = data[start:start + _ZSTD_BLOCK]
        start += len(block)
        last = start >= n
        out += [(int(last) | (len(block) << 3)).to_bytes(3, "little"), block]  # type 0: raw
        if last:
            return b"".join(out)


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


def write_binary(conn: Any, data: bytes) -> bool:
    """Write ``data`` as one binary websocket message onto ``conn`` now; False if not open.

    ``conn`` is viser's websockets (>= 13) asyncio ServerConnection. This is what its
    ``send`` does for one unfragmented message (the sans-I/O protocol frames it,
    ``send_data`` hands the bytes to the transport), without the coroutine, the send
    context and the flow-control wait: the stream skips frames while a tab's transport
    is backed up (`DirectStream.backed_up`) instead of awaiting it. A connection that is
    closing, or in the middle of a fragmented message (viser sends none), gets nothing.
    Call on the connection's event loop thread.
    """
    if conn.protocol.state is not _OPEN or conn.send_in_progress is not None:
        return False
    conn.protocol.send_binary(data)
    conn.send_data()
    return True


class Outbox:
    """Encoded frames waiting to be written (on viser's loop, by `flush`)."""

    def __init__(self) -> None:
        self._items: list[tuple[Any, bytes]] = []

    def put(self, conn: Any, data: bytes) -> None:
        self._items.append((conn, data))

    def flush(self) -> None:
        """Write what was put (call on the connections' event loop thread)."""
        items, self._items = self._items, []
        for conn, data in items:
            try:
                write_binary(conn, data)
            except Exception:  # a tab that just closed: viser tears it down
                pass


def _head(messages: Any, lengths: list[int]) -> bytes:
    """A message's part before its raw buffers: the 8-byte msgpack size, the 8-byte
    stored-zstd size, then the stored-zstd msgpack of the messages and buffer lengths."""
    inner = msgspec.msgpack.encode({"messages": messages, "timestampSec": time.perf_counter(),
                                    "binaryBufferLengths": lengths})
    compressed = zstd_stored(inner)
    return b"".join((len(inner).to_bytes(8, "little"), len(compressed).to_bytes(8, "little"),
                     compressed))


def plan_message(frame: Any, picks: list[int], owner: Any) -> tuple:
    """(layout, message dicts as msgspec.Raw, buffer lengths [bytes], gather index) of a
    direct frame updating the entries ``picks`` of ``frame`` (an `app.web.scene.Frame`)
    for a scene of ``owner``: everything of the message that depends only on which
    entries go, so it is planned once per choice.

    Every prop array is a slice of the frame's data. viser's wire format puts each raw
    buffer at an 8-byte aligned offset (`_append_aligned_buffers`); the gather index
    lays them out so, with padding elements (their values are never read: the lengths
    say where each buffer ends).
    """
    entries, kinds = frame.layout.entries, frame.layout.kinds
    dtype, size = frame.data.dtype.str, frame.data.itemsize
    messages, lengths, take = [], [], []
    for k in picks:
        name, props = entries[k]
        wire = {}
        for prop, a, b, _ in props:
            wire[prop] = {"__binary_index": len(lengths), "dtype": dtype}
            take.extend([a] * ((-len(take) * size) % 8 // size))  # to the next 8 bytes
            take.extend(range(a, b))
            lengths.append((b - a) * size)
        if kinds[k] == "update":
            messages.append({"name": name, "updates": wire, "owner": owner,
                             "type": _SCENE_UPDATE})
        else:  # a position or orientation of its own: SetPositionMessage / ...Orientation...
            messages.append({"name": name, **wire, "owner": owner,
                             "type": _POSE[kinds[k]][0].__name__})
    return (frame.layout, msgspec.Raw(msgspec.msgpack.encode(messages)), lengths,
            np.asarray(take, dtype=np.intp))


def frame_message(frame: Any, plan: tuple) -> bytes:
    """The websocket message of a direct frame: 8-byte sizes, the stored-zstd msgpack
    part, then the raw buffers (8-byte aligned) as ONE gather of ``frame.data``."""
    _, messages, lengths, take = plan
    head = _head(messages, lengths)
    lead = (8 - len(head) % 8) % 8  # the first buffer starts 8-aligned
    return b"".join((head, _PADDING[lead], frame.data[take]))


def gui_message(updates: list[tuple[str, dict[str, Any]]]) -> bytes:
    """The websocket message of GuiUpdateMessages, one per (uuid, {prop: value}), in
    viser's wire format: arrays (a plot's data) as 8-byte aligned raw buffers after the
    stored-zstd msgpack part, laid out by viser's own ``_append_aligned_buffers``."""
    buffers: list = []
    messages = [{"uuid": uuid, "updates": {k: _wire(v, buffers) for k, v in props.items()},
                 "type": _GUI_UPDATE} for uuid, props in updates]
    head = _head(messages, [b.nbytes for b in buffers])
    parts: list = [head]
    _append_aligned_buffers(parts, buffers, len(head))
    return b"".join(parts)


def scene_message(updates: list[tuple[str, dict[str, Any]]], owner: Any) -> bytes:
    """The websocket message of SceneNodeUpdateMessages, one per (node name, {prop:
    value}), for a scene of ``owner`` (a polyline's new points, a label's text)."""
    buffers: list = []
    messages = [{"name": name, "updates": {k: _wire(v, buffers) for k, v in props.items()},
                 "owner": owner, "type": _SCENE_UPDATE} for name, props in updates]
    head = _head(messages, [b.nbytes for b in buffers])
    parts: list = [head]
    _append_aligned_buffers(parts, buffers, len(head))
    return b"".join(parts)


class DirectStream:
    """Pose updates for one tab, written straight to its websocket (see above).

    server: the ViserServer; client: the tab's ClientHandle; outbox: the worker's.
    """

    MAX_QUEUED = 64 * 1024  # [bytes] on the tab's transport: more, and a frame is skipped

    def __init__(self, server: Any, client: Any, outbox: Outbox) -> None:
        self._conn = server._websock_server._live_connections.get(client.client_id)
        self._buffer = client._websock_connection.get_message_buffer()
        self._client_id = client.client_id
        self._owner = client.scene._owner_id
        self._outbox = outbox
        self._gate = -1
        self._cache: dict[tuple, tuple] = {}  # encoded message dicts by (layout, entries)
        self.sent = 0  # frames written
        self.skipped = 0  # frames left out while the tab was backed up
        self.hold()

    def hold(self) -> None:
        """Messages were just queued through viser: no direct frame overtakes them."""
        self._gate = self._buffer.message_counter - 1

    def backed_up(self) -> bool:
        """The tab is not keeping up: bytes pile up on its transport (skip this frame)."""
        transport = getattr(self._conn, "transport", None)
        return transport is not None and transport.get_write_buffer_size() >= self.MAX_QUEUED

    def ready(self) -> bool:
        """True if a frame written now arrives after viser's queued messages (whether the
        tab keeps up is `backed_up`, which the caller asks first)."""
        conn = self._conn
        if conn is None or self._buffer.done or getattr(conn, "transport", None) is None:
            return False
        return self._buffer.generator_cursors.get(self._client_id, -1) >= self._gate

    def send(self, frame: Any, picks: list[int]) -> None:
        """One websocket message updating the entries ``picks`` of ``frame`` (a
        `app.web.scene.Frame`): every prop array is a slice of the frame's float32 data.

        The message dicts depend only on which entries go (and the owner), so they are
        msgpack-encoded once per choice and embedded as ``msgspec.Raw``.
        """
        key = (id(frame.layout), tuple(picks))
        plan = self._cache.get(key)
        if plan is None or plan[0] is not frame.layout:
            plan = plan_message(frame, picks, self._owner)
            if len(self._cache) >= 64:
                self._cache.clear()
            self._cache[key] = plan
        self._outbox.put(self._conn, frame_message(frame, plan))
        self.sent += 1

    def send_gui(self, updates: list[tuple[str, dict[str, Any]]]) -> None:
        """One websocket message of GUI updates, (element uuid, {prop: value}) each
        (`gui_message`): a refresh's plots, numbers and status at once."""
        self._outbox.put(self._conn, gui_message(updates))

    def send_scene(self, updates: list[tuple[str, dict[str, Any]]]) -> None:
        """One websocket message of scene node prop updates (`scene_message`)."""
        self._outbox.put(self._conn, scene_message(updates, self._owner))
