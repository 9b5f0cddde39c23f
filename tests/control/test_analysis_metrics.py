"""Step metrics and windowed RMS (app.control.analysis) against closed forms.

References: PT1 K (1 - exp(-t/T)): t_r = T ln 9, t_s(2 %) = T ln 50, no overshoot;
PT2 with damping d < 1: overshoot exp(-pi d/sqrt(1 - d^2)), peak time pi/omega_d,
rise and settling times from root finding (scipy brentq) on the closed form, the
settling time inside the envelope bound; RMS against a brute-force window sum.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import lti

from app.control.analysis import (
    RunningRMS,
    overshoot,
    peak_time,
    rise_time,
    settling_time,
    steady_state_error,
    step_metrics,
    windowed_rms,
)


def pt2(t, d, w):
    """Unit step response of w^2/(s^2 + 2 d w s + w^2), d < 1."""
    wd = w * np.sqrt(1 - d * d)
    return 1 - np.exp(-d * w * t) * (np.cos(wd * t) + d / np.sqrt(1 - d * d) * np.sin(wd * t))


def test_pt1_step_rise_is_T_ln9_settling_T_ln50_and_no_overshoot():
    T, K, U, t0, y0 = 0.5, 2.0, 0.3, 1.0, -0.4
    t = np.arange(0.0, 12.0, 1e-3)
    y = y0 + np.where(t > t0, K * U * (1 - np.exp(-(t - t0) / T)), 0.0)
    m = step_metrics(t, y, t0=t0, reference=y0 + K * U)
    assert m.rise_time == pytest.approx(T * np.log(9.0), rel=1e-5)
    assert m.settling_time == pytest.approx(T * np.log(50.0), rel=1e-5)
    assert m.overshoot == 0.0
    assert np.isnan(m.peak_time)
    assert m.y0 == pytest.approx(y0) and m.y_final == pytest.approx(y0 + K * U, rel=1e-9)
    assert abs(m.steady_state_error) < 1e-9
    # a 5 % band: T ln 20
    assert settling_time(t, y, t0=t0, band=0.05) == pytest.approx(T * np.log(20.0), rel=1e-5)


@pytest.mark.parametrize("d", [0.1, 0.3, 0.5, 0.7, 0.9])
def test_pt2_overshoot_and_peak_time_are_the_closed_forms(d):
    w = 3.0
    t = np.arange(0.0, 40.0 / (d * w), 1e-3)
    y = 2.0 * pt2(t, d, w)  # a step of height 2
    Mp = 100 * np.exp(-np.pi * d / np.sqrt(1 - d * d))
    assert overshoot(t, y) == pytest.approx(Mp, rel=1e-5)
    assert peak_time(t, y) == pytest.approx(np.pi / (w * np.sqrt(1 - d * d)), abs=1e-5)


@pytest.mark.parametrize("d", [0.2, 0.45, 0.7])
def test_pt2_settling_time_is_the_last_exit_from_the_2_percent_band(d):
    w = 2.0
    wd = w * np.sqrt(1 - d * d)
    t = np.arange(0.0, 60.0 / (d * w), 1e-3)
    ts = settling_time(t, pt2(t, d, w))
    # envelope bound exp(-d w t)/sqrt(1 - d^2) = 0.02; the last exit lies within pi/wd before
    T_env = np.log(1 / (0.02 * np.sqrt(1 - d * d))) / (d * w)
    assert T_env - np.pi / wd < ts <= T_env
    assert ts == pytest.approx(4.0 / (d * w), rel=0.25)  # the rule of thumb 4/(d w_n)
    # the exact last exit: root of |y - 1| = 0.02 found from the closed form
    grid = np.linspace(T_env - np.pi / wd, T_env, 20001)
    e = np.abs(pt2(grid, d, w) - 1) - 0.02
    last = np.flatnonzero(e > 0)[-1]
    exact = brentq(lambda s: abs(pt2(s, d, w) - 1) - 0.02, grid[last], grid[last + 1])
    assert ts == pytest.approx(exact, abs=1e-6)


def test_pt2_rise_time_matches_root_finding_and_a_simulated_step():
    d, w = 0.4, 5.0
    t = np.arange(0.0, 10.0, 1e-3)
    t10 = brentq(lambda s: pt2(s, d, w) - 0.1, 0.0, 1.0)
    t90 = brentq(lambda s: pt2(s, d, w) - 0.9, 0.0, 1.0)
    # linear interpolation between 1 ms samples: error <= y'' dt^2 / (8 y') ~ 1e-6 s
    assert rise_time(t, pt2(t, d, w)) == pytest.approx(t90 - t10, abs=2e-6)
    # the same from scipy's simulation of the transfer function
    ts, ys = lti([w * w], [1, 2 * d * w, w * w]).step(T=t)
    m = step_metrics(ts, ys)
    assert m.rise_time == pytest.approx(t90 - t10, rel=1e-4)
    assert m.overshoot == pytest.approx(100 * np.exp(-np.pi * d / np.sqrt(1 - d * d)), rel=1e-4)


def test_steady_state_error_of_a_p_loop_on_a_pt1_is_one_over_one_plus_K():
    K = 4.0  # y' = -y + K (1 - y): y -> K/(1 + K)
    t = np.arange(0.0, 10.0, 1e-3)
    y = K / (1 + K) * (1 - np.exp(-(1 + K) * t))
    assert steady_state_error(t, y, 1.0) == pytest.approx(1 / (1 + K), rel=1e-9)
    r = np.ones_like(t)
    assert steady_state_error(t, y, r, tail=0.1) == pytest.approx(1 / (1 + K), rel=1e-9)


def test_bad_records_are_refused_with_the_parameter_named():
    t = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match="strictly increasing"):
        rise_time(t[::-1], t)
    with pytest.raises(ValueError, match="y must have"):
        overshoot(t, t[:-1])
    with pytest.raises(ValueError, match="no step"):
        step_metrics(t, np.ones_like(t))
    with pytest.raises(ValueError, match="band"):
        settling_time(t, t, band=1.5)
    with pytest.raises(ValueError, match="levels"):
        rise_time(t, t, levels=(0.9, 0.1))
    with pytest.raises(ValueError, match="t0"):
        step_metrics(t, t, t0=2.0)


def test_a_response_still_outside_the_band_has_no_settling_time():
    t = np.linspace(0.0, 1.0, 1001)
    y = 1 - np.exp(-t)  # far from settled at 1 s, final value given
    assert np.isnan(settling_time(t, y, y_final=1.0))


# -- RMS ---------------------------------------------------------------------------


def brute_rms(x, N):
    return np.array([np.sqrt(np.mean(x[max(0, k - N + 1):k + 1] ** 2, axis=0))
                     for k in range(len(x))])


def test_rms_of_a_sine_over_whole_periods_is_amplitude_over_sqrt2():
    dt, A, f = 1e-3, 1.7, 2.0
    t = np.arange(0.0, 3.0, dt)
    r = windowed_rms(t, A * np.sin(2 * np.pi * f * t + 0.3), 1.0 / f)
    assert r[-1] == pytest.approx(A / np.sqrt(2), rel=1e-9)
    assert np.all(np.abs(r[t > 0.5] - A / np.sqrt(2)) < 1e-9)


@pytest.mark.parametrize("shape", [(), (3,)])
def test_running_rms_equals_the_batch_form_and_a_brute_force_window(shape):
    rng = np.random.default_rng(0)
    dt, N = 2e-3, 50
    x = rng.normal(size=(700,) + shape)
    t = np.arange(700) * dt
    batch = windowed_rms(t, x, N * dt)
    run = RunningRMS.for_duration(N * dt, dt, shape)
    live = np.array([run.update(v) for v in x])
    ref = brute_rms(x, N)
    np.testing.assert_allclose(batch, ref, rtol=1e-10)
    np.testing.assert_allclose(live, ref, rtol=1e-10)


def test_running_rms_does_not_drift_after_large_values_leave_the_window():
    N = 100
    x = np.concatenate([np.full(1000, 1e6), 1e-3 * np.sin(np.arange(3000))])
    run = RunningRMS(N)
    live = np.array([run.update(v) for v in x])
    np.testing.assert_allclose(live[-500:], brute_rms(x, N)[-500:], rtol=1e-9)


def test_running_rms_refuses_bad_windows_and_shapes():
    with pytest.raises(ValueError, match="samples"):
        RunningRMS(0)
    with pytest.raises(ValueError, match="window"):
        RunningRMS.for_duration(1e-4, 1e-3)
    run = RunningRMS(3, (2,))
    with pytest.raises(ValueError, match="shape"):
        run.update(1.0)
    assert np.all(run.value == 0.0)
