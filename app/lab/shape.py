"""A lab spec sized for the robot in use: `shape_spec(spec, shape)` (`LabSpec.shaped`).

A spec is written once for the largest robot the lab offers (``spec.n_max``
joints). For the robot in use (`app.lab.spec.Shape`):

- parameters of joints it does not have (``joint > n``) and ``hidden`` ones go, and so
  do ``hidden`` signals (det J of a robot whose task Jacobian is not square) with
  their plot series and panels;
  a per-joint position slider takes the joint's unit (deg for a revolute joint,
  cm for a prismatic one) and its range (the joint limits); a "rate" slider its
  unit; an "index" parameter (which joint) runs up to n;
- per-joint signals are cut to n along their joint axis, with one unit per joint
  (rad / m, N m / N: `app.lab.spec.prismatic_unit`) and the robot's own unit where
  the spec names one for it (``shape.units``: U_s in V or τ in N m);
- time-plot series of joints it does not have go (a chart with a series of
  nothing but NaN draws nothing at all in uPlot: its auto range is NaN), and so do
  series of a signal named in ``hidden`` (a comparison loop switched off: the signal
  itself goes too); a plot with none left goes; a plot in its signals' unit takes
  their shaped unit, a plot in degrees (deg/s) shows a prismatic joint in cm (cm/s),
  and series in different units are split into sibling plots (one unit per plot); XY
  series picking a missing joint go;
- a matrix panel of a per-joint signal keeps the row (or column) headers of the
  joints the robot has.

>>> from app.lab.spec import LabSpec, Param, Plot, Series, Shape, Signal
>>> spec = LabSpec("x", "X", "", "", "", (Param("j", "joint", "", 0, 6, 1, 0, kind="int",
...     per_joint="index"),), (Signal("q", "rad", (6,), per_joint=True),),
...     (Plot("q", "q", "deg", tuple(Series("q", i) for i in range(6)), 57.29577951308232),))
>>> s = shape_spec(spec, Shape(3, "RRP", (-1.0,) * 3, (1.0,) * 3))
>>> s.param("j").max, [(p.id, p.unit, len(p.series)) for p in s.plots]
(3, [('q', 'deg', 2), ('q_cm', 'cm', 1)])
"""

from __future__ import annotations

import math
from dataclasses import replace

from app.lab.spec import (
    LabSpec,
    MatrixPanel,
    Param,
    Pick,
    Plot,
    Series,
    Shape,
    Signal,
    XYPlot,
    prismatic_unit,
)

__all__ = ["shape_spec"]

DEG = math.degrees(1.0)


def shape_spec(spec: LabSpec, shape: Shape) -> LabSpec:
    """``spec`` sized for ``shape`` (see the module docstring); ``spec`` is a full spec."""
    params = tuple(p for p in (_param(p, shape) for p in spec.params) if p is not None)
    signals = tuple(_signal(s, shape, spec.n_max) for s in spec.signals
                    if s.name not in shape.hidden)
    by_name = {s.name: s for s in signals}
    declared = {s.name: s for s in spec.signals}
    plots: list[Plot | XYPlot] = []
    for plot in spec.plots:
        plots += _plot(plot, by_name, declared, shape)
    panels = tuple(_panel(p, by_name) for p in spec.panels if p.signal not in shape.hidden)
    return replace(spec, params=params, signals=signals, plots=tuple(plots), panels=panels,
                   shape=shape, parent=spec)


def _param(p: Param, shape: Shape) -> Param | None:
    if p.name in shape.hidden:
        return None
    n = shape.n
    if n is None:
        return p
    if p.joint is not None and p.joint > n:
        return None
    if p.per_joint == "index":
        return replace(p, max=n, default=min(p.default, n))
    if p.per_joint and p.joint is not None:
        i = p.joint - 1
        unit, k = shape.joint_unit(i, p.per_joint)
        if p.per_joint == "position" and i < len(shape.lower):
            lo, hi = round(shape.lower[i] * k, 6), round(shape.upper[i] * k, 6)
            return replace(p, unit=unit, min=lo, max=hi,
                           default=min(max(float(p.default), lo), hi))
        return replace(p, unit=unit)
    return p


def _signal(s: Signal, shape: Shape, n_max: int) -> Signal:
    unit = shape.unit_for(s)
    if shape.n is None or not s.per_joint or not s.shape:
        return s if unit == s.unit else replace(s, unit=unit)
    n = shape.n
    dims = list(s.shape)
    dims[s.joint_axis] = dims[s.joint_axis] - n_max + n
    units = tuple(unit if k == "R" else prismatic_unit(unit) for k in shape.kinds[:n]) \
        if s.joint_axis == 0 else ()
    return replace(s, shape=tuple(dims), unit=unit, units=units)


def _kept(index: int | None, s: Signal | None) -> bool:
    """Does element ``index`` (first axis) of ``s`` exist for this robot?"""
    return s is None or index is None or not s.shape or index < s.shape[0]


def _plot(plot: Plot | XYPlot, signals: dict[str, Signal], declared: dict[str, Signal],
          shape: Shape) -> list[Plot | XYPlot]:
    if isinstance(plot, XYPlot):
        def keeps(pick: Pick) -> bool:
            if pick.signal in shape.hidden:
                return False
            s = signals.get(pick.signal)
            return pick.signal not in shape.hidden and (
                not pick.index or s is None or not s.per_joint or s.joint_axis != 0
                or _kept(pick.index[0], s))
        series = tuple(x for x in plot.series if keeps(x.x) and keeps(x.y))
        return [replace(plot, series=series)] if series else []
    series = tuple(x for x in plot.series if x.signal not in shape.hidden
                   and _kept(x.index, signals.get(x.signal)))
    if not series:
        return []
    follows = plot.scale == 1.0 and all(
        x.signal in declared and declared[x.signal].unit == plot.unit for x in series)
    in_degrees = plot.unit in ("deg", "deg/s") and abs(plot.scale - DEG) < 1e-9

    def unit(x: Series) -> tuple[str, float]:
        """(unit, scale) this series is drawn in."""
        s = signals.get(x.signal)
        prismatic = (shape.n is not None and s is not None and s.per_joint
                     and s.joint_axis == 0 and x.index is not None and shape.kinds[x.index] == "P")
        if follows and s is not None:
            return s.unit_of(x.index or 0), 1.0
        if in_degrees and prismatic:
            return prismatic_unit(plot.unit), 100.0
        return plot.unit, plot.scale

    groups: dict[tuple[str, float], list[Series]] = {}
    for x in series:
        groups.setdefault(unit(x), []).append(x)
    out: list[Plot | XYPlot] = []
    for k, ((u, scale), members) in enumerate(groups.items()):
        extra = {} if k == 0 else {"id": f"{plot.id}_{u}", "title": f"{plot.title} ({u})"}
        out.append(replace(plot, unit=u, scale=scale, series=tuple(members), **extra))
    return out


def _panel(panel, signals: dict[str, Signal]):
    if not isinstance(panel, MatrixPanel):
        return panel
    s = signals.get(panel.signal)
    if s is None or not s.per_joint or len(s.shape) < 2:
        return panel
    size = s.shape[s.joint_axis]
    if s.joint_axis == 0 and panel.rows:
        return replace(panel, rows=panel.rows[:size])
    if s.joint_axis == 1 and panel.cols:
        return replace(panel, cols=panel.cols[:size], col_units=panel.col_units[:size],
                       col_scale=panel.col_scale[:size])
    return panel
