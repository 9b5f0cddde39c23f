"""A Session as a worker hosts it: its lock, its tabs, its real-time bookkeeping.

`HostedSession` serialises every use of one `app.session.Session` (REST
calls, the tabs' widgets, the real-time loop) behind one lock, fans frames,
plots and events out to the session's `LabView`s (computed in the loop
thread, handed to viser's event loop thread to send), and answers the
panel's requests (`PanelHost`). `jsonable` (app.lab.runtime) makes what a session returns safe for
JSON (NaN and inf become null: the state of a diverged simulation must
still be readable).
"""

from __future__ import annotations

import logging
import threading
import time
import traceback
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from app.lab.runtime import jsonable
from app.web.numbers import numbers_html
from app.web.plots import history_arrays, plot_arrays, plot_signals, time_plots
from app.web.scene import SceneLayout

__all__ = ["HostedSession"]

log = logging.getLogger("armlab.session")

STEP_SECONDS = 0.1  # the panel's "Step" button
MAX_CATCH_UP_S = 0.25  # most simulated time one tick makes up for skipped ticks
MAX_DEBT_S = 0.5  # most wall time lost to stalls that a session still repays (the rest is let go)


_NOTED: set[str] = set()


def _note_once(exc: BaseException) -> None:
    """Print a streaming error once per kind. A tab stays attached: only its websocket
    closing detaches it (viser 1.1.1 sets an asyncio.Event from the pushing thread,
    which now and then raises "deque mutated during iteration" after the message was
    queued; the next frame goes out as usual)."""
    key = f"{type(exc).__name__}: {exc}"
    if key not in _NOTED:
        _NOTED.add(key)
        traceback.print_exception(type(exc), exc, exc.__traceback__, limit=6)


