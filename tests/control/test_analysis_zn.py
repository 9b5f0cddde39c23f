"""Ziegler-Nichols experiments (seed 001 §7.5) on models with known answers.

- Step-response method on a FOPDT K_p e^{-L s}/(T s + 1): R = K_p/T, L = the delay,
  and the table reads the classical 1.2 T/(K_p L), 2 L, L/2; on the speed plant
  1/(0.1 s^2 + s + 1) (scipy's step) the tangent at the analytic inflection point.
- Ultimate-gain method: P control of 1/(s + 1)^3 (closed loop (s + 1)^3 + K) has
  K_u = 8, omega_u = sqrt(3); of 1/(0.1 s^3 + s^2 + s) K_u = 10, omega_u = sqrt(10)
  (Routh). The loops are simulated by scipy's solve_ivp, not by the module.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import lti, tf2ss

from app.control.analysis import (
    oscillation,
    ultimate_gain_experiment,
    zn_step_experiment,
    zn_step_gains,
    zn_ultimate_gains,
)


def test_step_experiment_on_fopdt_finds_R_L_and_the_classical_table():
    Kp, T, L, U, t0 = 2.0, 1.5, 0.4, 0.5, 0.2
    dt = 1e-4
    t = np.arange(0.0, 12.0, dt)
    y = 0.3 + np.where(t > t0 + L, U * Kp * (1 - np.exp(-(t - t0 - L) / T)), 0.0)
    st = zn_step_experiment(t, y, U=U, t0=t0)
    assert st.R == pytest.approx(Kp / T, rel=1e-3)
    assert st.L == pytest.approx(L, abs=2 * dt)
    g = st.gains("PID")
    assert g.K == pytest.approx(1.2 * T / (Kp * L), rel=2e-3)
    assert (g.Ti, g.Td) == pytest.approx((2 * L, L / 2), abs=4 * dt)
    pi = st.gains("PI")
    assert pi.K == pytest.approx(0.9 * T / (Kp * L), rel=2e-3)
    assert pi.Ti == pytest.approx(3 * L, abs=6 * dt) and pi.Td == 0.0
    # the tangent passes through the initial level at t0 + L
    assert st.tangent(t0 + st.L) == pytest.approx(0.3, abs=1e-12)
    assert st.as_dict() == {"R_slope": st.R, "L_lag": st.L}


def test_step_experiment_on_the_speed_plant_is_the_inflection_tangent():
    """LABS.md §4.8 claim 3: 1/(0.1 s^2 + s + 1): R = 0.835, L = 0.0684, K = 21.0."""
    p1, p2 = np.roots([0.1, 1.0, 1.0])
    t_inf = np.log(p2 / p1) / (p1 - p2)  # y'' = 0
    y_inf = 1 + (p2 * np.exp(p1 * t_inf) - p1 * np.exp(p2 * t_inf)) / (p1 - p2)
    R_ref = p1 * p2 / (p1 - p2) * (np.exp(p1 * t_inf) - np.exp(p2 * t_inf))
    L_ref = t_inf - y_inf / R_ref
    t, y = lti([1.0], [0.1, 1.0, 1.0]).step(T=np.arange(0.0, 8.0, 1e-4))
    st = zn_step_experiment(t, y)
    assert st.R == pytest.approx(R_ref, rel=1e-6)
    assert st.L == pytest.approx(L_ref, rel=1e-4)
    assert st.t_star == pytest.approx(t_inf, abs=1e-4)
    assert (st.R, st.L) == pytest.approx((0.835, 0.0684), rel=1e-3)
    g = st.gains()
    assert (g.K, g.Ti, g.Td) == pytest.approx((21.0, 0.137, 0.034), rel=0.01)


def test_the_seed_tables_by_their_printed_ratios():
    g = zn_step_gains(2.0, 0.5)
    assert (g.K, g.Ti, g.Td) == pytest.approx((6 / (5 * 2.0 * 0.5), 1.0, 0.25))
    assert g.parallel() == pytest.approx((1.2, 1.2, 0.3))
    assert g.as_pid() == {"K": g.K, "Ti": 1.0, "Td": 0.25}
    u = zn_ultimate_gains(8.0, 4.0)
    assert (u.K, u.Ti, u.Td) == pytest.approx((4.8, 2.0, 0.5))
    u = zn_ultimate_gains(8.0, 4.0, "PI")
    assert (u.K, u.Ti, u.Td) == pytest.approx((3.6, 10 / 3, 0.0))
    with pytest.raises(ValueError, match="L"):
        zn_step_gains(1.0, 0.0)
    with pytest.raises(ValueError, match="kind"):
        zn_ultimate_gains(1.0, 1.0, "PD")


def p_loop(den, t_end=60.0, dt=0.01):
    """simulate(K) of u = K (1 - y) on 1/den(s), unit step reference, by solve_ivp."""
    A, B, C, _ = tf2ss([1.0], den)
    Acl_of = lambda K: A - K * B @ C  # noqa: E731

    def simulate(K):
        Acl = Acl_of(K)
        t = np.arange(0.0, t_end, dt)
        sol = solve_ivp(lambda _, x: Acl @ x + K * B[:, 0], (0.0, t_end), np.zeros(A.shape[0]),
                        t_eval=t, rtol=1e-10, atol=1e-12, method="LSODA")
        return sol.t, (C @ sol.y)[0]

    return simulate


def test_ultimate_gain_of_a_third_order_lag_is_8_at_omega_sqrt3():
    res = ultimate_gain_experiment(p_loop(np.poly([-1.0, -1.0, -1.0])), 1.0)
    assert res.K_u == pytest.approx(8.0, rel=5e-4)
    assert res.omega_u == pytest.approx(np.sqrt(3.0), rel=5e-4)
    assert res.T_u == pytest.approx(2 * np.pi / np.sqrt(3.0), rel=5e-4)
    g = res.gains()
    assert (g.K, g.Ti, g.Td) == pytest.approx((4.8, np.pi / np.sqrt(3), np.pi / (4 * np.sqrt(3))),
                                              rel=3e-3)
    # every run below K_u decayed, every run above grew
    for K, sigma, _ in res.runs:
        if abs(K / 8.0 - 1) > 2e-3:
            assert (sigma > 0) == (K > 8.0), (K, sigma)


def test_ultimate_gain_of_the_stand_with_inductance_is_10():
    """LABS.md §4.8 claim 3: 1/(0.1 s^3 + s^2 + s): K_u = 10, T_u = 2 pi/sqrt(10) = 1.987 s."""
    res = ultimate_gain_experiment(p_loop([0.1, 1.0, 1.0, 0.0], t_end=40.0, dt=0.005), 2.0)
    assert res.K_u == pytest.approx(10.0, rel=5e-4)
    assert res.T_u == pytest.approx(2 * np.pi / np.sqrt(10.0), rel=5e-4)
    g = res.gains()
    assert (g.K, g.Ti, g.Td) == pytest.approx((6.0, 0.993, 0.248), rel=0.01)
    pi = res.gains("PI")
    assert (pi.K, pi.Ti) == pytest.approx((4.5, 1.656), rel=0.01)
    assert res.as_dict() == {"K_u": res.K_u, "T_u": res.T_u}


@pytest.mark.parametrize("K", [2.0, 5.0, 12.0])
def test_measured_growth_rate_is_the_dominant_pole_real_part(K):
    t, y = p_loop(np.poly([-1.0, -1.0, -1.0]))(K)
    osc = oscillation(t, y)
    s = -1 + np.cbrt(K) * np.exp(1j * np.pi / 3)  # roots of (s + 1)^3 = -K
    assert osc.growth_rate == pytest.approx(s.real, abs=2e-3)
    assert osc.period == pytest.approx(2 * np.pi / s.imag, rel=2e-3)


def test_sweep_refuses_a_start_above_K_u_and_a_loop_that_never_oscillates():
    with pytest.raises(ValueError, match="K_start"):
        ultimate_gain_experiment(p_loop(np.poly([-1.0, -1.0, -1.0])), 10.0)
    with pytest.raises(RuntimeError, match="K_max"):
        ultimate_gain_experiment(p_loop([1.0, 1.0], t_end=10.0), 1.0, K_max=100.0)
