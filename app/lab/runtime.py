"""Runtime base classes: a `LabSpec` turned into a running lab that `app.session` drives.

A lab module's ``build(params)`` returns a `LabRuntime`. The session validates
every parameter change against the (shaped) spec and then calls ``update(params,
changed)`` with each changed name's route (`app.lab.spec.Route`); the runtime
applies the change route by route, building every new part before it replaces
any, so it either applies all of it or raises before touching anything (the
session's all-or-nothing promise). ``advance`` moves simulated time, ``values``
reads the signals now, the `Recorder` keeps their history (the whole run since
the reset) and the `EventLog` the events ("diverged", "singular", "info").
``shape_of(params)`` says which robot the page is sized for (`Shape`), and
``scene_data()`` gives the geometry of dynamic scene nodes (a TCP trail, a label).

Three kinds:

- `KinematicRuntime` (euler-angles, dh-kinematics): the signals are a pure
  function of the parameters (`compute`); time only advances the history,
  sampled at 50 Hz, so plots show what the sliders did;
- `app.lab.timed.TimedKinematicRuntime` (CLIK, jogging, potential-field descent,
  IBVS): a kinematic state integrated in time, q' = f(q, t), without a plant;
- `app.lab.sim_runtime.SimRuntime` / `ArmSimRuntime` (reference-model, mrac,
  flexible-joint): a plant, a controller and a scenario run by `app.sim.loop.Loop`
  at 1 kHz from the lab's small builders; a divergence pauses this runtime (only
  this one) with an event.

All draw their 3D scene through ``scene_nodes()`` / ``scene_poses()``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from app.lab.recorder import (
    DEFAULT_ARCHIVE,
    DEFAULT_CAPACITY,
    DEFAULT_PERIOD,
    Recorder,
    finite_list,
)
from app.lab.spec import ParamError, Route, SceneNode, Shape

__all__ = ["EventLog", "KinematicRuntime", "LabRuntime", "jsonable"]


def jsonable(value: Any) -> Any:
    """numpy arrays / scalars (also nested in dicts, lists) as plain JSON-able Python values.

    Non-finite floats become None (strict JSON, as browsers parse it, has no NaN).

    >>> jsonable({"q": np.array([1.0, np.nan]), "flag": np.bool_(True), "n": np.int64(3)})
    {'q': [1.0, None], 'flag': True, 'n': 3}
    """
    tp = type(value)  # exact types first: state() runs this at display rate
    if tp is float:
        return value if math.isfinite(value) else None
    if tp is np.ndarray and value.ndim == 1 and value.dtype.kind == "f":
        out = value.tolist()
        # a finite sum means every entry is finite (NaN and inf propagate; an overflow
        # of finite entries only takes the exact path)
        return out if math.isfinite(sum(out)) else finite_list(value)
    if tp is dict:
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return finite_list(value)
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        value = value.item()
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


class EventLog:
    """Numbered events {"seq", "t", "kind", "message"}; the newest ``maxlen`` are kept."""

    KINDS = ("diverged", "singular", "info")

    def __init__(self, maxlen: int = 200) -> None:
        self._events: deque[dict[str, Any]] = deque(maxlen=maxlen)
        self._seq = 0

    def emit(self, t: float, kind: str, message: str) -> dict[str, Any]:
        if kind not in self.KINDS:
            raise ValueError(f"event kind must be one of {self.KINDS}, got {kind!r}")
        self._seq += 1
        event = {"seq": self._seq, "t": float(t), "kind": kind, "message": message}
        self._events.append(event)
        return event

    def since(self, seq: int = 0) -> list[dict[str, Any]]:
        """Events with a sequence number > seq (copies)."""
        return [dict(e) for e in self._events if e["seq"] > seq]


class LabRuntime(ABC):
    """One running lab. Subclasses set the signals and implement the abstract methods.

    params:        the validated parameter values (spec units), every parameter of the
                   full spec (those the current shape hides keep their values).
    record_period: history resolution [s]; capacity: samples the recent ring keeps at
                   full resolution; archive: rows for the rest of the run (`Recorder`).
    """

    def __init__(
        self,
        params: Mapping[str, Any],
        *,
        record_period: float = DEFAULT_PERIOD,
        capacity: int = DEFAULT_CAPACITY,
        archive: int = DEFAULT_ARCHIVE,
    ) -> None:
        self.params = dict(params)
        self.record_period = float(record_period)
        self.capacity = int(capacity)
        self.archive = int(archive)
        self.log = EventLog()
        self.scene_version = 0
        self.pause_reason: str | None = None
        self.recorder = Recorder([], capacity=1, archive=0)
        self.actions: dict[str, Callable[[], None]] = {}
        self._shape: tuple[dict[str, Any] | None, Shape] = (None, Shape())

    # -- subclasses -----------------------------------------------------------
    @property
    @abstractmethod
    def t(self) -> float:
        """Simulated time [s] since the last reset."""

    @abstractmethod
    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        """(name, shape) of every recorded signal, for the current model."""

    @abstractmethod
    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        """Apply validated ``params``; ``changed`` maps each name that differs to its route.

        Must raise (`ParamError`) before changing anything, or succeed entirely.
        Returns the params kept.
        """

    @abstractmethod
    def advance(self, seconds: float) -> None:
        """Move simulated time forward by ``seconds`` (recording as it goes)."""

    @abstractmethod
    def values(self) -> dict[str, Any]:
        """Every signal now, by name, plus "q" and "qd"."""

    @abstractmethod
    def restart(self) -> None:
        """Back to t = 0 with the current parameters (the model keeps its state layout)."""

    @abstractmethod
    def scene_nodes(self) -> list[SceneNode]:
        """The static 3D geometry (bump ``scene_version`` when it changes)."""

    _pose_names: tuple[int, list[str]] = (-1, [])

    @abstractmethod
    def scene_poses(self) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every scene node, by name."""

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        """The page's shape for ``params`` (the robot they choose, the parameters without
        effect in the situation they set); pure: a function of the choice, bool and int
        parameters only, so a change can be checked against the shape it leads to."""
        return Shape()

    def scene_data(self) -> dict[str, np.ndarray | str]:
        """Geometry of the dynamic scene nodes (`SceneNode.dynamic`) by name: the points
        (M, 3) [m] of a polyline / point cloud, the text of a label. Default: none."""
        return {}

    def settle(self, timeout: float = 60.0) -> None:
        """Wait (at most ``timeout`` s) for background work a change started (a planner,
        `app.lab.background`) and take its result in. A headless run
        (`app.session.Session.run`) settles first, so a script sees what its change leads
        to; the real-time tick (`app.session.Session.advance_realtime`) never waits.
        Default: no background work."""
        return None

    # -- common behaviour -----------------------------------------------------------
    def shape(self) -> Shape:
        """`shape_of` the current params (kept until they change)."""
        params, shape = self._shape
        if params is not self.params:
            shape = self.shape_of(self.params)
            self._shape = (self.params, shape)
        return shape

    def scene_pose_array(self) -> np.ndarray:
        """(N, 4, 4) world poses in ``scene_nodes()`` order: the display's per-frame read.

        This stacks `scene_poses` (a node it leaves out gets the identity);
        a runtime that can produce the array directly overrides it.
        """
        if self._pose_names[0] != self.scene_version:
            self._pose_names = (self.scene_version, [n.name for n in self.scene_nodes()])
        names = self._pose_names[1]
        poses = self.scene_poses()
        out = np.tile(np.eye(4), (len(names), 1, 1))
        for i, name in enumerate(names):
            T = poses.get(name)
            if T is not None:
                out[i] = T
        return out

    @property
    def paused(self) -> bool:
        return self.pause_reason is not None

    def new_recorder(self) -> None:
        """A fresh, empty history for the current signal shapes."""
        self.recorder = Recorder(self.signal_shapes(), capacity=self.capacity,
                                 period=self.record_period, archive=self.archive)

    def pause(self, reason: str) -> None:
        """Stop advancing until `reset`, with a "diverged" event."""
        if self.pause_reason is None:
            self.pause_reason = reason
            self.log.emit(self.t, "diverged", reason + " — session paused; reset to continue")

    def run(self, seconds: float) -> None:
        """Advance unless paused."""
        if not self.paused:
            self.advance(seconds)

    def reset(self) -> None:
        """t = 0 with current params; clears history and the paused state."""
        self.restart()
        self.pause_reason = None
        self.recorder.clear()
        self.log.emit(0.0, "info", "reset: t = 0")

    def act(self, name: str) -> None:
        """Run action ``name``: ``self.actions[name]``, else the method ``act_<name>``."""
        action = self.actions.get(name) or getattr(self, f"act_{name}", None)
        if action is None:
            raise ParamError(name, f"unknown action; actions: {list(self.actions)}")
        action()

    def state(self) -> dict[str, Any]:
        """{"t", "paused", "q", "qd", ...signals} as JSON-able values.

        A value given as a read-only array (a root locus, a Bode curve: recomputed only
        when the parameters change) is converted once and its lists reused while
        ``values`` returns the same array object: don't change what state() returns.
        """
        out: dict[str, Any] = {"t": self.t, "paused": self.paused}
        cache = self.__dict__.setdefault("_json_kept", {})
        for name, v in self.values().items():
            if type(v) is np.ndarray and not v.flags.writeable:
                kept = cache.get(name)
                if kept is None or kept[0] is not v:
                    kept = cache[name] = (v, jsonable(v))
                out[name] = kept[1]
            else:
                out[name] = jsonable(v)
        return out

    def history(self, names: Sequence[str] | None = None, *, since: float | None = None,
                max_points: int | None = None) -> dict[str, list]:
        return self.recorder.history(names, since=since, max_points=max_points)

    def history_arrays(self, names: Sequence[str] | None = None, *, since: float | None = None,
                       max_points: int | None = None) -> dict[str, np.ndarray]:
        return self.recorder.arrays(names, since=since, max_points=max_points)

    def close(self) -> None:
        """Drop references to the model (a closed session frees its memory)."""
        self.actions = {}


