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

from app.control.reference_model import pt2_zoh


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
