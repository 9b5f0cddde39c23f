"""Pins on the viser 1.1.1 internals of `app.web.compat` (DESIGN.md, web front).

Every private piece the web layer uses is in app/web/compat/, checked at start-up
(`app.web.compat.check`, which falls back to viser's public API where one fails).
These tests pin the same assumptions end to end; if a viser upgrade moves any of
them, they say which one:
- the client page is one self-contained index.html titled "Viser";
- a tab's raw websocket connection (and its request path, which carries the
  session id through the relay) is in ``WebsockServer._live_connections``
  while the connect callbacks run;
- ``SceneApi._queue_scene_message`` and ``GuiUpdateMessage`` carry several
  properties in one message (`app.web.compat.viser_queue`);
- that connection is a websockets asyncio ServerConnection whose sans-I/O
  ``protocol`` frames a message and ``send_data`` writes it (`write_binary`).
- ``infra._infra._append_aligned_buffers`` lays out a message's raw buffers as
  viser's producer does (`gui_message` uses it; the pose frames match it).
"""

from __future__ import annotations

import asyncio
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import viser

from app.session import lab_spec
from app.web import compat
from app.web.compat.viser_queue import client_path
from app.web.panel import param_label
from app.web.probe import ViserProbe
from app.web.settings import Settings
from app.web.worker import Worker


def test_viser_is_the_pinned_version_with_its_single_file_client():
    assert viser.__version__ == "1.1.1"
    build = Path(viser.__file__).parent / "client" / "build"
    assert [p.name for p in build.iterdir()] == ["index.html"]
    assert b"<title>Viser</title>" in (build / "index.html").read_bytes()


@pytest.fixture(scope="module")
def worker():
    w = Worker(Settings())
    w.start()
    yield w
    w.shutdown()


def _connect(worker: Worker, path: str, seconds: float = 2.0) -> ViserProbe:
    async def run() -> ViserProbe:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}{path}")
        await probe.drain(seconds)
        await probe.close()
        return probe

    return asyncio.run(run())


def _raw_frames(worker: Worker, sid: str, seconds: float, each=None) -> list[bytes]:
    """The websocket frames a tab of session ``sid`` receives in ``seconds`` (``each()``
    is called after every receive, while the tab is open)."""
    raws: list[bytes] = []

    async def run() -> None:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                raws.append(await asyncio.wait_for(probe.ws.recv(), 0.5))
            except TimeoutError:
                pass
            if each is not None:
                each()
        await probe.close()

    asyncio.run(run())
    return raws


def test_the_websocket_path_reaches_the_connect_callback_and_picks_the_session(worker):
    a = worker.op_open("euler-angles", live=False)["id"]
    b = worker.op_open("euler-angles", {"A": 50.0}, live=False)["id"]
    seen: list[str] = []
    worker.server.on_client_connect(
        lambda client: seen.append(client_path(worker.server, client)))
    probe = _connect(worker, f"/s/{b}")
    assert f"/s/{b}" in seen
    # the tab got session b's panel (A = 50), not a's
    assert probe.gui[param_label(lab_spec("euler-angles").param("A"))]["value"] == 50.0
    assert worker.sessions[a].views == []


def test_an_unknown_session_path_gets_a_notice_not_a_panel(worker):
    probe = _connect(worker, "/s/nobody", seconds=1.5)
    assert not any(label.startswith("A |") for label in probe.gui)


def test_one_scene_message_moves_a_batched_group_and_one_gui_message_sets_plot_data(worker):
    sid = worker.op_open("dh-kinematics", live=True)["id"]
    got: list[dict] = []

    async def run() -> None:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        await probe.drain(1.5)
        worker.op_set(sid, {"q1": 60.0})
        got.extend(await probe.drain(1.5))
        await probe.close()

    asyncio.run(run())
    updates = [m for m in got if m["type"] == "SceneNodeUpdateMessage"
               and "batched_positions" in m["updates"]]
    assert updates, "no pose update after moving q1"
    assert all({"batched_positions", "batched_wxyzs"} <= set(m["updates"]) for m in updates)
    plots = [m for m in got if m["type"] == "GuiUpdateMessage" and "data" in m["updates"]]
    assert plots and all(len(m["updates"]["data"]) >= 2 for m in plots)
    t = np.asarray(plots[-1]["updates"]["data"][0])
    assert t.size > 0 and np.all(np.diff(t) > 0)


