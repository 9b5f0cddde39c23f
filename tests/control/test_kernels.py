"""The compiled per-sample kernels against the numpy expressions they evaluate.

`linear_sample` is y = F (q_d - q, qd, q_d, q, s) with its last entries as signs;
`stacked_apply` is u = W (tau, qdd, qd, sigma) (seed 000 eq. 4.16). The reference
here is numpy's own product over the concatenated vector: same sums, another order
of summation, so they agree to rounding; the signs must agree exactly.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.control.kernels import linear_sample as _linear_sample_into
from app.control.kernels import stacked_apply as _stacked_apply_into


def linear_sample(F, q, qd, q_d, s, nsign, out=None):
    """The kernel's result in a fresh array (a poisoned one: every entry must be written)."""
    out = np.full(F.shape[0], np.nan) if out is None else out
    _linear_sample_into(F, q, qd, q_d, s, nsign, out)
    return out


def stacked_apply(W, tau, qdd, qd, sigma, out=None):
    out = np.full(W.shape[0], np.nan) if out is None else out
    _stacked_apply_into(W, tau, qdd, qd, sigma, out)
    return out

_sizes = st.integers(min_value=1, max_value=7)


@settings(max_examples=60, deadline=None)
@given(n=_sizes, extra_rows=st.integers(0, 3), seed=st.integers(0, 2**31 - 1),
       signs=st.booleans())
def test_linear_sample_is_the_stacked_product_with_signs(n, extra_rows, seed, signs):
    rng = np.random.default_rng(seed)
    m = 4 * n + extra_rows + (n if signs else 0)
    F = rng.normal(size=(m, 6 * n)) * 10.0 ** rng.integers(-3, 4, size=(m, 1))
    q, qd, q_d = rng.normal(size=(3, n))
    s = rng.normal(size=2 * n)
    nsign = n if signs else 0
    y = linear_sample(F, q, qd, q_d, s, nsign)
    ref = F @ np.concatenate((q_d - q, qd, q_d, q, s))
    plain = m - nsign
    np.testing.assert_allclose(y[:plain], ref[:plain], rtol=1e-12,
                               atol=1e-12 * np.abs(F).max() * 10)
    np.testing.assert_array_equal(y[plain:], np.sign(ref[plain:]))


def test_linear_sample_sign_of_an_exact_zero_is_zero():
    # at rest the motor speed is exactly 0: no Coulomb direction (sign 0), as np.sign
    F = np.zeros((3, 6))
    F[1, 1] = 1.0   # y1 = qd
    F[2, 1] = -1.0  # y2 = -qd, as a sign
    y = linear_sample(F, np.array([0.3]), np.array([0.0]), np.array([0.3]),
                      np.zeros(2), 2)
    assert y.tolist() == [0.0, 0.0, 0.0]
    y = linear_sample(F, np.array([0.3]), np.array([2.5]), np.array([0.3]),
                      np.zeros(2), 2)
    assert y.tolist() == [0.0, 1.0, -1.0]


@settings(max_examples=60, deadline=None)
@given(n=_sizes, rows=st.integers(1, 7), seed=st.integers(0, 2**31 - 1),
       coulomb=st.booleans())
def test_stacked_apply_is_the_stacked_product(n, rows, seed, coulomb):
    rng = np.random.default_rng(seed)
    k = n if coulomb else 0
    W = rng.normal(size=(rows, 3 * n + k))
    tau, qdd, qd = rng.normal(size=(3, n)) * [[40.0], [5.0], [1.0]]
    sigma = np.sign(rng.normal(size=k))
    u = stacked_apply(W, tau, qdd, qd, sigma)
    ref = W @ np.concatenate((tau, qdd, qd, sigma))
    np.testing.assert_allclose(u, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("call", [
    lambda: linear_sample(np.zeros((4, 12)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(3), 0),                    # s not (2n,)
    lambda: linear_sample(np.zeros((4, 11)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(4), 0),                    # F not (m, 6n)
    lambda: linear_sample(np.zeros((4, 12)), np.zeros(2), np.zeros(3), np.zeros(2),
                          np.zeros(4), 0),                    # qd not (n,)
    lambda: linear_sample(np.zeros((4, 12)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(4), 5),                    # more signs than rows
    lambda: stacked_apply(np.zeros((2, 8)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(1)),                       # W not (r, 3n + k)
    lambda: stacked_apply(np.zeros((2, 6)), np.zeros(2), np.zeros(1), np.zeros(2),
                          np.zeros(0)),                       # qdd not (n,)
    lambda: linear_sample(np.zeros((4, 12)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(4), 0, np.zeros(3)),       # out not (m,)
    lambda: stacked_apply(np.zeros((2, 6)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(0), np.zeros(3)),          # out not (r,)
])
def test_a_shape_mismatch_is_refused_not_read_past(call):
    with pytest.raises(ValueError, match="must be"):
        call()
