"""Bounded signal history: a preallocated ring buffer of named signals.

The loop records a sample every few physics steps (the record period, 4 ms =
250 Hz by default) into fixed numpy arrays, so a session that runs for hours
keeps a constant memory footprint: the last ``capacity`` samples (30 s at
250 Hz by default). Appending writes into preallocated rows and allocates
nothing; reading (`history`) copies out, at display rate.

>>> rec = Recorder([("q", (2,)), ("e", ())], capacity=3)
>>> for k in range(5):
...     rec.append(0.1 * k, ([k, -k], 0.5 * k))
>>> h = rec.history()
>>> h["t"], h["q"], h["e"]
([0.2, 0.30000000000000004, 0.4], [[2.0, -2.0], [3.0, -3.0], [4.0, -4.0]], [1.0, 1.5, 2.0])
>>> rec.history(["e"], since=0.25)
{'t': [0.30000000000000004, 0.4], 'e': [1.5, 2.0]}
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from app.lab.spec import EXCERPT, ParamError, excerpt

__all__ = ["Recorder", "finite_list"]

#: Default history: 30 s at the default record period of 4 ms (250 Hz).
DEFAULT_PERIOD = 0.004
DEFAULT_CAPACITY = 7500


def finite_list(a: np.ndarray) -> list | float | None:
    """``a.tolist()`` with NaN and +-inf as None (strict JSON has no NaN; a diverged run has).

    >>> finite_list(np.array([1.0, np.nan, np.inf]))
    [1.0, None, None]
    """
    a = np.asarray(a)
    if a.dtype.kind == "f" and not np.isfinite(a).all():
        return np.where(np.isfinite(a), a, None).tolist()
    return a.tolist()


class Recorder:
    """Ring buffer of named signals with fixed shapes.

    signals:  (name, shape) pairs in the order `append` takes the values;
              shape () for a scalar, (n,) per joint, (4, 4) for a pose ...
    capacity: number of samples kept (older samples are overwritten).
    period:   the nominal record period [s] (the loop decides when to record;
              kept here so readers know the resolution).
    """

    def __init__(
        self,
        signals: Sequence[tuple[str, tuple[int, ...]]],
        *,
        capacity: int = DEFAULT_CAPACITY,
        period: float = DEFAULT_PERIOD,
    ) -> None:
        if capacity < 1:
            raise ValueError("Recorder capacity must be >= 1")
        self.names = [name for name, _ in signals]
        if len(set(self.names)) != len(self.names) or "t" in self.names:
            raise ValueError(f"signal names must be unique and not 't': {self.names}")
        self.shapes = {name: tuple(shape) for name, shape in signals}
        self.capacity = int(capacity)
        self.period = float(period)
        self._t = np.zeros(self.capacity)
        # One row per sample holds every signal, flattened side by side; each signal's
        # buffer is a (capacity, *shape) view of its columns. When every signal is a
        # vector (k,), a sample is written by ONE concatenate into its row.
        sizes = [int(np.prod(shape, dtype=int)) for _, shape in signals]
        self._table = np.zeros((self.capacity, sum(sizes)))
        starts = np.cumsum([0] + sizes)
        self._bufs = [self._table[:, a:b].reshape(self.capacity, *shape)
                      for (_, shape), a, b in zip(signals, starts[:-1], starts[1:], strict=True)]
        self._flat = bool(signals) and all(len(shape) == 1 for _, shape in signals)
        self._index = {name: j for j, name in enumerate(self.names)}
        self._next = 0
        self._count = 0

    def __len__(self) -> int:
        return self._count

    def clear(self) -> None:
        """Forget every sample (the buffers are kept)."""
        self._next = 0
        self._count = 0

    def append(self, t: float, values: Sequence[Any]) -> None:
        """Record one sample: time t [s] and one value per signal, in `names` order."""
        i = self._next
        self._t[i] = t
        if self._flat and len(values) == len(self._bufs):
            try:
                np.concatenate(values, out=self._table[i])
            except ValueError:  # a value of the wrong shape: the per-signal path says which
                self._append_each(i, values)
        else:
            self._append_each(i, values)
        i += 1
        self._next = 0 if i == self.capacity else i
        if self._count < self.capacity:
            self._count += 1

    def _append_each(self, i: int, values: Sequence[Any]) -> None:
        for buf, value in zip(self._bufs, values, strict=True):
            buf[i] = value

    def _order(self) -> np.ndarray:
        """Buffer rows from the oldest to the newest sample."""
        if self._count < self.capacity:
            return np.arange(self._count)
        return (np.arange(self.capacity) + self._next) % self.capacity

    def latest(self, name: str) -> np.ndarray | None:
        """A copy of the newest value of ``name`` (None before the first sample)."""
        if self._count == 0:
            return None
        return self._bufs[self._index[name]][self._next - 1].copy()

    def check_names(self, names: Sequence[str]) -> list[str]:
        """``names`` as a list, or `ParamError` naming the first unknown signal."""
        if isinstance(names, str):
            names = [n for n in names.split(",") if n]
        out = list(names)
        for name in out:
            if name != "t" and name not in self._index:
                shown = name if isinstance(name, str) and len(name) <= EXCERPT else excerpt(name)
                raise ParamError(shown, f"unknown signal; recorded signals: {self.names}")
        return [n for n in out if n != "t"]

    def _rows(self, since: float | None, max_points: int | None) -> np.ndarray:
        """Buffer rows, oldest first, with t > since, thinned to at most max_points."""
        rows = self._order()
        if since is not None:
            if not isinstance(since, (int, float)) or isinstance(since, bool) \
                    or not math.isfinite(since):
                raise ParamError("since", f"expected a finite time in s, got {excerpt(since)}")
            rows = rows[np.searchsorted(self._t[rows], since, side="right"):]
        if max_points is not None:
            if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) \
                    or max_points < 1:
                raise ParamError("max_points",
                                 f"expected a whole number >= 1, got {excerpt(max_points)}")
            if len(rows) > max_points:
                stride = -(-len(rows) // max_points)
                rows = rows[::-1][::stride][::-1]
        return rows

    def arrays(
        self,
        names: Sequence[str] | None = None,
        *,
        since: float | None = None,
        max_points: int | None = None,
    ) -> dict[str, np.ndarray]:
        """Recorded samples as arrays (copies): {"t": (M,), name: (M, *shape)}.

        The same selection as `history` (NaN stays NaN): what a live plot reads.
        """
        wanted = self.names if names is None else self.check_names(names)
        rows = self._rows(since, max_points)
        out = {"t": self._t[rows]}
        for name in wanted:
            out[name] = self._bufs[self._index[name]][rows]
        return out

    def history(
        self,
        names: Sequence[str] | None = None,
        *,
        since: float | None = None,
        max_points: int | None = None,
    ) -> dict[str, list]:
        """Recorded samples as JSON-able lists: {"t": [...], name: [value per sample]}.

        names:      signals to return (all if None); an unknown name raises `ParamError`.
        since:      only samples with t > since [s].
        max_points: at most this many samples, evenly thinned, newest always kept.
        """
        arrays = self.arrays(names, since=since, max_points=max_points)
        return {name: a.tolist() if name == "t" else finite_list(a)
                for name, a in arrays.items()}
