"""What a lab declares: parameters, signals, plots, panels, actions, presets, text, scene.

A lab module in ``labs/`` builds one `LabSpec`; `app.session` turns it into a
running lab and `app.web` renders any spec (sliders from `Param`, live time
plots from `Plot`, XY plots from `XYPlot`, rasters from `ImagePanel`, live
matrices from `MatrixPanel`, buttons from `Action`, the preset box from
`Preset`, the 3D scene from `SceneNode`s). Nothing here knows about the web.

Parameter values are kept in the unit the spec states (the unit the lecture
uses and the slider shows: degrees for Euler and DH angles, seconds for T,
kilograms for a payload). A lab converts to SI radians internally.

The spec is written once for the largest robot a lab offers; `LabSpec.shaped`
sizes it for the robot in use (`Shape`): parameters of joints the robot does
not have disappear, per-joint sliders take the joint's unit (deg or cm) and
range (the joint limits), per-joint signals and plot series shrink to n, a
plot with no series left disappears.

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
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

__all__ = [
    "Action", "ImagePanel", "LabSpec", "MatrixPanel", "Param", "ParamError", "Pick", "Plot",
    "Preset", "Route", "SceneNode", "Series", "Shape", "Signal", "XYPlot", "XYSeries",
    "DEG", "EXCERPT", "Params", "direct_drive_unit", "excerpt", "prismatic_unit",
]

#: Parameter values by name, in spec units: what a runtime's builders read.
Params = Mapping[str, Any]

#: Degrees per radian: the `Plot.scale` of an angle plot in the sliders' degrees.
DEG = math.degrees(1.0)

EXCERPT = 40  # most characters of a refused value that a message repeats


def excerpt(value: Any, limit: int = EXCERPT) -> str:
    """``repr(value)``, cut to ``limit`` characters: a message about a refused value names
    it without echoing a megabyte back.

    >>> excerpt("fast")
    "'fast'"
    >>> excerpt("x" * 1000)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx... (1002 characters)"
    >>> excerpt(10 ** 400)
    'an integer of about 401 digits'
    """
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** limit:
        # (repr refuses integers of more than 4300 digits: count them from the bits)
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    try:
        text = repr(value)
    except Exception:  # a value whose repr fails is still refused with a message
        text = f"<{type(value).__name__}>"
    if len(text) <= limit:
        return text
    return f"{text[:limit - 1]}... ({len(text)} characters)"


class ParamError(ValueError):
    """A rejected parameter value; the message names the parameter and its range."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.name = name


ParamKind = Literal["float", "int", "bool", "choice"]

#: Where a parameter change goes (the runtime applies changes route by route, building
#: every new part before it replaces any, so a refused value changes nothing):
#: "rebuild"    a new model (robot choice, DH table): every part rebuilt, t = 0;
#: "plant"      the plant (MuJoCo) changes, the controller's own model does not
#:              (payload, model error: what the controller cannot know);
#: "model"      what the plant is AND what the controller believes (the flexible joint's
#:              k, J, I: its controller knows them): plant changed, controller rebuilt on
#:              the new model, state goes on;
#: "controller" a new controller (another law, sampling period), state goes on;
#: "gains"      ``controller.set_gains(**{name: value})`` on the running controller;
#: "scenario"   a new desired motion / target, from the current time on;
#: "view"       drawing only (ellipsoid scale, which ghosts): no physics changes;
#: ""           kinematic labs: recompute (a plant-in-the-loop lab treats it as "rebuild").
Route = Literal["rebuild", "plant", "model", "controller", "gains", "scenario", "view", ""]

#: How a per-joint parameter is shaped by the robot in use (`Shape`):
#: "position": deg for a revolute joint, cm for a prismatic one, range = joint limits;
#: "rate":     deg/s or cm/s, the declared range;
#: "index":    a joint number (int, 0 = all): its max is the robot's n;
#: "":         not per joint (or per joint with a fixed unit, e.g. a DH offset).
PerJoint = Literal["position", "rate", "index", ""]


