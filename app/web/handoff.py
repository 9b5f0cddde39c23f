"""Handing a tab's websocket to its worker: the front steps out of the stream.

Every tab's viser websocket arrives at the front, the one public port. Relaying
it (`app.web.routes.relay`) means the front parses and re-frames every message
the worker sends: at 60 playing tabs that was 14-16 % of a core, for bytes it
only copies. Instead, once the front knows which worker hosts the session, it
gives that worker the browser's TCP connection itself: the socket's file
descriptor travels over a Unix seqpacket socket (SCM_RIGHTS), together with the
upgrade request the front has already read (its path rewritten to the worker's
``/s/<session id>``), and the worker's viser server answers the handshake and
streams straight to the browser. The front keeps no part of the connection; a
student still types one URL and a classroom still opens one port.

Front: `hand_over(ws, channel, path)`, one `HandoffChannel` per worker.
Worker: `Adopter` (a thread that receives connections and feeds them to viser's
websocket server). The two places this reaches past public APIs (the transport
under uvicorn's websocket, the protocol factory of viser's websockets server) are
`app.web.compat.sockets`, checked at start-up; where a check fails, or with
``ARMLAB_COMPAT=public``, the worker offers no handoff and the front relays.

The relay remains the fallback, used when a connection cannot be handed: TLS
(the front holds the session keys), a server that is not uvicorn's websocket
protocol (Starlette's TestClient has no socket), a worker without a handoff
socket, or a worker that reports it could not adopt the connection.
"""

from __future__ import annotations

import array
import asyncio
import contextlib
import logging
import os
import socket
import threading
from collections.abc import Callable
from typing import Any

from app.web.compat.sockets import transport_of

__all__ = ["Adopter", "HandoffChannel", "hand_over", "request_head"]

log = logging.getLogger("armlab.handoff")

GIVE_TIMEOUT_S = 5.0  # how long the front waits for a worker to confirm an adoption
MAX_HEAD = 64 * 1024  # the largest upgrade request handed over (uvicorn's own limit is lower)


def request_head(scope: dict[str, Any], path: str) -> bytes:
    """The HTTP upgrade request of a websocket ``scope``, for ``path`` instead of its own.

    uvicorn has read the request from the socket; the worker's server must see it
    again. Headers go in their original order and spelling (the ASGI scope keeps both).

    >>> request_head({"headers": [(b"Host", b"a:8000"), (b"Upgrade", b"websocket")],
    ...               "query_string": b"x=1"}, "/s/abc")
    b'GET /s/abc?x=1 HTTP/1.1\\r\\nHost: a:8000\\r\\nUpgrade: websocket\\r\\n\\r\\n'
    """
    qs = scope.get("query_string") or b""
    lines = [b"GET " + path.encode("ascii") + (b"?" + qs if qs else b"") + b" HTTP/1.1"]
    lines += [name + b": " + value for name, value in scope["headers"]]
    return b"\r\n".join(lines) + b"\r\n\r\n"


class HandoffChannel:
    """The front's end of one worker's handoff socket (connected on first use)."""

    def __init__(self, path: str) -> None:
        self.path = path
        self._sock: socket.socket | None = None
        self._lock = asyncio.Lock()

    async def give(self, fd: int, head: bytes) -> bool | None:
        """Send the connection ``fd`` and its request ``head``; the worker's verdict.

        True: the worker owns the connection now. False: it was not sent, or the worker
        could not adopt it (and closed its copy): the front may still serve it.
        None: sent, but no verdict in time: the front must let go of the connection
        (the worker may still adopt it; two owners would corrupt the stream).
        """
        loop = asyncio.get_running_loop()
        async with self._lock:
            try:
                if self._sock is None:
                    s = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
                    s.setblocking(False)
                    try:
                        await loop.sock_connect(s, self.path)
                    except OSError:
                        s.close()
                        raise
                    self._sock = s
                self._sock.sendmsg([head], [(socket.SOL_SOCKET, socket.SCM_RIGHTS,
                                             array.array("i", [fd]))])
            except OSError as exc:
                log.warning("handoff to %s failed, relaying instead: %s", self.path, exc)
                self.close()
                return False
            try:
                reply = await asyncio.wait_for(loop.sock_recv(self._sock, 16), GIVE_TIMEOUT_S)
            except (OSError, TimeoutError) as exc:
                log.warning("no handoff verdict from %s: %r", self.path, exc)
                self.close()  # a late verdict must not answer the next connection
                return None
            if reply == b"1":
                return True
            if reply == b"0":
                return False
            self.close()  # b"": the worker went away
            return None

    def close(self) -> None:
        if self._sock is not None:
            with contextlib.suppress(OSError):
                self._sock.close()
            self._sock = None


