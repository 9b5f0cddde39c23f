"""A headless viser client: connects like a browser tab and reads what it is sent.

Used by ``armlab bench web`` (many simulated students) and by the tests. It
speaks viser 1.1.1's wire protocol: it offers the ``viser-v<version>``
subprotocol, sends one ``ViewerCameraMessage`` (viser reports a client as
connected only after its first camera message), and decodes each incoming
frame (8-byte sizes, zstd-compressed msgpack, then raw aligned binary
buffers for numpy arrays) into plain message dicts with arrays restored.
It can also move a slider the way the browser does (``GuiUpdateMessage``).
What it sends is built as plain msgpack dicts, as the browser's client does
(tests/web/test_viser_pins.py compares them with viser's own messages).
"""

from __future__ import annotations

import asyncio
import time
from typing import Any

import msgspec
import numpy as np
import viser
import zstandard
from websockets.asyncio.client import connect

from app.web.compat.intro import camera_message, introduction

__all__ = ["ViserProbe", "decode_frame", "gui_value_message"]

_ZSTD = zstandard.ZstdDecompressor()


def _restore(obj: Any, buffers: list[memoryview]) -> Any:
    if isinstance(obj, dict):
        if "__binary_index" in obj and "dtype" in obj:
            return np.frombuffer(buffers[obj["__binary_index"]], dtype=np.dtype(obj["dtype"]))
        return {k: _restore(v, buffers) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_restore(v, buffers) for v in obj]
    return obj


def decode_frame(frame: bytes) -> list[dict[str, Any]]:
    """The messages of one server -> client websocket frame."""
    size = int.from_bytes(frame[0:8], "little")
    csize = int.from_bytes(frame[8:16], "little")
    inner = msgspec.msgpack.decode(_ZSTD.decompress(frame[16:16 + csize], max_output_size=size))
    offset = 16 + csize
    buffers = []
    for n in inner.get("binaryBufferLengths", ()):
        offset += (8 - offset % 8) % 8
        buffers.append(memoryview(frame)[offset:offset + n])
        offset += n
    return [_restore(m, buffers) for m in inner["messages"]]


def gui_value_message(uuid: str, value: Any) -> bytes:
    """A widget's new value as the browser sends it: a msgpack ``GuiUpdateMessage``."""
    return msgspec.msgpack.encode({"uuid": uuid, "updates": {"value": value},
                                   "type": "GuiUpdateMessage"})


class ViserProbe:
    """One simulated tab. ``await probe.open(url)``, then ``await probe.recv()``.

    ``frames`` counts websocket frames, ``pose_updates`` the scene update
    messages that carry batched positions (one per moved group).
    """

    def __init__(self) -> None:
        self.ws = None
        self.frames = 0
        self.bytes = 0
        self.pose_updates = 0
        self.gui: dict[str, dict[str, Any]] = {}  # label -> GuiAdd message
        self.last_pose_at = 0.0

    async def open(self, url: str, timeout: float = 20.0, keepalive: bool = True,
                   headers: dict[str, str] | None = None,
                   introduce: str | None = None) -> ViserProbe:
        """Connect and say hello (one camera message). ``keepalive=False``: no pings of
        our own (for a caller that takes over the transport after the handshake).
        ``headers`` go with the upgrade request: the browser's cookie (the session's
        owner, `app.web.client.cookie_header`) or ``Authorization: Bearer <token>``.
        ``introduce``: a session id, introduced first as the front's relay does for a
        worker that cannot read the path (`app.web.compat.intro`; straight to a worker)."""
        self.ws = await connect(url, subprotocols=[f"viser-v{viser.__version__}"],
                                max_size=None, compression=None, open_timeout=timeout,
                                additional_headers=headers or None,
                                **({} if keepalive else {"ping_interval": None}))
        if introduce is not None:
            await self.ws.send(introduction(introduce))
        await self.ws.send(camera_message())
        return self

    def _note(self, messages: list[dict[str, Any]]) -> None:
        for m in messages:
            kind = m.get("type", "")
            if kind == "SceneNodeUpdateMessage" and "batched_positions" in m.get("updates", {}):
                self.pose_updates += 1
                self.last_pose_at = time.perf_counter()
            elif kind.startswith("Gui") and "props" in m and "label" in m["props"]:
                self.gui[m["props"]["label"]] = m

    async def recv(self, timeout: float | None = None) -> list[dict[str, Any]]:
        """The messages of the next frame (TimeoutError if none arrives in time)."""
        frame = await asyncio.wait_for(self.ws.recv(), timeout)
        self.frames += 1
        self.bytes += len(frame)
        messages = decode_frame(frame)
        self._note(messages)
        return messages

    async def drain(self, seconds: float) -> list[dict[str, Any]]:
        """Every message received during the next ``seconds``."""
        out: list[dict[str, Any]] = []
        end = time.perf_counter() + seconds
        while (left := end - time.perf_counter()) > 0:
            try:
                out += await self.recv(timeout=left)
            except TimeoutError:
                break
        return out

    async def wait_for(self, label: str, timeout: float = 20.0) -> dict[str, Any]:
        """The GUI element labelled ``label`` (waits until it has been sent)."""
        end = time.perf_counter() + timeout
        while label not in self.gui:
            await self.recv(timeout=max(0.01, end - time.perf_counter()))
        return self.gui[label]

    async def move(self, label: str, value: Any) -> None:
        """Move the slider (or set the widget) labelled ``label``, as the browser does."""
        uuid = (await self.wait_for(label))["uuid"]
        await self.ws.send(gui_value_message(uuid, value))

    async def close(self) -> None:
        if self.ws is not None:
            await self.ws.close()