class HostedSession:
    """One session in a worker. ``live`` sessions (opened by a lab page) play in real time
    once their first tab attaches; until then they are ``pending`` (held, and released by
    the worker after ``pending_s``: a page fetched without a tab costs no CPU)."""

    def __init__(self, session, *, live: bool, wake: Callable[[], None],
                 post: Callable[[Callable[[], None]], None] | None = None,
                 plot_window_s: float = 10.0, plot_points: int = 200) -> None:
        self.s = session
        self.id: str = session.id
        self.lab: str = session.lab_id
        self.spec = session.spec
        self.lock = threading.RLock()
        self.pending = live  # a page session whose first tab has not attached yet
        self.playing = False
        self.born = time.monotonic()
        self.diverged_seen = False  # its divergence has been logged (until a reset)
        self.views: list = []
        self.closed = False
        self.error: str | None = None
        self.last_used = time.monotonic()
        self.dirty = True
        self.moved = True  # simulated time advanced since the last pose frame
        self._clock: float | None = None  # wall time of its last real-time step
        self._wake = wake
        # Runs a callable on viser's event loop thread: viser's message buffers set an
        # asyncio.Event from the pushing thread (unsafe), so the stream pushes from there.
        self._post = post if post is not None else (lambda fn: fn())
        self._layout: SceneLayout | None = None
        self._event_seq = -1
        self._plot_names = plot_signals(time_plots(self.spec.plots))
        self._plot_window = plot_window_s
        self._plot_points = plot_points
        # Real-time factor over a sliding window: simulated / wall seconds.
        self.rt_sim = 0.0
        self.rt_wall = 0.0
        self.rtf = 1.0
        self.sim_total = 0.0  # since opening, for the bench
        self.wall_total = 0.0
        self._owed = 0.0  # simulated time due from ticks skipped while the lock was busy
        self._debt = 0.0  # wall time lost to stalls, still to be repaid (`step_to`)

    # ------------------------------------------------------------ bookkeeping
    def touch(self) -> None:
        self.last_used = time.monotonic()

    def attach(self, view) -> None:
        """A tab's view joins; the first one starts a pending page session playing."""
        self.views.append(view)
        if self.pending:
            self.pending = False
            self.playing = True
        self.touch()

    def note_divergence(self) -> None:
        """Log the session's "diverged" event once, when it has just paused (caller holds
        the lock; called after every step, real-time or headless)."""
        if self.diverged_seen or not self.s.paused:
            return
        self.diverged_seen = True
        found = [e for e in self.s.events(0) if e.get("kind") == "diverged"]
        event = found[-1] if found else {"t": float("nan"), "message": "paused"}
        log.warning("session %.8s (%s) diverged at t = %.3f s: %s", self.id, self.lab,
                    float(event.get("t", float("nan"))), event.get("message", ""))

    def mark_changed(self) -> None:
        """Params or state changed outside the loop: push a frame now, not at the next tick."""
        self.dirty = True
        self.touch()
        self._wake()

    def info(self) -> dict[str, Any]:
        """What ``GET /api/sessions/{sid}`` shows (caller holds the lock)."""
        s = self.s
        events = s.events(0)
        return jsonable({
            "id": self.id, "lab": self.lab, "params": s.params, "state": s.state(),
            "paused": bool(s.paused), "playing": self.playing, "clients": len(self.views),
            "page": f"/labs/{self.lab}/s/{self.id}/", "events": events[-20:],
            "error": self.error, "pending": self.pending,
        })

    # ------------------------------------------------------------- real time
    def step_to(self, now: float, max_tick: float, repay: float = 0.0) -> None:
        """Advance by the wall time since this session's last step (at most ``max_tick``
        of it: an overloaded worker slows the session instead of making it jump).

        Each session keeps its own wall clock: in a pass that runs long the sessions
        stepped last get the time since their own last step, none is given time
        twice. Wall time beyond ``max_tick`` (a stall: the host paused the process, or
        the pass ran long) becomes a debt of at most ``MAX_DEBT_S``, repaid at up to
        ``repay`` times the tick's own time (0.25: the arm runs at most 1.25x real time
        for a moment) on the passes the worker says it has the CPU for. So on a host
        that pauses now and then the simulation keeps the wall clock on average, and
        an overloaded worker (``repay`` = 0) slows its sessions instead of piling up
        work. A held session owes nothing."""
        last, self._clock = self._clock, now
        wall = 0.0 if last is None else max(0.0, now - last)
        dt = min(wall, max_tick)
        if not self.playing:
            self._debt = 0.0
        else:
            self._debt = min(self._debt + (wall - dt), MAX_DEBT_S)
        extra = min(self._debt, repay * dt)
        self._debt -= extra
        self.advance(dt + extra, wall)

    def advance(self, dt: float, wall: float) -> None:
        """One real-time tick: ``dt`` simulated seconds for ``wall`` elapsed wall seconds.

        ``dt`` < ``wall`` when the loop is overloaded (the worker caps a tick),
        which shows as a real-time factor below 1. A tick skipped because a
        REST call holds the session is owed and caught up next time (up to
        ``MAX_CATCH_UP_S``); held or stopped sessions do not advance.
        """
        if not self.playing or self.closed:
            self._owed = 0.0
            return
        self._owed = min(self._owed + dt, MAX_CATCH_UP_S)
        self.rt_wall += wall
        self.wall_total += wall
        if not self.lock.acquire(blocking=False):
            return
        try:
            if self.s.paused:
                self._owed = 0.0
                return
            owed, self._owed = self._owed, 0.0
            if owed <= 0.0:  # no wall time since the last step (stepped just before)
                return
            self.s.advance_realtime(owed)
            self.note_divergence()
            self.rt_sim += owed
            self.sim_total += owed
            self.moved = True
        except Exception as exc:  # a broken controller stops this session, nothing else
            self.fail(exc)
        finally:
            self.lock.release()

    def fail(self, exc: BaseException) -> None:
        self.playing = False
        self.error = f"{type(exc).__name__}: {exc}"
        traceback.print_exception(type(exc), exc, exc.__traceback__, limit=8)
        views, error = list(self.views), self.error

        def apply() -> None:
            for v in views:
                v.notify("Simulation stopped", f"internal error: {error}", "red")

        self._post(apply)

    # --------------------------------------------------------------- frames
    def layout(self, check: bool = True) -> SceneLayout:
        """The scene layout of the session's current scene_nodes() (caller holds the lock).

        The node list only changes when parameters change (a rebuild), so the
        30 Hz frames reuse the layout and only a changed session (``dirty``) or
        the plot-rate refresh asks the session again (``check``).
        """
        if self._layout is not None and (not check
                                         or self._layout.version == self.s.scene_version):
            return self._layout
        version, nodes = self.s.scene_nodes()
        if self._layout is None or self._layout.version != version:
            self._layout = SceneLayout(version, nodes)
            self.dirty = True
        return self._layout

    def snapshot(self) -> tuple[SceneLayout, dict[str, Any], tuple[np.ndarray, float]]:
        """(layout, packed poses, camera extent) for a tab that is attaching."""
        with self.lock:
            layout = self.layout()
            poses = self.s.scene_pose_array()
            return layout, layout.pack(poses), layout.extent(poses)

    def push_frame(self) -> int:
        """Pack the current poses once and send what moved to every tab.

        Nothing is computed if simulated time has not advanced and nothing changed
        since the last frame (a held session; on a loaded worker, a frame that
        comes round before the session's next real-time step).
        """
        views = list(self.views)
        if not views:
            self.dirty = False
            return 0
        if not (self.dirty or self.moved):  # nothing happened since the last frame
            return 0
        flush = self.dirty
        self.dirty = self.moved = False
        with self.lock:
            if self.closed:  # closed (REST) while this pass ran: `close` waits for the lock
                return 0
            layout = self.layout(check=flush)
            poses = self.s.scene_pose_array()
            if len(poses) != len(layout.nodes):  # the geometry changed since the last check
                layout = self.layout(check=True)
            packed = layout.pack(poses)
            events = self._new_events()

        def apply() -> None:
            for v in views:
                try:
                    if v.scene.layout is not layout:
                        v.rebuild(layout, packed)
                    else:
                        v.frame(packed, flush=flush)
                    for e in events:
                        v.event(e)
                except Exception as exc:  # a tab closing under our feet
                    _note_once(exc)

        self._post(apply)
        return len(views)

    def _new_events(self) -> list[dict[str, Any]]:
        events = [e for e in self.s.events(max(self._event_seq, 0))
                  if int(e.get("seq", 0)) > self._event_seq]
        if events:
            self._event_seq = max(int(e["seq"]) for e in events)
        return events

    def push_refresh(self) -> None:
        """Plots, live numbers, status and widget values for every tab (plot rate)."""
        views = list(self.views)
        if not views:
            return
        with self.lock:
            if self.closed:
                return
            self.layout(check=True)  # a rebuild marks the session dirty: next frame swaps nodes
            state = self.s.state()
            params = self.s.params
            paused = bool(self.s.paused)
            t = float(state.get("t", 0.0))
            history = (self.s.history_arrays(self._plot_names,
                                             since=max(0.0, t - self._plot_window),
                                             max_points=self._plot_points)
                       if self._plot_names else None)
        if self.rt_wall > 0.5:
            self.rtf = self.rt_sim / self.rt_wall
            self.rt_sim = self.rt_wall = 0.0
        numbers = numbers_html(self.spec.signals, state)
        plot_data = None
        if history is not None:
            arrays = history_arrays(history, self._plot_names)
            plot_data = [tuple(np.ascontiguousarray(a, dtype=np.float64)
                               for a in plot_arrays(p, history, arrays))
                         for p in time_plots(self.spec.plots)]
        status = (t, self.playing, paused, self.rtf)

        def apply() -> None:
            for v in views:
                try:
                    v.refresh(plot_data, numbers, params, status)
                except Exception as exc:
                    _note_once(exc)

        self._post(apply)

    # ------------------------------------------------------------ PanelHost
    def gui_set(self, changes: Mapping[str, Any]) -> Mapping[str, Any]:
        with self.lock:
            try:
                out = self.s.set(**dict(changes))
            except ValueError:
                self._resync()
                raise
        self.mark_changed()
        return out

    def gui_preset(self, name: str) -> Mapping[str, Any]:
        with self.lock:
            try:
                out = self.s.preset(name)
            except ValueError:
                self._resync()
                raise
        self.mark_changed()
        return out

    def gui_action(self, name: str) -> None:
        with self.lock:
            self.s.act(name)
        self.mark_changed()

    def gui_transport(self, command: str) -> None:
        if command == "Play":
            self.playing = True
        elif command == "Pause":
            self.playing = False
        elif command == "Reset":
            self.reset()
        elif command == "Step":
            self.playing = False
            with self.lock:
                self.s.run(STEP_SECONDS)
                self.note_divergence()
        self.mark_changed()

    def reset(self) -> None:
        """Back to t = 0 (the panel's Reset, ``POST .../reset``): no error, and real time
        starts afresh (no stall debt is repaid into the new run). The event numbers go on,
        so the tabs are not shown the events of the run before again."""
        with self.lock:
            self.s.reset()
            self.error = None
            self.diverged_seen = False
            self._debt = self._owed = 0.0

    def _resync(self) -> None:
        params = self.s.params
        for v in list(self.views):
            try:
                v.panel.sync(params, settle_s=0.0)  # a refused value: show the valid one now
            except Exception as exc:
                _note_once(exc)

    def close(self) -> None:
        self.closed = True
        with self.lock:
            try:
                self.s.close()
            except Exception:
                pass