def prismatic_unit(unit: str) -> str:
    """The unit a prismatic joint's quantity has where a revolute joint's has ``unit``.

    >>> [prismatic_unit(u) for u in ("rad", "rad/s", "N m", "N m s/rad", "V/rad", "kg m²")]
    ['m', 'm/s', 'N', 'N s/m', 'V/m', 'kg']
    >>> prismatic_unit("deg/s"), prismatic_unit("V")
    ('cm/s', 'V')
    """
    for revolute, prismatic in (("N m", "N"), ("kg m²", "kg"), ("deg", "cm"), ("rad", "m")):
        unit = unit.replace(revolute, prismatic)
    return unit


def direct_drive_unit(unit: str) -> str:
    """The unit of a quantity of a robot without a drive where the spec, written for the
    RV6 drive (seed 000 §4.2), has ``unit``: the plant input U_s [V] is then the joint
    torque τ [N m] (and the inertia seen at the input, V s²/rad, is kg m²).

    >>> [direct_drive_unit(u) for u in ("V", "V/rad", "V s/rad", "V s²/rad", "rad", "")]
    ['N m', 'N m/rad', 'N m s/rad', 'kg m²', 'rad', '']
    """
    out = re.sub(r"\bV\b", "N m", unit)
    return "kg m²" if out == "N m s²/rad" else out


@dataclass(frozen=True)
class Param:
    """One slider, checkbox or dropdown, in the lecture's own symbol.

    name:    identifier used by the API (``s.set(T=0.2)``), e.g. "T", "d", "K_P0".
    label:   what the page shows, the lecture's symbol ("T", "d", "A", "θ₁").
    unit:    unit of the value ("s", "deg", "kg", "" for none).
    min, max, step: range and slider step (ignored for bool / choice).
    default: initial value.
    doc:     one sentence: what it is, with the seed equation.
    kind:    "float", "int", "bool" or "choice" (then ``options`` lists the values).
    group:   panel folder the web puts it in ("Reference model", "Plant", ...).
    route:   where a change goes (`Route`); "rebuild" for the robot choice, DH values.
    scale:   "log" for a slider over decades (motor constants 1e-6 .. 1: min > 0);
             the value is still the plain number.
    joint:   1-based joint this parameter belongs to (q3, θ3 offset, T_3 ...): absent
             (`LabSpec.shaped`) while the robot has fewer joints; None: not per joint.
    per_joint: how the joint's kind shapes unit and range (`PerJoint`); "index" needs no
             ``joint``.
    implies: per option of a choice (or True / False of a bool), the values other
             parameters take when this one is switched to it, unless the same change
             names them (a controller switch brings gains that suit it: link-PD comes
             with K_P below k).
    hides:   per option of a choice (or True / False of a bool), the parameters without
             effect while it is chosen (feedback linearization hides the PD gains; a
             "per joint" switch the shared T): `LabSpec.hidden`.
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
    route: Route = ""
    scale: Literal["linear", "log"] = "linear"
    joint: int | None = None
    per_joint: PerJoint = ""
    implies: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    hides: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.scale == "log" and not (self.kind in ("float", "int") and self.min > 0):
            raise ValueError(f"{self.name}: a log-scale slider needs a number range above 0")
        allowed = (True, False) if self.kind == "bool" else self.options
        for option in (*self.implies, *self.hides):
            if option not in allowed or (self.kind == "bool") != isinstance(option, bool):
                raise ValueError(f"{self.name}: implies or hides names {option!r}, not an option")

    @property
    def rebuild(self) -> bool:
        """True if changing it rebuilds the model (route "rebuild")."""
        return self.route == "rebuild"

    def validate(self, value: Any) -> Any:
        """The value coerced to this parameter's type, or `ParamError`."""
        if self.kind == "choice":
            if not isinstance(value, str) or value not in self.options:
                raise ParamError(self.name, f"expected one of {list(self.options)}, "
                                            f"got {excerpt(value)}")
            return value
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            if isinstance(value, (int, float)) and not isinstance(value, bool) and value in (0, 1):
                return bool(value)
            raise ParamError(self.name, f"expected true or false, got {excerpt(value)}")
        unit = f" {self.unit}" if self.unit else ""
        rng = f"[{self.min:g}, {self.max:g}]{unit}"
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ParamError(self.name, f"expected a finite number in {rng}, got {excerpt(value)}")
        try:
            v = float(value)
        except OverflowError:  # an integer beyond the largest float (1.8e308)
            raise ParamError(self.name, f"expected a finite number in {rng}, got "
                                        f"{excerpt(value)}") from None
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
            "rebuild": self.rebuild, "route": self.route, "scale": self.scale,
            "joint": self.joint, "per_joint": self.per_joint,
        }


