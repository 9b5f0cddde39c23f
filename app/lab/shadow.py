"""A comparison loop run in step with a lab's own: the same plant, another controller.

Seed 000 §5.3 claims the adapted loop's error is several times smaller than with the
gains left where they started. `ShadowedArmRuntime` makes that a live number: it keeps
a running RMS of a controller signal (``rms_signal``, e.g. ε = q_R − q) over the last
``rms_window`` seconds (`app.control.analysis.RunningRMS`, one value per record) and,
while the bool parameter ``shadow_switch`` is on, a `ShadowLoop`: a second copy of the
plant (same robot, same payload, same start pose) under the controller the lab builds
for ``twin_params(params)`` (MRAC: ``adapt`` off, the gains frozen at their start
values), on its own copy of the scenario, with the RMS of the same signal.

The twin runs in step: at every record instant t of the lab's loop it runs through its
own controller sample at t (whole samples, `ShadowLoop.through`), so both RMS windows
hold the values of the same instants. It follows the lab's changes: the payload and
robot of the plant (route "plant") and a dropped load, the gains the twin's parameters
give (route "gains"), the desired motion (route "scenario"; a "step now" triggers its
scenario at the lab's time, at most one record period ahead of the twin); it keeps its
own controller on a "controller" change (a frozen comparison does not restart its
gains). Switching it on or off (route "rebuild" for the switch) starts both loops at
t = 0. While it is off the twin's signals are neither recorded nor shown
(`app.lab.spec.Shape.hidden`); before the twin's first sample they read NaN.
The twin costs about as much as the lab's own loop.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.control.analysis import RunningRMS
from app.control.base import Controller, Measurement, Setpoint
from app.lab.sim_runtime import ArmSimRuntime, same_robot
from app.lab.spec import Plot, Route, Series, Signal
from app.sim.loop import Loop, PlantLike
from app.sim.scenario import Scenario

__all__ = ["RMS_SIGNALS", "ShadowLoop", "ShadowedArmRuntime", "rms_plots", "rms_signals"]

#: The signals `ShadowedArmRuntime.sample` appends to a lab's own (`rms_signals`).
RMS_SIGNALS = ("rms", "rms_frozen", "rms_ratio")


def rms_signals(symbol: str, unit: str, n_max: int = 6, window: float = 2.0) -> tuple[Signal, ...]:
    """The per-joint RMS of ``symbol`` over the last ``window`` s for the lab's loop and the
    frozen twin, and their ratio twin / lab (the twin's two are hidden while it is off)."""
    return tuple(Signal(name, u, (n_max,), doc, label, per_joint=True) for name, u, doc, label in (
        ("rms", unit, f"RMS of {symbol} over the last {window:g} s", f"RMS {symbol}"),
        ("rms_frozen", unit, "the same for the frozen-gain twin", f"RMS {symbol} frozen"),
        ("rms_ratio", "", "RMS of the twin / RMS of the lab's loop", "ratio")))


def rms_plots(symbol: str, unit: str, scale: float = 1.0, joints: int = 3,
              window: float = 2.0) -> tuple[Plot, Plot]:
    """RMS(``symbol``) of the lab's loop (solid) and of the twin (dashed) for the first
    ``joints`` joints, and their ratio."""
    both = tuple(Series(name, i, f"{label}{i + 1}", dash) for name, label, dash in (
        ("rms", "adapted ", False), ("rms_frozen", "frozen ", True)) for i in range(joints))
    ratio = tuple(Series("rms_ratio", i, f"joint {i + 1}") for i in range(joints))
    return (Plot("rms", f"RMS({symbol}), last {window:g} s: adapted and frozen twin", unit, both,
                 scale),
            Plot("rms_ratio", f"RMS({symbol}) frozen / adapted", "", ratio))


class ShadowLoop:
    """A plant, a controller and a scenario advanced on demand to a given time.

    >>> from app.control.computed_torque import ComputedTorque
    >>> from app.control.model import RobotModel
    >>> from app.robots import load
    >>> from app.sim.plant import Plant
    >>> from app.sim.scenario import Hold
    >>> r = load("planar-2r")
    >>> tw = ShadowLoop(Plant(r), ComputedTorque(RobotModel(r), Kp=100.0, Kd=20.0),
    ...                 Hold(r.pose("home")), r.pose("home"))
    >>> tw.advance_to(0.0105); round(tw.plant.t, 6)
    0.011
    >>> tw.through(0.02); round(tw.plant.t, 6)
    0.021
    """

    def __init__(self, plant: PlantLike, controller: Controller, scenario: Scenario,
                 q0: np.ndarray) -> None:
        self.plant, self.controller, self.scenario = plant, controller, scenario
        self.q0 = np.array(q0, dtype=float)
        self.loop = Loop(plant, controller, scenario, on_record=None)
        self.reset()

    def reset(self) -> None:
        """t = 0 at q0, at rest."""
        self.plant.reset(self.q0)
        self.loop.reset()

    def advance_to(self, t: float) -> None:
        """Run whole controller samples until the plant is at t [s] (the nearest sample
        instant; nothing if it is there or beyond)."""
        samples = round((t - self.plant.t) / self.loop.sample_period)
        if samples > 0:
            self.loop.run(samples * self.loop.sample_period)

    def through(self, t: float) -> None:
        """Run up to and including the controller sample at t: its signals are then those
        at t, as a loop's are when it records at t (the plant one sample further on)."""
        self.advance_to(t + self.loop.sample_period)

    def replace_scenario(self, scenario: Scenario) -> None:
        self.scenario = self.loop.scenario = scenario


class ShadowedArmRuntime(ArmSimRuntime):
    """An `ArmSimRuntime` with a running RMS of ``rms_signal`` and an optional twin loop
    (see the module docstring). A lab names its own recorded values in ``own_signals``
    and gives them in ``own_sample``; `signal_names` and `sample` append RMS_SIGNALS,
    the twin's two only while it runs (they are neither recorded nor shown without it)."""

    own_signals: tuple[str, ...] = ()

    shadow_switch = "shadow"
    rms_signal = "eps"
    rms_window = 2.0
    #: the parameters `gains` passes to the controller's ``set_gains``
    gain_names: tuple[str, ...] = ()
    #: what the twin's parameters change (MRAC: {"adapt": False})
    twin_overrides: Mapping[str, Any] = {}

    def gains(self, params: Mapping[str, Any]) -> dict[str, Any]:
        return {k: params[k] for k in self.gain_names}

    def twin_params(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """The parameters the twin's controller is built for: ``twin_overrides`` on top."""
        return {**params, **self.twin_overrides}

    # -- building ----------------------------------------------------------------------
    @property
    def signal_names(self) -> tuple[str, ...]:  # type: ignore[override]
        return (*self.own_signals, *(RMS_SIGNALS if self._twin_on else RMS_SIGNALS[:1]))

    def start(self, plant: PlantLike, controller: Controller, scenario: Scenario,
              q0: np.ndarray) -> None:
        self.twin: ShadowLoop | None = None
        self._twin_on = bool(self.params.get(self.shadow_switch))
        n = self.model.n
        self._rms = RunningRMS.for_duration(self.rms_window, self.record_period, (n,))
        self._twin_rms = RunningRMS.for_duration(self.rms_window, self.record_period, (n,))
        self._nan = np.full(n, np.nan)
        self._nan.setflags(write=False)  # the twin's values while it is off, kept
        super().start(plant, controller, scenario, q0)
        if self._twin_on:
            twin = self.twin_params(self.params)
            plant = self.build_plant(self.params, self.model)  # same robot, same payload
            self.twin = ShadowLoop(plant, self.build_controller(twin, self.model),
                                   self.build_scenario(self.params, self.model), self.q0)

    def hidden(self, params: Mapping[str, Any]) -> set[str]:
        """The twin's signals while it is off (``twin_signals``)."""
        return set() if params.get(self.shadow_switch) else set(self.twin_signals)

    #: signals that exist only with the twin (hidden from the page while it is off)
    twin_signals: tuple[str, ...] = RMS_SIGNALS[1:]

    @abstractmethod
    def own_sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        """The lab's own recorded values (``signal_names`` without RMS_SIGNALS)."""

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        rms = self.rms()
        if not self._twin_on:
            return (*self.own_sample(meas, ref, u), rms)
        frozen = self.twin_rms()
        return (*self.own_sample(meas, ref, u), rms, frozen, frozen / np.maximum(rms, 1e-300))

    # -- running -----------------------------------------------------------------------
    def restart(self) -> None:
        super().restart()
        twin = getattr(self, "twin", None)
        if twin is not None:
            mass = self.payload(self.params)
            if twin.plant.payload_mass != mass:
                twin.plant.set_payload(mass)
            twin.reset()
        for rms in (getattr(self, "_rms", None), getattr(self, "_twin_rms", None)):
            if rms is not None:
                rms.reset()

    def _record(self, t: float, meas: Measurement, ref: Setpoint, u: np.ndarray) -> None:
        self._rms.add(self.controller.signals()[self.rms_signal])
        twin = self.twin
        if twin is not None and twin.loop.diverged is None:
            twin.through(t)
            if twin.loop.diverged is not None:  # its RMS reads NaN from now on
                self.log.emit(t, "info", f"frozen twin diverged: {twin.loop.diverged}")
            else:
                self._twin_rms.add(twin.controller.signals()[self.rms_signal])
        super()._record(t, meas, ref, u)

    def rms(self) -> np.ndarray:
        """(n,) RMS of ``rms_signal`` over the last ``rms_window`` s (the lab's loop)."""
        return self._rms.value

    def twin_rms(self) -> np.ndarray:
        """(n,) the same for the twin; NaN before its first sample or after it diverged."""
        on = self.twin is not None and self.twin.loop.diverged is None
        return self._twin_rms.value if on else self._nan

    def twin_state(self) -> dict[str, np.ndarray]:
        """The twin controller's signals now ({} while it is off)."""
        return {} if self.twin is None else self.twin.controller.signals()

    # -- following the lab's changes -----------------------------------------------------
    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        routes = set(changed.values())
        follow = self.twin is not None and not routes & {"rebuild", ""}
        scenario = self.build_scenario(params, self.model) if follow and "scenario" in routes \
            else None
        gains = self.gains(self.twin_params(params)) if follow and "gains" in routes else None
        out = super().update(params, changed)  # raises before anything changed, or commits
        if follow:
            twin = self.twin
            if "plant" in routes:
                robot, mass = self.plant_robot(params, self.model.robot), self.payload(params)
                if not same_robot(robot, twin.plant.robot):
                    twin.plant.rebuild(robot)
                if mass != twin.plant.payload_mass:
                    twin.plant.set_payload(mass)
            if gains is not None:
                twin.controller.set_gains(**gains)
            if scenario is not None:
                twin.replace_scenario(scenario)
        return out

    def act_drop_load(self) -> None:
        super().act_drop_load()
        if self.twin is not None:
            self.twin.plant.set_payload(0.0)

    def act_step(self) -> None:
        super().act_step()
        if self.twin is not None:
            self.twin.scenario.trigger(self.t)
