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
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

import labs
from app.lab.runtime import LabRuntime
from app.lab.spec import LabSpec, ParamError, SceneNode, Shape, excerpt

__all__ = ["ParamError", "Session", "SessionError", "check_seconds", "lab_ids", "lab_spec"]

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
        raise SessionError(f"unknown lab {excerpt(lab_id)}; labs: {lab_ids()}")
    return labs.spec(lab_id)


def check_seconds(seconds: Any) -> float:
    """``seconds`` as a float if it is a number in (0, `MAX_RUN_SECONDS`], else `ParamError`."""
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float, np.integer, np.floating)):
        raise ParamError("seconds", f"expected a number in (0, {MAX_RUN_SECONDS:g}] s, "
                                    f"got {excerpt(seconds)}")
    try:
        s = float(seconds)
    except OverflowError:  # an integer beyond the largest float
        raise ParamError("seconds", f"expected a number in (0, {MAX_RUN_SECONDS:g}] s, "
                                    f"got {excerpt(seconds)}") from None
    if not math.isfinite(s) or not 0.0 < s <= MAX_RUN_SECONDS:
        raise ParamError("seconds", f"expected a number in (0, {MAX_RUN_SECONDS:g}] s, got {s}")
    return s


def _probe(full: LabSpec, changes: Any, current: dict[str, Any]) -> dict[str, Any]:
    """``current`` with the choice, bool and int values of ``changes`` (checked against the
    full spec): enough to tell the shape the change leads to (`LabRuntime.shape_of`).
    Unknown names and bad choices are refused here."""
    if not isinstance(changes, Mapping):
        raise ParamError("params", f"expected an object of name: value, got {excerpt(changes)}")
    probe = dict(current)
    for name, value in changes.items():
        p = full.param(str(name))
        if p.kind in ("choice", "bool", "int"):
            probe[p.name] = p.validate(value)
    return probe


