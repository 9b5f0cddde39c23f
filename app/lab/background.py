"""Work a lab does off the 1 kHz loop, off its session's lock and off the interpreter: a
planner, a raster.

A path planner costs 20 ms for a small roadmap and seconds at the far ends of its sliders.
Run under the session's lock it would freeze the session's page (and the worker's display
loop, which waits for that lock at every refresh); run on a thread it would still stall
every session of the worker, since one numpy call on a few million numbers keeps the
interpreter for a good part of a second. `BackgroundJob` computes it in a child process
instead (`python -m app.lab.background`, one per process, shared by all its jobs, started
at the first request), the newest request winning:

- `submit(fn, *args)` asks for ``fn(*args)`` (a module-level function of picklable,
  immutable arguments); a request made while one computes waits, replacing any older
  waiting one, so a slider dragged through twenty values costs at most two computations;
- `poll()`, called by the runtime on its own thread (with the session's lock), hands over
  the newest request's outcome once, and only then does the runtime change its state; an
  answer to a request that was superseded is dropped;
- `wait(timeout)` blocks until the newest request is answered: a headless run
  (`app.lab.runtime.LabRuntime.settle`) sees what a change leads to; the real-time tick
  never waits, the page shows "planning" meanwhile.

The child answers one request at a time, in order, each as (value or error, seconds); it
ends when its parent does (its stdin closes). A computation that raises is answered with
its error; if the child dies, its open requests are answered with that error and the next
request starts a new child. (Not `multiprocessing`: its spawned children import the
parent's main script again, which a script without a ``__main__`` guard does not survive;
forking a parent that runs threads is unsafe.)

>>> job = BackgroundJob()
>>> job.submit(sum, range(10))
1
>>> job.wait(60.0), job.busy
(True, False)
>>> out = job.poll(); out.ticket, out.value, out.error, job.poll()
(1, 45, None, None)
"""

from __future__ import annotations

import atexit
import os
import pickle
import queue
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, BinaryIO

__all__ = ["BackgroundError", "BackgroundJob", "Outcome"]

_HEADER = 8  # bytes of a frame's length


def _write(stream: BinaryIO, obj: Any) -> None:
    body = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(len(body).to_bytes(_HEADER, "big") + body)
    stream.flush()


def _read(stream: BinaryIO) -> Any:
    """The next frame's object; EOFError when the other end is gone."""
    header = stream.read(_HEADER)
    if len(header) < _HEADER:
        raise EOFError
    n = int.from_bytes(header, "big")
    body = stream.read(n)
    if len(body) < n:
        raise EOFError
    return pickle.loads(body)


class _Child:
    """The child process, the parent's writer of requests and reader of answers (threads
    of their own: no caller ever blocks on the pipes)."""

    def __init__(self) -> None:
        read_fd, write_fd = os.pipe()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
        self.proc = subprocess.Popen([sys.executable, "-m", "app.lab.background", str(write_fd)],
                                     stdin=subprocess.PIPE, pass_fds=(write_fd,), env=env)
        os.close(write_fd)
        self.answers = os.fdopen(read_fd, "rb")
        self.lock = threading.Lock()
        self.waiting: dict[int, Callable[[Any, BaseException | None, float], None]] = {}
        self.requests: queue.SimpleQueue = queue.SimpleQueue()
        self.next_id = 0
        self.alive = True
        for target in (self._writer, self._reader):
            threading.Thread(target=target, name=f"lab-background{target.__name__}",
                             daemon=True).start()

    def call(self, fn: Callable[..., Any], args: tuple,
             answer: Callable[[Any, BaseException | None, float], None]) -> None:
        with self.lock:
            if not self.alive:
                raise BackgroundError("the background process ended")
            self.next_id += 1
            self.waiting[self.next_id] = answer
            self.requests.put((self.next_id, fn, args))

    def _answer(self, rid: int, value: Any, error: BaseException | None,
                seconds: float) -> None:
        with self.lock:
            answer = self.waiting.pop(rid, None)
        if answer is not None:
            answer(value, error, seconds)

    def _writer(self) -> None:
        while True:
            request = self.requests.get()
            if request is None:
                return
            try:
                _write(self.proc.stdin, request)
            except (pickle.PicklingError, TypeError, AttributeError) as exc:
                self._answer(request[0], None, exc, 0.0)
            except (OSError, ValueError):  # the child is gone: the reader answers the rest
                return

    def _reader(self) -> None:
        while True:
            try:
                rid, value, error, seconds = _read(self.answers)
            except (EOFError, OSError, pickle.UnpicklingError):
                break
            self._answer(rid, value, error, seconds)
        with self.lock:
            self.alive = False
            left, self.waiting = list(self.waiting.values()), {}
        self.requests.put(None)
        for answer in left:
            answer(None, BackgroundError("the background process ended"), 0.0)

    def close(self) -> None:
        self.requests.put(None)
        try:
            self.proc.stdin.close()
            self.proc.wait(timeout=5.0)
        except (OSError, ValueError, subprocess.TimeoutExpired):
            self.proc.kill()


