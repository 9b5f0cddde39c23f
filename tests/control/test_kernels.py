"""The compiled per-sample kernels against the numpy expressions they evaluate.

`diagonal_sample` is y = F (q_d - q, qd, q_d, q, s) for an F of diagonal blocks (given
as their diagonals, `diagonal_blocks`) with its last entries signs of a dense product;
`stacked_apply` is u = W (tau, qdd, qd, sigma) (seed 000 eq. 4.16). The reference
here is numpy's own product over the concatenated vector: same sums, another order
of summation, so they agree to rounding; the signs must agree exactly. `mrac_sample` is
`MRAC.update` compiled: tests/control/test_bound_forms.py holds it to that readable law,
bit for bit; here only its shape checks.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.control.kernels import diagonal_blocks, mrac_sample
from app.control.kernels import diagonal_sample as _diagonal_sample_into
from app.control.kernels import stacked_apply as _stacked_apply_into


def diagonal_sample(C, S, q, qd, q_d, s, out=None):
    """The kernel's result in a fresh array (a poisoned one: every entry must be written)."""
    out = np.full(C.shape[0] * C.shape[2] + S.shape[0], np.nan) if out is None else out
    _diagonal_sample_into(C, S, q, qd, q_d, s, out)
    return out


def stacked_apply(W, tau, qdd, qd, sigma, out=None):
    out = np.full(W.shape[0], np.nan) if out is None else out
    _stacked_apply_into(W, tau, qdd, qd, sigma, out)
    return out

_sizes = st.integers(min_value=1, max_value=7)


def block_diagonal(rng, rows: int, n: int) -> np.ndarray:
    """(rows n, 6n): random (n, n) diagonal blocks of mixed magnitudes, some blocks zero."""
    F = np.zeros((rows * n, 6 * n))
    idx = np.arange(n)
    for j in range(rows):
        for b in range(6):
            if rng.random() < 0.7:
                F[j * n + idx, b * n + idx] = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
    return F


@settings(max_examples=60, deadline=None)
@given(n=_sizes, rows=st.integers(1, 5), seed=st.integers(0, 2**31 - 1),
       signs=st.booleans())
def test_diagonal_sample_is_the_stacked_product_with_signs(n, rows, seed, signs):
    rng = np.random.default_rng(seed)
    F = block_diagonal(rng, rows, n)
    S = rng.normal(size=(n if signs else 0, n))
    q, qd, q_d = rng.normal(size=(3, n))
    s = rng.normal(size=2 * n)
    y = diagonal_sample(diagonal_blocks(F, rows, n), S, q, qd, q_d, s)
    ref = F @ np.concatenate((q_d - q, qd, q_d, q, s))
    np.testing.assert_allclose(y[:rows * n], ref, rtol=1e-12,
                               atol=1e-12 * max(np.abs(F).max(), 1.0) * 10)
    np.testing.assert_array_equal(y[rows * n:], np.sign(S @ qd))


def test_diagonal_sample_sign_of_an_exact_zero_is_zero():
    # at rest the motor speed is exactly 0: no Coulomb direction (sign 0), as np.sign
    C = np.zeros((1, 6, 1))
    C[0, 1, 0] = 1.0                 # y0 = qd
    S = np.array([[1.0], [-1.0]])    # y1 = sign(qd), y2 = sign(-qd)
    args = (np.array([0.3]), np.array([0.0]), np.array([0.3]), np.zeros(2))
    assert diagonal_sample(C, S, *args).tolist() == [0.0, 0.0, 0.0]
    args = (np.array([0.3]), np.array([2.5]), np.array([0.3]), np.zeros(2))
    assert diagonal_sample(C, S, *args).tolist() == [2.5, 1.0, -1.0]


def test_diagonal_blocks_refuses_an_entry_off_a_diagonal():
    F = block_diagonal(np.random.default_rng(1), 2, 3)
    assert diagonal_blocks(F, 2, 3).shape == (2, 6, 3)
    F[4, 2 * 3 + 0] = 1.0            # block row 1, column block 2: row i = 1, column l = 0
    with pytest.raises(ValueError, match="off its blocks' diagonals"):
        diagonal_blocks(F, 2, 3)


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


_C2 = np.zeros((4, 6, 2))  # n = 2, four block rows
@pytest.mark.parametrize("call", [
    lambda: diagonal_sample(_C2, np.zeros((0, 2)), np.zeros(2), np.zeros(2), np.zeros(2),
                            np.zeros(3)),                     # s not (2n,)
    lambda: diagonal_sample(np.zeros((4, 5, 2)), np.zeros((0, 2)), np.zeros(2), np.zeros(2),
                            np.zeros(2), np.zeros(4), np.zeros(8)),   # C not (r, 6, n)
    lambda: diagonal_sample(_C2, np.zeros((0, 2)), np.zeros(2), np.zeros(3), np.zeros(2),
                            np.zeros(4)),                     # qd not (n,)
    lambda: diagonal_sample(_C2, np.zeros((2, 3)), np.zeros(2), np.zeros(2), np.zeros(2),
                            np.zeros(4), np.zeros(10)),       # S not (k, n)
    lambda: stacked_apply(np.zeros((2, 8)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(1)),                       # W not (r, 3n + k)
    lambda: stacked_apply(np.zeros((2, 6)), np.zeros(2), np.zeros(1), np.zeros(2),
                          np.zeros(0)),                       # qdd not (n,)
    lambda: diagonal_sample(_C2, np.zeros((2, 2)), np.zeros(2), np.zeros(2), np.zeros(2),
                            np.zeros(4), np.zeros(8)),        # out not (r n + k,)
    lambda: stacked_apply(np.zeros((2, 6)), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros(0), np.zeros(3)),          # out not (r,)
])
def test_a_shape_mismatch_is_refused_not_read_past(call):
    with pytest.raises(ValueError, match="must be"):
        call()


@pytest.mark.parametrize("shape_of, bad", [("P", (9, 2)), ("Z", (6, 3)), ("x", (3,)),
                                           ("x", (12,)), ("K", (2,)), ("x_next", (2,)),
                                           ("K_next", (5,)), ("sig", (7,)), ("u", (1,))])
def test_mrac_sample_refuses_a_shape_mismatch(shape_of, bad):
    arrays = {"P": (10, 2), "Z": (6, 2), "x": (4,), "K": (4,), "x_next": (4,), "K_next": (4,),
              "sig": (8,), "u": (2,)}                    # n = 2, the Lyapunov rule (x (2n,))
    arrays[shape_of] = bad
    a = {k: np.ones(v) for k, v in arrays.items()}
    with pytest.raises(ValueError, match="must be"):
        mrac_sample(a["P"], a["Z"], np.zeros(2), np.zeros(2), np.zeros(2), a["x"], a["K"],
                    0.0, 3, a["x_next"], a["K_next"], a["sig"], a["u"])