def test_direct_pose_frames_follow_the_nodes_they_move_and_carry_viser_s_owner(worker):
    from app.web.probe import decode_frame

    sid = worker.op_open("reference-model", live=True)["id"]
    frames = [decode_frame(raw) for raw in _raw_frames(worker, sid, 2.5)]
    created: dict[str, str] = {}  # node name -> owner, as viser created it
    direct = labels = 0
    poses = ("SceneNodeUpdateMessage", "SetPositionMessage")
    for frame in frames:
        updates = [m for m in frame if m["type"] in poses]
        for m in frame:
            if m["type"] in ("BatchedMeshesMessage", "BatchedAxesMessage", "LabelMessage",
                             "LineSegmentsMessage", "PointCloudMessage"):
                created[m["name"]] = m["owner"]
        for m in updates:  # never a pose for a node the tab has not been sent
            assert created.get(m["name"]) == m["owner"], m["name"]
        if len(updates) == len(frame) and len(updates) >= 5:
            direct += 1  # every group (and label) of the frame in one websocket message
            arrays = [a for m in updates for a in (m["updates"].values() if "updates" in m
                                                    else [m["position"]])]
            assert all(isinstance(a, np.ndarray) and a.dtype == np.float32 for a in arrays)
            # a label moves through SetPositionMessage (viser ignores a props "position")
            labels += sum(m["type"] == "SetPositionMessage" and "/label_" in m["name"]
                          for m in updates)
            assert not any("position" in m.get("updates", {}) for m in updates)
    assert direct >= 30, f"{direct} direct frames in 2.5 s (30 Hz stream)"
    assert labels > 0, "the frame labels never moved"


def test_without_the_direct_stream_poses_go_through_viser_s_buffer():
    w = Worker(Settings(direct_stream=False))
    w.start()
    try:
        sid = w.op_open("reference-model", live=True)["id"]
        probe = _connect(w, f"/s/{sid}", seconds=1.5)
        assert probe.pose_updates >= 20  # one message per moved group, 30 Hz
    finally:
        w.shutdown()


@pytest.mark.parametrize("binary", [True, False])
def test_the_fast_wire_dict_is_what_viser_itself_would_send(binary):
    from viser import _messages

    from app.web.compat.viser_queue import _fields, wire_dict

    rng = np.random.default_rng(0)
    scene = _messages.SceneNodeUpdateMessage("/lab/v1/solid_sphere", {
        "batched_positions": rng.random((14, 3)).astype(np.float32),
        "batched_wxyzs": rng.random((14, 4)).astype(np.float32)})
    scene.owner = "client-3"
    label = _messages.SetPositionMessage("/lab/v1/label_2", np.ones(3, np.float32))
    label.owner = "client-3"
    turn = _messages.SetOrientationMessage("/lab/v1/gizmo_4", np.ones(4, np.float32))
    plot = _messages.GuiUpdateMessage("uuid-1", {"data": (np.arange(5.0), rng.random(5))})
    for msg in (scene, label, turn, plot):
        fields = _fields(type(msg))
        ours, theirs = ([] if binary else None), ([] if binary else None)
        assert wire_dict(msg, fields, ours) == type(msg).as_serializable_dict(msg, theirs)
        assert ours == theirs  # the same binary buffers, in the same order


def test_the_real_time_loop_advances_a_live_session_with_wall_time(worker):
    sid = worker.op_open("euler-angles", live=True)["id"]
    assert worker.op_info(sid)["pending"] is True  # a page session waits for its tab
    time.sleep(0.2)
    assert worker.op_info(sid)["state"]["t"] == 0.0  # ... and does not play meanwhile
    worker.op_play(sid, True)
    t0, w0 = worker.op_info(sid)["state"]["t"], time.perf_counter()
    time.sleep(1.0)
    t1, w1 = worker.op_info(sid)["state"]["t"], time.perf_counter()
    assert (t1 - t0) == pytest.approx(w1 - w0, rel=0.25)
    held = worker.op_open("euler-angles", live=False)["id"]
    time.sleep(0.3)
    assert worker.op_info(held)["state"]["t"] == 0.0


