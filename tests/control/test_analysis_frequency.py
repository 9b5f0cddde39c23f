"""Sine sweep (app.control.analysis.frequency) against known transfer functions.

The records come from scipy.signal.lsim (the plant simulated from rest, transient
included); the reference is scipy.signal.freqs of the same polynomials.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import freqs, lsim

from app.control.analysis import (
    antiresonance_dips,
    frequency_point,
    resonance_peaks,
    sine_phasor,
    sine_sweep,
    sweep_from_records,
    tf_response,
)

# G(s) = 4 (0.5 s + 1) / ((s^2 + 1.2 s + 4)(0.2 s + 1)): stable, a lightly damped pair
NUM = [2.0, 4.0]
DEN = np.polymul([1.0, 1.2, 4.0], [0.2, 1.0])


def lsim_sine(num, den, t_end, dt, amp=0.7, phase=0.4):
    def simulate(w):
        t = np.arange(0.0, t_end, dt)
        u = amp * np.sin(w * t + phase)
        _, y, _ = lsim((num, den), u, t)
        return t, u, y
    return simulate


def test_sine_sweep_matches_the_transfer_function_to_1e_3():
    omegas = np.array([0.3, 1.0, 1.9, 3.0, 8.0])
    sw = sine_sweep(lsim_sine(NUM, DEN, 80.0, 2e-3), omegas, t_start=40.0)
    _, G = freqs(NUM, DEN, worN=omegas)
    np.testing.assert_allclose(sw.magnitude, np.abs(G), rtol=1e-3)
    np.testing.assert_allclose(sw.phase, np.unwrap(np.angle(G)), atol=1e-3)
    np.testing.assert_allclose(tf_response(NUM, DEN, omegas), G, rtol=1e-12)


def test_integrating_plants_are_measured_with_the_trend_term():
    """1/(s (s + 1)) rides on an offset, 1/(s^2 (s + 1)) on a ramp: trend=1 removes both."""
    omegas = np.array([0.5, 2.0, 5.0])
    for den in ([1.0, 1.0, 0.0], [1.0, 1.0, 0.0, 0.0]):
        sim = lsim_sine([1.0], den, 60.0, 2e-3)
        _, G = freqs([1.0], den, worN=omegas)
        sw = sine_sweep(sim, omegas, t_start=30.0)
        np.testing.assert_allclose(sw.magnitude, np.abs(G), rtol=1e-3)
        np.testing.assert_allclose(sw.phase, np.unwrap(np.angle(G)), atol=1e-3)
    t, u, y = sim(0.5)
    offset_only = frequency_point(t, u, y, 0.5, t_start=30.0, trend=0)
    assert abs(offset_only / G[0] - 1) > 0.01  # the ramp leaks into a fit without it


def test_peaks_and_dips_of_a_two_mass_response():
    """(s^2 + 0.02 s + 4)/((s^2 + 0.05 s + 25)(s + 1)): dip near 2, peak near 5 rad/s."""
    num, den = [1.0, 0.02, 4.0], np.polymul([1.0, 0.05, 25.0], [1.0, 1.0])
    w = np.geomspace(0.5, 20.0, 300)
    mag = np.abs(freqs(num, den, worN=w)[1])
    peaks, dips = resonance_peaks(w, mag), antiresonance_dips(w, mag)
    assert peaks.size == 1 and dips.size == 1
    # exact extrema of |G| on a fine grid
    fine = np.linspace(1.5, 6.0, 200001)
    mf = np.abs(freqs(num, den, worN=fine)[1])
    assert peaks[0] == pytest.approx(fine[np.argmax(mf)], rel=2e-3)
    assert dips[0] == pytest.approx(fine[np.argmin(mf)], rel=2e-3)
    # a monotone magnitude has neither
    assert resonance_peaks(w, 1 / (1 + w)).size == 0 and antiresonance_dips(w, 1 / w).size == 0


def test_small_ripples_are_not_peaks():
    w = np.linspace(1.0, 10.0, 91)
    mag = 1.0 / w * (1 + 0.05 * np.sin(5 * w))
    assert resonance_peaks(w, mag).size == 0
    assert resonance_peaks(w, mag, min_prominence=1.0).size > 0


def test_recorded_sweep_equals_the_callback_sweep():
    sim = lsim_sine(NUM, DEN, 60.0, 5e-3)
    omegas = [2.0, 0.5, 1.0]
    a = sine_sweep(sim, omegas)
    b = sweep_from_records((w, *sim(w)) for w in omegas)
    np.testing.assert_array_equal(a.omega, [0.5, 1.0, 2.0])
    np.testing.assert_allclose(a.G, b.G)


def test_sine_fit_and_window_checks():
    t = np.linspace(0.0, 2.0, 401)
    with pytest.raises(ValueError, match="shorter than one period"):
        frequency_point(t, np.sin(0.5 * t), np.sin(0.5 * t), 0.5)
    with pytest.raises(ValueError, match="omega"):
        sine_phasor(t, t, -1.0)
    with pytest.raises(ValueError, match="no component"):
        frequency_point(t, np.zeros_like(t), np.sin(20 * t), 20.0)
    with pytest.raises(ValueError, match="increasing"):
        resonance_peaks([3.0, 2.0, 1.0], [1.0, 2.0, 1.0])


def test_hann_taper_cuts_the_leakage_of_an_undamped_free_oscillation():
    """1/(s^2 + 25) driven at 3 rad/s from rest keeps its free 5 rad/s oscillation forever."""
    t = np.arange(0.0, 40.0, 1e-3)
    w, w0 = 3.0, 5.0
    u = np.sin(w * t)
    y = (np.sin(w * t) - w / w0 * np.sin(w0 * t)) / (w0**2 - w**2)  # closed form from rest
    G = 1.0 / (w0**2 - w**2)
    hann = frequency_point(t, u, y, w)
    rect = frequency_point(t, u, y, w, taper="none")
    assert abs(hann / G - 1) < 1e-4
    assert abs(rect / G - 1) > 10 * abs(hann / G - 1)


def test_an_undamped_antiresonance_counts_whichever_way_the_phase_unwraps():
    """Zeros on the imaginary axis (a frictionless two-mass motor response, seed 001 §7.7):
    the phase jumps by pi at the dip, down or up as np.unwrap rounds; both are a dip, while
    a valley with a flat phase is not."""
    w = np.geomspace(0.5, 5.0, 41)
    mag = np.abs((4.0 - w**2) / (w**2 * (9.0 - w**2)))       # zeros at 2, poles at 0, 3
    for sign in (-1.0, 1.0):
        phase = np.where(w < 2.0, -np.pi, -np.pi + sign * np.pi)
        phase = np.where(w < 3.0, phase, phase - np.pi)
        (dip,) = antiresonance_dips(w, mag, phase=phase)
        assert dip == pytest.approx(2.0, rel=0.02)
    flat = np.full_like(w, -np.pi)
    assert antiresonance_dips(w, mag, phase=flat).size == 0
