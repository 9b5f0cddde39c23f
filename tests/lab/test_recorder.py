"""The recorder against a plain Python list of every sample (the obvious reference).

The ring alone (``archive=0``) keeps the newest samples; with the archive the history is
the whole run: every s-th sample that left the ring, s the smallest power of two that
fits them into the archive's rows, then the ring.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import app.lab.recorder
from app.lab.recorder import Recorder
from app.lab.spec import ParamError


def filled(capacity: int, samples: int, archive: int = 0) -> tuple[Recorder, list[tuple]]:
    rng = np.random.default_rng(1)
    rec = Recorder([("q", (3,)), ("T", (4, 4)), ("w", ())], capacity=capacity, archive=archive)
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


def whole_run(everything: list[tuple], capacity: int, archive: int) -> list[tuple]:
    """The samples a whole-run history must hold, computed from the list of all samples."""
    evicted = max(len(everything) - capacity, 0)
    stride = 1
    while -(-evicted // stride) > archive:
        stride *= 2
    return everything[:evicted:stride] + everything[evicted:]


@given(capacity=st.integers(1, 40), archive=st.integers(1, 20).map(lambda a: 2 * a),
       samples=st.integers(0, 1500))
@settings(max_examples=80, deadline=None)
def test_history_is_the_whole_run_thinned_by_powers_of_two_then_the_ring(
        capacity, archive, samples):
    rec, everything = filled(capacity, samples, archive)
    kept = whole_run(everything, capacity, archive)
    h = rec.history()
    assert len(rec) == len(kept) <= capacity + archive
    assert h["t"] == [s[0] for s in kept]
    np.testing.assert_array_equal(np.array(h["T"]).reshape(-1, 4, 4),
                                  np.reshape([s[2] for s in kept], (-1, 4, 4)))
    assert h["w"] == [s[3] for s in kept]
    # since and max_points select across the archive and the ring alike
    if kept:
        cut = kept[len(kept) // 3][0]
        assert rec.history(["w"], since=cut)["t"] == [s[0] for s in kept if s[0] > cut]
        thin = rec.history(["w"], max_points=7)["t"]
        assert len(thin) <= 7 and thin[-1] == kept[-1][0] and set(thin) <= set(h["t"])


def test_the_archive_is_allocated_only_when_the_ring_overflows_and_memory_stays_bounded():
    rec, _ = filled(100, 100, archive=50)
    assert rec._a_table is None
    rec, everything = filled(100, 20000, archive=50)
    assert rec._a_table.shape[0] == 50 and len(rec) <= 150
    assert rec.history()["t"][0] == everything[0][0]  # the first sample is still there
    rec.clear()
    assert len(rec) == 0 and rec.history()["t"] == [] and rec.archive_stride == 1


def test_docstring_examples():
    assert doctest.testmod(app.lab.recorder).failed == 0
