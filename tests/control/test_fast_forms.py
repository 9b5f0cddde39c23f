"""The controllers' laws and closed forms against independent evaluations of them.

The closed-form ZOH against scipy's matrix exponential (seed 000 eq. 5.4), the stacked
input map against app.arm.actuators (4.16), and the controllers' `update` (the laws in
numpy, which their compiled bound samplers equal bit for bit: test_bound_forms.py)
against (5.11), (5.14), (5.23)-(5.25) evaluated here with scipy's ZOH and app.arm's numpy
RNE, Walker-Orin M(q) and M*, b*.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from app.arm import actuators, dynamics
from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.mrac import MRAC
from app.control.output import InputMap
from app.control.reference_model import ReferenceModelController, pt2_zoh
from app.robots import load


@pytest.mark.parametrize("T", [0.002, 0.02, 0.1, 1.0])
@pytest.mark.parametrize("d", [0.1, 0.7, 1.0 - 1e-9, 1.0, 1.0 + 1e-7, 1.5, 2.0, 10.0])
@pytest.mark.parametrize("h", [1e-3, 5e-3, 2e-2])
def test_pt2_zoh_closed_form_equals_matrix_exponential(T, d, h):
    a0, a1 = 1.0 / T**2, 2.0 * d / T
    aug = np.array([[0.0, 1.0, 0.0], [-a0, -a1, a0], [0.0, 0.0, 0.0]])
    E = expm(aug * h)
    Phi, Gam = pt2_zoh(np.array([a0]), np.array([a1]), h)
    scale = np.abs(E).max()
    np.testing.assert_allclose(Phi[0], E[:2, :2], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(Gam[0], E[:2, 2], rtol=0, atol=1e-12 * scale)


def test_stacked_input_map_with_joint_friction_equals_actuators_eq_4_16():
    robot = load("articulated-6r")
    imap = InputMap(robot)
    F_D = np.linspace(0.5, 3.0, 6)
    W = imap.stacked(F_D)
    assert W.shape == (6, 24)  # tau, qdd, qd and sign(Omega) blocks (RV6 has Coulomb friction)
    rng = np.random.default_rng(11)
    for k in range(5):
        tau, qd, qdd = rng.normal(size=(3, 6)) * [[50.0], [1.0], [5.0]]
        if k == 0:
            qd[:] = 0.0  # at rest sign(Omega) = 0: no Coulomb term
        if k == 1:
            qd[3:] = 0.0
        U_ref = actuators.inverse_model_from_tau(robot.drive, tau + F_D * qd, qdd, qd)
        np.testing.assert_allclose(imap.apply(W, tau, qdd, qd), U_ref, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(imap(tau, qd, qdd), actuators.inverse_model_from_tau(
            robot.drive, tau, qdd, qd), rtol=1e-13, atol=1e-12)


def _zoh_by_expm(a0, a1, h):
    out = []
    for A0, A1 in zip(a0, a1, strict=True):
        E = expm(np.array([[0.0, 1.0, 0.0], [-A0, -A1, A0], [0.0, 0.0, 0.0]]) * h)
        out.append(E[:2])
    return np.array(out)  # (n, 2, 3): [Phi | Gamma]


@pytest.mark.parametrize("kind", ["PT2", "PT1"])
@pytest.mark.parametrize("pt1_qd", ["difference", "setpoint"])
def test_reference_model_sample_equals_eq_5_11_5_14_written_out(kind, pt1_qd):
    robot = load("articulated-6r")
    model = RobotModel(robot)
    n, h = robot.n, 2e-3
    T, d = np.linspace(0.05, 0.3, n), np.linspace(0.4, 1.6, n)
    ctrl = ReferenceModelController(model, kind=kind, T=T, d=d, pt1_qd=pt1_qd, dt=h)
    rng = np.random.default_rng(5)
    q0, qd0 = rng.normal(size=(2, n))
    ctrl.reset(Measurement(0.0, q0, qd0))
    A0, A1, B1 = 1 / T**2, (2 * d / T if kind == "PT2" else 2 / T), 1 / T
    ZOH = _zoh_by_expm(A0, A1, h)
    qR, qdR, q_d_prev = q0.copy(), qd0.copy(), q0.copy()
    for k in range(6):
        q, qd = rng.normal(size=(2, n))
        if k == 2:
            qd[:] = 0.0  # at rest: no Coulomb friction in b*
        q_d, qd_d, qdd_d = rng.normal(size=(3, n))
        u = ctrl.update(Measurement(k * h, q, qd), Setpoint(q_d, qd_d, qdd_d))
        sig = ctrl.signals()
        # (5.11) with (5.9) / (5.10), element by element
        if kind == "PT2":
            r0 = A0 * (q_d - q) - A1 * qd
        else:
            qd_used = (q_d - q_d_prev) / h if pt1_qd == "difference" else qd_d
            r0 = B1 * qd_used + A0 * (q_d - q) - A1 * qd
        # (5.14) from app.arm: M*(q) r0 + b*(q, qd) with numpy RNE / Walker-Orin
        M = dynamics.mass_matrix(robot, q)
        b = dynamics.bias(robot, q, qd)
        U_ref = actuators.inverse_model(robot.drive, M, b, r0, qd)
        np.testing.assert_allclose(sig["r0"], r0, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(u, U_ref, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(sig["q_ref"], qR, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sig["e"], qR - q, rtol=0, atol=1e-12)
        if kind == "PT2":
            np.testing.assert_allclose(sig["qd_ref"], qdR, rtol=0, atol=1e-12)
            x = np.einsum("nij,nj->ni", ZOH, np.stack([qR, qdR, q_d], axis=1))
            qR, qdR = x[:, 0], x[:, 1]
        else:
            np.testing.assert_allclose(sig["qd_ref"], (q_d - qR) / T, rtol=1e-12, atol=1e-9)
            qR = q_d + (qR - q_d) * np.exp(-h / T)
        q_d_prev = q_d


@pytest.mark.parametrize("rule", ["lyapunov", "mit"])
@pytest.mark.parametrize("mu", [0.0, 2.0])
@pytest.mark.parametrize("gravity", [False, True])
def test_mrac_sample_equals_fig_5_8_and_adaptation_laws_written_out(rule, mu, gravity):
    robot = load("articulated-6r")
    model = RobotModel(robot)
    n, h, T, d = robot.n, 1e-3, 0.1, 0.8
    gP, gV = 300.0, 30.0
    ctrl = MRAC(model, T=T, d=d, gamma_P=gP, gamma_V=gV, rule=rule, mu=mu, gravity=gravity,
                K_V_max=0.4, dt=h)
    rng = np.random.default_rng(9)
    q0, qd0 = rng.normal(size=(2, n)) * 0.3
    ctrl.reset(Measurement(0.0, q0, qd0))
    M_nom = np.diag(actuators.M_star(robot.drive, dynamics.mass_matrix(robot, q0)))
    a, b = T**2, 2 * d * T
    K_P, K_V = M_nom / a, np.minimum(b * M_nom / a - model.friction_diag, 0.4)
    np.testing.assert_allclose(ctrl.K_P, K_P, rtol=1e-12)
    np.testing.assert_allclose(ctrl.K_V, K_V, rtol=1e-12)
    ZOH = _zoh_by_expm(np.full(n, 1 / a), np.full(n, b / a), h)
    lam = d / T
    qR, qdR = q0.copy(), qd0.copy()
    zP = zPd = zV = zVd = np.zeros(n)
    for k in range(8):
        q, qd, q_d = rng.normal(size=(3, n)) * 0.3
        u = ctrl.update(Measurement(k * h, q, qd), Setpoint.hold(q_d))
        sig = ctrl.signals()
        u_ref = K_P * (q_d - q) - K_V * qd                       # Fig. 5.8
        if gravity:  # U_s holding G(q): K_M^-1 S_G^-1 G(q) (seed 000 eq. 4.16)
            u_ref = u_ref + np.linalg.solve(robot.drive.S_G, dynamics.gravity(robot, q)) \
                / robot.drive.K_M
        eps, epsd = qR - q, qdR - qd
        eps_f = lam * eps + epsd
        np.testing.assert_allclose(u, u_ref, rtol=1e-12, atol=1e-12)
        for name, want in (("q_R", qR), ("qd_R", qdR), ("eps", eps), ("eps_f", eps_f),
                           ("K_P", K_P), ("K_V", K_V)):
            np.testing.assert_allclose(sig[name], want, rtol=1e-12, atol=1e-12, err_msg=name)
        # adaptation (module docstring): rates relative to K_P0 = M*_ii / a, forward Euler
        w1, w2 = (q_d - q, qd) if rule == "lyapunov" else (zP, zV)
        e_a = eps_f if rule == "lyapunov" else eps
        norm = 1.0 + mu * (w1**2 + w2**2)
        K_P = np.clip(K_P + h * (M_nom / a) * gP * e_a * w1 / norm, 1e-3 * M_nom / a,
                      1e3 * M_nom / a)
        K_V = np.clip(K_V - h * (M_nom / a) * gV * e_a * w2 / norm, 0.0, 0.4)
        # exact ZOH of the reference model (5.23) and of the MIT filters G_R
        def step(x, xd, w):
            return tuple(np.einsum("nij,nj->ni", ZOH, np.stack([x, xd, w], axis=1)).T)

        zP, zPd = step(zP, zPd, q_d - q)
        zV, zVd = step(zV, zVd, qd)
        qR, qdR = step(qR, qdR, q_d)
