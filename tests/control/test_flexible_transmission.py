"""Flexible transmission (seed 001 §7.7) and the geared link (§5.2), independently checked.

The transfer functions are compared with the finite-difference linearisation of the
test's own plant equations (scipy ss2tf); the sine sweep of app.control.analysis runs
on exact responses of the transfer functions (scipy tf2ss + expm, started from rest);
the rigid limit is integrated by scipy's solve_ivp.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.signal import ss2tf, tf2ss

from app.control.analysis import antiresonance_dips, sine_sweep
from app.control.flexible import plant_rhs
from app.control.flexible_transmission import (
    antiresonance,
    geared_params,
    link_tf,
    motor_tf,
    resonance,
    rigid_rhs,
    rigid_spring_torque,
    to_link_side,
    undamped_modes,
)
from app.robots.flexible_link import FLEX

FREE = replace(FLEX, m=0.0)  # Mgl = 0, no friction: seed 001 §7.7's setting


def f_plant(p, x, u):
    q1, v1, q2, v2 = x
    return np.array([v1, (-p.Mgl * np.sin(q1) - p.k * (q1 - q2) - p.B_l * v1) / p.I,
                     v2, (u - p.k * (q2 - q1) - p.B_m * v2) / p.J])


def monic(c):
    c = np.trim_zeros(np.asarray(c, dtype=float), "f")
    return c / c[0]


@pytest.mark.parametrize("p, q1_eq", [(FREE, 0.0), (replace(FLEX, B_l=0.05, B_m=0.3), 0.6)])
def test_transfer_functions_are_the_linearised_plant(p, q1_eq):
    u_eq = p.Mgl * np.sin(q1_eq)
    x_eq = np.array([q1_eq, 0.0, q1_eq + u_eq / p.k, 0.0])
    h = 1e-6
    A = np.array([(f_plant(p, x_eq + h * e, u_eq) - f_plant(p, x_eq - h * e, u_eq)) / (2 * h)
                  for e in np.eye(4)]).T
    B = ((f_plant(p, x_eq, u_eq + h) - f_plant(p, x_eq, u_eq - h)) / (2 * h))[:, None]
    for tf, row in ((link_tf, 0), (motor_tf, 2)):
        num_ref, den_ref = ss2tf(A, B, np.eye(4)[row:row + 1], np.zeros((1, 1)))
        num, den = tf(p, q1_eq)
        scale = den[0]
        np.testing.assert_allclose(den / scale, den_ref, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(np.trim_zeros(num / scale, "f"),
                                   np.trim_zeros(np.round(num_ref[0], 9), "f"), rtol=1e-6)


def test_denominator_is_the_seeds_expansion():
    """Seed 001 §7.7: J_m J_l s^4 + (J_l B_m + J_m B_l) s^3 + (k (J_m + J_l) + B_m B_l) s^2
    + k (B_m + B_l) s (J_l = I, J_m = J)."""
    p = replace(FREE, B_l=0.07, B_m=0.2)
    I, J, k, Bl, Bm = p.I, p.J, p.k, p.B_l, p.B_m
    seed = [J * I, I * Bm + J * Bl, k * (J + I) + Bm * Bl, k * (Bm + Bl), 0.0]
    np.testing.assert_allclose(link_tf(p)[1], seed, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(motor_tf(p)[0], [I, Bl, k])


def test_catalogue_defaults_give_17_9_and_10_9_rad_per_s():
    """LABS.md §5 flexible-joint item 2: k = 20, J = 0.1, I = 0.1669 -> 17.9 and 10.9 rad/s."""
    assert (FLEX.k, FLEX.J) == (20.0, 0.1)
    assert FLEX.I == pytest.approx(2.0 * (3 * 0.02**2 + 0.5**2) / 12 + 2.0 * 0.25**2)
    assert FLEX.I == pytest.approx(0.1669, abs=5e-5)
    w_r = np.sqrt(FLEX.k * (FLEX.J + FLEX.I) / (FLEX.J * FLEX.I))
    w_a = np.sqrt(FLEX.k / FLEX.I)
    assert (round(w_r, 1), round(w_a, 1)) == (17.9, 10.9)
    # the module's frequencies are the poles and zeros of its own polynomials
    num, den = motor_tf(FREE)
    assert resonance(FREE) == pytest.approx(w_r, rel=1e-12)
    assert antiresonance(FREE) == pytest.approx(w_a, rel=1e-12)
    np.testing.assert_allclose(np.sort(np.abs(np.roots(den))), [0, 0, w_r, w_r], atol=1e-6)
    np.testing.assert_allclose(np.abs(np.roots(num)), [w_a, w_a], rtol=1e-12)


def test_gravity_splits_the_rigid_mode_off_zero():
    p, q = FLEX, 0.4
    w = undamped_modes(p, q)
    den = np.polymul([p.I, 0, p.k + p.Mgl * np.cos(q)], [p.J, 0, p.k])
    den[-1] -= p.k**2
    np.testing.assert_allclose(np.sort(np.abs(np.roots(den)))[::2], w, rtol=1e-9)
    assert antiresonance(p, q) == pytest.approx(np.sqrt((p.k + p.Mgl * np.cos(q)) / p.I))


def exact_sine_response(num, den, t_end=40.0, dt=5e-3):
    """simulate(omega) -> (t, u, y): y of num/den from rest under u = sin(omega t), exactly
    (the plant and the sine generator as one linear system, stepped by expm)."""
    A, B, C, D = tf2ss(num, den)
    n = A.shape[0]

    def simulate(w):
        Aa = np.zeros((n + 2, n + 2))
        Aa[:n, :n], Aa[:n, n] = A, B[:, 0]
        Aa[n, n + 1], Aa[n + 1, n] = w, -w  # z_n = sin(w t), z_{n+1} = cos(w t)
        t = np.arange(0.0, t_end, dt)
        Z = np.zeros((1, n + 2))
        Z[0, n + 1] = 1.0
        P = expm(Aa * dt)
        while Z.shape[0] < t.size:  # Z[m:2m] = Z[0:m] P^m
            Z = np.vstack([Z, Z @ P.T])
            P = P @ P
        Z = Z[:t.size]
        return t, Z[:, n], Z[:, :n] @ C[0] + D[0, 0] * Z[:, n]

    return simulate


def test_sine_sweep_finds_the_resonance_and_the_antiresonance_within_2_percent():
    omegas = np.geomspace(6.0, 30.0, 60)
    w_r = np.sqrt(FREE.k * (FREE.J + FREE.I) / (FREE.J * FREE.I))
    w_a = np.sqrt(FREE.k / FREE.I)
    link = sine_sweep(exact_sine_response(*link_tf(FREE)), omegas)
    motor = sine_sweep(exact_sine_response(*motor_tf(FREE)), omegas)
    (peak_l,) = link.peaks()
    (peak_m,) = motor.peaks()
    (dip_m,) = motor.dips()
    assert peak_l == pytest.approx(w_r, rel=0.02)
    assert peak_m == pytest.approx(w_r, rel=0.02)
    assert dip_m == pytest.approx(w_a, rel=0.02)
    # Theta_l/U has no zeros: its valley at w_r/sqrt(2) (between the 1/w^2 roll-off and the
    # resonance) is a minimum of |G| but no antiresonance, and the phase test says so
    assert link.dips().size == 0
    (valley,) = antiresonance_dips(link.omega, link.magnitude)
    assert valley == pytest.approx(w_r / np.sqrt(2), rel=0.02)


# -- seed 001 §5.2: the geared link and its rigid limit ------------------------------


def test_reflected_model_is_the_motor_side_model():
    """§5.2's J_l th_l'' + Mgl sin th_l = k (th_m/r - th_l), J_m th_m'' + (k/r)(th_m/r - th_l)
    = u_m, against plant_rhs with theta_m <- theta_m/r, J_m <- r^2 J_m, u <- r u_m."""
    J_l, J_m, r, k, m, l = 0.16687, 1e-5, 100.0, 20.0, 2.0, 0.25
    p = geared_params(J_l=J_l, J_m=J_m, r=r, k=k, m=m, l=l)
    Mgl = m * 9.81 * l
    rng = np.random.default_rng(6)
    for th_l, w_l, th_m, w_m, u_m in rng.normal(size=(5, 5)):
        th_m, w_m = r * th_m, r * w_m
        acc_l = (k * (th_m / r - th_l) - Mgl * np.sin(th_l)) / J_l
        acc_m = (u_m - k / r * (th_m / r - th_l)) / J_m
        q2, u = to_link_side(th_m, u_m, r)
        x = np.array([th_l, w_l, q2, w_m / r])
        np.testing.assert_allclose(plant_rhs(p, x, u), [w_l, acc_l, w_m / r, acc_m / r],
                                   rtol=1e-10)


def test_the_response_approaches_the_rigid_link_as_k_grows():
    """k -> inf: (r^2 J_m + J_l) theta'' + Mgl sin theta = r u_m (seed 001 §5.2); q1 - theta
    and k (q2 - q1) - F shrink like 1/k."""
    u = lambda t: 3.0 * np.sin(np.pi * t / 2) ** 2 if t < 2.0 else 0.0  # noqa: E731
    t = np.linspace(0.0, 3.0, 601)
    rigid = solve_ivp(lambda s, x: rigid_rhs(FLEX, x, u(s)), (0, 3), [0.0, 0.0], t_eval=t,
                      rtol=1e-11, atol=1e-12, method="DOP853").y
    F = np.array([rigid_spring_torque(FLEX, rigid[:, i], u(s)) for i, s in enumerate(t)])
    err, err_F = [], []
    for k in (1e2, 1e3, 1e4):
        p = replace(FLEX, k=k)
        x = solve_ivp(lambda s, z, p=p: f_plant(p, z, u(s)), (0, 3), np.zeros(4), t_eval=t,
                      rtol=1e-11, atol=1e-12, method="DOP853").y
        err.append(np.max(np.abs(x[0] - rigid[0])))
        err_F.append(np.max(np.abs(k * (x[2] - x[0]) - F)))
    assert np.max(np.abs(rigid[0])) > 0.5  # a real swing
    for e in (err, err_F):
        assert e[1] == pytest.approx(e[0] / 10, rel=0.3) and e[2] == pytest.approx(e[1] / 10,
                                                                                   rel=0.3)
    assert err[2] < 5e-4 and err_F[2] < 1.5e-3  # rad, N m at k = 1e4 N m/rad