@dataclass(frozen=True)
class Signal:
    """A named, recorded quantity: ``shape`` () for scalars, (n,) per joint, (4, 4) ...

    per_joint:  axis ``joint_axis`` runs over the joints (declared for the lab's largest
                robot, `LabSpec.n_max` joints; `LabSpec.shaped` cuts it to the robot's n:
                a (n_max + 1, 4, 4) stack of frames becomes (n + 1, 4, 4), a Jacobian
                (6, n_max) with ``joint_axis=1`` becomes (6, n)).
    units:      per element along the first axis, where they differ (q of an RRP arm:
                ("rad", "rad", "m")); set by `LabSpec.shaped`, else ``unit`` for all.
    col_units:  per element along the last axis instead (a DH table's θ, d, a, α:
                ("rad", "m", "m", "rad")).
    record:     False for a value of the state only (a root locus over the gains, an
                image): read by state picks and panels, not kept in the history or CSV.
    made_by:    the action whose result the value is (a sine sweep): NaN until it ran.
    """

    name: str
    unit: str
    shape: tuple[int, ...] = ()
    doc: str = ""
    label: str = ""
    per_joint: bool = False
    units: tuple[str, ...] = ()
    col_units: tuple[str, ...] = ()
    joint_axis: int = 0
    record: bool = True
    made_by: str = ""

    def unit_of(self, i: int) -> str:
        """The unit of element ``i`` along the first axis."""
        return self.units[i] if i < len(self.units) else self.unit

    def unit_at(self, index: tuple[int, ...]) -> str:
        """The unit of the element at ``index`` (C order of `shape`).

        >>> Signal("dh", "", (2, 4), col_units=("rad", "m", "m", "rad")).unit_at((1, 2))
        'm'
        >>> Signal("q", "rad", (2,), units=("rad", "m")).unit_at((1,))
        'm'
        """
        if self.col_units and index:
            return self.col_units[index[-1]]
        return self.unit_of(index[0]) if index else self.unit

    def element_units(self) -> list[str]:
        """One unit per element, in C order (the CSV's columns of this signal)."""
        return [self.unit_at(ix) for ix in np.ndindex(*self.shape)] if self.shape \
            else [self.unit]

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "unit": self.unit, "shape": list(self.shape),
                "doc": self.doc, "label": self.label or self.name,
                "per_joint": self.per_joint, "units": list(self.units),
                "col_units": list(self.col_units), "joint_axis": self.joint_axis,
                "record": self.record, "made_by": self.made_by}


@dataclass(frozen=True)
class Series:
    """One curve of a time plot: element ``index`` of signal ``signal`` (None: scalar)."""

    signal: str
    index: int | None = None
    label: str = ""
    dashed: bool = False


@dataclass(frozen=True)
class Plot:
    """A live time plot of a few series, e.g. q_1 against q_ref,1 and q_d,1.

    scale: multiplies the plotted values (``180/π`` to plot radians in degrees, the
           unit the sliders use; ``unit`` names the plotted unit).
    log:   drawn in decades, log₁₀ of the values (an error decaying as e^{−Kt} is a
           straight line of slope −K/ln 10); values <= 0 are left out.
    """

    id: str
    title: str
    unit: str
    series: tuple[Series, ...]
    scale: float = 1.0
    log: bool = False

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "title": self.title, "unit": self.unit, "kind": "time",
                "scale": self.scale, "log": self.log,
                "series": [{"signal": s.signal, "index": s.index, "label": s.label or s.signal,
                            "dashed": s.dashed} for s in self.series]}


