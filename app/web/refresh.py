"""What a tab's plot-rate refresh shows, computed once per session for all its tabs.

`Content` is built from a session's (shaped) spec. Each refresh it says which
history it needs (`Content.requests`), and turns the session's state and that
history into a `Bundle`: the data of every time and XY plot, the tables of the
matrix panels, the pictures of the image panels that are due (on change, at
most their ``max_hz``), the live numbers, the status line, the parameter values
and the preset in force. A lab without XY plots, images or matrices pays
nothing for them; a table, or an XY plot of state picks only (a root locus), is
computed again only when its signals changed (the same object goes out again
otherwise, and a tab sends nothing for it: `app.web.experiment`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.lab.spec import ImagePanel, LabSpec, MatrixPanel, Plot, XYPlot
from app.web.images import ImageFeed
from app.web.matrices import matrix_html
from app.web.numbers import numbers_html
from app.web.plots import history_arrays, plot_arrays, plot_signals
from app.web.xyplots import xy_data, xy_signals, xy_window

__all__ = ["Bundle", "Content"]


@dataclass
class Bundle:
    """One refresh. ``plots``: per spec plot its data; ``scales``: per plot the axis
    ranges of an equal XY plot (else None); ``panels``: per spec panel a matrix's
    HTML, an image (H, W, 3) uint8, or None (no new picture)."""

    plots: list[tuple] | None
    scales: list[dict[str, Any] | None]
    panels: list[str | np.ndarray | None]
    numbers: str
    status: tuple[float, bool, bool, float]
    params: dict[str, Any]
    preset: tuple[str | None, bool]


class Content:
    """The refresh of one spec (rebuilt when a session's shaped spec changes)."""

    def __init__(self, spec: LabSpec, window_s: float, points: int) -> None:
        self.spec = spec
        self.window_s = float(window_s)
        self.points = int(points)
        self.time_plots = [p for p in spec.plots if isinstance(p, Plot)]
        self.xy_plots = [p for p in spec.plots if isinstance(p, XYPlot)]
        self.time_names = plot_signals(self.time_plots)
        # XY history picks, grouped by the window they cover
        self.xy_windows: dict[float, list[str]] = {}
        for p in self.xy_plots:
            names = self.xy_windows.setdefault(xy_window(p, window_s), [])
            names += [n for n in xy_signals(p, "history") if n not in names]
        self.xy_windows = {w: n for w, n in self.xy_windows.items() if n}
        self.feeds = {i: ImageFeed(p) for i, p in enumerate(spec.panels)
                      if isinstance(p, ImagePanel)}
        shown = {p.signal for p in spec.panels}  # a panel's signal is not repeated below
        self.number_signals = tuple(s for s in spec.signals if s.name not in shown)
        # per XY plot of state picks only, and per matrix panel: (inputs, output) last made
        self._xy_state = {i: [n for n in xy_signals(p, "state")] for i, p in enumerate(spec.plots)
                          if isinstance(p, XYPlot) and not xy_signals(p, "history")}
        self._made: dict[tuple[str, int], tuple[list, Any]] = {}

    def _cached(self, key: tuple[str, int], inputs: list, make) -> Any:
        """``make()``, or what it made last time for equal ``inputs`` (the same object)."""
        last = self._made.get(key)
        if last is not None and last[0] == inputs:
            return last[1]
        out = make()
        self._made[key] = (inputs, out)
        return out

    def requests(self) -> list[tuple[list[str], float]]:
        """(signal names, seconds back) of every history read this refresh needs; the
        first is the time plots' (empty names: no time plots)."""
        return [(self.time_names, self.window_s)] + [(names, w) for w, names in
                                                     self.xy_windows.items()]

    def bundle(self, state: Mapping[str, Any], params: Mapping[str, Any],
               histories: Sequence[Mapping[str, np.ndarray] | None],
               status: tuple[float, bool, bool, float],
               preset: tuple[str | None, bool]) -> Bundle:
        """The refresh for ``state`` and the histories read for `requests` (in order)."""
        spec = self.spec
        time_history = histories[0] if histories else None
        arrays = (history_arrays(time_history, self.time_names)
                  if time_history is not None else None)
        xy_history: dict[float, Mapping[str, np.ndarray]] = dict(
            zip(self.xy_windows, histories[1:], strict=False))
        plots: list[tuple] = []
        scales: list[dict[str, Any] | None] = []
        for i, p in enumerate(spec.plots):
            if isinstance(p, Plot):
                if arrays is None:
                    plots.append(())
                else:
                    plots.append(tuple(np.ascontiguousarray(a, dtype=np.float64)
                                       for a in plot_arrays(p, time_history, arrays)))
                scales.append(None)
            else:
                h = xy_history.get(xy_window(p, self.window_s), {})
                if i in self._xy_state:  # the state's lists compare fast; the picks don't
                    data, sc = self._cached(("xy", i), [state.get(n) for n in self._xy_state[i]],
                                            lambda p=p, h=h: xy_data(p, state, h))
                else:
                    data, sc = xy_data(p, state, h)
                plots.append(data)
                scales.append(sc)
        panels: list[str | np.ndarray | None] = []
        for i, p in enumerate(spec.panels):
            if isinstance(p, MatrixPanel):
                value = state.get(p.signal)
                panels.append(self._cached(("matrix", i), [value],
                                           lambda p=p, v=value: matrix_html(p, v)))
            else:
                panels.append(self.feeds[i].due(state))
        return Bundle(plots if spec.plots else None, scales, panels,
                      numbers_html(self.number_signals, state), status, dict(params), preset)
