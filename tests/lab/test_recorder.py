"""The ring buffer against a plain Python list of every sample (the obvious reference)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import app.lab.recorder
from app.lab.recorder import Recorder
from app.lab.spec import ParamError


def filled(capacity: int, samples: int) -> tuple[Recorder, list[tuple]]:
    rng = np.random.default_rng(1)
    rec = Recorder([("q", (3,)), ("T", (4, 4)), ("w", ())], capacity=capacity)
    everything = []
    for k in range(samples):
        sample = (0.004 * k, rng.normal(size=3), rng.normal(size=(4, 4)), float(rng.normal()))
        rec.append(sample[0], sample[1:])
        everything.append(sample)
    return rec, everything


@pytest.mark.parametrize("samples", [0, 5, 100, 101, 357])
def test_history_is_the_newest_capacity_samples_in_time_order(samples):
    rec, everything = filled(100, samples)
    kept = everything[-100:]
    h = rec.history()
    assert len(rec) == len(kept)
    assert h["t"] == [s[0] for s in kept]
    np.testing.assert_array_equal(np.array(h["q"]).reshape(-1, 3),
                                  np.reshape([s[1] for s in kept], (-1, 3)))
    np.testing.assert_array_equal(np.array(h["T"]).reshape(-1, 4, 4),
                                  np.reshape([s[2] for s in kept], (-1, 4, 4)))
    assert h["w"] == [s[3] for s in kept]


@pytest.mark.parametrize("samples", [0, 5, 357])
def test_arrays_are_the_history_as_arrays_with_nan_kept(samples):
    rec, everything = filled(100, samples)
    if samples:
        rec.append(9.0, (np.array([np.nan, 1.0, np.inf]), np.eye(4), np.nan))
    a = rec.arrays(["q", "w"], since=0.1, max_points=30)
    h = rec.history(["q", "w"], since=0.1, max_points=30)
    assert set(a) == set(h) == {"t", "q", "w"}
    assert a["t"].tolist() == h["t"] and a["q"].shape == (len(h["t"]), 3)
    for name in ("q", "w"):
        as_json = np.where(np.isfinite(a[name]), a[name], None).tolist()
        assert as_json == h[name]
    a["q"][:] = 0.0  # copies: the buffer is not the caller's
    assert rec.arrays(["q"])["q"].any() == bool(samples)


def test_since_returns_only_later_samples():
    rec, everything = filled(100, 250)
    h = rec.history(["w"], since=0.9)
    assert h["t"] == [s[0] for s in everything[-100:] if s[0] > 0.9]
    assert set(h) == {"t", "w"}


def test_max_points_thins_evenly_and_keeps_the_newest():
    rec, everything = filled(1000, 1000)
    h = rec.history(["w"], max_points=30)
    assert 15 < len(h["t"]) <= 30
    assert h["t"][-1] == everything[-1][0]
    steps = np.diff(h["t"])
    np.testing.assert_allclose(steps, steps[0])


def test_unknown_signal_and_bad_arguments_raise_param_error_naming_them():
    rec, _ = filled(10, 5)
    with pytest.raises(ParamError, match="nope"):
        rec.history(["q", "nope"])
    with pytest.raises(ParamError, match="since"):
        rec.history(since=float("nan"))
    with pytest.raises(ParamError, match="max_points"):
        rec.history(max_points=0)


def test_clear_forgets_and_latest_copies():
    rec, everything = filled(10, 5)
    latest = rec.latest("q")
    np.testing.assert_array_equal(latest, everything[-1][1])
    latest[:] = 0.0
    np.testing.assert_array_equal(rec.latest("q"), everything[-1][1])
    rec.clear()
    assert len(rec) == 0 and rec.history()["t"] == [] and rec.latest("q") is None


def test_docstring_examples():
    assert doctest.testmod(app.lab.recorder).failed == 0
