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

from app.lab.spec import Plot

__all__ = ["PADDING_PX", "PALETTE", "PLOT_HEIGHT_PX", "history_arrays", "plot_arrays",
           "plot_signals", "uplot_config"]

PLOT_HEIGHT_PX = 190  # a time plot in the experiment panel: several fit beside the scene
#: a chart's padding (top, right, bottom, left) [px]: viser's default top padding of 0
#: cuts the label of a tick at the top of the y axis in half
PADDING_PX = (10, 24, 0, 0)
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
        "axes": ({"label": "t [s]"}, {"label": (f"log₁₀ ({plot.unit})" if plot.unit else "log₁₀")
                                      if plot.log else plot.unit or ""}),
        "legend": {"show": True, "live": False},
        "height": PLOT_HEIGHT_PX,
        "padding": PADDING_PX,
    }


def _signal_arrays(history: Mapping[str, Sequence[Any]], names: Sequence[str]
                   ) -> dict[str, np.ndarray]:
    out = {}
    for name in names:
        values = history.get(name, ())
        try:
            arr = np.asarray(values, dtype=float)
        except (TypeError, ValueError):  # ragged or None entries
            arr = np.asarray([np.nan if v is None else v for v in values], dtype=float)
        out[name] = arr.reshape(len(values), -1) if len(values) else np.zeros((0, 1))
    return out


def plot_arrays(plot: Plot, history: Mapping[str, Sequence[Any]],
                arrays: Mapping[str, np.ndarray] | None = None) -> tuple[np.ndarray, ...]:
    """(t, y_1, ..., y_k) float arrays of equal length for one chart.

    ``arrays`` (signal -> (M, k) array) lets several charts share one conversion
    of the history's nested lists.

    >>> from app.lab.spec import Series
    >>> p = Plot("q", "joint 1", "rad", (Series("q", 0), Series("q_ref", 0, dashed=True)))
    >>> h = {"t": [0.0, 0.1], "q": [[0.0, 1.0], [0.5, 1.0]], "q_ref": [[0.1, 0], [0.6, 0]]}
    >>> [a.tolist() for a in plot_arrays(p, h)]
    [[0.0, 0.1], [0.0, 0.5], [0.1, 0.6]]
    """
    if arrays is None:
        arrays = history_arrays(history, [s.signal for s in plot.series])
    t = np.asarray(history.get("t", ()), dtype=float)
    cols = [t]
    for s in plot.series:
        a = arrays.get(s.signal)
        k = 0 if s.index is None else s.index
        if a is None or a.shape[0] != len(t) or k >= a.shape[1]:
            cols.append(np.full(len(t), np.nan))
        else:
            col = a[:, k] * plot.scale if plot.scale != 1.0 else a[:, k]
            if plot.log:  # decades: the exponent, readable on a plain axis
                with np.errstate(divide="ignore", invalid="ignore"):
                    col = np.where(col > 0.0, np.log10(col), np.nan)
            cols.append(col)
    return tuple(cols)


def history_arrays(history: Mapping[str, Sequence[Any]], names: Sequence[str]
                   ) -> dict[str, np.ndarray]:
    """Each named signal of a history as a float (M, k) array (scalars: k = 1)."""
    return _signal_arrays(history, names)
