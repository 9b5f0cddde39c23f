"""Flexible joint (seed 001 §7.7, §8.3.3): FL places the poles, motor-PD is always stable,
link-PD loses stability above the Routh-Hurwitz limit (= k without link friction).

The plant here is the test's own transcription of the two equations
    I q1'' + B_l q1' + Mgl sin q1 + k (q1 - q2) = 0,   J q2'' + B_m q2' + k (q2 - q1) = u
integrated by scipy; linearisations are finite-difference Jacobians of the
closed loop (plant + controller.update), not the module's polynomials.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from app.control.base import Measurement, Setpoint
from app.control.flexible import (
    FeedbackLinearization,
    LinkPD,
    MotorPD,
    char_poly,
    closed_loop_poles,
    fl_alpha_beta,
    fl_coordinates,
    link_pd_stability_limit,
)
from app.robots.flexible_link import FLEX


def f_plant(p, x, u):
    q1, v1, q2, v2 = x
    return np.array([v1, (-p.Mgl * np.sin(q1) - p.k * (q1 - q2) - p.B_l * v1) / p.I,
                     v2, (u - p.k * (q2 - q1) - p.B_m * v2) / p.J])


def meas(x, t=0.0):
    return Measurement(t, np.array([x[0], x[2]]), np.array([x[1], x[3]]))


def closed_loop_jacobian(p, ctrl, x_eq, y_d, h=1e-6):
    """d/dx of plant(x, u(x)) at x_eq (central differences), controller evaluated directly."""
    ref = Setpoint.hold(np.array([y_d, 0.0]))

    def f(x):
        ctrl.reset(meas(x))
        return f_plant(p, x, ctrl.update(meas(x), ref)[0])

    cols = [(f(x_eq + h * e) - f(x_eq - h * e)) / (2 * h) for e in np.eye(4)]
    return np.array(cols).T


def equilibrium(p, y_d):
    """Link at y_d, spring wound by Mgl sin(y_d)/k (§8.3.3 at rest)."""
    return np.array([y_d, 0.0, y_d + p.Mgl * np.sin(y_d) / p.k, 0.0])


def simulate(p, ctrl, x0, y_d, t_end):
    """Sampled loop (ZOH at ctrl.dt), scipy between samples; returns t (K,), x (K, 4)."""
    h = ctrl.dt
    x = np.array(x0, dtype=float)
    ref = Setpoint.hold(np.array([y_d, 0.0]))
    ctrl.reset(meas(x))
    ts, xs = [], []
    for k in range(int(round(t_end / h)) + 1):
        ts.append(k * h)
        xs.append(x.copy())
        u = ctrl.update(meas(x, k * h), ref)[0]
        x = solve_ivp(lambda t, z, u: f_plant(p, z, u), (0, h), x, args=(u,), rtol=1e-9,
                      atol=1e-11).y[:, -1]
    return np.array(ts), np.array(xs)


# -- the feedback-linearizing transformation (§8.3.3 steps 4, 5) ---------------------


@pytest.mark.parametrize("B_l, B_m", [(0.0, 0.0), (0.05, 0.3)])
def test_T1_to_T4_and_alpha_beta_are_the_lie_derivatives(B_l, B_m):
    """T_{i+1} = L_f T_i, L_g T_i = 0 (i < 4), L_g T4 = 1/beta, L_f T4 = -alpha/beta."""
    p = replace(FLEX, B_l=B_l, B_m=B_m)
    rng = np.random.default_rng(1)
    g = np.array([0.0, 0.0, 0.0, 1.0 / p.J])
    h = 1e-6
    for x in rng.normal(size=(5, 4)):
        f = f_plant(p, x, 0.0)
        grads = np.array([(fl_coordinates(p, x + h * e) - fl_coordinates(p, x - h * e)) / (2 * h)
                          for e in np.eye(4)]).T  # row i: grad T_i
        T = fl_coordinates(p, x)
        assert T[0] == x[0]
        np.testing.assert_allclose(grads[:3] @ f, T[1:], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(grads[:3] @ g, 0.0, atol=1e-6)
        alpha, beta = fl_alpha_beta(p, x)
        assert grads[3] @ g == pytest.approx(1.0 / beta, rel=1e-6)
        assert grads[3] @ f == pytest.approx(-alpha / beta, rel=1e-6, abs=1e-5)


def test_alpha_is_the_seeds_formula_with_sin_x1_x2_squared():
    """Seed 001 §8.3.3 Step 5 with the (Mgl/I) cos(x1) x2^2 typo read as sin(x1) x2^2."""
    p = FLEX
    I, J, k, Mgl = p.I, p.J, p.k, p.Mgl
    for x1, x2, x3, x4 in np.random.default_rng(2).normal(size=(5, 4)):
        seed = -(J * I / k) * (Mgl / I * np.sin(x1) * x2**2 + k / I * k / J * (x1 - x3)
                               + (Mgl / I * np.cos(x1) + k / I)
                               * (Mgl / I * np.sin(x1) + k / I * (x1 - x3)))
        alpha, beta = fl_alpha_beta(p, np.array([x1, x2, x3, x4]))
        assert alpha == pytest.approx(seed, rel=1e-12, abs=1e-12)
        assert beta == pytest.approx(J * I / k)


def test_feedback_linearization_gives_the_chosen_error_dynamics():
    """y = q1 obeys (s + 3)(s + 10)(s + 12)(s + 15) y~ = 0 on the nonlinear plant."""
    p = FLEX
    poles = [-3.0, -10.0, -12.0, -15.0]
    y_d = 0.8
    ctrl = FeedbackLinearization(p, poles=poles)
    x0 = np.array([0.0, 0.0, 0.0, 0.0])
    t, x = simulate(p, ctrl, x0, y_d, 3.0)
    # prediction: e = T(x) - (y_d, 0, 0, 0) evolves as e' = A_c e (companion form)
    c = np.poly(poles)
    A_c = np.diag(np.ones(3), 1)
    A_c[3] = -c[1:][::-1]
    e0 = fl_coordinates(p, x0) - np.array([y_d, 0, 0, 0])
    w, V = np.linalg.eig(A_c)
    coef = np.linalg.solve(V, e0)
    pred = (V @ (coef[:, None] * np.exp(np.outer(w, t)))).real[0]
    e = x[:, 0] - y_d
    assert np.max(np.abs(e - pred)) < 0.01 * abs(e0[0])
    late = t > 1.0  # the -3 mode dominates
    rate = np.polyfit(t[late], np.log(np.abs(e[late])), 1)[0]
    assert rate == pytest.approx(-3.0, rel=0.05)


def test_feedback_linearized_loop_linearises_to_the_chosen_poles():
    p = replace(FLEX, B_m=0.1)
    poles = np.array([-3.0, -5.0 - 2.0j, -5.0 + 2.0j, -9.0])
    ctrl = FeedbackLinearization(p, poles=poles)
    y_d = 0.6
    A = closed_loop_jacobian(p, ctrl, equilibrium(p, y_d), y_d)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(poles),
                               atol=1e-4)
    np.testing.assert_allclose(closed_loop_poles("fl", {"poles": poles}, p),
                               np.sort_complex(poles))
    ctrl.set_gains(p=-7.0)  # a 4-fold pole: compare polynomials, not ill-conditioned roots
    A = closed_loop_jacobian(p, ctrl, equilibrium(p, y_d), y_d)
    np.testing.assert_allclose(np.poly(A), np.poly([-7.0] * 4), rtol=1e-5)


# -- PD on the motor or on the link (§7.7) -----------------------------------------


@pytest.mark.parametrize("q1_eq", [0.0, 1.0])
def test_motor_pd_is_stable_for_a_sweep_of_gains(q1_eq):
    p = FLEX  # no friction at all: only K_D damps
    for Kp in (1.0, 10.0, 100.0, 1000.0):
        for Kd in (0.1, 1.0, 10.0, 100.0):
            ctrl = MotorPD(p, Kp=Kp, Kd=Kd)
            eig = np.linalg.eigvals(closed_loop_jacobian(p, ctrl, equilibrium(p, q1_eq), q1_eq))
            assert eig.real.max() < 0, (Kp, Kd, eig)
            np.testing.assert_allclose(
                np.sort_complex(eig),
                closed_loop_poles("motor_pd", {"Kp": Kp, "Kd": Kd}, p, q1_eq),
                rtol=1e-5, atol=1e-5)


def test_motor_pd_gravity_offset_puts_the_link_at_the_set_point():
    p = replace(FLEX, B_m=0.1)
    y_d = 0.7
    ctrl = MotorPD(p, Kp=50.0, Kd=5.0, dt=2e-3)
    _, x = simulate(p, ctrl, np.zeros(4), y_d, 6.0)
    assert x[-1, 0] == pytest.approx(y_d, abs=1e-3)
    ctrl.set_gains(gravity_offset=False)
    _, x = simulate(p, ctrl, np.zeros(4), y_d, 6.0)
    assert abs(x[-1, 0] - y_d) > 0.05  # without it the link sags


def test_link_pd_limit_is_k_without_link_friction():
    """Seed 001 §7.7: unstable 'when the proportional gain reaches ... the elasticity'."""
    for k in (5.0, 20.0, 80.0):
        for Mgl, B_m in ((0.0, 0.2), (4.905, 1.0), (10.0, 0.05)):
            p = replace(FLEX, k=k, B_m=B_m, m=Mgl / (FLEX.g * FLEX.l) if Mgl else 0.0)
            assert link_pd_stability_limit(p) == pytest.approx(k, rel=1e-9)
    assert link_pd_stability_limit(FLEX) == -np.inf  # no friction: never asymptotically stable


@pytest.mark.parametrize("B_l, B_m, Kd, q1_eq", [(0.0, 0.5, 0.0, 0.0), (0.05, 1.0, 0.1, 0.5)])
def test_link_pd_is_unstable_above_the_limit_and_stable_below(B_l, B_m, Kd, q1_eq):
    p = replace(FLEX, B_l=B_l, B_m=B_m)
    limit = link_pd_stability_limit(p, Kd=Kd, q1_eq=q1_eq)
    assert np.isfinite(limit) and limit > 0
    x_eq = equilibrium(p, q1_eq)
    growth = {}
    for factor in (0.9, 1.1):
        ctrl = LinkPD(p, Kp=factor * limit, Kd=Kd)
        eig = np.linalg.eigvals(closed_loop_jacobian(p, ctrl, x_eq, q1_eq))
        np.testing.assert_allclose(
            np.sort_complex(eig),
            np.sort_complex(np.roots(char_poly("link_pd", {"Kp": factor * limit, "Kd": Kd}, p,
                                               q1_eq))), rtol=1e-5, atol=1e-5)
        assert (eig.real.max() < 0) == (factor < 1), (factor, eig)
        # a short simulation from a small kick of the link
        t, x = simulate(replace(p), LinkPD(p, Kp=factor * limit, Kd=Kd, dt=2e-3),
                        x_eq + np.array([0.01, 0.0, 0.0, 0.0]), q1_eq, 6.0)
        growth[factor] = np.max(np.abs(x[t > 5.0, 0] - q1_eq)) / 0.01
    assert growth[0.9] < 0.2
    assert growth[1.1] > 5.0
