"""uvicorn, Starlette, websockets and asyncio internals behind the socket handoff.

`app.web.handoff` gives a browser's TCP connection from the front to the worker
hosting its session. Two ends of it reach past public APIs, both here:

- the front: `transport_of` finds the asyncio transport under a not yet accepted
  ASGI websocket: uvicorn's websocket protocol is the object whose bound
  ``receive`` Starlette keeps as ``WebSocket._receive`` (uvicorn 0.56, every
  websocket implementation), and it keeps its transport as ``transport``;
- the worker: `viser_protocol_factory` finds the protocol factory of viser's
  websockets server: viser starts ``websockets.asyncio.server.serve`` inside a
  coroutine and keeps no reference to it, so the one ``Server`` object is found
  among the live objects, and its asyncio server's ``_protocol_factory`` makes a
  connection exactly as an accepted one.

`check_front` and `check_worker` verify these assumptions once at start-up;
where one fails the front relays every tab (`app.web.routes.relay`), which is
public API only. A connection that cannot be handed (TLS, Starlette's
TestClient, a transport already closing) is relayed as well.
"""

from __future__ import annotations

import asyncio
import gc
import inspect
import socket
from collections.abc import Callable
from typing import Any

__all__ = ["check_front", "check_worker", "transport_of", "viser_protocol_factory"]


def transport_of(ws: Any) -> asyncio.Transport | None:
    """The plain TCP (or Unix) transport under a not yet accepted ASGI websocket, or None.

    Its socket's descriptor is what is handed over (asyncio's TransportSocket,
    uvloop's PseudoSocket). Anything else (TestClient, TLS, a transport already
    closing) gives None: the relay serves it.
    """
    proto = getattr(getattr(ws, "_receive", None), "__self__", None)
    transport = getattr(proto, "transport", None)
    # duck-typed: uvloop's transports (uvicorn's default loop when installed) are not
    # asyncio.Transport subclasses
    if not all(hasattr(transport, m) for m in ("pause_reading", "resume_reading", "abort",
                                                "get_extra_info", "is_closing")):
        return None
    if transport.is_closing():
        return None
    if transport.get_extra_info("sslcontext") is not None:
        return None
    sock = transport.get_extra_info("socket")
    if sock is None or sock.family not in (socket.AF_INET, socket.AF_INET6, socket.AF_UNIX):
        return None
    return transport


def check_front() -> None:
    """Raise unless Starlette's WebSocket keeps its ``receive`` as ``_receive`` and
    uvicorn's websocket protocol (the one ``--ws auto`` picks, armlab's) keeps its
    transport as ``transport``."""
    from starlette.websockets import WebSocket

    async def receive() -> dict:
        return {}

    async def send(message: dict) -> None:
        return None

    ws = WebSocket({"type": "websocket", "path": "/", "headers": []}, receive, send)
    assert getattr(ws, "_receive", None) is receive, "Starlette's WebSocket keeps no _receive"
    from uvicorn.protocols.websockets.auto import AutoWebSocketsProtocol

    cls = AutoWebSocketsProtocol
    assert cls is not None, "uvicorn has no websocket protocol"
    assert "self.transport = transport" in inspect.getsource(cls.connection_made), \
        f"uvicorn's {cls.__name__}.connection_made keeps no transport"


def viser_protocol_factory(port: int) -> Callable[[], asyncio.Protocol] | None:
    """The protocol factory of the websockets server listening on ``port`` in this process,
    or None if not found."""
    from websockets.asyncio.server import Server

    for obj in gc.get_objects():
        if type(obj) is Server:
            aserver = getattr(obj, "server", None)
            socks = getattr(aserver, "sockets", None) or ()
            if any(s.getsockname()[1] == port for s in socks if s.family != socket.AF_UNIX):
                return getattr(aserver, "_protocol_factory", None)
    return None


def check_worker() -> None:
    """Raise unless asyncio's Server keeps its ``_protocol_factory`` and websockets'
    Server its asyncio server as ``server``."""
    from websockets.asyncio.server import Server

    assert "_protocol_factory" in asyncio.base_events.Server.__init__.__code__.co_names, \
        "asyncio's Server keeps no _protocol_factory"
    assert "server" in inspect.getsource(Server.wrap), "websockets' Server keeps no server"
