"""An `ImagePanel` rendered server-side in numpy: raster, colour map, overlays.

The signal is a state value: (H, W) numbers shown through ``colormap`` ("grey":
black to white over the value range; "heat": dark blue - teal - yellow, as a
potential U(q); "occupancy": free (0) white, occupied (>= 0.5) dark grey, a
C-space obstacle map) or an (H, W, 3) uint8 RGB picture (a camera image). Row 0
is the top. The raster is scaled up by whole pixels (nearest neighbour) to at least
`MIN_SIDE` pixels so overlays stay thin, then the overlays (`XYSeries` state picks
in ``extent`` units) are drawn into it: "line" as 2-pixel polylines, "points" as
3x3 dots, "marker" as discs with a dark rim.

`ImageFeed` decides when a tab gets a new picture: only when the signal or an
overlay changed, and at most ``max_hz`` times a second.

>>> from app.lab.spec import ImagePanel
>>> img = render(ImagePanel("c", "C-space", "occ", colormap="occupancy"), {"occ": [[0, 1]]})
>>> img.shape, img[0, 0].tolist(), img[0, -1].tolist()
((128, 256, 3), [255, 255, 255], [73, 80, 87])
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.lab.spec import ImagePanel, XYSeries
from app.web.plots import PALETTE

__all__ = ["ImageFeed", "MIN_SIDE", "colorize", "render"]

MIN_SIDE = 256  # [px] the rendered raster's longer side is at least this
_HEAT = np.array([[13, 8, 135], [35, 110, 160], [42, 170, 130], [180, 215, 60],
                  [253, 231, 37]], dtype=float)
_FREE, _OCCUPIED = np.array([255, 255, 255]), np.array([73, 80, 87])


def _hex(color: str) -> np.ndarray:
    return np.array([int(color[i:i + 2], 16) for i in (1, 3, 5)], dtype=np.uint8)


def colorize(values: np.ndarray, colormap: str) -> np.ndarray:
    """(H, W) numbers -> (H, W, 3) uint8 through a colour map (non-finite: light grey).

    >>> colorize(np.array([[0.0, 1.0]]), "grey").tolist()
    [[[0, 0, 0], [255, 255, 255]]]
    >>> colorize(np.array([[0.0, 0.5, 1.0]]), "heat")[0, [0, 2]].tolist()
    [[13, 8, 135], [253, 231, 37]]
    """
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    out = np.full((*v.shape, 3), 222, dtype=np.uint8)
    if not ok.any():
        return out
    if colormap == "occupancy":
        occ = (v >= 0.5)[..., None]
        out[...] = np.where(occ, _OCCUPIED, _FREE).astype(np.uint8)
    else:
        lo, hi = float(v[ok].min()), float(v[ok].max())
        u = np.clip((v - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros_like(v)
        if colormap == "heat":
            x = u * (len(_HEAT) - 1)
            rgb = np.stack([np.interp(x, np.arange(len(_HEAT)), _HEAT[:, c]) for c in range(3)],
                           axis=-1)
        else:
            rgb = np.repeat(u[..., None] * 255.0, 3, axis=-1)
        out[...] = np.rint(rgb).astype(np.uint8)
    out[~ok] = 222
    return out


def _raster(value: Any, colormap: str) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim == 3 and a.shape[2] == 3:
        return np.clip(np.nan_to_num(a.astype(float)), 0, 255).astype(np.uint8)
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        a = np.full((1, 1), np.nan)
    if a.ndim != 2 or not a.size:
        a = np.full((1, 1), np.nan)
    return colorize(a, colormap)


def _stamp(img: np.ndarray, rows: np.ndarray, cols: np.ndarray, radius: int,
           color: np.ndarray, disc: bool = False) -> None:
    """Paint squares (or discs) of ``radius`` pixels about the points, clipped."""
    h, w = img.shape[:2]
    for dr in range(-radius, radius + 1):
        for dc in range(-radius, radius + 1):
            if disc and dr * dr + dc * dc > radius * radius + radius:
                continue
            r, c = rows + dr, cols + dc
            ok = (r >= 0) & (r < h) & (c >= 0) & (c < w)
            img[r[ok], c[ok]] = color


def _polyline(img: np.ndarray, rows: np.ndarray, cols: np.ndarray, color: np.ndarray) -> None:
    """2-pixel line through the points in order (each segment sampled per pixel)."""
    if len(rows) < 2:
        _stamp(img, rows.astype(int), cols.astype(int), 1, color)
        return
    r0, c0, r1, c1 = rows[:-1], cols[:-1], rows[1:], cols[1:]
    steps = np.maximum(np.ceil(np.maximum(np.abs(r1 - r0), np.abs(c1 - c0))), 1).astype(int)
    seg = np.repeat(np.arange(len(steps)), steps + 1)
    frac = np.concatenate([np.linspace(0.0, 1.0, s + 1) for s in steps])
    rr = np.rint(r0[seg] + (r1 - r0)[seg] * frac).astype(int)
    cc = np.rint(c0[seg] + (c1 - c0)[seg] * frac).astype(int)
    for dr, dc in ((0, 0), (1, 0), (0, 1), (1, 1)):
        r, c = rr + dr, cc + dc
        ok = (r >= 0) & (r < img.shape[0]) & (c >= 0) & (c < img.shape[1])
        img[r[ok], c[ok]] = color


def _pick(series: XYSeries, state: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    out = []
    for p in (series.x, series.y):
        try:
            out.append(np.asarray(p.take(np.asarray(state[p.signal], dtype=float)),
                                  dtype=float).ravel())
        except (KeyError, TypeError, ValueError, IndexError):
            out.append(np.zeros(0))
    n = min(len(out[0]), len(out[1]))
    x, y = out[0][:n], out[1][:n]
    ok = np.isfinite(x) & np.isfinite(y)
    return x[ok], y[ok]


def render(panel: ImagePanel, state: Mapping[str, Any]) -> np.ndarray:
    """The panel's picture (H', W', 3) uint8 for the current ``state``."""
    img = _raster(state.get(panel.signal), panel.colormap)
    h, w = img.shape[:2]
    k = max(1, math.ceil(MIN_SIDE / max(h, w)))
    img = np.ascontiguousarray(np.repeat(np.repeat(img, k, axis=0), k, axis=1))
    if not panel.overlays:
        return img
    x0, x1, y0, y1 = panel.extent if panel.extent is not None else (0.0, w, 0.0, h)
    H, W = img.shape[:2]
    for i, s in enumerate(panel.overlays):
        x, y = _pick(s, state)
        if not len(x):
            continue
        cols = (x - x0) / (x1 - x0) * (W - 1)
        rows = (y1 - y) / (y1 - y0) * (H - 1)
        color = _hex(PALETTE[i % len(PALETTE)])
        if s.kind == "line":
            _polyline(img, rows, cols, color)
        elif s.kind == "points":
            _stamp(img, np.rint(rows).astype(int), np.rint(cols).astype(int), 1, color)
        else:
            r, c = np.rint(rows).astype(int), np.rint(cols).astype(int)
            _stamp(img, r, c, 6, np.array([33, 37, 41], np.uint8), disc=True)
            _stamp(img, r, c, 4, color, disc=True)
    return img


class ImageFeed:
    """When one panel's picture is due: on change only, at most ``panel.max_hz``."""

    def __init__(self, panel: ImagePanel) -> None:
        self.panel = panel
        self._last: list[np.ndarray] | None = None
        self._at = -math.inf

    def _inputs(self, state: Mapping[str, Any]) -> list[np.ndarray]:
        names = [self.panel.signal] + [p.signal for s in self.panel.overlays for p in (s.x, s.y)]
        out = []
        for name in names:
            try:
                out.append(np.asarray(state.get(name), dtype=float))
            except (TypeError, ValueError):
                out.append(np.asarray(np.nan))
        return out

    def due(self, state: Mapping[str, Any], now: float | None = None) -> np.ndarray | None:
        """The new picture if the inputs changed and the rate allows, else None."""
        now = time.monotonic() if now is None else now
        if now - self._at < 1.0 / max(self.panel.max_hz, 1e-6):
            return None
        inputs = self._inputs(state)
        if self._last is not None and len(inputs) == len(self._last) and all(
                a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
                for a, b in zip(inputs, self._last, strict=True)):
            return None
        self._last, self._at = inputs, now
        return render(self.panel, state)