@dataclass(frozen=True)
class Pick:
    """Which numbers of a signal a curve takes.

    source: "history": the recorded samples over the plot window, (M,) after indexing
            each sample's value with ``index``; "state": the current value, an array
            whose first axis runs along the curve (a path (N, 2), a root locus
            (N, 4, 2)), indexed with ``index`` where None keeps an axis:
            ``Pick("locus", (None, 2, 0), "state")`` is Re of branch 3 over the gains.
    scale:  multiplies the numbers (rad -> deg).
    """

    signal: str
    index: tuple[int | None, ...] = ()
    source: Literal["history", "state"] = "history"
    scale: float = 1.0

    def take(self, value: np.ndarray) -> np.ndarray:
        """The picked numbers of one value (state) or of stacked samples (history (M, ...)).

        >>> Pick("locus", (None, 1, 0), "state").take(np.arange(16.0).reshape(2, 4, 2))
        array([ 2., 10.])
        >>> Pick("q", (1,)).take(np.array([[0.0, 1.0], [2.0, 3.0]]))  # two samples of q
        array([1., 3.])
        """
        a = np.asarray(value, dtype=float)
        idx = tuple(slice(None) if i is None else i for i in self.index)
        if self.source == "history":
            idx = (slice(None), *idx)
        return np.atleast_1d(a[idx]) * self.scale


@dataclass(frozen=True)
class XYSeries:
    """One curve of an XY plot: y against x, both picked from signals.

    kind: "line" (connected), "points" (markers only), "marker" (the live point: one
          big marker at the newest x, y — a state pick of one number each).
    """

    x: Pick
    y: Pick
    label: str = ""
    kind: Literal["line", "points", "marker"] = "line"
    dashed: bool = False


@dataclass(frozen=True)
class XYPlot:
    """y against x: a root locus with the current poles marked, a phase plane e-ė, a
    C-space path, an image-plane feature path, a static curve with a live marker.

    equal: equal axis scales (a locus, a workspace, an image plane); window_s: history
    picks cover the last ``window_s`` seconds (None: the page's plot window).
    """

    id: str
    title: str
    x_label: str
    x_unit: str
    y_label: str
    y_unit: str
    series: tuple[XYSeries, ...]
    equal: bool = False
    window_s: float | None = None

    def as_dict(self) -> dict[str, Any]:
        def pick(p: Pick) -> dict[str, Any]:
            return {"signal": p.signal, "index": list(p.index), "source": p.source,
                    "scale": p.scale}

        return {"id": self.id, "title": self.title, "kind": "xy",
                "x": {"label": self.x_label, "unit": self.x_unit},
                "y": {"label": self.y_label, "unit": self.y_unit},
                "equal": self.equal, "window_s": self.window_s,
                "series": [{"x": pick(s.x), "y": pick(s.y), "label": s.label,
                            "kind": s.kind, "dashed": s.dashed} for s in self.series]}


@dataclass(frozen=True)
class ImagePanel:
    """A small raster shown beside the plots, pushed when it changes (at most ``max_hz``).

    signal:   a state value (H, W) (grey or ``colormap`` heat map) or (H, W, 3) uint8 RGB.
    extent:   (x_min, x_max, y_min, y_max) of the raster in the overlay's units (the
              C-space square in degrees); row 0 is y_max (top), as an image is drawn.
    overlays: XY curves drawn into the raster (state picks in ``extent`` units): PRM
              samples and edges, a path, the start / goal / current markers.
    """

    id: str
    title: str
    signal: str
    extent: tuple[float, float, float, float] | None = None
    colormap: Literal["grey", "heat", "occupancy"] = "grey"
    overlays: tuple[XYSeries, ...] = ()
    max_hz: float = 5.0

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "title": self.title, "kind": "image", "signal": self.signal,
                "extent": None if self.extent is None else list(self.extent),
                "colormap": self.colormap, "max_hz": self.max_hz,
                "overlays": [o.label for o in self.overlays]}