class Session:
    """One running lab. Create with `Session.open`; not thread-safe by itself.

    ``spec`` is the lab's spec shaped for the robot in use (`LabSpec.shaped`: no
    joints it lacks, per-joint units, no parameter without effect now); it is the same
    object while the shape stays (compare with ``is`` to see a change). The full spec
    for the largest robot is ``spec.full`` (what ``labs.spec(id)`` and GET /api/labs
    give).
    """

    def __init__(self, spec: LabSpec, runtime: LabRuntime) -> None:
        self.id = secrets.token_urlsafe(16)
        self.lab_id = spec.id
        self._full = spec.full
        self._rt: LabRuntime | None = runtime
        self.preset_name: str | None = None  # the preset loaded last (`preset`)
        self.preset_modified = False  # a parameter changed since

    @classmethod
    def open(cls, lab_id: str, **initial: Any) -> Session:
        """A new session of ``lab_id`` with default parameters, then ``initial`` applied.

        ``Session.open(lab, **p)`` is the same as ``Session.open(lab)`` followed by
        ``.set(**p)``, but fails as a whole (ParamError) if any value is bad.
        """
        spec = lab_spec(lab_id)
        if spec.build is None:
            raise SessionError(f"lab {lab_id!r} has no build function")
        _probe(spec, initial, spec.defaults())  # unknown names, bad choices: before building
        session = cls(spec, spec.build(spec.defaults()))
        if initial:
            try:
                session._apply(session._validate(session._runtime, initial))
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

    def _validate(self, rt: LabRuntime, changes: Any) -> dict[str, Any]:
        """``changes`` checked against the shape they lead to (a change of the robot is
        checked against the NEW robot): the new full params, or `ParamError`."""
        full = self._full
        probe = _probe(full, changes, rt.params)
        shape = self._shape(rt, probe)
        spec = full.shaped(shape)
        for name in changes:
            if spec.has(name):
                continue
            p = full.param(name)
            if p.name in shape.hidden:
                raise ParamError(name, "has no effect in this situation (the page hides it); "
                                       "set it together with the choice that uses it")
            if p.joint is not None and shape.n is not None and p.joint > shape.n:
                raise ParamError(name, f"is a parameter of joint {p.joint}, but "
                                       f"{shape.describe()}")
        return spec.validate(changes, rt.params)

    def _shape(self, rt: LabRuntime, params: dict[str, Any]) -> Shape:
        """The runtime's shape for ``params`` (its robot) with the parameters the spec's
        choices hide (`LabSpec.hidden`)."""
        shape = rt.shape() if params is rt.params else rt.shape_of(params)
        hidden = self._full.hidden(params)
        return replace(shape, hidden=shape.hidden | hidden) if hidden else shape

    def _apply(self, new: dict[str, Any], rt: LabRuntime | None = None) -> dict[str, Any]:
        """Hand the runtime the values that differ, each with its route."""
        rt = rt or self._runtime
        routes = {k: self._full.param(k).route for k, v in new.items()
                  if v != rt.params.get(k)}
        if routes:
            rt.update(new, routes)
        return dict(rt.params)

    # -- parameters -------------------------------------------------------------
    @property
    def spec(self) -> LabSpec:
        """The lab's spec shaped for the robot in use (see the class docstring)."""
        rt = self._runtime
        return self._full.shaped(self._shape(rt, rt.params))

    @property
    def params(self) -> dict[str, Any]:
        """A copy of the current values of the parameters ``spec`` shows (spec units)."""
        values = self._runtime.params
        return {p.name: values[p.name] for p in self.spec.params}

    def set(self, **changes: Any) -> dict[str, Any]:
        """Validate every change, then apply all of them (or none); returns the new params.

        Values are checked against the shaped spec of the situation the change leads to:
        a joint the robot lacks (q6 on planar-2r) or a parameter without effect there is
        refused with a message that says so.

        On a session paused by a divergence the change is applied and the run starts
        again at t = 0 (an info event says so): a student who lowers the gain that blew
        the loop up sees the effect at once, without looking for Reset.
        """
        rt = self._runtime
        new = self._validate(rt, changes)
        was_paused = rt.paused
        self._apply(new)
        if was_paused and self._runtime.paused and changes:
            self._runtime.reset()
            self._runtime.log.emit(0.0, "info", "restarted at t = 0 with the new values "
                                                "after the divergence")
        self.preset_modified = self.preset_name is not None
        return self.params

    def preset(self, name: str) -> dict[str, Any]:
        """Load the lecture situation ``name`` (`app.lab.spec.Preset`) as a whole: every
        parameter at its default except the preset's values, history cleared, t = 0.

        Fails as a whole (`ParamError`) on an unknown name; the session is unchanged then.
        """
        if not isinstance(name, str):
            raise ParamError("preset", f"expected a preset name, got {excerpt(name)}")
        preset = self._full.preset(name)
        old = self._runtime
        rt = self._full.build(self._full.defaults())
        try:
            self._apply(self._validate(rt, preset.values), rt)
        except Exception:
            rt.close()
            raise
        # the tabs follow by event number and scene version: both go on from the old run;
        # what setting the preset up said (a singular pose) follows the preset's own event
        said, rt.log = rt.log.since(0), old.log
        rt.scene_version = old.scene_version + 1 + rt.scene_version
        old.close()
        self._rt = rt
        rt.log.emit(0.0, "info", f"preset {name!r}: t = 0")
        for event in said:
            rt.log.emit(event["t"], event["kind"], event["message"])
        self.preset_name, self.preset_modified = name, False
        return self.params

    # -- time ---------------------------------------------------------------------
    def run(self, seconds: float) -> dict[str, Any]:
        """Advance simulated time by ``seconds`` as fast as possible; returns `state`.

        On a paused (diverged) session nothing happens and the state is returned.
        """
        s = check_seconds(seconds)
        self._runtime.run(s)
        return self.state()

    def advance_realtime(self, seconds: float) -> None:
        """The web's real-time tick: advance ``seconds`` (the wall time since the last tick).

        As `run`, without building the state dict (JSON-able copies of every signal)
        that a tick would throw away: the page reads state at its own, lower rate."""
        self._runtime.run(check_seconds(seconds))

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
        """Recorded signals of the whole run since the last reset: {"t": [...], name: [value
        per sample]}. The newest samples (20 s of a plant lab) at full resolution, the older
        ones thinned by the recorder's archive (`app.lab.recorder`), never dropped."""
        return self._runtime.history(names, since=since, max_points=max_points)

    def history_arrays(self, names: Sequence[str] | None = None, *, since: float | None = None,
                       max_points: int | None = None) -> dict[str, np.ndarray]:
        """`history` as float arrays {"t": (M,), name: (M, *shape)} (NaN kept): for plots."""
        return self._runtime.history_arrays(names, since=since, max_points=max_points)

    def units(self, names: Sequence[str] | None = None) -> dict[str, list[str]]:
        """One unit per element (C order) of each recorded signal for the robot in use:
        {"q": ["rad", "rad", "m"], "dh": ["rad", "m", "m", "rad", ...], ...} (a CSV header)."""
        spec = self.spec
        wanted = spec.signal_names() if names is None else list(names)
        shapes = dict(self._runtime.recorder.shapes)
        out = {}
        for name in wanted:
            if name == "t":
                continue
            signal = spec.signal(name)
            units = signal.element_units()
            size = int(np.prod(shapes.get(name, signal.shape), dtype=int))
            out[name] = units if len(units) == size else [signal.unit] * size
        return out

    def events(self, since: int = 0) -> list[dict[str, Any]]:
        """Events with seq > since: {"seq", "t", "kind", "message"}."""
        if isinstance(since, bool) or not isinstance(since, (int, np.integer)):
            raise ParamError("since", f"expected a whole event number, got {excerpt(since)}")
        return self._runtime.log.since(int(since))

    def act(self, name: str) -> dict[str, Any]:
        """Press a spec action button (e.g. "drop_load"); returns `state`."""
        actions = [a.name for a in self._full.actions]
        if not isinstance(name, str) or name not in actions:
            raise ParamError(name if isinstance(name, str) and len(name) <= 40 else excerpt(name),
                             f"unknown action; actions: {actions}")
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

    def scene_data(self) -> dict[str, np.ndarray | str]:
        """Geometry of the dynamic scene nodes (`SceneNode.dynamic`) by name: points (M, 3)
        [m] of a polyline or point cloud, the text of a label (copies)."""
        return {k: v.copy() if isinstance(v, np.ndarray) else v
                for k, v in self._runtime.scene_data().items()}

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
