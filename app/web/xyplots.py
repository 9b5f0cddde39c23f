"""XY charts (`XYPlot`): y against x, drawn by uPlot in its scatter mode (mode 2).

A root locus (one line per branch over the gain range, the current poles as big
markers), a phase plane e-ė, a C-space path, an image-plane feature path, a
static curve with a live marker. uPlot's mode 2 takes one (xs, ys) pair per
series; viser's chart widget reads the x range of its first column, so that
column carries the x extent of the data (two numbers).

Per `XYSeries` kind: "line" a connected curve, "points" small rings, "marker"
big rings (the live point: the last sample of a history pick, or every number of
a state pick: the current poles). uPlot's scatter mode draws no point markers
without a JavaScript path builder (it has no index window in mode 2), so a ring
is a short polyline sized in pixels of the chart (`MARKER_PX`, `POINT_PX`),
the rings of a series separated by gaps (null: those columns go as plain lists) and
laid out left to right so uPlot's gap clipping hides only what lies between them
(`_rings`).
Both axis ranges are set here (so a ring's size in data units is known): rounded
outward to a few steps of the data's extent, they change only when the data
leaves them (a changed range is a new chart options message: viser redraws the
chart). ``equal`` plots have the same length per unit on both axes (x spans
`EQUAL_RATIO` times the y span, as the plot area is wider than high).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.lab.spec import Pick, XYPlot
from app.web.plots import PADDING_PX, PALETTE

__all__ = ["EQUAL_RATIO", "XY_HEIGHT_PX", "xy_blank", "xy_config", "xy_data", "xy_signals",
           "xy_window"]

_FACETS = [{"scale": "x", "auto": True}, {"scale": "y", "auto": True}]
XY_HEIGHT_PX = 300
MARKER_PX, POINT_PX = 7.0, 3.0  # ring radii [px]
MAX_RINGS = 100  # rings of a series at most (uPlot thins past 4 samples per pixel column)
#: a chart's plot area inside its axes in the experiment panel [px] (uPlot's bbox at the
#: panel's width and XY_HEIGHT_PX, measured in Chromium)
AREA_PX = (318.0, 210.0)
#: x span / y span of an equal plot, so a unit is as long on both axes
EQUAL_RATIO = AREA_PX[0] / AREA_PX[1]


def xy_signals(plot: XYPlot, source: str) -> list[str]:
    """The signal names the plot's ``source`` ("history" or "state") picks read."""
    out: list[str] = []
    for s in plot.series:
        for p in (s.x, s.y):
            if p.source == source and p.signal not in out:
                out.append(p.signal)
    return out


def _label(text: str, unit: str) -> str:
    return f"{text} [{unit}]" if unit else text


def xy_config(plot: XYPlot) -> dict[str, Any]:
    """Keyword arguments for ``gui.add_uplot`` besides ``data`` (see `xy_blank`)."""
    series: list[dict[str, Any]] = [{"label": _label(plot.x_label, plot.x_unit)}]
    for k, s in enumerate(plot.series):
        color = PALETTE[k % len(PALETTE)]
        cfg: dict[str, Any] = {"label": s.label or s.y.signal, "facets": _FACETS}
        width = {"line": 1.5, "points": 1.5, "marker": 3.0}[s.kind]
        cfg.update(stroke=color, width=width, points={"show": False}, spanGaps=False)
        if s.dashed:
            cfg["dash"] = [6, 4]
        series.append(cfg)
    return {
        "series": tuple(series),
        "mode": 2,
        "title": plot.title,
        "scales": {"x": {"time": False, "auto": True}, "y": {"auto": True}},
        "axes": ({"label": _label(plot.x_label, plot.x_unit)},
                 {"label": _label(plot.y_label, plot.y_unit)}),
        "legend": {"show": True, "live": False},
        "cursor": {"drag": {"x": False, "y": False}},
        "height": XY_HEIGHT_PX,
        "padding": PADDING_PX,
    }