@dataclass(frozen=True)
class MatrixPanel:
    """A live matrix or table with headers and units: R, T_0_n, J, the DH table.

    signal:     a state value (rows, cols); a per-joint signal's rows follow the robot.
    rows, cols: header labels (empty: numbered); ``col_units`` one unit per column
                (the DH table: deg, m, m, deg) and ``col_scale`` the factor from the
                signal's SI value to that unit (180/π for an angle); ``digits``
                significant digits (|x| below 1e-12 of the largest entry shows as 0).
    """

    id: str
    title: str
    signal: str
    rows: tuple[str, ...] = ()
    cols: tuple[str, ...] = ()
    col_units: tuple[str, ...] = ()
    col_scale: tuple[float, ...] = ()
    unit: str = ""
    digits: int = 4

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "title": self.title, "kind": "matrix", "signal": self.signal,
                "rows": list(self.rows), "cols": list(self.cols),
                "col_units": list(self.col_units), "col_scale": list(self.col_scale),
                "unit": self.unit, "digits": self.digits}


@dataclass(frozen=True)
class Action:
    """A button: a one-shot event such as "drop the load" or "step the set point"."""

    name: str
    label: str
    doc: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "label": self.label, "doc": self.doc}


@dataclass(frozen=True)
class Preset:
    """A whole situation from the lecture: every parameter at its default except
    ``values``, then t = 0 (`app.session.Session.preset`). ``text``: what to look for."""

    name: str
    values: Mapping[str, Any]
    text: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "values": dict(self.values), "text": self.text}


SceneKind = Literal["frame", "capsule", "sphere", "box", "ellipsoid", "arrow", "polyline",
                    "points", "plane", "frustum", "label", "mesh", "gizmo"]


@dataclass(frozen=True)
class SceneNode:
    """One thing the 3D view draws; its pose arrives every frame by ``name``.

    frame:     axes triad, ``size`` = axis length [m]; ``label`` drawn beside it and
               moving with it.
    capsule:   a link body along its local z axis from 0 to ``size[0]`` [m],
               radius ``size[1]`` [m].
    sphere:    radius ``size[0]``.
    box:       edge lengths ``size``.
    ellipsoid: unit sphere scaled by the pose's columns (pose given as 4x4 with
               the semi-axes in the rotation block).
    arrow:     from the pose's origin along its z column, whose length is the arrow's
               length [m] (the pose's rotation block may be scaled, as an ellipsoid's:
               `app.lab.scene.arrow_pose`); ``size[0]`` shaft radius [m]; ``dashed``
               (style "dashed"): a direction the arm cannot move in.
    polyline:  a line through points (M, 3) [m] in the node's frame: ``points`` if fixed,
               else the runtime's ``scene_data()[name]`` (a TCP trail, a path);
               ``size[0]`` line width [m].
    points:    a point cloud (M, 3) like polyline (a workspace sample, PRM samples);
               ``size[0]`` point size [m].
    plane:     a rectangle ``size`` = (width, height) [m] in the node's x-y plane
               (a wall, a table).
    frustum:   a camera: ``size`` = (vertical fov [rad], aspect w/h, depth [m]), looking
               along the node's +z (seed 001 App. B camera frame).
    label:     text at the node's origin; ``label`` is the text, or the runtime's
               ``scene_data()[name]`` (a str) when it changes (τ_i at a joint).
    mesh:      the mesh file ``mesh`` (a path under ``assets/``, GLB or STL, metres,
               in the node's frame), scaled by ``size`` (one number or three).
    gizmo:     a draggable transform bound to parameters (``binds``): dragging it is a
               validated `Session.set` of x, y, z [m] (and A, B, C [deg], seed 000
               eq. (2.12), when six names are bound); its pose follows the parameters.
               The bound values are coordinates in the node's frame: the runtime poses
               the node at that frame (the identity: the world), the web draws the
               gizmo at node pose @ bound pose (lengths in m, cm or mm, angles in deg
               or rad, as the bound parameters' units say).
    opacity:   1 solid, < 1 translucent (ghost arm).
    style:     "" or "dashed" (arrows, polylines), "highlight" (the ghost in use).
    """

    name: str
    kind: SceneKind
    size: tuple[float, ...] = (0.1,)
    color: tuple[int, int, int] = (200, 200, 200)
    opacity: float = 1.0
    label: str = ""
    points: tuple[tuple[float, float, float], ...] = ()
    mesh: str = ""
    binds: tuple[str, ...] = ()
    style: str = ""

    def __post_init__(self) -> None:
        if self.kind == "gizmo" and len(self.binds) not in (2, 3, 6):
            raise ValueError(f"gizmo {self.name!r}: bind 2 (x, y), 3 (x, y, z) or 6 "
                             f"(x, y, z, A, B, C) parameters, got {self.binds}")
        if self.kind == "mesh" and not self.mesh:
            raise ValueError(f"mesh node {self.name!r} names no mesh file")

    @property
    def dynamic(self) -> bool:
        """Geometry (not only the pose) comes from the runtime each frame (`scene_data`)."""
        return self.kind in ("polyline", "points") and not self.points or (
            self.kind == "label" and not self.label)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "size": list(self.size),
                "color": list(self.color), "opacity": self.opacity, "label": self.label,
                "points": [list(p) for p in self.points], "mesh": self.mesh,
                "binds": list(self.binds), "style": self.style}


