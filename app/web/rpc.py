"""The front <-> worker wire: length-prefixed pickle frames over a Unix socket.

The front listens on a socket in a private (0700) directory, each worker
connects to it once; both ends are processes of the same server, so pickle
is safe here and carries numpy arrays as they are. A request is
``{"id": int, "op": str, "args": dict}``; the answer ``{"id": int, "ok": value}``
or ``{"id": int, "err": kind, "msg": str}`` with kind one of "param",
"session", "busy", "internal".

>>> frame = encode({"id": 1, "op": "ping", "args": {}})
>>> int.from_bytes(frame[:4], "big") == len(frame) - 4
True
>>> decode(frame[4:])["op"]
'ping'
"""

from __future__ import annotations

import asyncio
import pickle
import socket
import struct
from typing import Any

__all__ = ["MAX_FRAME", "decode", "encode", "read_frame", "recv_frame", "send_frame"]

MAX_FRAME = 256 * 1024 * 1024  # a 600 s history of every signal fits well below this
_HEADER = struct.Struct(">I")


def encode(obj: Any) -> bytes:
    """One frame: 4-byte big-endian length, then the pickle."""
    body = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    if len(body) > MAX_FRAME:
        raise ValueError(f"frame of {len(body)} bytes exceeds {MAX_FRAME}")
    return _HEADER.pack(len(body)) + body


def decode(body: bytes) -> Any:
    return pickle.loads(body)


async def read_frame(reader: asyncio.StreamReader) -> Any:
    """Next object from an asyncio stream; `asyncio.IncompleteReadError` at EOF."""
    (n,) = _HEADER.unpack(await reader.readexactly(_HEADER.size))
    if n > MAX_FRAME:
        raise ValueError(f"frame of {n} bytes exceeds {MAX_FRAME}")
    return decode(await reader.readexactly(n))


def _recv_exactly(sock: socket.socket, n: int) -> bytes:
    chunks = []
    while n:
        chunk = sock.recv(min(n, 1 << 20))
        if not chunk:
            raise EOFError("peer closed the connection")
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def recv_frame(sock: socket.socket) -> Any:
    """Next object from a blocking socket; `EOFError` when the peer is gone."""
    (n,) = _HEADER.unpack(_recv_exactly(sock, _HEADER.size))
    if n > MAX_FRAME:
        raise ValueError(f"frame of {n} bytes exceeds {MAX_FRAME}")
    return decode(_recv_exactly(sock, n))


def send_frame(sock: socket.socket, obj: Any) -> None:
    sock.sendall(encode(obj))
