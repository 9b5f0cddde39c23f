"""`armlab bench web`: its frame classifier against full decoding; one tiny run (no timing)."""

from __future__ import annotations

import asyncio
import re
import time

import pytest

from app.bench.web import _FrameCounter, _is_pose_frame
from app.cli import main as armlab
from app.web.probe import ViserProbe, decode_frame
from app.web.settings import Settings
from app.web.worker import Worker


def _captured(direct: bool) -> list[bytes]:
    """The websocket messages a reference-model tab receives in 1.5 s."""
    w = Worker(Settings(direct_stream=direct))
    w.start()
    try:
        sid = w.op_open("reference-model", live=True)["id"]
        raws: list[bytes] = []

        async def run() -> None:
            probe = await ViserProbe().open(f"ws://127.0.0.1:{w.port}/s/{sid}")
            end = time.monotonic() + 1.5
            while time.monotonic() < end:
                try:
                    raws.append(await asyncio.wait_for(probe.ws.recv(), 0.5))
                except TimeoutError:
                    pass
            await probe.close()

        asyncio.run(run())
    finally:
        w.shutdown()
    return raws


def _server_frame(opcode: int, payload: bytes) -> bytes:
    """An unmasked server websocket frame (RFC 6455 §5.2), the reference encoder."""
    n = len(payload)
    if n < 126:
        head = bytes([0x80 | opcode, n])
    elif n < 1 << 16:
        head = bytes([0x80 | opcode, 126]) + n.to_bytes(2, "big")
    else:
        head = bytes([0x80 | opcode, 127]) + n.to_bytes(8, "big")
    return head + payload


class _Transport:
    def __init__(self) -> None:
        self.written: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.written.append(data)


def test_the_lean_tab_reader_counts_what_decoding_counts_in_any_chunking():
    raws = _captured(direct=True)
    truth = sum(any("batched_wxyzs" in (m.get("updates") or m.get("props") or {})
                    for m in decode_frame(raw)) for raw in raws)
    stream = b"".join(_server_frame(2, raw) for raw in raws)
    stream += _server_frame(9, b"hi")  # a ping the reader must answer
    for chunk in (len(stream), 4096, 7, 1):
        t = _Transport()
        reader = _FrameCounter(t)
        for k in range(0, len(stream), chunk):
            reader.data_received(stream[k:k + chunk])
        assert reader.frames == truth and not reader.buf
        assert t.written == [bytes([0x8A, 0x82]) + b"\0\0\0\0" + b"hi"]  # masked pong


@pytest.mark.parametrize("direct", [True, False])
def test_pose_frames_are_told_apart_from_plot_and_panel_frames_as_decoding_does(direct):
    raws = _captured(direct)
    # a frame "carries poses" if a message in it sets batched orientations (updates, or
    # the props of a node being created)
    truth = [any("batched_wxyzs" in (m.get("updates") or m.get("props") or {})
                 for m in decode_frame(raw)) for raw in raws]
    assert [_is_pose_frame(raw) for raw in raws] == truth
    assert sum(truth) >= 20 and not all(truth)  # poses at 30 Hz, plots and panel between


def test_a_tiny_web_bench_runs_and_reports(capsys):
    assert armlab(["bench", "web", "--steps", "2", "--window", "1", "--trials", "3",
                   "--latency-at", "2"]) == 0
    out = capsys.readouterr().out
    assert "holds in real time:" in out and "slider-to-scene latency at 2 sessions" in out
    assert "memory per idle session" in out and "box speed:" in out
    # every simulated tab's stream was handed to its worker (the front relays none)
    handed = re.search(r"tabs' websockets: (\d+) handed to their worker, 0 relayed", out)
    assert handed and int(handed.group(1)) >= 2, out
    assert "paused %" in out
    assert "per active session (playing, tab + stream): not measured (it takes two --steps)" \
        in out  # one step has no growth to measure (it printed "nan MB")


def test_the_web_bench_ramps_the_lab_it_is_given(capsys):
    assert armlab(["bench", "web", "--steps", "1", "--window", "1", "--latency-at", "0",
                   "--lab", "mrac"]) == 0
    out = capsys.readouterr().out
    assert "lab mrac (robot = articulated-6r, h = 1 ms)" in out
    assert re.search(r"^\s+1\s+\d\.\d{3}", out, re.M), out  # one session measured
    assert armlab(["bench", "web", "--lab", "no-such-lab"]) == 2  # a usage error, no server
    assert "no lab 'no-such-lab'; the labs are" in capsys.readouterr().err