@dataclass(frozen=True)
class Shape:
    """The robot a lab runs now, as far as the page's shape depends on it.

    n:      joints (None: the lab has no arm; only ``hidden`` applies).
    kinds:  "R"/"P" per joint.
    lower, upper: joint limits (n,) [rad or m].
    hidden: parameters that have no effect in the current situation (the FL poles while
            a PD runs): the page hides them and `app.session.Session.set` refuses them;
            signals named here have no meaning now (det J of a non-square Jacobian) or no
            data (a comparison loop switched off): they leave the shaped spec with their
            plot series and panels.
    robot:  the robot's name (refusals name it).
    drive:  False for a robot without a drive: units declared for the RV6 drive (V, V/rad,
            V s²/rad) become the torque units (`direct_drive_unit`); None: not an arm.
    units:  (signal, unit) pairs: a signal's unit for this robot where neither rule gives
            it; per-element units of per-joint signals then follow the kinds
            (`prismatic_unit`).

    Hashable: `LabSpec.shaped` keeps one shaped spec per shape.
    """

    n: int | None = None
    kinds: str = ""
    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()
    hidden: frozenset[str] = frozenset()
    robot: str = ""
    units: tuple[tuple[str, str], ...] = ()
    drive: bool | None = None

    @classmethod
    def of(cls, robot: Any, hidden: frozenset[str] | set[str] = frozenset(),
           units: Mapping[str, str] | None = None) -> Shape:
        """The shape of an `app.arm.robot.Robot` (anything with n, kinds, q_limits, name)."""
        lo, hi = robot.q_limits
        return cls(robot.n, robot.kinds, tuple(map(float, lo)), tuple(map(float, hi)),
                   frozenset(hidden), str(getattr(robot, "name", "")),
                   tuple(sorted((units or {}).items())), getattr(robot, "drive", None) is not None)

    def unit_for(self, signal: Signal) -> str:
        """The unit of ``signal`` (its revolute-joint unit, for a per-joint one) here."""
        unit = dict(self.units).get(signal.name)
        if unit is not None:
            return unit
        return direct_drive_unit(signal.unit) if self.drive is False else signal.unit

    def joint_unit(self, i: int, per_joint: PerJoint) -> tuple[str, float]:
        """(unit, slider units per SI unit) of joint i (0-based) for a per-joint param.

        >>> Shape(2, "RP", (-3.14, 0.0), (3.14, 0.5)).joint_unit(1, "position")
        ('cm', 100.0)
        """
        revolute = self.kinds[i] == "R"
        if per_joint == "rate":
            return ("deg/s", math.degrees(1.0)) if revolute else ("cm/s", 100.0)
        return ("deg", math.degrees(1.0)) if revolute else ("cm", 100.0)

    def describe(self) -> str:
        """'planar-2r has 2 joints: q1, q2' (for refusals)."""
        who = self.robot or "the robot"
        joints = ", ".join(f"q{i + 1}" for i in range(self.n or 0))
        return f"{who} has {self.n} joint{'s' if self.n != 1 else ''}: {joints}"


