"""What a lab declares: parameters, signals, plots, actions, text, scene.

A lab module in ``labs/`` builds one `LabSpec`; `app.session` turns it into a
running lab and `app.web` renders any spec (sliders from `Param`, live plots
from `Plot`, buttons from `Action`, the 3D scene from `SceneNode`s). Nothing
here knows about the web.

Parameter values are kept in the unit the spec states (the unit the lecture
uses and the slider shows: degrees for Euler and DH angles, seconds for T,
kilograms for a payload). A lab converts to SI radians internally.

>>> p = Param("T", "T", "s", 0.01, 1.0, 0.01, 0.1, doc="time constant of (5.4)")
>>> p.validate(0.2)
0.2
>>> p.validate(float("nan"))
Traceback (most recent call last):
...
app.lab.spec.ParamError: T: expected a finite number in [0.01, 1] s, got nan
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

__all__ = [
    "Action", "LabSpec", "Param", "ParamError", "Plot", "SceneNode", "Series", "Signal",
]


class ParamError(ValueError):
    """A rejected parameter value; the message names the parameter and its range."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.name = name


ParamKind = Literal["float", "int", "bool", "choice"]


@dataclass(frozen=True)
class Param:
    """One slider, checkbox or dropdown, in the lecture's own symbol.

    name:  identifier used by the API (``s.set(T=0.2)``), e.g. "T", "d", "K_P0".
    label: what the page shows, the lecture's symbol ("T", "d", "A", "θ₁").
    unit:  unit of the value ("s", "deg", "kg", "" for none).
    min, max, step: range and slider step (ignored for bool / choice).
    default: initial value.
    doc:   one sentence: what it is, with the seed equation.
    kind:  "float", "int", "bool" or "choice" (then ``options`` lists the values).
    group: panel folder the web puts it in ("Reference model", "Plant", ...).
    rebuild: True if changing it rebuilds the model (DH parameters, robot choice).
    """

    name: str
    label: str
    unit: str
    min: float
    max: float
    step: float
    default: Any
    doc: str = ""
    kind: ParamKind = "float"
    options: tuple[str, ...] = ()
    group: str = ""
    rebuild: bool = False

    def validate(self, value: Any) -> Any:
        """The value coerced to this parameter's type, or `ParamError`."""
        if self.kind == "choice":
            if not isinstance(value, str) or value not in self.options:
                raise ParamError(self.name, f"expected one of {list(self.options)}, got {value!r}")
            return value
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            if isinstance(value, (int, float)) and not isinstance(value, bool) and value in (0, 1):
                return bool(value)
            raise ParamError(self.name, f"expected true or false, got {value!r}")
        unit = f" {self.unit}" if self.unit else ""
        rng = f"[{self.min:g}, {self.max:g}]{unit}"
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ParamError(self.name, f"expected a finite number in {rng}, got {value!r}")
        v = float(value)
        if not math.isfinite(v):
            raise ParamError(self.name, f"expected a finite number in {rng}, got {v}")
        tol = 1e-9 * max(1.0, abs(self.max - self.min))
        if v < self.min - tol or v > self.max + tol:
            raise ParamError(self.name, f"{v:g}{unit} is outside the range {rng}")
        v = min(max(v, self.min), self.max)
        if self.kind == "int":
            if abs(v - round(v)) > 1e-9:
                raise ParamError(self.name, f"expected a whole number in {rng}, got {v:g}")
            return int(round(v))
        return v

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name, "label": self.label, "unit": self.unit, "min": self.min,
            "max": self.max, "step": self.step, "default": self.default, "doc": self.doc,
            "kind": self.kind, "options": list(self.options), "group": self.group,
            "rebuild": self.rebuild,
        }


@dataclass(frozen=True)
class Signal:
    """A named, recorded quantity: ``shape`` () for scalars, (n,) per joint, (4, 4) ..."""

    name: str
    unit: str
    shape: tuple[int, ...] = ()
    doc: str = ""
    label: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "unit": self.unit, "shape": list(self.shape),
                "doc": self.doc, "label": self.label or self.name}


