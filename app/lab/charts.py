"""Plots several labs declare the same way: a signal over the joints, a root locus.

>>> p = root_locus_plot("locus", "Root locus over K_P")
>>> [(s.kind, s.x.signal, s.x.index) for s in p.series][::4]
[('line', 'locus', (None, 0, 0)), ('marker', 'poles', (0, 0))]
>>> [s.label for s in joints_plot("e", "Error", "rad", "e", 2).series]
['e1', 'e2']
>>> [s.kind for s in curve_marker_plot("law", "λ(σ)", ("σ", ""), ("λ", ""), "law",
...                                    ("sigma", "lam")).series]
['line', 'marker']
>>> [(s.x.index, s.y.index) for s in progress_plot("path", "Path", "s", 3).series]
[((0,), (1,)), ((0,), (2,)), ((0,), (0,))]
"""

from __future__ import annotations

from app.lab.spec import Pick, Plot, Series, XYPlot, XYSeries

__all__ = ["curve_marker_plot", "joints_plot", "progress_plot", "root_locus_plot"]


def joints_plot(signal: str, title: str, unit: str, label: str, joints: int = 6,
                scale: float = 1.0) -> Plot:
    """A time plot of a per-joint signal, one series per joint (``label`` + joint number)
    for the first ``joints`` joints; the page's shape keeps the robot's (`LabSpec.shaped`)."""
    return Plot(signal, title, unit, tuple(Series(signal, i, f"{label}{i + 1}")
                                           for i in range(joints)), scale)


def root_locus_plot(id: str, title: str, locus: str = "locus", poles: str = "poles",
                    branches: int = 4, unit: str = "1/s") -> XYPlot:
    """Im against Re of each branch of a state value ``locus`` (N, branches, 2) (the poles
    over a gain range, one branch per column), and one marker per pole of the signal
    ``poles`` (branches, 2) (Re, Im now), on equal axes."""
    def branch(b: int) -> XYSeries:
        return XYSeries(Pick(locus, (None, b, 0), "state"), Pick(locus, (None, b, 1), "state"),
                        f"branch {b + 1}")

    def pole(b: int) -> XYSeries:
        return XYSeries(Pick(poles, (b, 0), "state"), Pick(poles, (b, 1), "state"),
                        f"p{b + 1}", "marker")

    return XYPlot(id, title, "Re", unit, "Im", unit,
                  (*map(branch, range(branches)), *map(pole, range(branches))), equal=True)


def curve_marker_plot(id: str, title: str, x: tuple[str, str], y: tuple[str, str], curve: str,
                      marker: tuple[str, str], equal: bool = False) -> XYPlot:
    """A static curve, the state value ``curve`` (N, 2) of (x, y) points, with the live point
    now (the scalar signals ``marker`` = (x name, y name)) as a big marker on it; ``x`` and
    ``y`` are (label, unit)."""
    return XYPlot(id, title, *x, *y, (
        XYSeries(Pick(curve, (None, 0), "state"), Pick(curve, (None, 1), "state"), y[0]),
        XYSeries(Pick(marker[0], (), "state"), Pick(marker[1], (), "state"), "now", "marker")),
        equal=equal)
def progress_plot(id: str, title: str, progress: str, joints: int = 6,
                  window_s: float | None = 4.0) -> XYPlot:
    """s_j against s_1 from the history of a per-joint progress signal (`app.lab.paths`),
    j = 2 .. ``joints``, over the last ``window_s`` seconds, and s_1 against itself: the
    diagonal, on which they lie while the joints move in step; equal axes. The page's
    shape drops the joints the robot lacks."""
    def joint(j: int) -> XYSeries:  # lines: a ring per point would cost a class its plot rate
        return XYSeries(Pick(progress, (0,)), Pick(progress, (j,)), f"s{j + 1}")

    line = XYSeries(Pick(progress, (0,)), Pick(progress, (0,)), "s_j = s_1", dashed=True)
    return XYPlot(id, title, "s_1", "", "s_j", "", (*map(joint, range(1, joints)), line),
                  equal=True, window_s=window_s)