def xy_blank(plot: XYPlot) -> tuple[np.ndarray, ...]:
    """Data the chart is created with (viser checks for equal-length 1-D columns)."""
    return (np.array([0.0, 1.0]),) + tuple(np.full(2, np.nan) for _ in plot.series)


def _take(pick: Pick, state: Mapping[str, Any], history: Mapping[str, np.ndarray]
          ) -> np.ndarray:
    if pick.source == "history":
        value = history.get(pick.signal)
        if value is None or not len(value):
            return np.zeros(0)
    else:
        if pick.signal not in state:
            return np.zeros(0)
        try:
            value = np.asarray(state[pick.signal], dtype=float)
        except (TypeError, ValueError):
            return np.zeros(0)
    try:
        return np.asarray(pick.take(value), dtype=np.float64).ravel()
    except IndexError:  # the signal is smaller than the spec says (a smaller robot)
        return np.zeros(0)


def xy_data(plot: XYPlot, state: Mapping[str, Any], history: Mapping[str, np.ndarray]
            ) -> tuple[tuple, dict[str, Any] | None]:
    """(data, scales) of one chart: data = (x range (2,), (xs, ys) per series), the
    non-finite pairs left out, points and markers as rings (lists with None gaps);
    scales: both axis ranges (uPlot scale options).

    ``state``: the session's state; ``history``: float arrays by signal over the
    plot's window (`app.session.Session.history_arrays`).

    >>> from app.lab.spec import XYSeries
    >>> p = XYPlot("pp", "phase plane", "e", "rad", "ė", "rad/s", (
    ...     XYSeries(Pick("e"), Pick("ed")), XYSeries(Pick("e"), Pick("ed"), kind="marker")))
    >>> data, scales = xy_data(p, {}, {"e": np.array([0.0, 1.0, 2.0]),
    ...                                 "ed": np.array([1.0, np.nan, 3.0])})
    >>> [a.tolist() for a in data[1]], data[0].tolist(), scales["y"]["range"]
    ([[0.0, 2.0], [1.0, 3.0]], [-0.5, 2.5], [0.5, 3.5])
    >>> ring_x, ring_y = data[2]  # the live marker: a ring about the last sample (2, 3)
    >>> round((min(ring_x) + max(ring_x)) / 2, 9), round(max(ring_y) - 3.0, 3)
    (2.0, 0.1)
    """
    cols: list[tuple[np.ndarray, np.ndarray]] = []
    for s in plot.series:
        x, y = _take(s.x, state, history), _take(s.y, state, history)
        n = min(len(x), len(y))
        x, y = x[:n], y[:n]
        if s.kind == "marker" and (s.x.source == "history" or s.y.source == "history"):
            x, y = x[-1:], y[-1:]
        ok = np.isfinite(x) & np.isfinite(y)
        cols.append((np.ascontiguousarray(x[ok]), np.ascontiguousarray(y[ok])))
    xs = np.concatenate([c[0] for c in cols]) if cols else np.zeros(0)
    ys = np.concatenate([c[1] for c in cols]) if cols else np.zeros(0)
    box = _square(xs, ys, EQUAL_RATIO) if plot.equal else (*_range(xs), *_range(ys))
    scales = {"x": {"time": False, "auto": False, "range": list(box[:2])},
              "y": {"auto": False, "range": list(box[2:])}}
    rx, ry = (box[1] - box[0]) / AREA_PX[0], (box[3] - box[2]) / AREA_PX[1]  # units per px
    out: list[tuple] = []
    for s, (x, y) in zip(plot.series, cols, strict=True):
        if s.kind == "line":
            out.append((x, y))
        else:
            r = MARKER_PX if s.kind == "marker" else POINT_PX
            out.append(_rings(x, y, r * rx, r * ry, 12 if s.kind == "marker" else 6))
    return (np.array(box[:2]), *out), scales