class KinematicRuntime(LabRuntime):
    """A lab whose signals follow from its parameters alone (no dynamics).

    Subclasses implement `compute` (pure: params -> signal values, raising
    `ParamError` for an impossible combination) and may override `commit` (keep the
    model that goes with the new values). Every change recomputes, whatever its
    route. ``advance`` records the (constant) values every ``record_period`` so the
    history shows slider changes over time.
    """

    #: Signal whose rising edge emits a "singular" event (None: no such signal).
    singular_signal: str | None = "singular"

    def __init__(self, params: Mapping[str, Any], *, record_period: float = 0.02,
                 capacity: int = 1000, archive: int = 2000) -> None:
        super().__init__(params, record_period=record_period, capacity=capacity,
                         archive=archive)
        self._t = 0.0
        self._values = self.compute(self.params)
        self.commit()
        self.new_recorder()
        self._record()

    @property
    def t(self) -> float:
        return self._t

    @abstractmethod
    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """Signal values (including "q" and "qd") for ``params``; must not mutate self."""

    def commit(self) -> None:
        """Called after `compute` succeeded for ``self.params`` (default: nothing to keep)."""
        return None

    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        return [(k, np.shape(v)) for k, v in self._values.items() if k not in ("q", "qd")]

    def _record(self) -> None:
        self.recorder.append(self._t, [v for k, v in self._values.items()
                                       if k not in ("q", "qd")])

    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        new_params = dict(params)
        values = self.compute(new_params)
        was_singular = bool(self._values.get(self.singular_signal, False)) \
            if self.singular_signal else False
        reshaped = [(k, np.shape(v)) for k, v in values.items() if k not in ("q", "qd")] \
            != self.signal_shapes()
        self.params, self._values = new_params, values
        self.commit()
        if reshaped:
            self.new_recorder()
        self._record()
        if self.singular_signal and bool(values.get(self.singular_signal)) and not was_singular:
            self.log.emit(self._t, "singular", self.singular_message())
        return dict(self.params)

    def singular_message(self) -> str:
        return "singular configuration"

    def advance(self, seconds: float) -> None:
        """Record the values at every record instant in (t, t + seconds]; a long jump
        records at most ring + archive samples, spread evenly (the values are constant)."""
        period = self.record_period
        start = math.floor(self._t / period + 1e-9)
        self._t += seconds
        stop = math.floor(self._t / period + 1e-9)
        stride = max(1, -(-(stop - start) // (self.capacity + self.archive)))
        t_save = self._t
        for k in range(stop, start, -stride)[::-1]:
            self._t = k * period
            self._record()
        self._t = t_save

    def values(self) -> dict[str, Any]:
        return dict(self._values)

    def restart(self) -> None:
        self._t = 0.0
        self.recorder.clear()
        self._record()

    def reset(self) -> None:
        self.pause_reason = None
        self.restart()
        self.log.emit(0.0, "info", "reset: t = 0")
