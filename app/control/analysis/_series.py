"""Input checks shared by the response tools: a record is t (K,) increasing, y (K, ...) finite."""

from __future__ import annotations

import numpy as np


def as_record(t, y, *, name: str = "y", min_len: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """(t (K,), y (K, ...)) as float arrays; ValueError naming the parameter when malformed."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.size < min_len:
        raise ValueError(f"t must be a 1-D array of at least {min_len} samples, got shape "
                         f"{t.shape}")
    if y.shape[:1] != t.shape:
        raise ValueError(f"{name} must have len(t) = {t.size} samples along axis 0, got shape "
                         f"{y.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise ValueError(f"t and {name} must be finite")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, y


def check_fraction(name: str, value: float, *, lo: float = 0.0, hi: float = 1.0,
                   closed_hi: bool = False) -> float:
    """value as float, checked lo <= value < hi (or <= hi)."""
    v = float(value)
    ok = lo <= v <= hi if closed_hi else lo <= v < hi
    if not ok:
        right = "]" if closed_hi else ")"
        raise ValueError(f"{name} must be in [{lo}, {hi}{right}, got {value}")
    return v


def check_positive(name: str, value: float) -> float:
    """value as float, checked finite and > 0."""
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be finite and > 0, got {value}")
    return v
