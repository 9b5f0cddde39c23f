"""The "live numbers" box: a session's current signals as a small HTML table.

Scalars show with their unit, vectors as one row, matrices (T_0_n, R, J)
as a grid, flags as yes / no. Only signals small enough to read are shown
(at most 36 numbers); the rest are in the plots and the CSV.

Rounding noise shows as 0, never as 3.062e-17: in a vector or matrix an entry
below ``ZERO_REL`` of its largest entry, and a scalar below ``ZERO_REL`` itself
(SI units: no quantity of the labs is meaningful at 1e-12).
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.lab.spec import Signal

__all__ = ["ZERO_REL", "fmt", "numbers_html", "zero_floor"]

MAX_NUMBERS = 36
ZERO_REL = 1e-12  # relative to the largest entry (arrays), absolute (scalars)


def zero_floor(values: Any) -> float:
    """The magnitude below which the entries of ``values`` show as 0:
    ``ZERO_REL`` times the largest finite magnitude (at least ``ZERO_REL``).

    >>> zero_floor([[1.0, 3.062e-17], [0.5, float("nan")]])
    1e-12
    >>> zero_floor([2e-6, 1e-20])
    2e-18
    """
    try:
        a = np.abs(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        return ZERO_REL
    a = a[np.isfinite(a)]
    top = float(a.max()) if a.size else 0.0
    return ZERO_REL * top if top > 0.0 else ZERO_REL


def fmt(x: Any, floor: float = ZERO_REL, digits: int = 4) -> str:
    """A number in ``digits`` significant digits (0 below ``floor``), a flag as yes / no.

    >>> [fmt(v) for v in (0.000012345, 3.14159, True, float("nan"), -2, 3.062e-17)]
    ['1.234e-05', '3.142', 'yes', 'nan', '-2', '0']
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
    if abs(v) < floor:
        return "0"
    return f"{v:.{digits}g}"


def _cell_grid(arr: np.ndarray) -> str:
    rows = arr.reshape(1, -1) if arr.ndim == 1 else arr.reshape(arr.shape[0], -1)
    # the largest finite magnitude, in plain Python: a state's values are lists of floats
    top = max((abs(v) for v in arr.ravel().tolist() if type(v) is float and abs(v) < math.inf),
              default=0.0)
    floor = ZERO_REL * top if top > 0.0 else ZERO_REL
    body = "".join("<tr>" + "".join(f"<td>{fmt(v, floor)}</td>" for v in r) + "</tr>"
                   for r in rows)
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
    style = ("<style>.ln{font:12px monospace;border-collapse:collapse;display:block;"
             "overflow-x:auto;max-width:100%;padding:0 8px}"
             ".ln th{text-align:left;padding:2px 6px 2px 0;font-weight:600;vertical-align:top}"
             ".ln .m td{padding:0 5px;text-align:right}</style>")
    return style + '<table class="ln">' + "".join(rows) + "</table>"
