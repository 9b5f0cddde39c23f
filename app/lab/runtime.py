"""Runtime base classes: a `LabSpec` turned into a running lab that `app.session` drives.

A lab module's ``build(params)`` returns a `LabRuntime`. The session validates
every parameter change against the spec and then calls ``update(params,
changed)``, which either applies all of it or raises before touching
anything (the session's all-or-nothing promise); ``advance`` moves simulated
time, ``values`` reads the signals now, the `Recorder` keeps their history
and the `EventLog` the events ("diverged", "singular", "info").

Two kinds:

- `KinematicRuntime` (euler-angles, dh-kinematics): the signals are a pure
  function of the parameters (`compute`); time only advances the history,
  sampled at 50 Hz, so plots show what the sliders did.
- `SimRuntime` (reference-model, mrac, flexible-joint): a plant, a
  controller and a scenario run by `app.sim.loop.Loop` at 1 kHz; a divergence
  pauses this runtime (only this one) with an event until `reset`.

Both draw their 3D scene through ``scene_nodes()`` / ``scene_poses()``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from app.arm.dh import world_frames
from app.arm.robot import Robot
from app.control.base import Controller, Measurement, Setpoint
from app.lab.recorder import DEFAULT_CAPACITY, DEFAULT_PERIOD, Recorder, finite_list
from app.lab.scene import ArmScene
from app.lab.spec import ParamError, SceneNode
from app.sim.loop import Loop, PlantLike
from app.sim.scenario import Scenario

__all__ = ["ArmSimRuntime", "EventLog", "KinematicRuntime", "LabRuntime", "SimRuntime",
           "jsonable"]

GHOST_COLOR = (240, 120, 20)  # orange against the blue arm and the white page
PAYLOAD_COLOR = (200, 60, 60)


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

    params:        the validated parameter values (spec units).
    record_period: history resolution [s]; capacity: samples kept.
    """

    def __init__(
        self,
        params: Mapping[str, Any],
        *,
        record_period: float = DEFAULT_PERIOD,
        capacity: int = DEFAULT_CAPACITY,
    ) -> None:
        self.params = dict(params)
        self.record_period = float(record_period)
        self.capacity = int(capacity)
        self.log = EventLog()
        self.scene_version = 0
        self.pause_reason: str | None = None
        self.recorder = Recorder([], capacity=1)
        self.actions: dict[str, Callable[[], None]] = {}

    # -- subclasses -----------------------------------------------------------
    @property
    @abstractmethod
    def t(self) -> float:
        """Simulated time [s] since the last reset."""

    @abstractmethod
    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        """(name, shape) of every recorded signal, for the current model."""

    @abstractmethod
    def update(self, params: Mapping[str, Any], changed: set[str]) -> dict[str, Any]:
        """Apply validated ``params`` (``changed`` names what differs); return the params kept.

        Must raise (`ParamError`) before changing anything, or succeed entirely.
        A runtime may adjust dependent values (a new robot brings its own DH
        table) and returns the final params.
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

    # -- common behaviour -----------------------------------------------------------
    @property
    def paused(self) -> bool:
        return self.pause_reason is not None

    def new_recorder(self) -> None:
        """A fresh, empty history for the current signal shapes."""
        self.recorder = Recorder(self.signal_shapes(), capacity=self.capacity,
                                 period=self.record_period)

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
        try:
            action = self.actions[name]
        except KeyError:
            raise ParamError(name, f"unknown action; actions: {list(self.actions)}") from None
        action()

    def state(self) -> dict[str, Any]:
        """{"t", "paused", "q", "qd", ...signals} as JSON-able values."""
        out = {"t": self.t, "paused": self.paused}
        out.update(jsonable(self.values()))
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
    `ParamError` for an impossible combination) and may override `normalise`
    (dependent parameter values) and `commit` (keep the model that goes with
    the new values). ``advance`` records the (constant) values every
    ``record_period`` so the history shows slider changes over time.
    """

    #: Signal whose rising edge emits a "singular" event (None: no such signal).
    singular_signal: str | None = "singular"

    def __init__(self, params: Mapping[str, Any], *, record_period: float = 0.02,
                 capacity: int = 3000) -> None:
        super().__init__(params, record_period=record_period, capacity=capacity)
        self._t = 0.0
        self.params = self.normalise(dict(params), set(params))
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

    def normalise(self, params: dict[str, Any], changed: set[str]) -> dict[str, Any]:
        """Adjust dependent parameters (default: none); must not mutate self."""
        return params

    def commit(self) -> None:
        """Called after `compute` succeeded for ``self.params`` (default: nothing to keep)."""
        return None

    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        return [(k, np.shape(v)) for k, v in self._values.items() if k not in ("q", "qd")]

    def _record(self) -> None:
        self.recorder.append(self._t, [v for k, v in self._values.items()
                                       if k not in ("q", "qd")])

    def update(self, params: Mapping[str, Any], changed: set[str]) -> dict[str, Any]:
        new_params = self.normalise(dict(params), set(changed))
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
        period = self.record_period
        start = math.floor(self._t / period + 1e-9)
        self._t += seconds
        stop = math.floor(self._t / period + 1e-9)
        todo = min(stop - start, self.capacity)
        t_save = self._t
        for k in range(stop - todo + 1, stop + 1):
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


