"""`armlab bench web`: its frame classifier against full decoding; one tiny run (no timing)."""

from __future__ import annotations

import asyncio
import time

import pytest

from app.bench.web import _is_pose_frame
from app.cli import main as armlab
from app.web.probe import ViserProbe, decode_frame
from app.web.settings import Settings
from app.web.worker import Worker


@pytest.mark.parametrize("direct", [True, False])
def test_pose_frames_are_told_apart_from_plot_and_panel_frames_as_decoding_does(direct):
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
    assert "memory per idle session" in out