@dataclass(frozen=True)
class Series:
    """One curve of a plot: element ``index`` of signal ``signal`` (None: scalar)."""

    signal: str
    index: int | None = None
    label: str = ""
    dashed: bool = False


@dataclass(frozen=True)
class Plot:
    """A live time plot of a few series, e.g. q_1 against q_ref,1 and q_d,1."""

    id: str
    title: str
    unit: str
    series: tuple[Series, ...]

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "title": self.title, "unit": self.unit,
                "series": [{"signal": s.signal, "index": s.index, "label": s.label or s.signal,
                            "dashed": s.dashed} for s in self.series]}


@dataclass(frozen=True)
class Action:
    """A button: a one-shot event such as "drop the load" or "step the set point"."""

    name: str
    label: str
    doc: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "label": self.label, "doc": self.doc}


SceneKind = Literal["frame", "capsule", "sphere", "box", "ellipsoid"]


@dataclass(frozen=True)
class SceneNode:
    """One thing the 3D view draws; its pose arrives every frame by ``name``.

    frame:     axes triad, ``size`` = axis length [m]; ``label`` drawn beside it.
    capsule:   a link body along its local z axis from 0 to ``size[0]`` [m],
               radius ``size[1]`` [m].
    sphere:    radius ``size[0]``.
    box:       edge lengths ``size``.
    ellipsoid: unit sphere scaled by the pose's columns (pose given as 4x4 with
               the semi-axes in the rotation block).
    opacity:   1 solid, < 1 translucent (ghost arm).
    """

    name: str
    kind: SceneKind
    size: tuple[float, ...] = (0.1,)
    color: tuple[int, int, int] = (200, 200, 200)
    opacity: float = 1.0
    label: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "size": list(self.size),
                "color": list(self.color), "opacity": self.opacity, "label": self.label}


@dataclass(frozen=True)
class LabSpec:
    """Everything a lab page shows, and how to build its running model.

    id:       URL id, e.g. "reference-model".
    title:    page title.
    section:  the lecture sections it makes tangible ("Seed 000 §5.1").
    summary:  one line for the landing card: what you will see.
    text:     the markdown shown beside the scene (the equation in play).
    params, signals, plots, actions: what the page exposes.
    build:    ``build(params) -> runtime`` (see app.session for the protocol).
    """

    id: str
    title: str
    section: str
    summary: str
    text: str
    params: tuple[Param, ...]
    signals: tuple[Signal, ...]
    plots: tuple[Plot, ...] = ()
    actions: tuple[Action, ...] = ()
    build: Callable[[Mapping[str, Any]], Any] | None = field(default=None, repr=False)
    presets: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise ParamError(name, f"unknown parameter; {self.id} has {[p.name for p in self.params]}")

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def validate(self, changes: Mapping[str, Any], current: Mapping[str, Any]) -> dict[str, Any]:
        """All of ``changes`` validated, or `ParamError` for the first bad one (nothing kept)."""
        if not isinstance(changes, Mapping):
            raise ParamError("params", f"expected an object of name: value, got {changes!r}")
        out = dict(current)
        for name, value in changes.items():
            out[name] = self.param(name).validate(value)
        return out

    def signal_names(self) -> list[str]:
        return [s.name for s in self.signals]

    def as_dict(self) -> dict[str, Any]:
        return {
            "id": self.id, "title": self.title, "section": self.section,
            "summary": self.summary, "text": self.text,
            "params": [p.as_dict() for p in self.params],
            "signals": [s.as_dict() for s in self.signals],
            "plots": [p.as_dict() for p in self.plots],
            "actions": [a.as_dict() for a in self.actions],
            "presets": {k: dict(v) for k, v in self.presets.items()},
        }