class SimRuntime(LabRuntime):
    """A lab that runs a plant, a controller and a scenario through `Loop`.

    Subclasses build their parts and call `start(plant, controller, scenario,
    q0)`; they implement `sample` (the recorded signal values at a controller
    sample, in `signal_names` order) and the scene. ``q0`` (n,) is where the
    arm starts after every reset (at rest).
    """

    #: Names of the recorded signals, in `sample` order (subclasses set it).
    signal_names: tuple[str, ...] = ()

    def start(self, plant: PlantLike, controller: Controller, scenario: Scenario,
              q0: np.ndarray, **loop_options: Any) -> None:
        """Install the parts, place the arm at q0 and start at t = 0 with a fresh history."""
        self.plant, self.controller, self.scenario = plant, controller, scenario
        self.q0 = np.array(q0, dtype=float)
        self._loop_options = loop_options
        self._new_loop()
        self.restart()
        self.new_recorder()
        self.pause_reason = None  # a fresh start at t = 0 (a rebuild) is not paused

    def _new_loop(self) -> None:
        self.loop = Loop(self.plant, self.controller, self.scenario, on_record=self._record,
                         record_period=self.record_period, **self._loop_options)

    def replace_controller(self, controller: Controller) -> None:
        """Swap in a new controller (e.g. another sampling period) at the current state.

        Time and the plant state go on; the controller starts from the current
        measurement, the scenario catches up with the current time.
        """
        self.controller = controller
        self._new_loop()

    def replace_scenario(self, scenario: Scenario) -> None:
        """Swap in a new desired motion; it starts at the current time."""
        self.scenario = self.loop.scenario = scenario

    @abstractmethod
    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        """Recorded values at one sample, in `signal_names` order."""

    def _record(self, t: float, meas: Measurement, ref: Setpoint, u: np.ndarray) -> None:
        self.recorder.append(t, self.sample(meas, ref, u))

    @property
    def t(self) -> float:
        return self.plant.t

    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        vals = self._now()
        return [(name, np.shape(v)) for name, v in zip(self.signal_names, vals, strict=True)]

    def _now(self) -> tuple:
        meas = Measurement(self.plant.t, self.plant.q, self.plant.qd)
        return self.sample(meas, self.scenario.setpoint(self.plant.t), self.loop.u)

    def values(self) -> dict[str, Any]:
        out = {"q": self.plant.q, "qd": self.plant.qd}
        # copies: a sample's values may be views the controller writes again (its signals)
        out.update((name, v.copy() if isinstance(v, np.ndarray) else v)
                   for name, v in zip(self.signal_names, self._now(), strict=True))
        return out

    def advance(self, seconds: float) -> None:
        reason = self.loop.run(seconds)
        if reason is not None:
            self.pause(reason)

    def restart(self) -> None:
        self.plant.reset(self.q0)
        self.loop.reset()


