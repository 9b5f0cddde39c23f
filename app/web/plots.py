"""Live uPlot charts of a lab's signals, from `Plot` specs and session history.

One chart per `Plot`: x is simulated time [s], one curve per `Series`
(element ``index`` of signal ``signal``); reference curves (``dashed``) are
drawn dashed. `plot_arrays` cuts the recorded history to the chart's
columns; the chart gets only the last ``window`` seconds, decimated to a few
hundred points, a few times a second: what the eye can use, not what the
1 kHz loop records.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.sim.spec import Plot

__all__ = ["PALETTE", "plot_arrays", "plot_signals", "uplot_config"]

PALETTE = ("#1c7ed6", "#e8590c", "#2f9e44", "#ae3ec9", "#f08c00", "#0c8599", "#c2255c",
           "#5c7cfa")


def plot_signals(plots: Sequence[Plot]) -> list[str]:
    """The signal names the plots need, each once, in order."""
    names: list[str] = []
    for p in plots:
        for s in p.series:
            if s.signal not in names:
                names.append(s.signal)
    return names


def uplot_config(plot: Plot) -> dict[str, Any]:
    """Keyword arguments for ``gui.add_uplot`` besides ``data``."""
    series: list[dict[str, Any]] = [{"label": "t [s]"}]
    for k, s in enumerate(plot.series):
        label = s.label or (s.signal if s.index is None else f"{s.signal}[{s.index + 1}]")
        cfg: dict[str, Any] = {"label": label, "stroke": PALETTE[k % len(PALETTE)],
                               "width": 1.5, "spanGaps": False}
        if s.dashed:
            cfg["dash"] = [6, 4]
        series.append(cfg)
    return {
        "series": tuple(series),
        "title": f"{plot.title} [{plot.unit}]" if plot.unit else plot.title,
        "scales": {"x": {"time": False}},
        "axes": ({"label": "t [s]"}, {"label": plot.unit or ""}),
        "legend": {"show": True},
        "aspect": 1.6,
    }


def _column(values: Sequence[Any], index: int | None) -> np.ndarray:
    if not len(values):
        return np.zeros(0)
    if index is None:
        arr = np.asarray(values, dtype=float)
        return arr if arr.ndim == 1 else arr.reshape(len(values), -1)[:, 0]
    arr = np.asarray(values, dtype=float).reshape(len(values), -1)
    return arr[:, index] if index < arr.shape[1] else np.full(len(values), np.nan)


def plot_arrays(plot: Plot, history: Mapping[str, Sequence[Any]]) -> tuple[np.ndarray, ...]:
    """(t, y_1, ..., y_k) float arrays of equal length for one chart.

    >>> from app.sim.spec import Series
    >>> p = Plot("q", "joint 1", "rad", (Series("q", 0), Series("q_ref", 0, dashed=True)))
    >>> h = {"t": [0.0, 0.1], "q": [[0.0, 1.0], [0.5, 1.0]], "q_ref": [[0.1, 0], [0.6, 0]]}
    >>> [a.tolist() for a in plot_arrays(p, h)]
    [[0.0, 0.1], [0.0, 0.5], [0.1, 0.6]]
    """
    t = np.asarray(history.get("t", ()), dtype=float)
    cols = [t]
    for s in plot.series:
        y = _column(history.get(s.signal, ()), s.index)
        if len(y) != len(t):
            y = np.full(len(t), np.nan)
        cols.append(y)
    return tuple(cols)
