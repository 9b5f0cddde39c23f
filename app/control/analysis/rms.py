"""RMS over a sliding window: a batch form for records and an O(1)-per-sample running form.

RMS_k = sqrt( (1/N_k) sum_{j in W_k} x_j^2 ),  W_k = the samples with t_k - W < t_j <= t_k,

N_k their count (fewer than the full window at the start of a record). It is the
"several times smaller" error measure of an adaptive loop (LABS.md §5 `mrac` item 2)
and a tracking-quality readout for the joint-level labs; the seeds use no RMS
(the definition is the usual one).

Public API
----------
``windowed_rms(t, x, window) -> (K, ...)``: for a record t (K,) [s], x (K,) or (K, n),
window W [s].
``RunningRMS(samples, shape=())``: ``update(x) -> rms`` per sample at a fixed rate (a
ring buffer of squares and a running sum, re-summed once per window so rounding
cannot drift), ``add(x)`` the same without the RMS; ``RunningRMS.for_duration(window,
dt)``; ``value``; ``reset()``.
Both agree sample by sample on a uniformly sampled record with W = samples * dt.
"""

from __future__ import annotations

import math

import numpy as np

from app.control.analysis._series import as_record, check_positive

__all__ = ["windowed_rms", "RunningRMS"]


def windowed_rms(t, x, window: float) -> np.ndarray:
    """(K, ...) RMS of x over the trailing window (t_k - W, t_k] at every sample.

    t: (K,) [s], strictly increasing; x: (K,) or (K, n); window: W [s] > 0.

    >>> t = np.arange(0.0, 4.0, 0.01)
    >>> r = windowed_rms(t, 2.0 * np.sin(2 * np.pi * t), 1.0)
    >>> round(float(r[-1]), 6), round(float(np.sqrt(2.0)), 6)
    (1.414214, 1.414214)
    """
    t, x = as_record(t, x, name="x", min_len=1)
    W = check_positive("window", window)
    sq = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(x * x, axis=0)])
    # first sample inside the half-open window; the relative margin keeps a sample
    # lying exactly W back (up to rounding of t) outside, as RunningRMS does
    start = np.searchsorted(t, t - W * (1.0 - 1e-9), side="right")
    end = np.arange(1, t.size + 1)
    count = (end - start).reshape((-1,) + (1,) * (x.ndim - 1))
    ms = (sq[end] - sq[start]) / count
    return np.sqrt(np.maximum(ms, 0.0))


class RunningRMS:
    """RMS of the last ``samples`` values, updated in O(1) per sample (a runtime's live signal).

    samples: window length N >= 1 (W = N dt at the sampling period dt);
    shape:   shape of each value (() for a scalar signal, (n,) per joint).

    >>> rms = RunningRMS(4)
    >>> [round(float(rms.update(v)), 4) for v in (3.0, -3.0, 0.0, 0.0, 0.0)]
    [3.0, 3.0, 2.4495, 2.1213, 1.5]
    """

    def __init__(self, samples: int, shape: tuple[int, ...] = ()) -> None:
        if int(samples) != samples or samples < 1:
            raise ValueError(f"samples must be an integer >= 1, got {samples}")
        self.samples = int(samples)
        self.shape = tuple(shape)
        self.reset()

    @classmethod
    def for_duration(cls, window: float, dt: float, shape: tuple[int, ...] = ()) -> RunningRMS:
        """Window of W = window [s] at sampling period dt [s]: N = round(W/dt) samples."""
        W, h = check_positive("window", window), check_positive("dt", dt)
        n = int(round(W / h))
        if n < 1:
            raise ValueError(f"window ({W} s) must be at least one sample period dt ({h} s)")
        return cls(n, shape)

    def reset(self) -> None:
        """Forget every sample."""
        self._buf = np.zeros((self.samples,) + self.shape)
        self._sum = np.zeros(self.shape)
        self._i = 0       # next slot
        self._count = 0   # samples held (<= N)
        self._since = 0   # updates since the last exact re-sum

    @property
    def value(self) -> np.ndarray | float:
        """Current RMS (0 before the first sample)."""
        if self._count == 0:
            return np.zeros(self.shape) if self.shape else 0.0
        r = np.sqrt(np.maximum(self._sum, 0.0) / self._count)
        return r if self.shape else float(r)

    def update(self, x) -> np.ndarray | float:
        """Add one sample (shape ``shape``) and return the RMS of the window."""
        self.add(x)
        return self.value

    def add(self, x) -> None:
        """Add one sample (shape ``shape``) without computing the RMS: the per-sample part of
        `update`, for a runtime that reads `value` less often than it adds (in place, a few
        numpy calls). Raises ValueError for a wrong shape or a non-finite entry (an entry
        whose square overflows counts as one), and then keeps nothing."""
        x = np.asarray(x, dtype=float)
        if x.shape != self.shape:
            raise ValueError(f"x must have shape {self.shape}, got {x.shape}")
        sq = x * x
        if not math.isfinite(sq.sum()):  # NaN / inf anywhere makes the sum so
            raise ValueError("x must be finite")
        i = self._i
        self._sum += sq
        self._sum -= self._buf[i]
        self._buf[i] = sq
        self._i = i + 1 if i + 1 < self.samples else 0
        if self._count < self.samples:
            self._count += 1
        self._since += 1
        if self._since >= self.samples:  # exact re-sum: rounding of +/- cannot accumulate
            self._sum = self._buf.sum(axis=0)
            self._since = 0
