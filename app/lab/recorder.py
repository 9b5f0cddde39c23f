"""Bounded signal history of a whole run: a recent ring at full resolution plus an archive.

The loop records a sample every few physics steps (the record period, 4 ms =
250 Hz by default) into fixed numpy arrays:

- the **ring** keeps the newest ``capacity`` samples at full resolution (20 s at
  250 Hz by default): what a live plot reads;
- the **archive** keeps everything older, back to the last reset, in at most
  ``archive`` rows (2500 by default): each sample leaving the ring enters it (at
  first every one); when it is full it keeps every other row and from then on takes
  every other sample leaving the ring, so its resolution halves each time the run
  doubles. It is allocated when the ring first overflows.

So a session that runs for hours keeps a constant memory footprint (ring + archive
rows, the same 7500 rows as the 30 s ring of earlier releases), and `history`
returns the whole run since the last reset: the archive's samples, then the ring's.
Appending writes into preallocated rows and allocates nothing; reading copies out.

>>> rec = Recorder([("q", (2,)), ("e", ())], capacity=3, archive=4)
>>> for k in range(5):
...     rec.append(0.1 * k, ([k, -k], 0.5 * k))
>>> h = rec.history()
>>> h["t"], h["e"]  # the ring holds t = 0.2 .. 0.4, the archive t = 0, 0.1
([0.0, 0.1, 0.2, 0.30000000000000004, 0.4], [0.0, 0.5, 1.0, 1.5, 2.0])
>>> rec.history(["e"], since=0.25)
{'t': [0.30000000000000004, 0.4], 'e': [1.5, 2.0]}
>>> for k in range(5, 9):
...     rec.append(0.1 * k, ([k, -k], 0.5 * k))
>>> rec.history(["e"])["e"], rec.archive_stride  # the archive halved: every 2nd sample
([0.0, 1.0, 2.0, 3.0, 3.5, 4.0], 2)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from app.lab.spec import EXCERPT, ParamError, excerpt

__all__ = ["Recorder", "finite_list"]

#: Default history: a 20 s ring at the default record period of 4 ms (250 Hz), and an
#: archive of 2500 rows for the rest of the run.
DEFAULT_PERIOD = 0.004
DEFAULT_CAPACITY = 5000
DEFAULT_ARCHIVE = 2500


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
    """A recent ring plus a whole-run archive of named signals with fixed shapes.

    signals:  (name, shape) pairs in the order `append` takes the values;
              shape () for a scalar, (n,) per joint, (4, 4) for a pose ...
    capacity: samples the ring keeps at full resolution (older ones move to the archive).
    period:   the nominal record period [s] (the loop decides when to record;
              kept here so readers know the resolution).
    archive:  rows of the archive (even, >= 2; default capacity / 2); 0: none (the
              history is the ring alone).
    """

    def __init__(
        self,
        signals: Sequence[tuple[str, tuple[int, ...]]],
        *,
        capacity: int = DEFAULT_CAPACITY,
        period: float = DEFAULT_PERIOD,
        archive: int | None = None,
    ) -> None:
        if capacity < 1:
            raise ValueError("Recorder capacity must be >= 1")
        self.names = [name for name, _ in signals]
        if len(set(self.names)) != len(self.names) or "t" in self.names:
            raise ValueError(f"signal names must be unique and not 't': {self.names}")
        self.shapes = {name: tuple(shape) for name, shape in signals}
        self.capacity = int(capacity)
        self.period = float(period)
        rows = self.capacity // 2 if archive is None else int(archive)
        self.archive_capacity = 0 if rows <= 0 else max(2, rows + rows % 2)
        self._sizes = [int(np.prod(shape, dtype=int)) for _, shape in signals]
        # One row per sample holds every signal, flattened side by side; each signal's
        # buffer is a (rows, *shape) view of its columns. When every signal is a
        # vector (k,), a sample is written by ONE concatenate into its row.
        self._t, self._table, self._bufs = self._allocate(self.capacity)
        self._flat = bool(signals) and all(len(shape) == 1 for _, shape in signals)
        self._index = {name: j for j, name in enumerate(self.names)}
        self._next = 0
        self._count = 0
        self._a_t = self._a_table = None
        self._a_bufs: list[np.ndarray] = []
        self._a_count = 0
        self.archive_stride = 1  # ring samples per archive row
        self._evicted = 0  # samples that have left the ring since the reset

    def _allocate(self, rows: int) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
        table = np.zeros((rows, sum(self._sizes)))
        starts = np.cumsum([0] + self._sizes)
        bufs = [table[:, a:b].reshape(rows, *self.shapes[name])
                for name, a, b in zip(self.names, starts[:-1], starts[1:], strict=True)]
        return np.zeros(rows), table, bufs

    def __len__(self) -> int:
        return self._a_count + self._count

    def clear(self) -> None:
        """Forget every sample (the buffers are kept)."""
        self._next = 0
        self._count = 0
        self._a_count = 0
        self.archive_stride = 1
        self._evicted = 0

    def append(self, t: float, values: Sequence[Any]) -> None:
        """Record one sample: time t [s] and one value per signal, in `names` order."""
        i = self._next
        if self._count == self.capacity and self.archive_capacity:
            self._evict(i)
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

    def _evict(self, i: int) -> None:
        """Ring row i is about to be overwritten: the archive takes every stride-th one."""
        k = self._evicted
        self._evicted = k + 1
        if k % self.archive_stride:
            return
        if self._a_table is None:
            self._a_t, self._a_table, self._a_bufs = self._allocate(self.archive_capacity)
        j = self._a_count
        if j == self.archive_capacity:  # full: keep every other row, take half as many
            half = j // 2
            self._a_t[:half] = self._a_t[0:j:2]
            self._a_table[:half] = self._a_table[0:j:2]
            self.archive_stride *= 2
            j = half  # k is a multiple of the new stride (j even): it is kept
        self._a_t[j] = self._t[i]
        self._a_table[j] = self._table[i]
        self._a_count = j + 1

    def _append_each(self, i: int, values: Sequence[Any]) -> None:
        for buf, value in zip(self._bufs, values, strict=True):
            buf[i] = value

    def _order(self) -> np.ndarray:
        """Ring rows from the oldest to the newest sample."""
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

    def _rows(self, since: float | None, max_points: int | None
              ) -> tuple[np.ndarray, np.ndarray]:
        """(archive rows, ring rows), oldest first, with t > since, thinned together to at
        most max_points (evenly by index, the newest kept)."""
        ring = self._order()
        arch = np.arange(self._a_count)
        if since is not None:
            if not isinstance(since, (int, float)) or isinstance(since, bool) \
                    or not math.isfinite(since):
                raise ParamError("since", f"expected a finite time in s, got {excerpt(since)}")
            ring = ring[np.searchsorted(self._t[ring], since, side="right"):]
            if len(arch):
                arch = arch[np.searchsorted(self._a_t[:len(arch)], since, side="right"):]
        if max_points is not None:
            if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) \
                    or max_points < 1:
                raise ParamError("max_points",
                                 f"expected a whole number >= 1, got {excerpt(max_points)}")
            total = len(arch) + len(ring)
            if total > max_points:
                stride = -(-total // max_points)
                keep = np.arange(total - 1, -1, -stride)[::-1]
                split = np.searchsorted(keep, len(arch))
                arch, ring = arch[keep[:split]], ring[keep[split:] - len(arch)]
        return arch, ring

    def arrays(
        self,
        names: Sequence[str] | None = None,
        *,
        since: float | None = None,
        max_points: int | None = None,
    ) -> dict[str, np.ndarray]:
        """Recorded samples as arrays (copies): {"t": (M,), name: (M, *shape)}.

        The same selection as `history` (NaN stays NaN): what a live plot reads (with
        ``since`` inside the ring, the archive is not touched).
        """
        wanted = self.names if names is None else self.check_names(names)
        arch, ring = self._rows(since, max_points)
        if not len(arch):
            out = {"t": self._t[ring]}
            for name in wanted:
                out[name] = self._bufs[self._index[name]][ring]
            return out
        out = {"t": np.concatenate((self._a_t[arch], self._t[ring]))}
        for name in wanted:
            j = self._index[name]
            out[name] = np.concatenate((self._a_bufs[j][arch], self._bufs[j][ring]))
        return out

    def history(
        self,
        names: Sequence[str] | None = None,
        *,
        since: float | None = None,
        max_points: int | None = None,
    ) -> dict[str, list]:
        """Recorded samples as JSON-able lists: {"t": [...], name: [value per sample]}.

        The whole run since the last reset (the archive, then the ring).
        names:      signals to return (all if None); an unknown name raises `ParamError`.
        since:      only samples with t > since [s].
        max_points: at most this many samples, evenly thinned, newest always kept.
        """
        arrays = self.arrays(names, since=since, max_points=max_points)
        return {name: a.tolist() if name == "t" else finite_list(a)
                for name, a in arrays.items()}