class BackgroundError(RuntimeError):
    """The background process ended before it answered."""


_child: _Child | None = None
_child_lock = threading.Lock()


def _call(fn: Callable[..., Any], args: tuple,
          answer: Callable[[Any, BaseException | None, float], None]) -> None:
    """Send one request to the child (a new child if there is none or it died)."""
    global _child
    for attempt in (0, 1):
        with _child_lock:
            if _child is None or not _child.alive:
                if _child is None:
                    atexit.register(_shutdown)
                _child = _Child()
            child = _child
        try:
            child.call(fn, args, answer)
            return
        except BackgroundError:
            if attempt:
                raise


def _shutdown() -> None:
    with _child_lock:
        if _child is not None:
            _child.close()


@dataclass(frozen=True)
class Outcome:
    """The answer to request ``ticket``: its ``value``, or the ``error`` it raised, and the
    time it computed [s] (in the child)."""

    ticket: int
    value: Any
    error: BaseException | None
    seconds: float


class BackgroundJob:
    """One computation at a time for one owner, in the shared child process."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._ticket = 0            # the newest request
        self._answered = 0          # the newest request answered
        self._pending: tuple[int, Callable[..., Any], tuple] | None = None
        self._running = False
        self._outcome: Outcome | None = None
        self._closed = False

    def submit(self, fn: Callable[..., Any], *args: Any) -> int:
        """Ask for ``fn(*args)``; returns the request's ticket (1, 2, ...)."""
        with self._cond:
            if self._closed:
                raise RuntimeError("background job closed")
            self._ticket += 1
            self._pending = (self._ticket, fn, args)
            self._outcome = None  # an older answer is no longer of interest
            ticket = self._ticket
            if not self._running:
                self._launch()
        return ticket

    def _launch(self) -> None:
        """Send the pending request (caller holds the condition; sending only queues it)."""
        ticket, fn, args = self._pending
        self._pending, self._running = None, True
        try:
            _call(fn, args, lambda value, error, seconds: self._done(ticket, value, error,
                                                                     seconds))
        except BackgroundError as exc:
            self._running = False
            self._answer(ticket, None, exc, 0.0)

    def _answer(self, ticket: int, value: Any, error: BaseException | None,
                seconds: float) -> None:
        if ticket == self._ticket and not self._closed:
            self._outcome = Outcome(ticket, value, error, seconds)
            self._answered = ticket
        self._cond.notify_all()

    def _done(self, ticket: int, value: Any, error: BaseException | None,
              seconds: float) -> None:
        with self._cond:
            self._running = False
            self._answer(ticket, value, error, seconds)
            if self._pending is not None and not self._closed:
                self._launch()

    @property
    def busy(self) -> bool:
        """True while the newest request is not answered."""
        with self._cond:
            return self._answered < self._ticket and not self._closed

    def poll(self) -> Outcome | None:
        """The newest request's outcome, once (None: none new)."""
        with self._cond:
            out, self._outcome = self._outcome, None
            return out

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the newest request is answered; False if ``timeout`` [s] ran out."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self._answered >= self._ticket or self._closed, timeout)

    def close(self) -> None:
        """Drop what is pending; a computation under way finishes and is dropped."""
        with self._cond:
            self._closed = True
            self._pending = None
            self._outcome = None
            self._cond.notify_all()


def _serve(answer_fd: int) -> None:
    """The child: answer requests from stdin on ``answer_fd`` until stdin closes."""
    out = os.fdopen(answer_fd, "wb")
    requests = sys.stdin.buffer
    sys.stdout = sys.stderr  # a stray print must not corrupt the answers
    while True:
        try:
            rid, fn, args = _read(requests)
        except EOFError:
            return
        t0 = time.perf_counter()
        try:
            value, error = fn(*args), None
        except Exception as exc:
            value, error = None, exc
        seconds = time.perf_counter() - t0
        try:
            _write(out, (rid, value, error, seconds))
        except (pickle.PicklingError, TypeError, AttributeError):
            _write(out, (rid, None, RuntimeError(f"unpicklable answer: {error or value!r}"),
                         seconds))


if __name__ == "__main__":
    _serve(int(sys.argv[1]))
