"""The "live numbers" box: a session's current signals as a small HTML table.

Scalars show with their unit, vectors as one row, matrices (T_0_n, R, J)
as a grid, flags as yes / no. Only signals small enough to read are shown
(at most 36 numbers); the rest are in the plots and the CSV.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.lab.spec import Signal

__all__ = ["fmt", "numbers_html"]

MAX_NUMBERS = 36


def fmt(x: Any) -> str:
    """A number in 4 significant digits, a flag as yes / no.

    >>> [fmt(v) for v in (0.000012345, 3.14159, True, float("nan"), -2)]
    ['1.234e-05', '3.142', 'yes', 'nan', '-2']
    """
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if x is None:
        return "–"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    try:
        v = float(x)
    except (TypeError, ValueError):
        return html.escape(str(x))
    if not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if v == 0.0:
        return "0"
    return f"{v:.4g}"


def _cell_grid(arr: np.ndarray) -> str:
    rows = arr.reshape(1, -1) if arr.ndim == 1 else arr.reshape(arr.shape[0], -1)
    body = "".join("<tr>" + "".join(f"<td>{fmt(v)}</td>" for v in r) + "</tr>" for r in rows)
    return f'<table class="m">{body}</table>'


def numbers_html(signals: Sequence[Signal], state: Mapping[str, Any]) -> str:
    """HTML for the signals in ``state`` (skipping t, q, qd, which the plots show)."""
    rows = []
    for sig in signals:
        if sig.name not in state or sig.name in ("t",):
            continue
        value = state[sig.name]
        label = html.escape(sig.label or sig.name)
        unit = f" [{html.escape(sig.unit)}]" if sig.unit else ""
        if isinstance(value, (bool, int, float, np.number, np.bool_)) or value is None:
            cell = fmt(value)
        else:
            try:
                arr = np.asarray(value, dtype=object)
                if arr.size > MAX_NUMBERS or arr.size == 0:
                    continue
                cell = _cell_grid(arr) if arr.ndim >= 1 else fmt(arr.item())
            except (TypeError, ValueError):
                cell = html.escape(str(value))
        rows.append(f"<tr><th>{label}{unit}</th><td>{cell}</td></tr>")
    if not rows:
        return ""
    style = ("<style>.ln{font:12px monospace;border-collapse:collapse}"
             ".ln th{text-align:left;padding:2px 6px 2px 0;font-weight:600;vertical-align:top}"
             ".ln .m td{padding:0 5px;text-align:right}</style>")
    return style + '<table class="ln">' + "".join(rows) + "</table>"
