"""viser 1.1.1's wire format and websockets' connection internals: the direct stream.

Through viser's buffer every pose message pays its bookkeeping (redundancy keys,
locks, a window loop that awaits a timer per window, a task per window, then a
serialise-compress-send): per tab and frame about as much of the event loop as the
physics of the session costs. A frame's pose updates are all of one kind
(SceneNodeUpdateMessage, arrays of one float32 vector), so `DirectStream` writes
them as ONE websocket message in viser's own wire format (8-byte sizes, zstd
msgpack (stored, `zstd_stored`), 8-byte aligned raw buffers, as viser's own
``infra._infra._append_aligned_buffers`` lays them out), straight onto the tab's
connection (`write_binary`, `Outbox`); a refresh's GUI updates likewise
(`gui_message`). Everything else (creating and removing nodes and widgets, widget
values, notifications) still goes through viser, in order: after queueing such
messages a view calls `DirectStream.hold`, and the direct path waits until viser's
producer has taken them.

Private pieces used: ``ViserServer._websock_server._live_connections`` (the tab's
websockets connection), ``ClientHandle._websock_connection`` (its message buffer:
``message_counter``, ``generator_cursors``, ``done``), ``SceneApi._owner_id`` (the
owner stamped on its scene messages), and of websockets' asyncio connection
``send_in_progress``, ``protocol.send_binary`` and ``send_data``. `check_direct`
verifies them, and the wire format against viser's own, once at start-up; without
it (`app.web.compat.paths.Fastpaths.direct` False) no `DirectStream` is made.
"""

from __future__ import annotations

import time
from typing import Any

import msgspec
import numpy as np
from websockets.protocol import State

from app.web.compat.viser_queue import _wire

__all__ = ["DirectStream", "Outbox", "check_direct", "frame_message", "gui_message",
           "plan_message", "scene_message", "write_binary", "zstd_stored"]

_OPEN = State.OPEN

_SCENE_UPDATE = "SceneNodeUpdateMessage"  # viser's message type names (`check_direct`)
_GUI_UPDATE = "GuiUpdateMessage"
_POSE_TYPES = {"position": "SetPositionMessage", "wxyz": "SetOrientationMessage"}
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


def _aligned(parts: list, buffers: list, offset: int) -> None:
    """Append ``buffers`` to ``parts``, each at an 8-byte aligned offset from the start of
    the message (``offset``: the bytes before them), as viser's producer lays them out
    (``infra._infra._append_aligned_buffers``; `check_direct` compares the two)."""
    for buf in buffers:
        pad = (8 - offset % 8) % 8
        if pad:
            parts.append(_PADDING[pad])
            offset += pad
        parts.append(buf)
        offset += buf.nbytes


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
    buffer at an 8-byte aligned offset (`_aligned`); the gather index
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
                             "type": _POSE_TYPES[kinds[k]]})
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
    stored-zstd msgpack part, laid out as viser's producer lays them out (`_aligned`)."""
    buffers: list = []
    messages = [{"uuid": uuid, "updates": {k: _wire(v, buffers) for k, v in props.items()},
                 "type": _GUI_UPDATE} for uuid, props in updates]
    head = _head(messages, [b.nbytes for b in buffers])
    parts: list = [head]
    _aligned(parts, buffers, len(head))
    return b"".join(parts)


def scene_message(updates: list[tuple[str, dict[str, Any]]], owner: Any) -> bytes:
    """The websocket message of SceneNodeUpdateMessages, one per (node name, {prop:
    value}), for a scene of ``owner`` (a polyline's new points, a label's text)."""
    buffers: list = []
    messages = [{"name": name, "updates": {k: _wire(v, buffers) for k, v in props.items()},
                 "owner": owner, "type": _SCENE_UPDATE} for name, props in updates]
    head = _head(messages, [b.nbytes for b in buffers])
    parts: list = [head]
    _aligned(parts, buffers, len(head))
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


def check_direct() -> None:
    """Raise unless the pieces `DirectStream` and `write_binary` use are where they were:
    viser's client handle keeps its connection (its message buffer: ``message_counter``,
    ``generator_cursors``, ``done``), its scene API an ``_owner_id``, websockets'
    connection ``send_in_progress``, ``send_data`` and a sans-I/O ``protocol`` with
    ``send_binary``; the message type names are viser's; and a direct GUI message lays
    its raw buffers out as viser's own producer does."""
    import asyncio

    from viser import _messages
    from viser._scene_api import SceneApi
    from viser._viser import ClientHandle
    from viser.infra import WebsockClientConnection
    from viser.infra._async_message_buffer import AsyncMessageBuffer
    from viser.infra._infra import _append_aligned_buffers
    from websockets.asyncio.connection import Connection
    from websockets.protocol import Protocol

    assert "_websock_connection" in ClientHandle.__init__.__code__.co_names, \
        "ClientHandle keeps no _websock_connection"
    assert callable(getattr(WebsockClientConnection, "get_message_buffer", None)), \
        "WebsockClientConnection has no get_message_buffer"
    assert "_owner_id" in SceneApi.__init__.__code__.co_names, "SceneApi has no _owner_id"
    loop = asyncio.new_event_loop()
    try:
        buf = AsyncMessageBuffer(loop, persistent_messages=False)
        for name in ("message_counter", "generator_cursors", "done"):
            assert hasattr(buf, name), f"AsyncMessageBuffer has no {name}"
    finally:
        loop.close()
    assert "send_in_progress" in Connection.__init__.__code__.co_names, \
        "websockets' Connection has no send_in_progress"
    assert callable(getattr(Connection, "send_data", None)), "Connection has no send_data"
    assert callable(getattr(Protocol, "send_binary", None)), "Protocol has no send_binary"
    for name in (_SCENE_UPDATE, _GUI_UPDATE, *_POSE_TYPES.values()):
        assert isinstance(getattr(_messages, name, None), type), f"viser has no {name}"
    buffers = [np.arange(3, dtype=np.float32).data, np.arange(5.0).data]
    for offset in (16, 21):
        ours: list = []
        theirs: list = []
        _aligned(ours, buffers, offset)
        _append_aligned_buffers(theirs, buffers, offset)
        assert b"".join(ours) == b"".join(theirs), "viser aligns its raw buffers otherwise"
