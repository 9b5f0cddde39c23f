"""Session: THE api of armlab. The web pages, HTTP and the tests all drive labs through it.

One `Session` is one student's private lab: its own parameters, plant,
controller state, history and events (DESIGN.md "The session API").

>>> s = Session.open("euler-angles")
>>> s.set(B=30.0)["B"]
30.0
>>> s.set(B=float("nan"))
Traceback (most recent call last):
...
app.lab.spec.ParamError: B: expected a finite number in [-180, 180] deg, got nan
>>> s.params["B"], round(s.run(1.0)["t"], 6)
(30.0, 1.0)
>>> s.close()
"""

from __future__ import annotations

import math
import secrets
from collections.abc import Sequence
from typing import Any

import numpy as np

import labs
from app.lab.runtime import LabRuntime
from app.lab.spec import LabSpec, ParamError, SceneNode

__all__ = ["ParamError", "Session", "SessionError", "lab_ids", "lab_spec"]

#: Longest single run() / advance_realtime() call [s of simulated time].
MAX_RUN_SECONDS = 600.0


class SessionError(ValueError):
    """Unknown lab or closed session."""


def lab_ids() -> list[str]:
    """The ids of every lab (labs/<module>.py exposing SPEC), in lecture order."""
    return labs.ids()


def lab_spec(lab_id: str) -> LabSpec:
    """The LabSpec of ``lab_id``; `SessionError` naming the known labs otherwise."""
    if not isinstance(lab_id, str) or lab_id not in labs.specs():
        raise SessionError(f"unknown lab {lab_id!r}; labs: {lab_ids()}")
    return labs.spec(lab_id)


def _seconds(seconds: Any) -> float:
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float, np.integer, np.floating)):
        raise ParamError("seconds", f"expected a number in (0, {MAX_RUN_SECONDS:g}] s, "
                                    f"got {seconds!r}")
    s = float(seconds)
    if not math.isfinite(s) or not 0.0 < s <= MAX_RUN_SECONDS:
        raise ParamError("seconds", f"expected a number in (0, {MAX_RUN_SECONDS:g}] s, got {s}")
    return s


class Session:
    """One running lab. Create with `Session.open`; not thread-safe by itself."""

    def __init__(self, spec: LabSpec, runtime: LabRuntime) -> None:
        self.id = secrets.token_urlsafe(16)
        self.lab_id = spec.id
        self.spec = spec
        self._rt: LabRuntime | None = runtime

    @classmethod
    def open(cls, lab_id: str, **initial: Any) -> Session:
        """A new session of ``lab_id`` with default parameters, then ``initial`` applied.

        ``Session.open(lab, **p)`` is the same as ``Session.open(lab)`` followed by
        ``.set(**p)``, but fails as a whole (ParamError) if any value is bad.
        """
        spec = lab_spec(lab_id)
        if spec.build is None:
            raise SessionError(f"lab {lab_id!r} has no build function")
        checked = spec.validate(initial, spec.defaults())  # fail before building anything
        session = cls(spec, spec.build(spec.defaults()))
        if initial:
            try:
                session._apply(checked, set(initial))
            except Exception:
                session.close()
                raise
        return session

    # -- helpers --------------------------------------------------------------
    @property
    def _runtime(self) -> LabRuntime:
        if self._rt is None:
            raise SessionError(f"session {self.id} of {self.lab_id!r} is closed")
        return self._rt

    def _apply(self, new: dict[str, Any], names: set[str]) -> dict[str, Any]:
        rt = self._runtime
        changed = {k for k in names if new[k] != rt.params.get(k)}
        if changed:
            rt.update(new, changed)
        return dict(rt.params)

    # -- parameters -------------------------------------------------------------
    @property
    def params(self) -> dict[str, Any]:
        """A copy of the current parameter values (spec units)."""
        return dict(self._runtime.params)

    def set(self, **changes: Any) -> dict[str, Any]:
        """Validate every change, then apply all of them (or none); returns the new params."""
        rt = self._runtime
        new = self.spec.validate(changes, rt.params)
        return self._apply(new, set(changes))

    # -- time ---------------------------------------------------------------------
    def run(self, seconds: float) -> dict[str, Any]:
        """Advance simulated time by ``seconds`` as fast as possible; returns `state`.

        On a paused (diverged) session nothing happens and the state is returned.
        """
        s = _seconds(seconds)
        self._runtime.run(s)
        return self.state()

    def advance_realtime(self, seconds: float) -> None:
        """The web's real-time tick: advance ``seconds`` (the wall time since the last tick).

        As `run`, without building the state dict (JSON-able copies of every signal)
        that a tick would throw away: the page reads state at its own, lower rate."""
        self._runtime.run(_seconds(seconds))

    def reset(self) -> None:
        """Back to t = 0 with the current params; clears history and the paused state."""
        self._runtime.reset()

    @property
    def paused(self) -> bool:
        """True after a divergence, until `reset`."""
        return self._runtime.paused

    # -- reading ------------------------------------------------------------------
    def state(self) -> dict[str, Any]:
        """{"t", "paused", "q", "qd", ...lab signals}, JSON-able."""
        return self._runtime.state()

    def history(self, names: Sequence[str] | None = None, *, since: float | None = None,
                max_points: int | None = None) -> dict[str, list]:
        """Recorded signals since the last reset: {"t": [...], name: [value per sample]}."""
        return self._runtime.history(names, since=since, max_points=max_points)

    def history_arrays(self, names: Sequence[str] | None = None, *, since: float | None = None,
                       max_points: int | None = None) -> dict[str, np.ndarray]:
        """`history` as float arrays {"t": (M,), name: (M, *shape)} (NaN kept): for plots."""
        return self._runtime.history_arrays(names, since=since, max_points=max_points)

    def events(self, since: int = 0) -> list[dict[str, Any]]:
        """Events with seq > since: {"seq", "t", "kind", "message"}."""
        if isinstance(since, bool) or not isinstance(since, (int, np.integer)):
            raise ParamError("since", f"expected a whole event number, got {since!r}")
        return self._runtime.log.since(int(since))

    def act(self, name: str) -> dict[str, Any]:
        """Press a spec action button (e.g. "drop_load"); returns `state`."""
        if not isinstance(name, str) or name not in {a.name for a in self.spec.actions}:
            raise ParamError(str(name), "unknown action; actions: "
                                        f"{[a.name for a in self.spec.actions]}")
        self._runtime.act(name)
        return self.state()

    # -- scene ------------------------------------------------------------------
    def scene_nodes(self) -> tuple[int, list[SceneNode]]:
        """(version, static nodes); the version bumps whenever the geometry changes."""
        rt = self._runtime
        return rt.scene_version, rt.scene_nodes()

    @property
    def scene_version(self) -> int:
        """The version `scene_nodes` would return, without building the nodes."""
        return self._runtime.scene_version

    def scene_poses(self) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every scene node by name (z up, m)."""
        return self._runtime.scene_poses()

    def scene_pose_array(self) -> np.ndarray:
        """(N, 4, 4) world poses in the order of `scene_nodes` (the display's fast read)."""
        return self._runtime.scene_pose_array()

    def close(self) -> None:
        """Free the model; any later call raises `SessionError`."""
        if self._rt is not None:
            self._rt.close()
            self._rt = None

    @property
    def closed(self) -> bool:
        return self._rt is None

    def __repr__(self) -> str:
        state = "closed" if self._rt is None else f"t={self._rt.t:.3f}"
        return f"<Session {self.lab_id} {state}>"
