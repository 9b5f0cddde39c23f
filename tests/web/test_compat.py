"""The compatibility module's public mode (`app.web.compat`): no private call at all.

With ``ARMLAB_COMPAT=public`` every tab goes through the front's relay, is introduced
to its worker (`app.web.compat.intro`), and its scene, plots and numbers go through
viser's own message queue as the handles' property setters send them. The live
server here runs with every function of `app.web.compat.PRIVATE` replaced, in the
front and in its workers, by one that raises (a ``sitecustomize`` on the server's
path): a page still gets its scene, moving poses and plot data.
"""

from __future__ import annotations

import asyncio
import logging
import textwrap
from pathlib import Path

import numpy as np
import pytest

from app.web import compat
from app.web.probe import ViserProbe
from app.web.settings import Settings

pytestmark = pytest.mark.server

REPO = Path(__file__).resolve().parents[2]
TRAP = "armlab test: a private internal was reached"


@pytest.fixture(scope="module")
def public(live_factory, tmp_path_factory):
    """A live server in public mode with every private reach of armlab made to raise."""
    site = tmp_path_factory.mktemp("site")
    (site / "sitecustomize.py").write_text(textwrap.dedent(f'''
        # Lazy: a compat module gets its traps right after it is imported (importing
        # them here would import MuJoCo in every Python process, glfw's probes too).
        import os
        import sys
        from importlib.abc import MetaPathFinder
        from importlib.machinery import PathFinder

        from app.web.compat import PRIVATE

        TRAPS = {{}}
        for entry in PRIVATE:
            module, name = entry.split(":")
            TRAPS.setdefault(module, []).append(name)


        def trap(name):
            def raising(*args, **kwargs):
                raise RuntimeError({TRAP!r} + ": " + name)
            return raising


        class Trapper(MetaPathFinder):
            def find_spec(self, fullname, path, target=None):
                if fullname not in TRAPS:
                    return None
                spec = PathFinder.find_spec(fullname, path)
                run = spec.loader.exec_module

                def exec_module(module):
                    run(module)
                    for name in TRAPS[fullname]:
                        setattr(module, name, trap(fullname + ":" + name))
                    with open({str(site / "trapped")!r}, "a") as f:
                        f.write(f"{{os.getpid()}} {{fullname}}\\n")

                spec.loader.exec_module = exec_module
                return spec


        sys.meta_path.insert(0, Trapper())
        '''))
    server = live_factory("--workers", "1", "--max-sessions", "4",
                          env={"ARMLAB_COMPAT": "public", "PYTHONPATH": f"{site}:{REPO}",
                               "ARMLAB_WORKER_START_S": "180"})
    server.trapped = site / "trapped"
    return server


def test_settings_take_the_compat_mode_and_refuse_others():
    assert Settings().compat == "auto" and Settings(compat="public").compat == "public"
    with pytest.raises(ValueError, match="compat must be one of auto, public"):
        Settings(compat="fast")


def test_the_public_mode_checks_nothing_and_uses_no_fast_path(caplog, monkeypatch):
    def raising() -> None:
        raise AssertionError("a check ran in public mode")

    monkeypatch.setattr(compat, "_checks", raising)
    with caplog.at_level(logging.INFO, logger="armlab.compat"):
        assert compat.check(Settings(compat="public")) == compat.PUBLIC
        assert compat.check(Settings(compat="public"), front=True).names() == []
    assert [r.levelno for r in caplog.records] == [logging.INFO] * 2
    monkeypatch.undo()
    compat.check(Settings())


def test_a_failed_check_logs_one_warning_and_falls_back_to_the_public_api(caplog,
                                                                         monkeypatch):
    from app.web.compat import viser_queue

    def broken() -> None:
        raise AttributeError("SceneApi has no _queue_scene_message")

    monkeypatch.setattr(viser_queue, "check_fused", broken)
    with caplog.at_level(logging.WARNING, logger="armlab.compat"):
        paths = compat.check(Settings())
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 1 and lines[0].startswith("armlab compat: viser's message classes "
                                                   "and queues not as expected")
    assert "property setters" in lines[0]
    # no fused messages, and so no direct stream (it needs props kept by the setters)
    assert not paths.fused and not paths.direct and paths.path and paths.adopt
    monkeypatch.undo()
    compat.check(Settings())


def test_a_public_mode_page_gets_its_scene_poses_and_plots_with_every_private_piece_raising(
        public):
    r = public.http.get("/labs/reference-model/", follow_redirects=False)
    assert r.status_code == 303, r.text
    path = r.headers["location"]

    async def run() -> tuple[ViserProbe, list[dict]]:
        probe = await ViserProbe().open(public.ws + path.rstrip("/"),
                                        headers=public.owner_headers())
        messages = await probe.drain(4.0)
        await probe.close()
        return probe, messages

    probe, messages = asyncio.run(run())
    kinds = {m["type"] for m in messages}
    assert {"BatchedMeshesMessage", "LabelMessage", "GuiUplotMessage",
            "GuiSliderMessage"} <= kinds
    poses = [m for m in messages if m["type"] == "SceneNodeUpdateMessage"
             and "batched_positions" in m["updates"]]
    assert len(poses) >= 20, f"{len(poses)} pose updates in 4 s"  # 30 Hz, one per group
    by_node: dict[str, list[np.ndarray]] = {}
    for m in poses:  # public: one message per property, so positions alone
        by_node.setdefault(m["name"], []).append(np.asarray(m["updates"]["batched_positions"]))
    assert any(not np.array_equal(seen[0], seen[-1]) for seen in by_node.values()), \
        "the arm never moved"
    plots = [m for m in messages if m["type"] == "GuiUpdateMessage" and "data" in m["updates"]]
    assert plots, "no plot data"
    times = {}  # the time axis of each plot, as last sent (an x-y plot has its own x)
    for m in plots:
        times[m["uuid"]] = np.asarray(m["updates"]["data"][0])
    assert any(t.size > 10 and np.all(np.diff(t) > 0) for t in times.values()), \
        "no plot of simulated time, recorded and growing"
    health = public.health()
    assert health["streams"]["relayed"] >= 1 and health["streams"]["handed"] == 0
    assert TRAP not in public.log.read_text()
    trapped = [line.split() for line in public.trapped.read_text().splitlines()]
    worker = {m for pid, m in trapped if int(pid) == health["workers"][0]["pid"]}
    front = {m for pid, m in trapped if int(pid) == public.proc.pid}
    # every compat module the processes imported was trapped: the worker's all of them
    assert worker == {e.split(":")[0] for e in compat.PRIVATE}, worker
    assert "app.web.compat.sockets" in front
