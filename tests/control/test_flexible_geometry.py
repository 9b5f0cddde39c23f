"""The flexible joint's Frobenius check (seed 001 §8.1-8.3) against an independent transcription.

The vector fields here are the test's own f(x), g of §8.3.3 Step 1 (+ §7.7 friction) with
its own central-difference Jacobians; the closed loop for y4' = v is integrated by scipy.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from app.control.base import Measurement, Setpoint
from app.control.flexible import FeedbackLinearization, fl_coordinates
from app.control.flexible_geometry import (
    ad_fields,
    ad_fields_numeric,
    chain_residual,
    field_brackets,
    frobenius_det,
    involutivity_residual,
    lie_bracket,
    pde_conditions,
)
from app.robots.flexible_link import FLEX

PARAMS = [FLEX, replace(FLEX, B_l=0.05, B_m=0.3), replace(FLEX, k=3.0, J=0.02, m=5.0)]


def f_plant(p, x):
    q1, v1, q2, v2 = x
    return np.array([v1, (-p.Mgl * np.sin(q1) - p.k * (q1 - q2) - p.B_l * v1) / p.I,
                     v2, (-p.k * (q2 - q1) - p.B_m * v2) / p.J])


def jac(F, x, h):
    return np.array([(F(x + h * e) - F(x - h * e)) / (2 * h) for e in np.eye(x.size)]).T


def own_fields(p, x, h=0.5):
    """X1..X4 at x by the test's own nested brackets [f, X] = DX f - Df X.

    A large step is exact here up to rounding (f is affine in x2..x4; the recursion
    meets sin x1 only through zero entries); small steps amplify rounding per level.
    """
    f = lambda z: f_plant(p, z)  # noqa: E731
    X = [lambda z: np.array([0.0, 0.0, 0.0, 1.0 / p.J])]
    for _ in range(3):
        X.append(lambda z, Xk=X[-1]: jac(Xk, z, h) @ f(z) - jac(f, z, h) @ Xk(z))
    return np.column_stack([Xi(x) for Xi in X])


@pytest.mark.parametrize("p", PARAMS)
def test_ad_fields_are_the_repeated_brackets_of_the_model(p):
    for x in np.random.default_rng(3).normal(scale=1.5, size=(4, 4)):
        ref = own_fields(p, x)
        scale = np.abs(ref).max()
        np.testing.assert_allclose(ad_fields(p), ref, atol=1e-8 * scale)
        np.testing.assert_allclose(ad_fields_numeric(p, x), ref, atol=1e-8 * scale)


def test_frictionless_fields_are_the_seeds_step2_vectors():
    """Seed 001 §8.3.3 Step 2 (its Step 3 prints X4's third entry as -k/J^2: a sign slip)."""
    I, J, k = FLEX.I, FLEX.J, FLEX.k
    seed = np.array([[0, 0, 0, 1 / J], [0, 0, -1 / J, 0], [0, k / (J * I), 0, -k / J**2],
                     [-k / (J * I), 0, k / J**2, 0]]).T
    np.testing.assert_allclose(ad_fields(FLEX), seed, rtol=1e-15)


@pytest.mark.parametrize("p", PARAMS)
def test_det_is_k2_over_J4_I2_and_the_rank_is_4(p):
    M = own_fields(p, np.array([0.3, -0.2, 0.5, 0.1]))
    assert np.linalg.det(M) == pytest.approx(p.k**2 / (p.J**4 * p.I**2), rel=1e-8)
    assert frobenius_det(p) == pytest.approx(np.linalg.det(M), rel=1e-8)
    assert np.linalg.matrix_rank(M) == 4


@pytest.mark.parametrize("B_m", [0.0, 0.3])
def test_without_the_spring_the_rank_drops_to_2(B_m):
    p = replace(FLEX, k=0.0, B_m=B_m)
    M = own_fields(p, np.array([0.3, -0.2, 0.5, 0.1]))
    assert np.linalg.matrix_rank(M, tol=1e-9 * np.abs(M).max()) == 2
    assert frobenius_det(p) == 0.0


@pytest.mark.parametrize("p", PARAMS)
def test_all_brackets_of_the_fields_vanish(p):
    """[X_i, X_j] = 0 (seed 001 §8.3.3), so span{X1, X2, X3} is involutive."""
    for x in np.random.default_rng(4).normal(scale=1.5, size=(3, 4)):
        B = field_brackets(p, x)
        assert np.abs(B).max() < 1e-7 * np.abs(ad_fields(p)).max()
        Xc = [lambda z, c=c: c for c in ad_fields(p).T[:3]]
        assert involutivity_residual(Xc, x) == 0.0


def test_the_involutivity_check_detects_a_non_involutive_distribution():
    """Rolling wheel: g1 = (cos th, sin th, 0), g2 = (0, 0, 1); [g1, g2] = (sin th, -cos th, 0)."""
    g1 = lambda x: np.array([np.cos(x[2]), np.sin(x[2]), 0.0])  # noqa: E731
    g2 = lambda x: np.array([0.0, 0.0, 1.0])  # noqa: E731
    x = np.array([0.2, -0.1, 0.7])
    np.testing.assert_allclose(lie_bracket(g1, g2, x), [np.sin(0.7), -np.cos(0.7), 0.0],
                               atol=1e-9)
    assert involutivity_residual([g1, g2], x) == pytest.approx(1.0, abs=1e-9)
    # adding the bracket direction closes the distribution
    g3 = lambda x: np.array([np.sin(x[2]), -np.cos(x[2]), 0.0])  # noqa: E731
    assert involutivity_residual([g1, g2, g3], x) < 1e-8


def test_lie_bracket_of_linear_fields_is_the_commutator():
    """Seed 001 §8.1.4: f = A x, g = B x gives [f, g] = (B A - A B) x."""
    rng = np.random.default_rng(5)
    A, B, x = rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.normal(size=3)
    np.testing.assert_allclose(lie_bracket(lambda z: A @ z, lambda z: B @ z, x),
                               (B @ A - A @ B) @ x, atol=1e-8)


@pytest.mark.parametrize("p", PARAMS)
def test_T1_equal_x1_solves_the_step3_pdes(p):
    """L_{X1} T1 = L_{X2} T1 = L_{X3} T1 = 0, L_{X4} T1 = -k/(J I) != 0 for T1 = x1."""
    x = np.array([0.4, 0.1, -0.3, 0.2])
    L = pde_conditions(p, x)
    np.testing.assert_allclose(L[:3], 0.0, atol=1e-9)
    assert L[3] == pytest.approx(-p.k / (p.J * p.I), rel=1e-8)
    # a T1 that depends on x3 violates the second PDE
    bad = pde_conditions(p, x, T1=lambda z: z[0] + 0.1 * z[2])
    assert abs(bad[1]) == pytest.approx(0.1 / p.J, rel=1e-6)


def closed_loop(p_plant, p_ctrl, poles, y_d, x0, t_end, n=4001):
    """u = alpha + beta v evaluated continuously (no sampling); returns t, T(x) (K,4), v (K,)."""
    ctrl = FeedbackLinearization(p_ctrl, poles=poles)
    ref = Setpoint.hold(np.array([y_d, 0.0]))

    def u_of(t, x):
        m = Measurement(t, np.array([x[0], x[2]]), np.array([x[1], x[3]]))
        u = ctrl.update(m, ref)[0]
        return u, ctrl.signals()["v"]

    def rhs(t, x):
        return f_plant(p_plant, x) + np.array([0.0, 0.0, 0.0, u_of(t, x)[0] / p_plant.J])

    t = np.linspace(0.0, t_end, n)
    sol = solve_ivp(rhs, (0.0, t_end), x0, t_eval=t, rtol=1e-11, atol=1e-12, method="DOP853")
    Y = np.array([fl_coordinates(p_plant, x) for x in sol.y.T])
    v = np.array([u_of(ti, x)[1] for ti, x in zip(t, sol.y.T, strict=True)])
    return t, Y, v


@pytest.mark.parametrize("p", [FLEX, replace(FLEX, B_l=0.05, B_m=0.3)])
def test_y4_dot_is_v_along_a_closed_loop_trajectory(p):
    poles = [-4.0, -6.0, -8.0, -10.0]
    t, Y, v = closed_loop(p, p, poles, 1.0, np.array([0.2, 0.0, 0.1, 0.0]), 2.0)
    res = chain_residual(t, Y, v)
    assert np.all(res < 1e-3), res
    dy4 = np.gradient(Y[:, 3], t, edge_order=2)
    assert np.max(np.abs(dy4 - v)) < 1e-3 * np.max(np.abs(v))


def test_y4_dot_is_not_v_when_the_controller_believes_the_wrong_spring():
    p = FLEX
    t, Y, v = closed_loop(p, replace(p, k=0.8 * p.k), [-4.0, -6.0, -8.0, -10.0], 1.0,
                          np.array([0.2, 0.0, 0.1, 0.0]), 2.0)
    res = chain_residual(t, Y, v)
    assert np.all(res[:3] < 1e-3)  # y1..y4 are still derivatives of each other
    assert res[3] > 1e-2           # but y4' = v no longer holds
