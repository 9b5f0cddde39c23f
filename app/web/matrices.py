"""A `MatrixPanel` as an HTML table: R, T_0_n, J, the DH table, live.

Row and column headers come from the panel (numbered when it gives none), each
column carries its unit in its header and is scaled from the signal's SI value to
that unit (``col_scale``: 180/π for an angle column). A per-joint signal has as many
rows as the robot in use has joints (extra row labels are dropped). Rounding noise
shows as 0 (`app.web.numbers.zero_floor`: below 1e-12 of the largest entry). The
table scrolls sideways inside its box when it is wider than the panel, never cut off.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np

from app.lab.spec import MatrixPanel
from app.web.numbers import fmt, zero_floor

__all__ = ["STYLE", "matrix_html"]

STYLE = ("<style>.al-mx{overflow-x:auto;max-width:100%;margin:2px 0 6px;padding:0 8px;"
         "box-sizing:border-box}"
         ".al-mx table{border-collapse:collapse;font:12px monospace}"
         ".al-mx th{font-weight:600;padding:1px 6px;background:#f1f3f5;white-space:nowrap}"
         ".al-mx td{padding:1px 6px;text-align:right;white-space:nowrap}"
         ".al-mx caption{text-align:left;font:600 12.5px sans-serif;padding:2px 0}</style>")


def _grid(value: Any) -> np.ndarray:
    """The signal as a float (rows, cols) array (a vector is one column; None -> NaN)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        a = np.full((1, 1), np.nan)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        a = a.reshape(-1, 1)
    elif a.ndim > 2:
        a = a.reshape(a.shape[0], -1)
    return a


def matrix_html(panel: MatrixPanel, value: Any) -> str:
    """The table of one panel for the signal's current ``value``.

    >>> p = MatrixPanel("dh", "DH table", "dh", rows=("1", "2", "3"),
    ...                 cols=("θ", "d", "a", "α"), col_units=("deg", "m", "m", "deg"),
    ...                 col_scale=(57.29577951308232, 1.0, 1.0, 57.29577951308232))
    >>> out = matrix_html(p, [[0.0, 0.3, 0.0, 1.5707963267948966], [0.0, 0.0, 0.5, 0.0]])
    >>> "<th>θ [deg]</th>" in out, "<td>90</td>" in out, out.count("<tr>")
    (True, True, 3)
    """
    a = _grid(value)
    scale = np.ones(a.shape[1])
    k = min(len(panel.col_scale), a.shape[1])
    scale[:k] = panel.col_scale[:k]
    a = a * scale[None, :]
    floor = zero_floor(a)
    cols = [panel.cols[j] if j < len(panel.cols) else str(j + 1) for j in range(a.shape[1])]
    units = [panel.col_units[j] if j < len(panel.col_units) else panel.unit
             for j in range(a.shape[1])]
    head = "".join(f"<th>{html.escape(c)}{f' [{html.escape(u)}]' if u else ''}</th>"
                   for c, u in zip(cols, units, strict=True))
    rows = [panel.rows[i] if i < len(panel.rows) else str(i + 1) for i in range(a.shape[0])]
    body = "".join(
        f"<tr><th>{html.escape(r)}</th>"
        + "".join(f"<td>{fmt(v, floor, panel.digits)}</td>" for v in a[i]) + "</tr>"
        for i, r in enumerate(rows))
    return (f'{STYLE}<div class="al-mx"><table><caption>{html.escape(panel.title)}</caption>'
            f"<tr><th></th>{head}</tr>{body}</table></div>")
