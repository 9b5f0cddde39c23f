"""The front gives a tab's websocket connection to its worker (app.web.handoff).

Live: through a real ``armlab serve``, a tab's stream goes on while the front
process is frozen (SIGSTOP) when its connection was handed over, and stops when
it is relayed (``ARMLAB_HANDOFF=0``): the frames no longer pass through the front.
In-process: the worker's side (viser's websocket server found among the live
objects, a connection adopted with the request the front had read) against a real
viser server and a real websocket client, and a refused adoption leaves the
connection to the front.
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import os
import signal
import socket

import httpx
import pytest
import viser

from app.web.compat.sockets import viser_protocol_factory
from app.web.handoff import Adopter, HandoffChannel
from app.web.probe import ViserProbe


def _open_tab(server) -> str:
    r = server.http.get("/labs/reference-model/", follow_redirects=False)
    assert r.status_code == 303, r.text
    return r.headers["location"]


async def _poses_while_front_frozen(server, path: str) -> tuple[int, int]:
    """Pose updates a tab receives in 1.5 s with the front running, then frozen."""
    probe = await ViserProbe().open(server.ws + path.rstrip("/"),
                                    headers=server.owner_headers())
    try:
        await probe.drain(2.0)  # the scene and panel arrive, the stream starts
        before = probe.pose_updates
        await probe.drain(1.5)
        running = probe.pose_updates - before
        os.kill(server.proc.pid, signal.SIGSTOP)
        try:
            # what the front relayed before it stopped may still be in the socket buffers
            await probe.drain(0.3)
            before = probe.pose_updates
            await probe.drain(1.5)
            frozen = probe.pose_updates - before
        finally:
            os.kill(server.proc.pid, signal.SIGCONT)
    finally:
        with contextlib.suppress(Exception):
            await probe.close()
    return running, frozen


@pytest.mark.parametrize("handoff", [True, False], ids=["handed", "relayed"])
def test_a_handed_tab_streams_without_the_front_and_a_relayed_one_does_not(live_factory,
                                                                             handoff):
    server = live_factory("--workers", "1", "--max-sessions", "4",
                          env={"ARMLAB_HANDOFF": "1" if handoff else "0"})
    path = _open_tab(server)
    running, frozen = asyncio.run(_poses_while_front_frozen(server, path))
    assert running >= 20  # 30 Hz for 1.5 s, with room for a slow box
    streams = server.health()["streams"]
    adopted = server.http.get("/api/stats").json()[0]["adopted"]
    if handoff:
        assert streams == {"handed": 1, "relayed": 0}
        assert adopted == 1
        assert frozen >= 20  # the worker writes to the browser's own connection
    else:
        assert streams == {"handed": 0, "relayed": 1}
        assert adopted is None  # no handoff socket at all
        assert frozen == 0  # every frame passes through the (frozen) front
    # the front woke up again and the session is intact
    assert server.http.get(f"/api/sessions/{path.rstrip('/').rsplit('/', 1)[-1]}").json()[
        "lab"] == "reference-model"


@pytest.fixture
def viser_server():
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield server
    with contextlib.redirect_stdout(io.StringIO()):
        server.stop()


async def _accept_upgrade(listener: socket.socket) -> tuple[socket.socket, bytes]:
    """Accept one connection and read its request head, as the front's uvicorn does."""
    loop = asyncio.get_running_loop()
    conn, _ = await loop.sock_accept(listener)
    head = b""
    while b"\r\n\r\n" not in head:
        chunk = await loop.sock_recv(conn, 4096)
        assert chunk, "the client hung up before its request was complete"
        head += chunk
    return conn, head


async def _handed_tab(channel: HandoffChannel, listener: socket.socket) -> ViserProbe:
    """A tab that connects to ``listener`` and is handed, as ``/s/abc``, through ``channel``."""
    port = listener.getsockname()[1]
    accepting = asyncio.create_task(_accept_upgrade(listener))
    opening = asyncio.create_task(
        ViserProbe().open(f"ws://127.0.0.1:{port}/labs/x/s/abc", timeout=10))
    conn, head = await accepting
    with conn:  # the front's copy: closed right after the handoff, as hand_over does
        assert await channel.give(conn.fileno(), head.replace(b"/labs/x/s/abc",
                                                              b"/s/abc")) is True
    return await opening


