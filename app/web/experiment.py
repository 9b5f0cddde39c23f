"""The experiment panel of a lab page: plots, image and matrix panels, live numbers.

Docked beside the 3D view (right), so the arm, the controls (left) and the
plots of the current experiment are on screen together. Its "Plots" tab holds,
in the spec's order, a uPlot chart per time plot (`app.web.plots`) and per XY plot
(`app.web.xyplots`), each image panel (``gui.add_image``, a new picture only
when `app.web.images.ImageFeed` says one is due) right after the first plot (so
the pictures are on screen too), then each matrix panel (an HTML table,
`app.web.matrices`), then the live numbers; its "Lecture" tab the lab's text with
the maths typeset (`app.web.typeset`).

`ExperimentPanel.updates` turns a refresh `Bundle` into GUI updates (only what
changed goes: a table's HTML, an equal XY plot's axis ranges); pictures go through
viser's image handle (encoded there, a few a second at most).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from app.lab.spec import ImagePanel, LabSpec, Plot, XYPlot
from app.web.plots import uplot_config
from app.web.refresh import Bundle
from app.web.typeset import lecture_html
from app.web.xyplots import xy_blank, xy_config

__all__ = ["ExperimentPanel"]

WIDTH_PX = 440


class ExperimentPanel:
    """One tab's experiment panel for one (shaped) spec; `rebuild` for a new spec."""

    def __init__(self, gui, spec: LabSpec) -> None:
        self.gui = gui
        self.panel = gui.add_panel()
        self.tab = self.panel.add_tab("Plots", viser.Icon.CHART_LINE)
        self.lecture_tab = self.panel.add_tab("Lecture", viser.Icon.BOOK)
        self.panel.dock_right()
        self.panel.set_width(WIDTH_PX)
        with self.lecture_tab:
            self.lecture = gui.add_html(lecture_html(spec.text or spec.summary))
        self.spec = spec
        self.handles: list[Any] = []
        self.plots: list[Any] = []
        self.panels: list[Any] = []
        self.numbers: Any = None
        self._shown: dict[int, Any] = {}  # what a handle last got (html, scales), by id
        self._sent: dict[int, Any] = {}  # the data object a chart last got, by id
        self._build(spec)

    def _build(self, spec: LabSpec) -> None:
        gui = self.gui
        self.spec = spec
        self._shown.clear()
        self._sent.clear()
        # the order on the page: the first plot, the pictures (on screen with it at 1440 x
        # 900, not below every plot), the other plots, the tables, the numbers
        plots = [("plot", i, p) for i, p in enumerate(spec.plots)]
        panels = [("panel", i, p) for i, p in enumerate(spec.panels)]
        images = [k for k in panels if isinstance(k[2], ImagePanel)]
        order = [*plots[:1], *images, *plots[1:], *(k for k in panels if k not in images)]
        made: dict[tuple[str, int], Any] = {}
        with self.tab:
            for kind, i, p in order:
                if isinstance(p, Plot):
                    # Never an empty x column: viser's chart keeps its x zoom relative to
                    # the data span, and the span of no data (inf - inf) would stick as NaN.
                    blank = (np.array([0.0, 1.0]),) + tuple(
                        np.full(2, np.nan) for _ in p.series)
                    made[kind, i] = gui.add_uplot(blank, **uplot_config(p))
                elif isinstance(p, XYPlot):
                    made[kind, i] = gui.add_uplot(xy_blank(p), **xy_config(p))
                elif isinstance(p, ImagePanel):
                    made[kind, i] = gui.add_image(np.full((8, 8, 3), 240, np.uint8),
                                                label=p.title, format="png")
                else:
                    made[kind, i] = gui.add_html("")
            self.numbers = gui.add_html("")
        self.plots = [made["plot", i] for i in range(len(spec.plots))]
        self.panels = [made["panel", i] for i in range(len(spec.panels))]
        self.handles = [*self.plots, *self.panels, self.numbers]

    def rebuild(self, spec: LabSpec) -> None:
        """A new shaped spec (another robot, another law): the widgets it changes anew."""
        if spec.plots == self.spec.plots and spec.panels == self.spec.panels \
                and spec.signals == self.spec.signals:
            self.spec = spec
            return
        for h in self.handles:
            h.remove()
        self.plots, self.panels = [], []
        self._build(spec)

    def _changed(self, handle: Any, value: Any) -> bool:
        if self._shown.get(id(handle), None) == value:
            return False
        self._shown[id(handle)] = value
        return True

    def updates(self, bundle: Bundle) -> list[tuple[Any, dict[str, Any]]]:
        """(handle, {prop: value}) for the plots, tables and numbers of a refresh
        (pictures are set here, through viser's image handle)."""
        out: list[tuple[Any, dict[str, Any]]] = []
        if bundle.plots is not None:
            for h, data, scales in zip(self.plots, bundle.plots, bundle.scales, strict=False):
                if not data or self._sent.get(id(h)) is data:  # nothing new (a cached locus)
                    continue
                self._sent[id(h)] = data
                props: dict[str, Any] = {"data": data}
                if scales is not None and self._changed(h, repr(scales)):
                    props["scales"] = scales
                out.append((h, props))
        for h, value in zip(self.panels, bundle.panels, strict=False):
            if value is None:
                continue
            if isinstance(value, str):
                if self._changed(h, value):
                    out.append((h, {"content": value}))
            else:
                h.image = value
        if self._changed(self.numbers, bundle.numbers):
            out.append((self.numbers, {"content": bundle.numbers}))
        return out