async def hand_over(ws: Any, channel: HandoffChannel, path: str) -> bool:
    """Give the browser connection under ``ws`` to the worker at ``channel``, as ``path``.

    Returns False (nothing changed: relay it) when the connection cannot be handed or
    the worker refused it; True when the front is done with it (handed, or dropped
    after an unconfirmed handoff: the page then reconnects).
    """
    transport = transport_of(ws)
    if transport is None:
        return False
    head = request_head(ws.scope, path)
    if len(head) > MAX_HEAD:
        return False
    transport.pause_reading()  # from here on the front's loop must not read the socket
    try:
        verdict = await channel.give(transport.get_extra_info("socket").fileno(), head)
    except BaseException:  # cancelled (server shutdown) or worse: who owns it is unknown
        transport.abort()
        raise
    if verdict is False:
        transport.resume_reading()
        return False
    transport.abort()  # closes the front's descriptor only: the worker holds its own
    await asyncio.sleep(0)  # let uvicorn see the connection go before the route returns
    return True


# ---------------------------------------------------------------- worker side
class Adopter:
    """The worker's end: receives connections from the front and adopts them into viser.

    loop:    viser's event loop (it runs the websocket server).
    factory: the protocol factory of that server
             (`app.web.compat.sockets.viser_protocol_factory`).
    path:    where to listen (a Unix seqpacket socket in the front's private folder).
    """

    def __init__(self, loop: asyncio.AbstractEventLoop,
                 factory: Callable[[], asyncio.Protocol], path: str) -> None:
        self.loop, self.factory, self.path = loop, factory, path
        self.adopted = 0
        self._listen = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self._listen.bind(path)
        os.chmod(path, 0o600)
        self._listen.listen(2)
        threading.Thread(target=self._serve, name="handoff", daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                conn, _ = self._listen.accept()
            except OSError:
                return
            with conn:
                try:
                    self._answer(conn)
                except Exception as exc:  # never a dead handoff thread: the front reconnects
                    log.warning("handoff connection failed: %r", exc)

    def _answer(self, conn: socket.socket) -> None:
        """Adopt every connection the front sends until it hangs up; answer each 1 or 0."""
        while True:
            try:
                head, fds, _flags, _ = socket.recv_fds(conn, MAX_HEAD + 1, 4)
            except OSError:
                return
            if not head and not fds:
                return  # the front closed its end
            ok = False
            for extra in fds[1:]:
                os.close(extra)
            if fds:
                sock = socket.socket(fileno=fds[0])
                try:
                    asyncio.run_coroutine_threadsafe(self._adopt(sock, head),
                                                     self.loop).result()
                    ok = True
                    self.adopted += 1
                except Exception as exc:  # our copy goes; the front's still serves it
                    sock.close()
                    log.warning("could not adopt a handed connection: %r", exc)
            try:
                conn.send(b"1" if ok else b"0")
            except OSError:
                return

    async def _adopt(self, sock: socket.socket, head: bytes) -> None:
        """Make ``sock`` a connection of viser's server, as if it had just been accepted."""
        sock.setblocking(False)
        _, protocol = await self.loop.connect_accepted_socket(self.factory, sock)
        # the request the front read: the browser sends nothing more before the answer
        protocol.data_received(head)

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self._listen.close()
