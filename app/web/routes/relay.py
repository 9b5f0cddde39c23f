"""A tab's viser connection, through the one public port: handed over or relayed.

viser's client connects to its page URL without the trailing slash, so a
session page ``/labs/<id>/s/<sid>/`` opens ``/labs/<id>/s/<sid>``. The front
looks up the worker hosting ``sid`` and gives it the connection itself
(`app.web.handoff`: the worker's viser server answers the handshake and
streams to the browser; the front is out of the stream). Where that cannot
be done (TLS, TestClient, ``handoff`` off, ``ARMLAB_COMPAT=public`` or a failed
`app.web.compat` check) it relays: it opens a websocket to that worker's
loopback viser server at ``/s/<sid>`` (the path tells the worker which
session to attach; a worker that cannot read it gets an introduction first,
`app.web.compat.intro`), passes the ``viser-v<version>`` subprotocol through and
copies frames both ways until either side closes; a close code and reason
from viser (e.g. a version mismatch) reach the browser unchanged.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging

import websockets
from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from websockets.asyncio.client import connect

from app.web.compat.intro import introduction
from app.web.deps import client_address
from app.web.handoff import hand_over
from app.web.owners import Credentials
from app.web.pool import UnknownSessionError, WorkerDownError

router = APIRouter()
log = logging.getLogger("armlab.http")

CLOSE_UNKNOWN = 4404  # application close code: no such session
CLOSE_NOT_OWNER = 4403  # the session belongs to another browser
CLOSE_DOWN = 4503  # the session's worker is down


async def _refuse(ws: WebSocket, proto: str | None, code: int, reason: str) -> None:
    """Accept, then close with a reason the page can show (a bare refusal is a mute 403)."""
    await ws.accept(subprotocol=proto)
    await ws.close(code=code, reason=reason)


@router.websocket("/labs/{lab_id}/s/{sid}")
async def relay(ws: WebSocket, lab_id: str, sid: str) -> None:
    pool = ws.app.state.pool
    offered = list(ws.scope.get("subprotocols") or ())
    proto = next((p for p in offered if p.startswith("viser-v")), None)
    try:
        worker, lab = pool.route(sid)
        if lab != lab_id:
            raise UnknownSessionError(sid)
    except UnknownSessionError:
        await _refuse(ws, proto, CLOSE_UNKNOWN, "unknown session: reload the page")
        return
    except WorkerDownError:
        await _refuse(ws, proto, CLOSE_DOWN, "session lost: reload the page")
        return
    gate = ws.app.state.gate
    creds = Credentials.of(ws)
    if not gate.owns(sid, creds):
        log.warning("refused %s websocket of session %.8s: 403 not its owner",
                    client_address(ws), sid)
        await _refuse(ws, proto, CLOSE_NOT_OWNER,
                      "this session belongs to another browser: reload for your own"
                      if creds.browser is not None else "this browser keeps no cookies for "
                      "this site: armlab needs one to know which session is yours")
        return
    gate.attached(sid)
    paths = getattr(ws.app.state, "compat", None)
    if worker.handoff is not None and paths is not None and paths.hand \
            and await hand_over(ws, worker.handoff, f"/s/{sid}"):
        pool.streams["handed"] += 1
        return
    pool.streams["relayed"] += 1
    try:
        upstream = await connect(
            f"ws://127.0.0.1:{worker.viser_port}/s/{sid}",
            subprotocols=[proto] if proto else None, compression=None, max_size=None,
            open_timeout=10, ping_interval=None, close_timeout=2)
    except (OSError, TimeoutError, websockets.InvalidHandshake):
        await _refuse(ws, proto, 1011, "the session's worker is not reachable")
        return
    if worker.introduce:  # the worker cannot read the path: this says which session it is
        await upstream.send(introduction(sid))
    await ws.accept(subprotocol=upstream.subprotocol)

    async def browser_to_worker() -> None:
        while True:
            msg = await ws.receive()
            if msg["type"] == "websocket.disconnect":
                return
            data = msg.get("bytes")
            await upstream.send(data if data is not None else msg.get("text", ""))

    async def worker_to_browser() -> None:
        async for data in upstream:
            if isinstance(data, bytes):
                await ws.send_bytes(data)
            else:
                await ws.send_text(data)

    tasks = [asyncio.create_task(browser_to_worker()), asyncio.create_task(worker_to_browser())]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for t in tasks:
            t.cancel()
        for t in tasks:
            with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect,
                                     websockets.ConnectionClosed, RuntimeError, OSError):
                await t
        code, reason = upstream.close_code, upstream.close_reason
        await upstream.close()
        with contextlib.suppress(RuntimeError, OSError, WebSocketDisconnect):
            await ws.close(code=code if code and code not in (1005, 1006) else 1000,
                           reason=reason or "")
