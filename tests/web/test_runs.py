"""Long headless runs never cost anyone their session, and a busy worker is not a dead one.

In-process: a worker answers pings and control calls while its run pool is full, and
a long run lets its own session's tab in between its slices. Live: a burst of long
runs on one worker is queued up to its depth and refused past it (429), the
bystander sessions of that worker keep answering, none is lost, the worker is not
restarted; kill -9 of a worker is logged, reported as "degraded" while it is down,
and recovered.
"""

from __future__ import annotations

import asyncio
import os
import signal
import socket
import threading
import time

import httpx
import pytest

from app.web.rpc import recv_frame, send_frame
from app.web.settings import Settings
from app.web.worker import Worker, serve

LAB = "reference-model"
LONG_S = 20.0  # simulated seconds of a "long" run: a second or more of a worker's CPU


@pytest.fixture(scope="module")
def worker():
    w = Worker(Settings(runs_per_worker=1))
    w.start()
    yield w
    w.shutdown()


def test_pings_and_control_calls_are_answered_while_the_run_pool_is_full(worker):
    sids = [worker.op_open(LAB)["id"] for _ in range(3)]
    front, ours = socket.socketpair()
    threading.Thread(target=serve, args=(ours, worker), daemon=True).start()
    try:
        for k, sid in enumerate(sids):  # one computes, two wait: the run pool is full
            send_frame(front, {"id": k, "op": "run", "args": {"sid": sid, "seconds": LONG_S}})
        control = {10: ("ping", {}), 11: ("stats", {}), 12: ("info", {"sid": sids[0]}),
                   13: ("set", {"sid": sids[2], "changes": {"T": 0.3}}),
                   14: ("open", {"lab": "euler-angles"})}
        for rid, (op, args) in control.items():
            send_frame(front, {"id": rid, "op": op, "args": args})
        answers = [recv_frame(front) for _ in range(len(sids) + len(control))]
    finally:
        front.close()
    order = [a["id"] for a in answers]
    assert set(order[:len(control)]) == set(control)  # none waited behind a run
    assert sorted(order[len(control):]) == [0, 1, 2]
    assert all("ok" in a for a in answers), answers
    runs = {a["id"]: a["ok"] for a in answers if a["id"] < 3}
    assert all(r["t"] == pytest.approx(LONG_S, abs=1e-6) for r in runs.values())


def test_a_long_run_lets_its_own_session_s_tab_in_between_its_slices(worker):
    sid = worker.op_open(LAB)["id"]
    h = worker.sessions[sid]
    done = threading.Event()
    result: dict = {}

    def long_run() -> None:
        result.update(worker.op_run(sid, LONG_S))
        done.set()

    threading.Thread(target=long_run, daemon=True).start()
    while h.s.state()["t"] == 0.0 and not done.is_set():
        time.sleep(0.005)
    params = h.gui_set({"T": 0.3})  # what a moved slider does, from viser's thread
    moved_during_the_run = not done.is_set()
    done.wait(120)
    assert moved_during_the_run and params["T"] == 0.3
    assert result["t"] == pytest.approx(LONG_S, abs=1e-6)


@pytest.fixture(scope="module")
def live(live_factory):
    return live_factory("--workers", "2", "--max-sessions", "20", "--runs-per-worker", "1",
                        env={"ARMLAB_RUN_QUEUE": "2"})


def test_a_burst_of_long_runs_is_queued_or_refused_and_costs_no_session(live):
    # placement: the least loaded worker, the lowest index first: evens on worker 0
    sids = [live.http.post("/api/sessions", json={"lab": LAB}).json()["id"] for _ in range(10)]
    on_w0, on_w1 = sids[0::2], sids[1::2]
    bystander = on_w0[4]

    async def burst() -> tuple[list[httpx.Response], list[int]]:
        async with httpx.AsyncClient(base_url=live.url, timeout=300,
                                     auth=live.http.auth) as api:
            runs = [asyncio.create_task(api.post(f"/api/sessions/{sid}/run",
                                                 json={"seconds": LONG_S}))
                    for sid in on_w0[:4]]
            await asyncio.sleep(0.3)  # the runs are in
            answered = []
            async with httpx.AsyncClient(base_url=live.url, timeout=10,
                                         auth=live.http.auth) as quick:
                while not all(r.done() for r in runs):
                    # a bystander on the busy worker, and one on the other: each answers
                    # within its 10 s timeout (an httpx.ReadTimeout fails the test)
                    for sid in (bystander, on_w1[0]):
                        answered.append((await quick.get(f"/api/sessions/{sid}")).status_code)
                    answered.append((await quick.patch(f"/api/sessions/{bystander}/params",
                                                       json={"T": 0.3})).status_code)
                    await asyncio.sleep(0.2)
            return [await r for r in runs], answered

    runs, answered = asyncio.run(burst())
    assert sorted(r.status_code for r in runs) == [200, 200, 200, 429]
    refused = next(r for r in runs if r.status_code == 429)
    assert int(refused.headers["retry-after"]) >= 1 and "runs" in refused.json()["detail"]
    assert all(r.json()["t"] == pytest.approx(LONG_S, abs=1e-6) for r in runs
               if r.status_code == 200)
    assert answered and set(answered) == {200}
    health = live.health()
    assert health["restarts"] == 0 and health["status"] == "ok"
    for sid in sids:  # none lost
        assert live.http.get(f"/api/sessions/{sid}").status_code == 200
    assert live.http.get(f"/api/sessions/{bystander}").json()["params"]["T"] == 0.3


def test_a_killed_worker_is_logged_reported_degraded_and_recovered(live):
    health = live.health()
    victim = health["workers"][1]["pid"]
    os.kill(victim, signal.SIGKILL)
    seen: list[tuple[int, str]] = []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        r = httpx.get(f"{live.url}/api/health", timeout=5)
        seen.append((r.status_code, r.json()["status"]))
        if seen[-1] == (200, "ok") and r.json()["restarts"] >= 1:
            break
        time.sleep(0.05)
    assert (200, "degraded") in seen  # while it was down, with the other serving
    assert seen[-1] == (200, "ok")
    log = live.log.read_text()
    assert f"(pid {victim}) is down" in log
    assert "worker 1 restarted" in log
    assert "sessions lost with it" in log