def test_a_session_whose_controller_raises_stops_alone(worker):
    good = worker.op_open("euler-angles", live=True)["id"]
    bad = worker.op_open("euler-angles", live=True)["id"]
    worker.op_play(good, True)
    worker.op_play(bad, True)
    h = worker.sessions[bad]

    def broken(seconds: float) -> None:
        raise FloatingPointError("controller blew up")

    h.s.advance_realtime = broken
    time.sleep(0.5)
    assert h.playing is False and "controller blew up" in (worker.op_info(bad)["error"] or "")
    t0 = worker.op_info(good)["state"]["t"]
    time.sleep(0.3)
    assert worker.op_info(good)["state"]["t"] > t0
    assert threading.active_count() > 1 and worker._loop.is_alive()


def test_a_diverging_session_tells_its_tab_with_a_notification(worker):
    from app.session import lab_spec

    preset = dict(lab_spec("reference-model").preset("too fast for the sampling (diverges)").values)
    sid = worker.op_open("reference-model", preset, live=True)["id"]
    got: list[dict] = []

    def stopped() -> bool:
        return any(m["type"] == "NotificationShowMessage"
                   and m["props"]["title"].startswith("Simulation stopped") for m in got)

    async def run() -> None:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        end = time.monotonic() + 30.0  # a few simulated seconds in real time, on a busy box
        while not stopped() and time.monotonic() < end:
            got.extend(await probe.drain(1.0))
        await probe.close()

    asyncio.run(run())
    assert worker.op_info(sid)["paused"] is True
    titles = [m["props"]["title"] for m in got if m["type"] == "NotificationShowMessage"]
    assert any(t.startswith("Simulation stopped") for t in titles), (
        titles, worker.op_info(sid)["events"], len(got), worker.sessions[sid].views)


def test_idle_sessions_without_a_tab_are_reaped_and_used_ones_kept():
    w = Worker(Settings(idle_minutes=0.5 / 60.0))  # 0.5 s
    try:
        idle = w.op_open("euler-angles")["id"]
        used = w.op_open("euler-angles")["id"]
        time.sleep(0.7)
        w.op_info(used)  # API use counts as activity
        w._reap()
        assert idle not in w.sessions and used in w.sessions
    finally:
        w.shutdown()


def test_a_session_closed_while_its_tab_streams_pushes_nothing_and_raises_nothing(worker):
    # DELETE /api/sessions/{id} runs on the RPC thread while the real-time loop is in a
    # pass over its sessions: the pass must skip the closed one, not fail on it
    sid = worker.op_open("reference-model", live=False)["id"]
    h = worker.sessions[sid]

    async def run() -> tuple[int, object]:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        await probe.drain(1.0)
        assert h.views, "the tab is attached"
        h.close()
        h.dirty = True  # as if a slider had moved just before
        out = h.push_frame(), h.push_refresh()
        await probe.close()
        return out

    assert asyncio.run(run()) == (0, None)


def test_write_binary_puts_one_message_on_an_open_tab_and_nothing_on_a_closed_one(worker):
    from app.web.compat.direct import write_binary

    sid = worker.op_open("euler-angles", live=False)["id"]
    loop = worker._viser_loop
    payload = bytes(range(256)) * 40  # 10 kB, larger than one small frame header covers

    def on_loop(fn):
        return asyncio.run_coroutine_threadsafe(_call(fn), loop).result(5.0)

    async def run() -> tuple[bool, bool, bytes | None]:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        await probe.drain(1.0)
        h = worker.sessions[sid]
        conn = worker.server._websock_server._live_connections[h.views[0].client.client_id]
        ok = on_loop(lambda: write_binary(conn, payload))
        got = None
        end = time.monotonic() + 3.0
        while got is None and time.monotonic() < end:  # viser's own messages may come first
            msg = await asyncio.wait_for(probe.ws.recv(), 3.0)
            got = msg if msg == payload else None
        await probe.close()
        await asyncio.sleep(0.3)
        closed = on_loop(lambda: write_binary(conn, payload))
        return ok, closed, got

    ok, closed, got = asyncio.run(run())
    assert ok is True and got == payload
    assert closed is False


async def _call(fn):
    return fn()


