"""A kinematic state integrated in time without a plant: x' = f(x, t) at a fixed step.

LABS.md S5: closed-loop inverse kinematics (seed 001 §3.3.2, q' = J⁺ K e),
Cartesian jogging, potential-field descent (§4.2.1, q' = −∇U), image-based
visual servoing in its kinematic mode (App. C.4, ξ = −γ L⁺ e) are all a state
moved by a rate law, with no dynamics and no MuJoCo. `TimedKinematicRuntime`
integrates ``rate(x, t)`` at the fixed step ``dt`` (classic Runge-Kutta 4 by
default, the midpoint rule or explicit Euler; a lab with a Δt slider gives the step
from its parameters, `step_size`), records ``outputs(x, t)`` every ``record_period``
(the loop's 250 Hz, rounded to a whole number of steps), keeps fractions of a step
for the next call (many short real-time ticks add up to one long run), and
pauses with a "diverged" event when the state stops being finite or leaves
``|x| <= x_limit`` (or a lab's own `guard` says so). Actions and events are a
`LabRuntime`'s; ``singular_signal`` emits a "singular" event on its rising edge, as
in `KinematicRuntime`.

A parameter change goes by its route: "rebuild" restarts at t = 0 from
``initial(params)`` with a fresh history; "view" changes nothing; any other route
keeps the state and time, and the rate law reads the new ``self.params`` from
the next step on (a new target, a new gain).

A subclass implements ``initial(params) -> x0``, ``rate(x, t) -> x'`` and
``outputs(x, t) -> {name: value}`` (recorded; "q" and "qd" are state values
like any other) and the scene. While ``moving()`` says False (x' = 0 and the
outputs do not depend on t: an animation at rate 0, a jog that stopped), `advance`
only records the outputs at the record instants, without integrating.

>>> class Decay(TimedKinematicRuntime):
...     def initial(self, params): return np.array([1.0])
...     def rate(self, x, t): return -self.params["K"] * x
...     def outputs(self, x, t): return {"q": x.copy()}
...     def scene_nodes(self): return []
...     def scene_poses(self): return {}
>>> rt = Decay({"K": 2.0})
>>> rt.run(0.5); round(float(rt.values()["q"][0]), 9), round(math.exp(-1.0), 9)
(0.367879441, 0.367879441)
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from app.lab.runtime import LabRuntime
from app.lab.spec import ParamError, Route

__all__ = ["TimedKinematicRuntime"]


class TimedKinematicRuntime(LabRuntime):
    """A state x (n,) moved by ``rate(x, t)`` at a fixed step, recorded like the loop.

    dt:      integration step [s] (1 ms) unless `step_size` says otherwise for the params.
    method:  "rk4" (4th order), "midpoint" (2nd order) or "euler" (1st order).
    x_limit: |x| beyond this (any entry) counts as divergence.
    """

    dt: float = 1e-3
    method: Literal["rk4", "midpoint", "euler"] = "rk4"
    x_limit: float = 1e6
    singular_signal: str | None = None

    def __init__(self, params: Mapping[str, Any], **options: Any) -> None:
        super().__init__(params, **options)
        self._period = self.record_period  # the period asked for; steps of dt fit it below
        self._start()

    # -- subclasses --------------------------------------------------------------------
    @abstractmethod
    def initial(self, params: Mapping[str, Any]) -> np.ndarray:
        """(n,) the state at t = 0 for ``params``."""

    @abstractmethod
    def rate(self, x: np.ndarray, t: float) -> np.ndarray:
        """(n,) dx/dt at state x, time t (reads ``self.params``)."""

    @abstractmethod
    def outputs(self, x: np.ndarray, t: float) -> dict[str, Any]:
        """The signals at state x, time t (recorded every ``record_period``)."""

    def step_size(self, params: Mapping[str, Any]) -> float:
        """The integration step [s] for ``params``: the class's ``dt`` unless a lab reads
        it from a parameter (a Δt slider, whose change goes by route "rebuild")."""
        return type(self).dt

    def guard(self, x: np.ndarray, t: float) -> str | None:
        """A lab's own divergence test (default: none beyond finiteness and ``x_limit``)."""
        return None

    def moving(self) -> bool:
        """False while the state stands still (x' = 0 and the outputs do not depend on t):
        `advance` then records the outputs at the record instants without integrating."""
        return True

    # -- the integrator ------------------------------------------------------------------
    def step(self, x: np.ndarray, t: float) -> np.ndarray:
        """x(t + dt) from x(t): one explicit Euler, midpoint or classic Runge-Kutta step."""
        h, f = self.dt, self.rate
        if self.method == "euler":
            return x + h * f(x, t)
        if self.method == "midpoint":  # x + h f(x + h/2 f(x, t), t + h/2): local error O(h³)
            return x + h * f(x + 0.5 * h * f(x, t), t + 0.5 * h)
        k1 = f(x, t)
        k2 = f(x + 0.5 * h * k1, t + 0.5 * h)
        k3 = f(x + 0.5 * h * k2, t + 0.5 * h)
        k4 = f(x + h * k3, t + h)
        return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def _start(self) -> None:
        dt = float(self.step_size(self.params))
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"the integration step must be > 0 s, got {dt!r}")
        # the record period: the whole number of steps nearest to the one asked for
        self.dt, self.steps_per_record = dt, max(1, round(self._period / dt))
        self.record_period = self.steps_per_record * dt
        x0 = np.array(self.initial(self.params), dtype=float).reshape(-1)
        self.x, self._k, self._carry = x0, 0, 0.0
        self._outputs = self.outputs(self.x, 0.0)
        self._singular = self._is_singular()
        self.new_recorder()
        self._record()

    def _is_singular(self) -> bool:
        return bool(self.singular_signal and self._outputs.get(self.singular_signal))

    def _record(self) -> None:
        self.recorder.append(self.t, list(self._outputs.values()))

    @property
    def t(self) -> float:
        return self._k * self.dt

    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        return [(k, np.shape(v)) for k, v in self._outputs.items()]

    def steps(self, x: np.ndarray, t: float, k: int) -> np.ndarray:
        """x after ``k`` steps from (x, t) (k never passes a record instant): `step` k
        times; a lab with a compiled integrator does all k in one call."""
        for i in range(k):
            x = self.step(x, t + i * self.dt)
        return x

    def advance(self, seconds: float) -> None:
        """Integrate ``seconds`` more (whole steps; the fraction carries to the next call)
        in runs of `steps` up to each record instant, where the outputs are recorded, the
        state is checked (finite, within ``x_limit``, `guard`) and singular events fire."""
        total = seconds / self.dt + self._carry
        left = int(total + 1e-9)
        self._carry = max(total - left, 0.0)
        if not self.moving():
            k_end, per = self._k + left, self.steps_per_record
            for k in range(-(-(self._k + 1) // per) * per, k_end + 1, per):
                self._k = k
                self._record()
            self._k = k_end
            return
        x, stepped = self.x, left
        with np.errstate(over="ignore", invalid="ignore"):
            while left > 0:
                k = min(left, self.steps_per_record - self._k % self.steps_per_record)
                x = self.steps(x, self.t, k)
                self._k += k
                left -= k
                reason = None
                # one reduction: a NaN compares False, an inf exceeds the limit
                if not np.abs(x).max(initial=0.0) <= self.x_limit:
                    reason = (f"the state left |x| <= {self.x_limit:g} (or is not finite) at "
                              f"t = {self.t:.3f} s")
                if reason is None and self._k % self.steps_per_record == 0:
                    self._outputs = self.outputs(x, self.t)
                    self._record()
                    reason = self.guard(x, self.t)
                    singular = self._is_singular()
                    if singular and not self._singular:
                        self.log.emit(self.t, "singular", self.singular_message())
                    self._singular = singular
                if reason is not None:
                    self.x = x
                    self.pause(reason)
                    return
        self.x = x
        if stepped and self._k % self.steps_per_record:  # (at a record instant: just computed)
            self._outputs = self.outputs(x, self.t)

    def singular_message(self) -> str:
        return "singular configuration"

    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        if set(changed.values()) & {"rebuild", "plant", "model"}:
            try:
                x0 = np.array(self.initial(params), dtype=float).reshape(-1)
            except (ValueError, KeyError) as exc:
                raise ParamError(", ".join(sorted(changed)), str(exc)) from None
            if not np.all(np.isfinite(x0)):
                raise ParamError(", ".join(sorted(changed)), "the start state is not finite")
            self.params = dict(params)
            self._start()
            self.pause_reason = None
            self.log.emit(0.0, "info", f"{', '.join(sorted(changed))}: restarted, t = 0")
        else:
            self.params = dict(params)
            self._outputs = self.outputs(self.x, self.t)
        return dict(self.params)

    def values(self) -> dict[str, Any]:
        return dict(self._outputs)

    def restart(self) -> None:
        self._start()

    def state_rate(self) -> np.ndarray:
        """dx/dt now (for a display of q')."""
        return np.asarray(self.rate(self.x, self.t), dtype=float)

    def close(self) -> None:
        super().close()
        self._outputs = {}
