"""The front's side of the workers: start them, talk to them, notice when one dies.

`WorkerHandle` is one ``python -m app.web.worker`` process: it connects back
to a Unix socket in a private directory, and `WorkerHandle.call` sends one
request and awaits its answer without blocking the event loop (with a
timeout). `WorkerPool` places new sessions on the least loaded worker,
remembers which worker hosts which session id, enforces ``max_sessions``,
queues headless runs per worker (`WorkerPool.run`: ``runs_per_worker`` at once,
``run_queue`` waiting, the rest refused), and runs a watchdog: a worker whose
socket closes (crash) or that stops answering pings is killed and restarted; its
sessions answer 503 (they are lost, the others are not). A worker answers pings
on its reader thread, ahead of any queued work, so a busy worker is never taken
for a hung one. Crashes and restarts are logged (logger ``armlab.pool``).
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import itertools
import json
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from app.lab.spec import excerpt
from app.web.handoff import HandoffChannel
from app.web.rpc import encode, read_frame
from app.web.settings import Settings

__all__ = ["PoolFullError", "RemoteError", "RunsBusyError", "UnknownSessionError",
           "WorkerDownError", "WorkerHandle", "WorkerPool"]

log = logging.getLogger("armlab.pool")

WATCHDOG_S = 2.0  # how often the pool pings and syncs its workers
PING_TIMEOUT_S = 20.0  # a worker that misses two pings of this long in a row is hung
STATS_TIMEOUT_S = 5.0  # the watchdog's session sync waits this long (a miss skips one sync)
LOST_KEEP_S = 3600.0  # how long a lost session id keeps answering 503 (then 404)


class WorkerDownError(RuntimeError):
    """The worker hosting a session crashed, hung or is restarting (HTTP 503)."""


class PoolFullError(RuntimeError):
    """``max_sessions`` sessions are open (HTTP 503)."""


class UnknownSessionError(LookupError):
    """No such session id (HTTP 404)."""


class RunsBusyError(RuntimeError):
    """The worker of a session has ``runs_per_worker`` runs going and ``run_queue``
    waiting (HTTP 429)."""


class RemoteError(Exception):
    """An error the worker reported: kind "param" (422), "session" (404), "internal" (500)."""

    def __init__(self, kind: str, msg: str, name: str | None = None) -> None:
        super().__init__(msg)
        self.kind, self.msg, self.name = kind, msg, name


class WorkerHandle:
    """One worker process and the socket to it."""

    def __init__(self, index: int, settings: Settings, sockdir: Path) -> None:
        self.index = index
        self.settings = settings
        self.sockdir = sockdir
        self.proc: subprocess.Popen | None = None
        self.pid = 0
        self.viser_port = 0
        self.handoff: HandoffChannel | None = None  # where to give its tabs' connections
        self.introduce = False  # relayed tabs are introduced (`app.web.compat.intro`)
        self.alive = False
        self.started = 0.0
        self.missed = 0  # watchdog pings missed in a row
        self._writer: asyncio.StreamWriter | None = None
        self._reader_task: asyncio.Task | None = None
        self._pending: dict[int, asyncio.Future] = {}
        self._ids = itertools.count(1)
        self._on_death: list = []
        self.runs = asyncio.Semaphore(max(1, settings.runs_per_worker))  # headless runs going
        self.runs_waiting = 0  # headless runs queued for one of those places

    async def start(self) -> None:
        loop = asyncio.get_running_loop()
        path = self.sockdir / f"w{self.index}-{time.monotonic_ns()}.sock"
        connected: asyncio.Future = loop.create_future()

        async def on_conn(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            if connected.done():
                writer.close()
                return
            connected.set_result((reader, writer))

        server = await asyncio.start_unix_server(on_conn, path=str(path))
        fields = {f.name: getattr(self.settings, f.name)
                  for f in dataclasses.fields(self.settings)}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app.web.worker", "--socket", str(path),
             "--settings", json.dumps(fields)],
            stdin=subprocess.DEVNULL)
        try:
            reader, writer = await asyncio.wait_for(connected, self.settings.worker_start_s)
            hello = await asyncio.wait_for(read_frame(reader), self.settings.worker_start_s)
        except (TimeoutError, asyncio.IncompleteReadError) as exc:
            self.kill()
            raise WorkerDownError(f"worker {self.index} did not start") from exc
        finally:
            server.close()
            with contextlib.suppress(OSError):
                path.unlink()
        self.pid, self.viser_port = int(hello["pid"]), int(hello["viser_port"])
        if hello.get("handoff"):  # a worker told handoff=False (Settings) offers none
            self.handoff = HandoffChannel(str(hello["handoff"]))
        self.introduce = bool(hello.get("introduce"))
        self._writer = writer
        self.alive = True
        self.started = time.monotonic()
        self._reader_task = asyncio.create_task(self._read(reader))

    async def _read(self, reader: asyncio.StreamReader) -> None:
        try:
            while True:
                msg = await read_frame(reader)
                fut = self._pending.pop(msg.get("id"), None)
                if fut is not None and not fut.done():
                    fut.set_result(msg)
        except (asyncio.IncompleteReadError, ConnectionError, OSError, ValueError):
            pass
        finally:
            self._died(f"worker {self.index} (pid {self.pid}) stopped")

    def _died(self, why: str) -> None:
        if not self.alive:
            return
        self.alive = False
        log.error("worker %d (pid %d) is down: %s", self.index, self.pid, why)
        if self.handoff is not None:
            self.handoff.close()
        for fut in self._pending.values():
            if not fut.done():
                fut.set_exception(WorkerDownError(why))
        self._pending.clear()
        for cb in self._on_death:
            cb(self)

    def on_death(self, cb) -> None:
        self._on_death.append(cb)

    async def call(self, op: str, timeout: float | None = None, **args: Any) -> Any:
        """Send one request and await its answer; raises RemoteError / WorkerDownError."""
        if not self.alive or self._writer is None:
            raise WorkerDownError(f"worker {self.index} is restarting")
        rid = next(self._ids)
        fut = asyncio.get_running_loop().create_future()
        self._pending[rid] = fut
        limit = self.settings.rpc_timeout_s if timeout is None else timeout
        try:
            frame = encode({"id": rid, "op": op, "args": args})
        except (RecursionError, ValueError, TypeError) as exc:  # the front refuses these first
            self._pending.pop(rid, None)
            raise RemoteError("param", f"the request cannot be passed on: {excerpt(exc)}",
                              "body") from None
        try:
            self._writer.write(frame)
            await asyncio.wait_for(self._writer.drain(), limit)
            msg = await asyncio.wait_for(fut, limit)
        except TimeoutError as exc:
            raise WorkerDownError(f"worker {self.index} did not answer {op!r} within {limit:g} s") \
                from exc
        except (ConnectionError, OSError) as exc:
            self._died(f"worker {self.index}: {exc}")
            raise WorkerDownError(f"worker {self.index} stopped") from exc
        finally:
            self._pending.pop(rid, None)
        if "err" in msg:
            raise RemoteError(msg["err"], msg.get("msg", ""), msg.get("name"))
        return msg["ok"]

    def kill(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout=5)

    async def stop(self) -> None:
        self.alive = False
        if self.handoff is not None:
            self.handoff.close()
        if self._writer is not None:
            self._writer.close()
        if self.proc is not None:
            try:
                await asyncio.wait_for(asyncio.to_thread(self.proc.wait), 5.0)
            except TimeoutError:
                self.kill()
        if self._reader_task is not None:
            self._reader_task.cancel()


class WorkerPool:
    """The workers, and which one hosts each session id."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.sockdir = Path(tempfile.mkdtemp(prefix="armlab-"))
        os.chmod(self.sockdir, 0o700)
        self.workers: list[WorkerHandle] = []
        self.where: dict[str, tuple[WorkerHandle, str]] = {}  # sid -> (worker, lab)
        self.lost: dict[str, float] = {}
        self.born: dict[str, float] = {}  # sid -> when the front learnt of it
        self.restarts = 0
        self.streams = {"handed": 0, "relayed": 0}  # tab websockets given to workers / relayed
        self._opening = 0
        self._watchdog: asyncio.Task | None = None
        self._restarting: set[int] = set()
        self._stopping = False

    # ---------------------------------------------------------------- life
    async def start(self) -> None:
        self.workers = [self._handle(i) for i in range(self.settings.n_workers)]
        await asyncio.gather(*(w.start() for w in self.workers))
        self._watchdog = asyncio.create_task(self._watch())

    def _handle(self, index: int) -> WorkerHandle:
        w = WorkerHandle(index, self.settings, self.sockdir)
        w.on_death(self._on_death)
        return w

    async def stop(self) -> None:
        self._stopping = True
        if self._watchdog is not None:
            self._watchdog.cancel()
        await asyncio.gather(*(w.stop() for w in self.workers), return_exceptions=True)
        shutil.rmtree(self.sockdir, ignore_errors=True)

    def _on_death(self, w: WorkerHandle) -> None:
        now = time.monotonic()
        lost = 0
        for sid, (host, _) in list(self.where.items()):
            if host is w:
                self.lost[sid] = now
                del self.where[sid]
                lost += 1
        if lost:
            log.error("worker %d: %d sessions lost with it", w.index, lost)
        if not self._stopping:
            asyncio.get_running_loop().create_task(self._restart(w.index))

    async def _restart(self, index: int) -> None:
        if index in self._restarting:
            return
        self._restarting.add(index)
        try:
            old = self.workers[index]
            old.kill()
            delay = 0.5
            while not self._stopping:
                new = self._handle(index)
                try:
                    await new.start()
                except WorkerDownError:
                    await asyncio.sleep(delay)
                    delay = min(delay * 2, 10.0)
                    continue
                self.workers[index] = new
                self.restarts += 1
                log.warning("worker %d restarted (pid %d; %d restarts so far)", index, new.pid,
                            self.restarts)
                return
        finally:
            self._restarting.discard(index)

    async def _watch(self) -> None:
        """Ping every worker; sync the session map with what each really hosts."""
        while True:
            await asyncio.sleep(WATCHDOG_S)
            for w in list(self.workers):
                if not w.alive:
                    continue
                if w.proc is not None and w.proc.poll() is not None:
                    w._died(f"worker {w.index} exited with {w.proc.returncode}")
                    continue
                asked = time.monotonic()
                try:  # answered on the worker's reader thread: busy is not hung
                    await w.call("ping", timeout=PING_TIMEOUT_S)
                except WorkerDownError:
                    w.missed += 1
                    if w.alive and w.missed >= 2:  # hung, not dead: kill it, restart it
                        w.kill()
                        w._died(f"worker {w.index} missed two pings of {PING_TIMEOUT_S:g} s")
                    continue
                w.missed = 0
                try:  # which sessions it still hosts; a slow answer only skips this sync
                    stats = await w.call("stats", timeout=STATS_TIMEOUT_S)
                except (WorkerDownError, RemoteError):
                    continue
                hosted = set(stats["sessions"])
                for sid, (host, _) in list(self.where.items()):
                    # reaped for idleness (a session opened after we asked is not in the list)
                    if host is w and sid not in hosted and self.born.get(sid, 0.0) < asked:
                        del self.where[sid]
                        self.born.pop(sid, None)
            cutoff = time.monotonic() - LOST_KEEP_S
            for sid, when in list(self.lost.items()):
                if when < cutoff:
                    del self.lost[sid]

    # ------------------------------------------------------------ sessions
    @property
    def count(self) -> int:
        return len(self.where) + self._opening

    def _pick(self) -> WorkerHandle:
        alive = [w for w in self.workers if w.alive]
        if not alive:
            raise WorkerDownError("no simulation worker is running (restarting)")
        load = {id(w): 0 for w in alive}
        for host, _ in self.where.values():
            if id(host) in load:
                load[id(host)] += 1
        return min(alive, key=lambda w: (load[id(w)], w.index))

    async def open(self, lab: str, params: dict[str, Any] | None = None,
                   live: bool = False) -> dict[str, Any]:
        limit = self.settings.session_limit
        if self.count >= limit:
            raise PoolFullError(f"the server is full: all {limit} sessions are in use")
        w = self._pick()
        self._opening += 1
        try:
            info = await w.call("open", lab=lab, params=params, live=live)
        finally:
            self._opening -= 1
        self.where[info["id"]] = (w, lab)
        self.born[info["id"]] = time.monotonic()
        return info

    def route(self, sid: str) -> tuple[WorkerHandle, str]:
        """The worker and lab of a session id."""
        hit = self.where.get(sid)
        if hit is not None and hit[0].alive:
            return hit
        if sid in self.lost or hit is not None:
            raise WorkerDownError(f"session {excerpt(sid)} was lost: its worker process stopped "
                                  "and is being restarted; open a new session")
        raise UnknownSessionError(f"unknown session {excerpt(sid)} (closed, expired or never "
                                  "opened)")

    async def call(self, sid: str, op: str, timeout: float | None = None, **args: Any) -> Any:
        w, _ = self.route(sid)
        try:
            return await w.call(op, timeout=timeout, sid=sid, **args)
        except RemoteError as exc:
            if exc.kind == "session":
                self.where.pop(sid, None)
            raise

    async def run(self, sid: str, seconds: Any, timeout: float) -> Any:
        """A headless run, queued for one of its worker's ``runs_per_worker`` places (at most
        ``run_queue`` wait; `RunsBusyError` past that). ``timeout`` starts when it runs:
        the wait in the queue is not held against it."""
        w, _ = self.route(sid)
        s = self.settings
        if w.runs.locked() and w.runs_waiting >= s.run_queue:
            raise RunsBusyError(
                f"the worker of session {sid[:8]}... is computing {s.runs_per_worker} runs "
                f"with {w.runs_waiting} more waiting: try again when one is done")
        w.runs_waiting += 1
        try:
            await w.runs.acquire()
        finally:
            w.runs_waiting -= 1
        try:
            return await self.call(sid, "run", timeout=timeout, seconds=seconds)
        finally:
            w.runs.release()

    async def close(self, sid: str) -> Any:
        out = await self.call(sid, "close")
        self.where.pop(sid, None)
        return out

    async def stats(self) -> list[dict[str, Any]]:
        out = []
        for w in self.workers:
            try:
                out.append(await w.call("stats"))
            except WorkerDownError as exc:
                out.append({"index": w.index, "down": str(exc)})
        return out