def _range(v: np.ndarray) -> tuple[float, float]:
    """An axis range about the values: 5 % margin, rounded outward to a fifth of a
    rounded span (a constant: +-10 % of it, at least 1e-6).

    >>> _range(np.array([0.13, 0.91])), _range(np.array([2.0, 2.0]))
    ((0.0, 1.0), (1.7, 2.3))
    """
    if not len(v):
        return (0.0, 1.0)
    lo, hi = float(v.min()), float(v.max())
    if hi - lo < 1e-12 * max(1.0, abs(lo)):
        half = max(0.1 * abs(lo), 1e-6)
        lo, hi = lo - half, hi + half
    pad = 0.05 * (hi - lo)
    step = _nice((hi - lo + 2 * pad) / 5.0)
    return (float(f"{math.floor((lo - pad) / step) * step:.12g}"),
            float(f"{math.ceil((hi + pad) / step) * step:.12g}"))


def _rings(x: np.ndarray, y: np.ndarray, rx: float, ry: float, sides: int
           ) -> tuple[list, list]:
    """Rings of ``sides`` corners about each point, radii rx, ry in data units, with a
    None (a gap) between rings: plain lists for the wire.

    uPlot hides a gap by clipping away the x band from the sample before it to the
    sample after it, and it thins a series of more than 4 samples per pixel column as
    if x rose: so the rings go left to right (sorted by x), each from its leftmost
    point once round and on to its rightmost point (the band between two rings is the
    empty space between them), and at most `MAX_RINGS` of them (evenly picked, the last
    one kept: a history of hundreds of samples).

    >>> xs, ys = _rings(np.array([5.0, 1.0]), np.array([0.0, 0.0]), 1.0, 1.0, 4)
    >>> [v if v is None else round(v, 6) + 0.0 for v in xs]
    [0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0, None, 4.0, 5.0, 6.0, 5.0, 4.0, 5.0, 6.0]
    """
    if len(x) > MAX_RINGS:
        keep = np.unique(np.linspace(0, len(x) - 1, MAX_RINGS).round().astype(int))
        x, y = x[keep], y[keep]
    order = np.argsort(x, kind="stable")
    t = math.pi + np.linspace(0.0, 3.0 * math.pi, (3 * sides) // 2 + 1)
    cx, cy = np.cos(t) * rx, np.sin(t) * ry
    out_x: list = []
    out_y: list = []
    for px, py in zip(x[order].tolist(), y[order].tolist(), strict=True):
        if out_x:
            out_x.append(None)
            out_y.append(None)
        out_x += (px + cx).tolist()
        out_y += (py + cy).tolist()
    return out_x, out_y


def _nice(h: float) -> float:
    """The smallest of 1, 1.25, 2, 2.5, 5 (x 10^k) >= h."""
    e = math.floor(math.log10(h))
    for m in (1.0, 1.25, 2.0, 2.5, 5.0, 10.0):
        if m * 10.0 ** e >= h * (1 - 1e-12):
            return m * 10.0 ** e
    return 10.0 ** (e + 1)


def _square(xs: np.ndarray, ys: np.ndarray, ratio: float = 1.0
            ) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) of a box around the points with 8 % margin whose x span is
    ``ratio`` times its y span; its half height a rounded size and its centre on a
    quarter of that (so it rarely moves).

    >>> _square(np.array([-3.0, -1.0]), np.array([-2.0, 2.0]))
    (-4.375, 0.625, -2.5, 2.5)
    """
    if not len(xs):
        return (-ratio, ratio, -1.0, 1.0)
    lo_x, hi_x, lo_y, hi_y = xs.min(), xs.max(), ys.min(), ys.max()
    h = _nice(max((hi_x - lo_x) / ratio, hi_y - lo_y, 1e-9) * 0.54)
    q = h / 4.0
    cx, cy = round((lo_x + hi_x) / 2 / q) * q, round((lo_y + hi_y) / 2 / q) * q
    while cx - ratio * h > lo_x or cx + ratio * h < hi_x or cy - h > lo_y or cy + h < hi_y:
        h = _nice(h * 1.01)
    return (float(cx - ratio * h), float(cx + ratio * h), float(cy - h), float(cy + h))


def xy_window(plot: XYPlot, default_s: float) -> float:
    """Seconds of history the plot's history picks cover."""
    return float(plot.window_s) if plot.window_s is not None else float(default_s)