def test_message_buffers_hand_a_foreign_thread_s_wake_up_to_their_loop(worker):
    # viser sets a tab buffer's message event from whichever thread queues a message;
    # a plain asyncio.Event iterates its waiters there while the loop changes them
    from app.web.compat.viser_queue import LoopEvent

    sid = worker.op_open("euler-angles", live=False)["id"]
    loop = worker._viser_loop
    woken: list[float] = []

    async def run() -> None:
        probe = await ViserProbe().open(f"ws://127.0.0.1:{worker.port}/s/{sid}")
        await probe.drain(1.0)
        h = worker.sessions[sid]
        buf = h.views[0].client._websock_connection.get_message_buffer()
        assert isinstance(buf.message_event, LoopEvent)

        async def waiter() -> None:
            event = LoopEvent(loop)
            done = threading.Event()
            for _ in range(200):  # wait/clear on the loop while a thread sets
                done.clear()
                threading.Thread(target=lambda: (event.set(), done.set())).start()
                await asyncio.wait_for(event.wait(), 2.0)
                event.clear()
                await asyncio.get_running_loop().run_in_executor(None, done.wait)
            woken.append(time.monotonic())

        await asyncio.wrap_future(asyncio.run_coroutine_threadsafe(waiter(), loop))
        await probe.close()

    asyncio.run(run())
    assert len(woken) == 1


@pytest.mark.parametrize("lab", ["reference-model", "dh-kinematics", "flexible-joint"])
def test_a_direct_frame_message_decodes_to_the_frame_s_arrays_in_viser_s_layout(lab):
    # the raw buffers are one gather with padding elements; viser's own assembly
    # (_append_aligned_buffers, zero padding) must give the same offsets and lengths
    from viser.infra._infra import _append_aligned_buffers

    from app.session import Session
    from app.web.compat.direct import frame_message, plan_message
    from app.web.probe import decode_frame
    from app.web.scene import SceneLayout

    s = Session.open(lab)
    try:
        s.run(0.05)
        version, nodes = s.scene_nodes()
        layout = SceneLayout(version, nodes)
        frame = layout.pack(s.scene_pose_array())
    finally:
        s.close()
    for picks in (list(range(len(layout.entries))), [1], [0, len(layout.entries) - 1]):
        plan = plan_message(frame, picks, 7)
        raw = frame_message(frame, plan)
        got = decode_frame(raw)
        assert [m["name"] for m in got] == [layout.entries[k][0] for k in picks]
        kinds = {"update": "SceneNodeUpdateMessage", "position": "SetPositionMessage",
                 "wxyz": "SetOrientationMessage"}
        for m, k in zip(got, picks, strict=True):
            assert m["owner"] == 7 and m["type"] == kinds[layout.kinds[k]]
            want = {p: frame.data[a:b].reshape(shape) for p, a, b, shape in layout.entries[k][1]}
            got_props = m["updates"] if "updates" in m else {p: m[p] for p in want}
            assert set(got_props) == set(want)
            for prop, arr in got_props.items():
                np.testing.assert_array_equal(np.asarray(arr).reshape(want[prop].shape),
                                              want[prop])
        csize = int.from_bytes(raw[8:16], "little")
        buffers = [memoryview(frame.data[a:b]).cast("B") for k in picks
                   for _, a, b, _ in layout.entries[k][1]]
        parts: list = []
        _append_aligned_buffers(parts, buffers, 16 + csize)
        assert len(raw) == 16 + csize + sum(len(p) for p in parts)


def test_a_direct_gui_message_decodes_as_viser_s_own_serialisation_of_the_same_updates():
    import msgspec
    import zstandard
    from viser import _messages
    from viser.infra._infra import _append_aligned_buffers

    from app.web.compat.direct import gui_message
    from app.web.probe import decode_frame

    updates = [("plot-1", {"data": (np.linspace(0.0, 1.0, 7), np.array([1.0, np.nan, 3.0] * 2
                                                                       + [4.0]))}),
               ("html-2", {"content": "<b>t = 1.00 s</b>"}),
               ("plot-3", {"data": (np.arange(3.0), np.arange(3.0) ** 2, -np.arange(3.0))})]
    # what viser's _message_producer writes for the same messages, step by step
    buffers: list = []
    dicts = tuple(_messages.GuiUpdateMessage(uuid, props).as_serializable_dict(buffers)
                  for uuid, props in updates)
    inner = msgspec.msgpack.encode({"messages": dicts, "timestampSec": 0.0,
                                    "binaryBufferLengths": tuple(b.nbytes for b in buffers)})
    compressed = zstandard.ZstdCompressor(level=1).compress(inner)
    parts: list = [len(inner).to_bytes(8, "little"), len(compressed).to_bytes(8, "little"),
                   compressed]
    _append_aligned_buffers(parts, buffers, 16 + len(compressed))
    theirs = decode_frame(b"".join(parts))
    ours = decode_frame(gui_message(updates))
    assert [(m["type"], m["uuid"], sorted(m["updates"])) for m in ours] == \
        [(m["type"], m["uuid"], sorted(m["updates"])) for m in theirs]
    for a, b in zip(ours, theirs, strict=True):
        for key, value in b["updates"].items():
            if key == "data":
                for x, y in zip(a["updates"][key], value, strict=True):
                    assert np.asarray(x).dtype == np.asarray(y).dtype
                    np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
            else:
                assert a["updates"][key] == value