@dataclass(frozen=True)
class LabSpec:
    """Everything a lab page shows, and how to build its running model.

    id:       URL id, e.g. "reference-model".
    title:    page title.
    section:  the lecture sections it makes tangible ("Seed 000 §5.1").
    summary:  one line for the landing card: what you will see.
    text:     the markdown shown beside the scene (the equation in play); maths as
              LaTeX between ``$...$`` (inline) or ``$$...$$`` (display, with its
              equation number as ``\\tag{5.11}``), typeset by the page.
    params, signals, actions: what the page exposes.
    plots:    time plots (`Plot`) and XY plots (`XYPlot`), in page order.
    panels:   images (`ImagePanel`) and live matrices / tables (`MatrixPanel`).
    tasks:    the "what to try" list beside the controls, one short line each.
    presets:  the lecture's situations (`Preset`); a mapping {name: values} is accepted
              and turned into presets.
    build:    ``build(params) -> runtime`` (see app.session for the protocol).
    n_max:    joints of the largest robot the spec is written for (per-joint signals and
              plots are declared for it and cut by `shaped`).
    shape:    the `Shape` a shaped spec was made for (None: the full spec); ``full`` is
              then the spec it was cut from.
    """

    id: str
    title: str
    section: str
    summary: str
    text: str
    params: tuple[Param, ...]
    signals: tuple[Signal, ...]
    plots: tuple[Plot | XYPlot, ...] = ()
    actions: tuple[Action, ...] = ()
    build: Callable[[Mapping[str, Any]], Any] | None = field(default=None, repr=False)
    presets: tuple[Preset, ...] | Mapping[str, Mapping[str, Any]] = ()
    panels: tuple[ImagePanel | MatrixPanel, ...] = ()
    tasks: tuple[str, ...] = ()
    n_max: int = 6
    shape: Shape | None = field(default=None, compare=False)
    parent: LabSpec | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.presets, Mapping):
            object.__setattr__(self, "presets", tuple(
                Preset(name, dict(values)) for name, values in self.presets.items()))
        if self.parent is not None:
            return  # a shaped copy: its full spec was checked
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"{self.id}: two parameters share a name")
        for preset in self.presets:
            unknown = set(preset.values) - set(names)
            if unknown:
                raise ValueError(f"{self.id}: preset {preset.name!r} names unknown "
                                 f"parameters {sorted(unknown)}")
        for p in self.params:  # an implied value is a value like any other
            unknown = {x for hidden in p.hides.values() for x in hidden} - set(names)
            if unknown:
                raise ValueError(f"{self.id}: {p.name} hides unknown parameters {sorted(unknown)}")
            for option, values in p.implies.items():
                for other, value in values.items():
                    try:
                        self.param(other).validate(value)
                    except ParamError as exc:
                        raise ValueError(f"{self.id}: {p.name} = {option!r} implies a bad "
                                         f"value: {exc}") from None

    @property
    def full(self) -> LabSpec:
        """The spec for the largest robot (self unless this one is shaped)."""
        return self.parent if self.parent is not None else self

    def has(self, name: str) -> bool:
        return any(p.name == name for p in self.params)

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        shown = name if isinstance(name, str) and len(name) <= EXCERPT else excerpt(name)
        raise ParamError(shown, f"unknown parameter; {self.id} has "
                                f"{[p.name for p in self.params]}")

    def preset(self, name: str) -> Preset:
        for p in self.presets:
            if p.name == name:
                return p
        raise ParamError("preset", f"unknown preset {excerpt(name)}; {self.id} has "
                                   f"{[p.name for p in self.presets]}")

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def validate(self, changes: Mapping[str, Any], current: Mapping[str, Any]) -> dict[str, Any]:
        """All of ``changes`` validated, or `ParamError` for the first bad one (nothing kept).

        A choice switched to an option with ``implies`` brings those values along,
        unless ``changes`` names them too; an implied parameter this (shaped) spec does
        not show (a joint the robot lacks) is checked against the full spec.
        """
        if not isinstance(changes, Mapping):
            raise ParamError("params", f"expected an object of name: value, got "
                                       f"{excerpt(changes)}")
        out = dict(current)
        for name, value in changes.items():
            out[name] = self.param(str(name)).validate(value)
        for name in changes:
            p = self.param(str(name))
            for other, value in p.implies.get(out[name], {}).items():
                if other not in changes:
                    spec = self if self.has(other) else self.full
                    out[other] = spec.param(other).validate(value)
        return out

    def hidden(self, params: Mapping[str, Any]) -> frozenset[str]:
        """The parameters the chosen options hide (`Param.hides`) for ``params``.

        >>> spec = LabSpec("x", "", "", "", "", (Param("law", "", "", 0, 0, 0, "PD",
        ...     kind="choice", options=("PD", "FL"), hides={"FL": ("K",)}),
        ...     Param("K", "K", "", 0, 1, 0.1, 0.5)), ())
        >>> sorted(spec.hidden({"law": "FL"})), sorted(spec.hidden({"law": "PD"}))
        (['K'], [])
        >>> switch = Param("each", "per joint", "", 0, 1, 1, False, kind="bool",
        ...                hides={False: ("K1",), True: ("K",)})
        >>> ks = (Param("K", "K", "", 0, 1, 0.1, 0.5), Param("K1", "K1", "", 0, 1, 0.1, 0.5))
        >>> sorted(LabSpec("y", "", "", "", "", (switch, *ks), ()).hidden({"each": True}))
        ['K']
        """
        return frozenset(x for p in self.params if p.hides
                         for x in p.hides.get(params.get(p.name), ()))

    def signal_names(self) -> list[str]:
        """The recorded signals (``record``), in spec order."""
        return [s.name for s in self.signals if s.record]

    def signal(self, name: str) -> Signal:
        for s in self.signals:
            if s.name == name:
                return s
        raise ParamError(name, f"unknown signal; {self.id} has {self.signal_names()}")

    def shaped(self, shape: Shape) -> LabSpec:
        """This spec sized for the robot in use (`app.lab.shape.shape_spec`), one per shape.

        >>> spec = LabSpec("x", "X", "", "", "", (
        ...     Param("q1", "q1", "deg", -180, 180, 1, 0, joint=1, per_joint="position"),
        ...     Param("q3", "q3", "deg", -180, 180, 1, 0, joint=3, per_joint="position")),
        ...     (Signal("q", "rad", (3,), per_joint=True),),
        ...     (Plot("q3", "Joint 3", "rad", (Series("q", 2),)),), n_max=3)
        >>> s = spec.shaped(Shape(2, "PR", (0.0, -1.0), (0.5, 1.0)))
        >>> [(p.name, p.unit, p.max) for p in s.params], s.signals[0].shape, s.plots
        ([('q1', 'cm', 50.0)], (2,), ())
        >>> s.signals[0].units, s.full is spec, spec.shaped(s.shape) is s
        (('m', 'rad'), True, True)
        """
        from app.lab.shape import shape_spec

        full = self.full
        cache = full.__dict__.setdefault("_shaped", {})
        out = cache.get(shape)
        if out is None:
            out = cache[shape] = shape_spec(full, shape)
        return out

    def as_dict(self) -> dict[str, Any]:
        shape = None if self.shape is None else {
            "n": self.shape.n, "kinds": self.shape.kinds, "robot": self.shape.robot,
            "hidden": sorted(self.shape.hidden)}
        return {
            "id": self.id, "title": self.title, "section": self.section,
            "summary": self.summary, "text": self.text,
            "params": [p.as_dict() for p in self.params],
            "signals": [s.as_dict() for s in self.signals],
            "plots": [p.as_dict() for p in self.plots],
            "panels": [p.as_dict() for p in self.panels],
            "actions": [a.as_dict() for a in self.actions],
            "presets": {p.name: dict(p.values) for p in self.presets},
            "preset_text": {p.name: p.text for p in self.presets if p.text},
            "tasks": list(self.tasks),
            "shape": shape,
        }
