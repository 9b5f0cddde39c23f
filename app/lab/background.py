"""Work a lab does off the 1 kHz loop and off its session's lock: a planner, a raster.

A path planner costs 20 ms for a small roadmap and over a second at the far ends of its
sliders; run under the session's lock it would freeze the session's page (and the
worker's display loop, which waits for that lock at every refresh). `BackgroundJob`
computes it on a thread instead, the newest request winning:

- `submit(fn)` asks for ``fn()`` (a pure function of an immutable snapshot of the
  parameters); a request made while one computes waits, replacing any older waiting
  one, so a slider dragged through twenty values costs at most two computations;
- `poll()`, called by the runtime on its own thread (with the session's lock), hands
  over the newest request's outcome once, and only then does the runtime change its
  state; an answer to a request that was superseded is dropped;
- `wait(timeout)` blocks until the newest request is answered: a headless run
  (`app.lab.runtime.LabRuntime.settle`) sees what a change leads to; the real-time
  tick never waits, the page shows "planning" meanwhile.

All jobs of a process share one thread (`EXECUTOR_THREADS`): at most one computation
competes with the real-time loop for the interpreter, and requests of different
sessions are answered in turn.

>>> job = BackgroundJob()
>>> job.submit(lambda: sum(range(10)))
1
>>> job.wait(5.0), job.busy
(True, False)
>>> out = job.poll(); out.ticket, out.value, out.error, job.poll()
(1, 45, None, None)
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

__all__ = ["EXECUTOR_THREADS", "BackgroundJob", "Outcome"]

EXECUTOR_THREADS = 1
_executor: ThreadPoolExecutor | None = None
_executor_lock = threading.Lock()


def _pool() -> ThreadPoolExecutor:
    global _executor
    with _executor_lock:
        if _executor is None:
            _executor = ThreadPoolExecutor(EXECUTOR_THREADS, thread_name_prefix="lab-background")
        return _executor


@dataclass(frozen=True)
class Outcome:
    """The answer to request ``ticket``: its ``value``, or the ``error`` it raised, and the
    wall time it took [s]."""

    ticket: int
    value: Any
    error: Exception | None
    seconds: float


class BackgroundJob:
    """One computation at a time for one owner, on the shared background thread."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._ticket = 0            # the newest request
        self._answered = 0          # the newest request answered (or dropped by close)
        self._pending: tuple[int, Callable[[], Any]] | None = None
        self._running = False
        self._outcome: Outcome | None = None
        self._closed = False

    def submit(self, fn: Callable[[], Any]) -> int:
        """Ask for ``fn()``; returns the request's ticket (1, 2, ...)."""
        with self._cond:
            if self._closed:
                raise RuntimeError("background job closed")
            self._ticket += 1
            self._pending = (self._ticket, fn)
            self._outcome = None  # an older answer is no longer of interest
            start = not self._running
            self._running = True
        if start:
            _pool().submit(self._work)
        return self._ticket

    def _work(self) -> None:
        while True:
            with self._cond:
                if self._pending is None or self._closed:
                    self._running = False
                    self._cond.notify_all()
                    return
                ticket, fn = self._pending
                self._pending = None
            t0 = time.perf_counter()
            try:
                value, error = fn(), None
            except Exception as exc:  # handed to the owner, who reports it
                value, error = None, exc
            with self._cond:
                if ticket == self._ticket and not self._closed:
                    self._outcome = Outcome(ticket, value, error, time.perf_counter() - t0)
                    self._answered = ticket
                self._cond.notify_all()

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
