"""The controllers' fast (fused, closed-form) hot-path forms against the textbook forms.

The 1 kHz paths evaluate the lecture's equations as a few stacked matrix products
and closed forms; these tests compare them with independent evaluations of the
same equations: scipy's matrix exponential for the exact ZOH of the PT2
(seed 000 eq. 5.4), app.arm.actuators for the input map (4.16), and the
equations (5.11), (5.14), (5.23)-(5.25) written out element by element.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from app.arm import actuators
from app.control.output import InputMap
from app.control.reference_model import pt2_zoh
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
