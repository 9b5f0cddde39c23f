"""A simulation worker process: its sessions, ONE viser server, a real-time loop.

``python -m app.web.worker --socket PATH --settings JSON`` is started by the
front (`app.web.pool`). It connects back to the front's Unix socket, says
hello with its pid and the loopback port of its viser server, then answers
RPC requests (`app.web.rpc`) until the front goes away.

Threads: the RPC reader answers pings itself (the watchdog's heartbeat never
waits behind work) and hands every other request to one of three pools: control
calls (open, set, info, close, stats, ...), headless runs (``runs_per_worker``
threads; a run computes in slices of `RUN_CHUNK_S`, releasing its session's lock
between them so the session's own tab is not frozen), and history reads; viser
runs its own event loop thread and calls `Worker.on_connect` when a tab's
websocket arrives; the real-time thread
ticks at ``realtime_hz``: every playing session steps by the wall time since
its own last step (at most ``MAX_TICK_S``, the rest repaid later) and, on
passes the ``stream_hz`` clock marks, pushes its pose frame right after (a
change's frame goes at once), each tab's as one direct websocket message
(`app.web.compat.direct`); plots and numbers go at ``plot_hz`` (one direct message
per tab as well), and idle sessions are closed, as are page sessions no tab
attached to within ``pending_s``.

A tab's websocket arrives at ``/s/<session id>``: handed over by the front
(`app.web.handoff.Adopter`, the browser's own connection) or through its relay.
Its session is found by that request path (`app.web.compat.viser_queue.client_path`)
or, where that fast path is off, by the relay's introduction (`app.web.compat.intro`).
Which private fast paths a worker uses is decided once, by `app.web.compat.check`,
when it starts; the hello tells the front whether it adopts handed connections and
whether its tabs must be introduced.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import logging
import math
import os
import socket
import sys
import threading
import time
import traceback
import warnings
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from app.lab.runtime import jsonable
from app.lab.spec import excerpt
from app.web import compat
from app.web.compat.direct import DirectStream, Outbox
from app.web.compat.intro import introduced
from app.web.compat.sockets import viser_protocol_factory
from app.web.compat.viser_queue import (
    client_path,
    thread_safe_message_events,
    tolerant_message_consumer,
)
from app.web.handoff import Adopter
from app.web.host import HostedSession
from app.web.logs import configure_logging
from app.web.rpc import encode, recv_frame, send_frame
from app.web.settings import Settings

__all__ = ["Worker", "main", "session_id_from_path"]

MAX_TICK_S = 0.05  # a pass steps a session at most this (1.5 frames); longer is a debt
STALL_S = 0.1  # a pass interval longer than this counts as a stall (bench diagnostics)
FLUSH_S = 0.004  # a long pass hands its queued frames to viser's loop at least this often
REPAY = 0.25  # stall debt repaid per pass, as a fraction of the pass's own time (`step_to`)
REPAY_BELOW = 0.5  # ... only after a pass that took less than this share of a frame period
RUN_CHUNK_S = 0.5  # simulated seconds a headless run computes per hold of the session lock
RUN_YIELD_S = 2e-4  # [s] a run sleeps between slices: a thread waiting for the lock gets it
RUN_OPS = frozenset({"run"})  # computed on the run pool
READ_OPS = frozenset({"history"})  # on the read pool (a long history pickles for a while)

log = logging.getLogger("armlab.worker")


def session_id_from_path(path: str) -> str:
    """The session id in a relayed websocket path.

    >>> session_id_from_path("/s/AbC_12-x?x=1")
    'AbC_12-x'
    """
    path = path.partition("?")[0].rstrip("/")
    return path.rsplit("/", 1)[-1]


def thread_cpu() -> dict[str, float]:
    """CPU seconds used so far by each thread of this process, by Python thread name."""
    names = {t.native_id: t.name for t in threading.enumerate()}
    out: dict[str, float] = {}
    tick = os.sysconf("SC_CLK_TCK")
    try:
        tids = os.listdir("/proc/self/task")
    except OSError:
        return out
    for tid in tids:
        try:
            with open(f"/proc/self/task/{tid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        name = names.get(int(tid), "other")
        name = "viser-pool" if name.startswith("ThreadPoolExecutor") else name
        out[name] = out.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / tick
    return out


def _rss_bytes() -> int:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def warm_up() -> None:
    """Compile (or load from numba's on-disk cache) the compiled kernels of the physics and
    the pose frames now, not while the first tab waits for its page (seconds the first
    time after an install, far less from the cache): a kernel compiles holding the GIL,
    so a first compile in a running worker would stall every session on it. Between them the
    labs run every kernel: reference-model's sample and frames, mrac's sample and
    quintic set-point, dh-kinematics' ellipsoid (rotations of a scaled node); the pose
    packing with and without labels; the CLIK law of inverse-kinematics has its own
    (`app.control.clik_kernel.warm`)."""
    import labs
    from app.control import clik_kernel
    from app.session import Session
    from app.web import posepack
    from app.web.kernelcache import uncompiled_kernels
    from app.web.scene import SceneLayout

    labs.specs()  # every lab module (and the kernels it uses) imported
    missing = uncompiled_kernels()
    start = time.perf_counter()
    if missing:
        print(f"armlab worker {os.getpid()}: compiling the numba kernels once (first start "
              f"after an install, {len(missing)} kernels: up to about 20 s) ...", flush=True)
    clik_kernel.warm()  # inverse-kinematics' CLIK law, its helpers too
    for lab in ("reference-model", "mrac", "dh-kinematics"):
        s = Session.open(lab)
        try:
            s.run(0.01)
            version, nodes = s.scene_nodes()
            layout = SceneLayout(version, nodes)
            poses = s.scene_pose_array()
            a = layout.pack(poses)  # labels: pack_leaders; a scene without labels: pack
            posepack.pack(poses, layout._inst, layout._inst_cap, layout._label_nodes, 0.0,
                          layout._gather)
            picks = posepack.moved(a.data, a.data, layout.starts, 0.0)
            posepack.merge(a.data, a.data, layout.starts, picks)
        finally:
            s.close()
    if missing:
        print(f"armlab worker {os.getpid()}: numba kernels compiled in "
              f"{time.perf_counter() - start:.1f} s (cached: later starts load them)", flush=True)


class Worker:
    """Sessions by id, the viser server they stream through, and the loop that runs them."""

    def __init__(self, settings: Settings) -> None:
        import viser

        from app import session as session_mod

        self.settings = settings
        self.session_mod = session_mod
        self.sessions: dict[str, HostedSession] = {}
        self._wake = threading.Event()
        self._stop = threading.Event()
        self.paths = compat.check(settings)  # the private fast paths this worker may use
        if self.paths.events:  # before the server makes its first message buffer
            thread_safe_message_events()
        if self.paths.consumer:  # a garbage frame from a tab: one debug line, no traceback
            tolerant_message_consumer()
        self._tabs = ThreadPoolExecutor(max_workers=32)  # builds connecting tabs' pages
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints its own URL banner
            self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.port = self.server.get_port()
        self._viser_loop = self.server.get_event_loop()
        self._posts: list = []
        self.outbox = Outbox()  # direct pose frames, written on the loop per flush
        self._posts_lock = threading.Lock()
        self.server.on_client_connect(self._connected)
        self.server.on_client_disconnect(self.on_disconnect)
        self.frames_sent = 0
        self.stalled_s = 0.0  # wall time of pass intervals beyond STALL_S
        self.tick_busy_s = 0.0
        self.ticks = 0
        self.frame_ticks = 0
        self.cpu = {"advance": 0.0, "frame": 0.0, "refresh": 0.0}  # loop thread CPU [s]
        self._frame_cpu = 0.0  # CPU [s] of pose frames so far (they time themselves)
        self._loop = threading.Thread(target=self._run_loop, name="realtime", daemon=True)
        self.adopter: Adopter | None = None  # tabs' connections handed over by the front

    # ------------------------------------------------------------- tabs
    def session_of(self, client) -> str:
        """The id of the session ``client`` (a tab, in viser's connect callback) asks for:
        from its request path, or (without that fast path) its introduction; "" if none."""
        if self.paths.path:
            return session_id_from_path(client_path(self.server, client))
        return introduced(client, list(self.sessions)) or ""

    async def _connected(self, client) -> None:
        """viser's connect callback, on its loop inside the handling of the tab's first
        camera message: which session it is is read now (an introduction is in that
        message), the page is built on a thread (`on_connect`)."""
        self._tabs.submit(self.on_connect, client, self.session_of(client))

    def on_connect(self, client, sid: str) -> None:
        """A tab of session ``sid`` connected (after its first camera message): attach it."""
        h = self.sessions.get(sid)
        if h is None or h.closed:
            client.add_notification(
                "Session not found",
                "This session has ended (idle too long, or the server restarted). "
                "Reload the page to start a new one.", color="red")
            return
        from app.web.view import LabView

        try:
            with h.lock:
                params = h.s.params
            layout, packed, extent = h.snapshot()
            stream = DirectStream(self.server, client, self.outbox) if self.paths.direct \
                else None
            view = LabView(client, h.spec, sid, h, params, layout, packed, extent, stream)
        except Exception:
            traceback.print_exc()
            return
        h.attach(view)
        h.mark_changed()

    def on_disconnect(self, client) -> None:
        for h in list(self.sessions.values()):
            for v in list(h.views):
                if v.client.client_id == client.client_id:
                    v.closed = True
                    with contextlib.suppress(ValueError):
                        h.views.remove(v)
                    h.touch()

    # ------------------------------------------------------------- loop
    def start(self) -> None:
        self._loop.start()

    def wake(self) -> None:
        self._wake.set()

    def _run_loop(self) -> None:
        """Step every playing session by the wall time since its own last step; stream.

        A pass steps each session once and, when the stream clock (``stream_hz``)
        says a frame is due, pushes that session's pose frame right after its step:
        every frame shows a pose that just moved, and a pass that runs long on a
        loaded machine (a few dozen sessions, the worker sharing its core) still
        gives each tab one fresh frame per pass. Sessions keep real time as long as
        a pass takes less than ``MAX_TICK_S`` (each steps by its own elapsed wall
        time); wall time beyond that (the host paused the process) is a debt repaid a
        little per pass while passes are short (`REPAY`, `HostedSession.step_to`): a
        pause costs the sessions no simulated time, and the passes right after it stay
        one frame long (the stream goes on at once instead of after a long catch-up
        pass). A moved slider is shown first (`_push_dirty`, also between sessions).
        Posts to viser's loop go in batches (`_flush_posts`) every few milliseconds of
        a pass, not per session.
        """
        s = self.settings
        tick = 1.0 / s.realtime_hz
        self._frame_dt, plot_dt = 1.0 / s.stream_hz, 1.0 / s.plot_hz
        self._slack = 0.3 * min(tick, self._frame_dt)  # a tick woken a little early streams
        last = time.perf_counter()
        self._next_frame = next_plot = next_reap = last
        busy = 0.0  # wall time of the last pass [s]
        while not self._stop.is_set():
            now = time.perf_counter()
            wall = now - last
            last = now
            if wall > STALL_S:
                self.stalled_s += wall - STALL_S  # the loop did not run: the host, or overload
            sessions = list(self.sessions.values())
            framing = self._frame_due(now)
            # CPU by part: frames time themselves; the rest of the pass is physics
            c0, f0 = time.thread_time(), self._frame_cpu
            self._push_dirty(sessions)  # a moved slider first: latency before throughput
            flushed = now
            # repay stall debts only with headroom: an overloaded worker would only grow
            # its passes (and lose frames) by running its sessions faster than real time
            repay = REPAY if busy < REPAY_BELOW * self._frame_dt else 0.0
            for h in sessions:
                h.step_to(time.perf_counter(), MAX_TICK_S, repay)
                if self._wake.is_set():  # a change arrived meanwhile: show it now
                    self._push_dirty(sessions)
                if framing:
                    c = time.thread_time()
                    self._frame(h)
                    self._frame_cpu += time.thread_time() - c
                    t = time.perf_counter()
                    if t - flushed > FLUSH_S:
                        self._flush_posts()
                        flushed = t
            self._flush_posts()
            if framing:
                self.frame_ticks += 1
            c4 = time.thread_time()
            frames = self._frame_cpu - f0
            self.cpu["frame"] += frames
            self.cpu["advance"] += (c4 - c0) - frames
            now = time.perf_counter()
            if now >= next_plot - self._slack:
                next_plot = max(next_plot + plot_dt, now - self._slack)
                for h in sessions:
                    try:
                        h.push_refresh()
                    except Exception:
                        traceback.print_exc()
                self._flush_posts()
            self.cpu["refresh"] += time.thread_time() - c4
            if now >= next_reap:
                next_reap = now + min(5.0, max(0.5, s.pending_s / 4.0))
                self._reap()
                self._flush_posts()
            busy = time.perf_counter() - last
            self.tick_busy_s += busy
            self.ticks += 1
            due = min(last + tick, self._next_frame)
            self._wake.wait(max(0.0, due - time.perf_counter()))
            self._wake.clear()

    def _frame_due(self, now: float) -> bool:
        """True if this pass streams (the stream clock is due), and the clock moves on."""
        if now < self._next_frame - self._slack:
            return False
        # on schedule; after a stall of more than a frame, the schedule restarts from now
        # (no burst of catch-up frames, and no frame sooner than one period away)
        self._next_frame += self._frame_dt
        if self._next_frame < now:
            self._next_frame = now + self._frame_dt
        return True

    def post(self, fn) -> None:
        """Queue ``fn`` for viser's event loop thread (sent with the next `_flush_posts`)."""
        with self._posts_lock:
            self._posts.append(fn)

    def _flush_posts(self) -> None:
        """Run the queued stream updates on viser's loop: one wake-up for the whole batch."""
        with self._posts_lock:
            fns, self._posts = self._posts, []
        if not fns:
            return

        def run() -> None:
            for fn in fns:
                try:
                    fn()
                except Exception:
                    traceback.print_exc()
            self.outbox.flush()

        try:
            self._viser_loop.call_soon_threadsafe(run)
        except RuntimeError:  # loop closed: shutting down
            pass

    def _push_dirty(self, sessions: list[HostedSession]) -> None:
        self._wake.clear()
        dirty = [h for h in sessions if h.dirty]
        if dirty:
            c = time.thread_time()
            for h in dirty:
                self._frame(h)
            self._frame_cpu += time.thread_time() - c
        self._flush_posts()

    def _frame(self, h: HostedSession) -> None:
        try:
            self.frames_sent += h.push_frame()
        except Exception:
            traceback.print_exc()

    def _reap(self) -> None:
        limit = self.settings.idle_minutes * 60.0
        now = time.monotonic()
        for sid, h in list(self.sessions.items()):
            if h.pending and not h.views and now - h.born > self.settings.pending_s:
                log.info("session %.8s (%s) released: no tab attached within %g s", sid, h.lab,
                         self.settings.pending_s)
                self._close(sid)
            elif not h.views and now - h.last_used > limit:
                self._close(sid)

    # ------------------------------------------------------------- RPC ops
    def _get(self, sid: str) -> HostedSession:
        h = self.sessions.get(sid)
        if h is None or h.closed:
            raise self.session_mod.SessionError(f"unknown session {excerpt(sid)} (closed or "
                                                "expired)")
        h.touch()
        return h

    def _close(self, sid: str) -> None:
        h = self.sessions.pop(sid, None)
        if h is None:
            return
        views = list(h.views)

        def tell() -> None:
            for v in views:
                with contextlib.suppress(Exception):
                    v.notify("Session closed", "This session was closed. Reload for a new one.",
                             "red")

        self.post(tell)
        self._flush_posts()
        h.close()

    def op_ping(self) -> dict[str, Any]:
        return {"pid": os.getpid(), "sessions": len(self.sessions)}

    def op_open(self, lab: str, params: dict[str, Any] | None = None,
                live: bool = False) -> dict[str, Any]:
        if params is not None and not isinstance(params, dict):
            from app.lab.spec import ParamError
            raise ParamError("params", f"expected an object of name: value, got "
                                       f"{excerpt(params)}")
        session = self.session_mod.Session.open(lab, **(params or {}))
        s = self.settings
        h = HostedSession(session, live=live, wake=self.wake, post=self.post,
                          plot_window_s=s.plot_window_s, plot_points=s.plot_points)
        self.sessions[h.id] = h
        with h.lock:
            return h.info()

    def op_info(self, sid: str) -> dict[str, Any]:
        h = self._get(sid)
        with h.lock:
            return h.info()

    def op_touch(self, sid: str) -> dict[str, Any]:
        h = self._get(sid)
        return {"id": h.id, "lab": h.lab}

    def op_peek(self, sid: str) -> dict[str, Any]:
        """Tabs and pending state, without counting as use (the front's admission asks)."""
        h = self.sessions.get(sid)
        if h is None or h.closed:
            raise self.session_mod.SessionError(f"unknown session {excerpt(sid)}")
        return {"id": h.id, "clients": len(h.views), "pending": h.pending}

    def op_set(self, sid: str, changes: Any) -> dict[str, Any]:
        h = self._get(sid)
        if not isinstance(changes, dict):
            from app.lab.spec import ParamError
            raise ParamError("params", f"expected an object of name: value, got "
                                       f"{excerpt(changes)}")
        with h.lock:
            h.s.set(**changes)
            out = h.info()
        h.mark_changed()
        return out

    def op_run(self, sid: str, seconds: Any) -> dict[str, Any]:
        """Advance ``seconds`` headless, in slices of at most `RUN_CHUNK_S` with the
        session's lock released between them (the same simulated time as one call: the
        loop carries a fraction of a sample over); a diverged session stops the run.
        Python's locks are not fair: without the short sleep between slices the run would
        take the lock straight back, ahead of the tab's slider waiting for it."""
        h = self._get(sid)
        total = self.session_mod.check_seconds(seconds)
        n = max(1, math.ceil(total / RUN_CHUNK_S - 1e-9))
        for _ in range(n):
            with h.lock:
                if h.closed:
                    raise self.session_mod.SessionError(f"session {sid[:8]}... was closed "
                                                        "during its run")
                if h.s.paused:
                    break
                h.s.advance_realtime(total / n)
                h.note_divergence()
            h.touch()
            time.sleep(RUN_YIELD_S)
        with h.lock:
            state = h.s.state()
        h.mark_changed()
        return jsonable(state)

    def op_reset(self, sid: str) -> dict[str, Any]:
        h = self._get(sid)
        with h.lock:
            h.reset()
            out = h.info()
        h.mark_changed()
        return out

    def op_act(self, sid: str, name: str) -> dict[str, Any]:
        h = self._get(sid)
        with h.lock:
            h.s.act(name)
            out = h.info()
        h.mark_changed()
        return out

    def op_history(self, sid: str, names: list[str] | None = None, since: float | None = None,
                   max_points: int | None = None, units: bool = False) -> dict[str, Any]:
        """The history; with ``units`` {"history": ..., "units": one per element} (the CSV)."""
        h = self._get(sid)
        with h.lock:
            hist = jsonable(h.s.history(names, since=since, max_points=max_points))
            return {"history": hist, "units": h.s.units(names)} if units else hist

    def op_close(self, sid: str) -> dict[str, Any]:
        self._get(sid)
        self._close(sid)
        return {"id": sid, "closed": True}

    def op_stats(self) -> dict[str, Any]:
        """Load figures: the front syncs its session map from these, the bench reads them."""
        now = time.monotonic()
        sessions = {}
        for sid, h in list(self.sessions.items()):
            sessions[sid] = {"lab": h.lab, "clients": len(h.views), "playing": h.playing,
                             "pending": h.pending,
                             "idle_s": now - h.last_used, "rtf": h.rtf,
                             "sim_s": h.sim_total, "wall_s": h.wall_total}
        streams = [v.stream for h in list(self.sessions.values()) for v in list(h.views)
                   if v.stream is not None]
        return {"pid": os.getpid(), "rss": _rss_bytes(), "frames_sent": self.frames_sent,
                "direct_frames": sum(s.sent for s in streams),
                "skipped_frames": sum(s.skipped for s in streams),
                "ticks": self.ticks, "frame_ticks": self.frame_ticks,
                "stalled_s": self.stalled_s,
                "tick_busy_s": self.tick_busy_s, "loop_cpu": dict(self.cpu),
                "adopted": self.adopter.adopted if self.adopter is not None else None,
                "compat": self.paths.names(),
                "threads": thread_cpu(), "sessions": sessions}

    def op_play(self, sid: str, playing: bool) -> dict[str, Any]:
        h = self._get(sid)
        h.playing = bool(playing)
        h.pending = False  # told to play or hold: no longer waiting for a tab
        h.mark_changed()
        return {"id": sid, "playing": h.playing}

    def handle(self, req: dict[str, Any]) -> dict[str, Any]:
        """Run one request; errors become {"err": kind, "msg": ...}, never a dead worker."""
        from app.lab.spec import ParamError

        rid = req.get("id")
        fn = getattr(self, f"op_{req.get('op')}", None)
        if fn is None:
            return {"id": rid, "err": "internal", "msg": f"unknown op {req.get('op')!r}"}
        try:
            return {"id": rid, "ok": fn(**req.get("args", {}))}
        except ParamError as exc:
            return {"id": rid, "err": "param", "msg": str(exc), "name": exc.name}
        except self.session_mod.SessionError as exc:
            return {"id": rid, "err": "session", "msg": str(exc)}
        except TypeError as exc:  # wrong argument types reaching the Session
            return {"id": rid, "err": "param", "msg": str(exc), "name": "body"}
        except Exception as exc:
            traceback.print_exc()
            return {"id": rid, "err": "internal", "msg": f"{type(exc).__name__}: {exc}"}

    def shutdown(self) -> None:
        self._stop.set()
        self._wake.set()
        for sid in list(self.sessions):
            with contextlib.suppress(Exception):
                self._close(sid)
        with contextlib.suppress(Exception), contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()
        self._tabs.shutdown(wait=False, cancel_futures=True)


def serve(sock: socket.socket, worker: Worker) -> None:
    """Answer requests until the front closes the socket.

    Pings are answered here, on the reader thread, ahead of anything queued: the
    watchdog's heartbeat says "alive" as long as the process runs Python at all.
    Headless runs (`RUN_OPS`) and history reads (`READ_OPS`) have pools of their own,
    so control calls never wait behind them (the front queues runs beyond
    ``runs_per_worker``, `app.web.pool.WorkerPool.run`)."""
    send_lock = threading.Lock()
    control = ThreadPoolExecutor(max_workers=4, thread_name_prefix="rpc")
    runs = ThreadPoolExecutor(max_workers=max(1, worker.settings.runs_per_worker),
                              thread_name_prefix="rpc-run")
    reads = ThreadPoolExecutor(max_workers=2, thread_name_prefix="rpc-read")

    def answer(req: dict[str, Any]) -> None:
        out = worker.handle(req)
        try:
            frame = encode(out)
        except Exception as exc:  # an answer that cannot be pickled: say so, never hang
            frame = encode({"id": req.get("id"), "err": "internal",
                            "msg": f"the answer could not be sent: {excerpt(exc)}"})
        try:
            with send_lock:
                sock.sendall(frame)
        except OSError:
            pass

    pools = (control, runs, reads)
    try:
        while True:
            req = recv_frame(sock)
            op = req.get("op")
            if op == "ping":  # answered inline: the watchdog's heartbeat
                answer(req)
            else:
                (runs if op in RUN_OPS else reads if op in READ_OPS else control).submit(
                    answer, req)
    except (EOFError, OSError):
        pass
    finally:
        for pool in pools:
            pool.shutdown(wait=False, cancel_futures=True)


def main(argv: list[str] | None = None) -> int:
    # A tab that closes mid-frame: viser warns once per dead connection; nothing is wrong.
    warnings.filterwarnings("ignore", message="Queued a .* on a closed connection")
    # Hand the GIL over more often than every 5 ms: a slider callback waiting for it is
    # latency the student sees, and the real-time loop does not mind.
    sys.setswitchinterval(0.002)
    parser = argparse.ArgumentParser(prog="python -m app.web.worker")
    parser.add_argument("--socket", required=True, help="the front's Unix socket")
    parser.add_argument("--settings", default="{}", help="Settings fields as JSON")
    args = parser.parse_args(argv)
    configure_logging("worker")
    settings = Settings(**json.loads(args.settings))
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(args.socket)
    except OSError as exc:  # the front gave up waiting for us (or is gone): nothing to serve
        print(f"armlab worker: cannot reach the front at {args.socket}: {exc}", file=sys.stderr)
        return 1
    if compat.public_forced(settings):  # before the first plant: MuJoCo's clock stays
        from app.sim import compat as mujoco_compat

        mujoco_compat.use_public()
    warm_up()
    worker = Worker(settings)
    worker.start()
    handoff = None
    factory = viser_protocol_factory(worker.port) if worker.paths.adopt else None
    if factory is not None:  # else the front relays this worker's tabs
        worker.adopter = Adopter(worker._viser_loop, factory, args.socket + ".h")
        handoff = worker.adopter.path
    send_frame(sock, {"hello": True, "pid": os.getpid(), "viser_port": worker.port,
                      "handoff": handoff, "introduce": not worker.paths.path})
    try:
        serve(sock, worker)
    finally:
        worker.shutdown()
        sock.close()
    sys.stdout.flush()
    os._exit(0)  # viser's and the pool's threads must not keep a dead worker alive


if __name__ == "__main__":
    raise SystemExit(main())