def test_the_worker_adopts_a_connection_into_viser_with_the_request_the_front_read(
        viser_server, tmp_path):
    factory = viser_protocol_factory(viser_server.get_port())
    assert factory is not None  # viser's websockets server and its factory are found
    adopter = Adopter(viser_server.get_event_loop(), factory, str(tmp_path / "h.sock"))
    paths: list[str] = []

    def on_connect(client) -> None:  # the worker finds a tab's session by this path
        conn = viser_server._websock_server._live_connections.get(client.client_id)
        paths.append(conn.request.path)
        client.scene.add_frame("/adopted")

    viser_server.on_client_connect(on_connect)
    listener = socket.create_server(("127.0.0.1", 0))
    listener.setblocking(False)

    async def run():
        channel = HandoffChannel(adopter.path)
        probe = await _handed_tab(channel, listener)
        messages = await probe.drain(1.5)
        await probe.close()
        channel.close()
        return messages

    try:
        messages = asyncio.run(run())
    finally:
        listener.close()
        adopter.close()
    assert paths == ["/s/abc"]  # viser saw the rewritten request
    assert adopter.adopted == 1
    kinds = {m["type"] for m in messages}
    assert "FrameMessage" in kinds  # added by the connect callback: the tab is viser's
    assert "ThemeConfigurationMessage" in kinds or len(messages) > 3


def test_a_refused_adoption_leaves_the_connection_with_the_front_and_the_next_is_adopted(
        tmp_path, viser_server):
    def broken_factory():
        raise RuntimeError("no protocol today")

    adopter = Adopter(viser_server.get_event_loop(), broken_factory, str(tmp_path / "h.sock"))
    listener = socket.create_server(("127.0.0.1", 0))
    listener.setblocking(False)
    port = listener.getsockname()[1]

    async def run():
        channel = HandoffChannel(adopter.path)
        accepting = asyncio.create_task(_accept_upgrade(listener))
        async with httpx.AsyncClient() as http:
            asking = asyncio.create_task(http.get(f"http://127.0.0.1:{port}/s/abc",
                                                  headers={"Upgrade": "websocket"}))
            conn, head = await accepting
            with conn:
                verdict = await channel.give(conn.fileno(), head)
                # still the front's to answer: the worker closed its copy
                body = b"refused, relayed instead"
                await asyncio.get_running_loop().sock_sendall(
                    conn, b"HTTP/1.1 200 OK\r\ncontent-length: %d\r\nconnection: close\r\n\r\n"
                    % len(body) + body)
            answer = await asking
        # the handoff thread lives on: with a working factory the next tab is adopted
        adopter.factory = viser_protocol_factory(viser_server.get_port())
        probe = await _handed_tab(channel, listener)
        messages = await probe.drain(1.0)
        await probe.close()
        channel.close()
        assert messages  # viser's initial state reached the adopted tab
        return verdict, answer

    try:
        verdict, answer = asyncio.run(run())
    finally:
        listener.close()
        adopter.close()
    assert verdict is False
    assert answer.text == "refused, relayed instead"
    assert adopter.adopted == 1  # the second, not the refused one


def test_a_channel_to_no_worker_refuses_without_raising(tmp_path):
    async def run():
        a, b = socket.socketpair()
        with a, b:
            return await HandoffChannel(str(tmp_path / "nobody.sock")).give(a.fileno(), b"GET")

    assert asyncio.run(run()) is False


def test_a_worker_that_does_not_answer_in_time_gets_the_connection_dropped(tmp_path,
                                                                         monkeypatch):
    import app.web.handoff as handoff

    monkeypatch.setattr(handoff, "GIVE_TIMEOUT_S", 0.3)
    path = str(tmp_path / "mute.sock")
    mute = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    mute.bind(path)
    mute.listen(1)

    async def run():
        channel = HandoffChannel(path)
        a, b = socket.socketpair()
        with a, b:
            verdict = await channel.give(a.fileno(), b"GET / HTTP/1.1\r\n\r\n")
        return verdict, channel._sock

    try:
        verdict, left_open = asyncio.run(run())
    finally:
        mute.close()
    # None: the front must let go (the worker might still adopt it); the channel is
    # closed so a late answer cannot be taken for the next connection's
    assert verdict is None and left_open is None