def test_a_tab_s_plots_numbers_and_status_arrive_as_one_direct_message_per_refresh(worker):
    from app.web.probe import decode_frame

    stored = (0xFD2FB528).to_bytes(4, "little") + b"\xa0"  # armlab's stored zstd, not viser's
    sid = worker.op_open("reference-model", live=True)["id"]
    h = worker.sessions[sid]
    uuids: set[str] = set()

    def plot_uuids() -> None:  # while the tab is attached
        if h.views and not uuids:
            uuids.update(p._impl.uuid for p in h.views[0].plots)

    raws = _raw_frames(worker, sid, 2.0, plot_uuids)
    worker.op_close(sid)
    refreshes = [decode_frame(r) for r in raws if r[16:21] == stored]
    refreshes = [f for f in refreshes if f and all(m["type"] == "GuiUpdateMessage" for m in f)]
    assert len(refreshes) >= 4, f"{len(refreshes)} direct refreshes in 2 s (4 Hz plots)"
    last = refreshes[-1]
    data = [m for m in last if "data" in m["updates"]]
    from app.lab.spec import Plot

    # every time plot's data in each refresh (an XY plot of state picks only when it changes)
    time_plots = [p for p in h.spec.plots if isinstance(p, Plot)]
    assert {m["uuid"] for m in data} <= uuids and len(data) >= len(time_plots)
    t = np.asarray(data[0]["updates"]["data"][0])
    assert t.size > 10 and np.all(np.diff(t) > 0)  # simulated time, recorded and growing
    status = [m["updates"]["content"] for m in last if "content" in m["updates"]]
    assert any("running" in c and "t = " in c for c in status)


def test_every_compat_check_passes_on_the_pinned_libraries(caplog):
    # each fast path's start-up check holds for the pinned viser, websockets, uvicorn
    worker_side = compat.check(Settings())
    front_side = compat.check(Settings(), front=True)
    assert worker_side.names() == ["fused", "direct", "path", "events", "consumer", "adopt"]
    assert front_side.names() == ["hand"]
    assert not [r for r in caplog.records if r.name == "armlab.compat"]
    # the Settings flags switch their paths off on top of the checks
    off = compat.check(Settings(direct_stream=False, handoff=False))
    assert not off.direct and not off.adopt and off.fused and off.path
    compat.check(Settings())


def test_the_plain_messages_a_tab_sends_are_viser_s_own():
    # the probe and the relay's introduction build viser's client messages as msgpack
    # dicts; viser's own deserialiser reads them as its message classes
    from viser import _messages

    from app.web.compat.intro import camera_message, introduction, ticket
    from app.web.probe import gui_value_message

    cam = _messages.Message.deserialize(camera_message(width=640, height=480))
    assert isinstance(cam, _messages.ViewerCameraMessage)
    assert (cam.image_width, cam.image_height, cam.look_at) == (640, 480, (0.0, 0.0, 0.5))
    intro = _messages.Message.deserialize(introduction("AbC_12-x"))
    assert isinstance(intro, _messages.ViewerCameraMessage)
    assert intro.image_width == ticket("AbC_12-x")
    gui = _messages.Message.deserialize(gui_value_message("u-1", 0.25))
    assert isinstance(gui, _messages.GuiUpdateMessage)
    assert (gui.uuid, gui.updates) == ("u-1", {"value": 0.25})