def same_geometry(a: Robot, b: Robot) -> bool:
    """True if two robots have the same DH chain and base mounting (masses may differ)."""
    return (a.n == b.n and np.array_equal(a.T_w_0, b.T_w_0) and all(
        (x.kind, x.theta, x.d, x.a, x.alpha) == (y.kind, y.theta, y.d, y.a, y.alpha)
        for x, y in zip(a.links, b.links, strict=True)))


class ArmSimRuntime(SimRuntime):
    """A `SimRuntime` of a rigid arm (`app.sim.plant.Plant`) with the standard scene.

    The scene is the plant's arm (`ArmScene` posed at ``plant.frames()``), a
    payload sphere at the flange while the payload mass is > 0, and, if
    ``ghost_signal`` names a controller signal (q_ref, q_R), a translucent ghost
    arm posed by forward kinematics of ``self.nominal`` (the controller's robot)
    at that signal: the plant's own MuJoCo kinematics when both arms have the
    same geometry, else app.arm.dh.world_frames (T_w_0 T_0_i).

    A lab builds every part for its parameters in `_assemble` (nothing changes
    yet, so a bad value changes nothing) and puts them in place in `_install`;
    `rebuild` does both for a new robot.
    """

    ghost_signal: str | None = None
    nominal: Robot

    @abstractmethod
    def _assemble(self, params: Mapping[str, Any]) -> tuple:
        """Every part (robot, model, plant, controller, scenario, ...) for ``params``."""

    @abstractmethod
    def _install(self, parts: tuple) -> None:
        """Put the parts of `_assemble` in place and `start` at t = 0."""

    def rebuild(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """A new robot: every part built first, then installed; t = 0 (an info event)."""
        parts = self._assemble(params)
        self.params = dict(params)
        self._install(parts)
        self.log.emit(0.0, "info", f"robot {params['robot']}: rebuilt, t = 0")
        return dict(self.params)

    def start(self, plant: PlantLike, controller: Controller, scenario: Scenario,
              q0: np.ndarray, **loop_options: Any) -> None:
        super().start(plant, controller, scenario, q0, **loop_options)
        self.arm = ArmScene(plant.robot)
        self.ghost = None if self.ghost_signal is None else ArmScene(
            self.nominal, prefix="ghost/", opacity=0.3, frames=False, color=GHOST_COLOR,
            meshes=False)
        # The controller's arm usually differs from the plant in masses only: then the
        # plant's own kinematics poses the ghost (MuJoCo), else app.arm.dh does.
        self._ghost_same_geometry = self.ghost is not None and same_geometry(
            self.nominal, plant.robot)
        self.scene_version += 1

    def set_payload(self, mass: float) -> None:
        """Change the plant's payload [kg] now (the controller is not told)."""
        had = self.plant.payload_mass > 0.0
        self.plant.set_payload(mass)
        if had != (mass > 0.0):
            self.scene_version += 1

    def scene_nodes(self) -> list[SceneNode]:
        nodes = self.arm.nodes()
        if self.ghost is not None:
            nodes += self.ghost.nodes()
        if self.plant.payload_mass > 0.0:
            nodes.append(SceneNode("payload", "sphere", (1.8 * self.arm.radius,),
                                   PAYLOAD_COLOR, label="payload"))
        return nodes

    def scene_poses(self) -> dict[str, np.ndarray]:
        names = [n.name for n in self.scene_nodes()]
        return dict(zip(names, self.scene_pose_array(), strict=True))

    def scene_pose_array(self) -> np.ndarray:
        """(N, 4, 4) in ``scene_nodes()`` order: arm, ghost (at the controller's
        ``ghost_signal``), payload; two batched products, no per-node work."""
        parts = [self.arm.pose_array(self.plant.frames())]
        if self.ghost is not None:
            q_ghost = self.controller.signals()[self.ghost_signal]
            F = (self.plant.frames_at(q_ghost) if self._ghost_same_geometry
                 else world_frames(self.nominal, q_ghost))
            parts.append(self.ghost.pose_array(F))
        if self.plant.payload_mass > 0.0:
            parts.append(self.plant.payload_pose()[None])
        return np.concatenate(parts) if len(parts) > 1 else parts[0]
