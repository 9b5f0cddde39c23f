"""The per-sample linear algebra of the model-based laws, compiled (numba).

At 1 kHz the cost of a sampled control law on a 6-joint arm is not its flops but
numpy's per-call overhead: the reference-model sample of seed 000 §5.1 was a
concatenate, a product, five slices and a sign (about 3 us) around one RNE pass
(1 us), and the drive's input map (4.16) another concatenate and product. Each
kernel here does one such block of arithmetic in a single compiled call; the
equations stay where they are written (`app.control.reference_model`,
`app.control.output`), the kernels only evaluate the matrices those modules build.

Kernels (all arrays float64, C-contiguous; each writes its result into ``out``, an
array the caller allocates: a fresh ``np.empty`` and an argument cost about 0.5 us less
than an array made and returned by the compiled code, whose boxing dominated the call):

``linear_sample(F, q, qd, q_d, s, nsign, out)``: out (m,) =
    y = F (q_d - q, qd, q_d, q, s) for F (m, 6n), q, qd, q_d (n,), s (2n,) the
    controller's own state; the last ``nsign`` entries of y are replaced by their
    sign (-1, 0 or 1). The tracking error enters as the difference q_d - q, as in
    `ReferenceModelController._derive`.
``stacked_apply(W, tau, qdd, qd, sigma, out)``: out (r,) =
    u = W (tau, qdd, qd, sigma) for W (r, 3n + k), tau, qdd, qd (n,), sigma (k,)
    (k = 0: no Coulomb column block): seed 000 eq. (4.16) as `InputMap.stacked`.

Shapes are checked (ValueError): the loops read no element outside the arrays. ``out``
must not share memory with an input (the rows are written while the inputs are read).
Both are the same sums as the numpy expressions they replace, in another order of
summation (tests/control/test_kernels.py: equal to 1e-12 relative, signs exact).
Compiled on first use and cached beside this file (``cache=True``). They keep the
GIL (no ``nogil``): a microsecond kernel that drops it hands it to a waiting thread of
the worker (viser's loop) and then waits up to a switch interval to get it back.

>>> F = np.zeros((2, 6)); F[0, 0] = 2.0; F[1, 1] = -1.0       # n = 1
>>> y = np.empty(2)
>>> linear_sample(F, np.array([1.0]), np.array([3.0]), np.array([1.5]),
...               np.array([0.0, 0.0]), 1, y)
>>> y.tolist()
[1.0, -1.0]
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["linear_sample", "stacked_apply"]


@njit(cache=True)
def linear_sample(F: np.ndarray, q: np.ndarray, qd: np.ndarray, q_d: np.ndarray,
                  s: np.ndarray, nsign: int, out: np.ndarray) -> None:
    """out (m,) = F (q_d - q, qd, q_d, q, s), its last ``nsign`` entries as signs."""
    n = q.shape[0]
    m = F.shape[0]
    if (F.shape[1] != 6 * n or qd.shape[0] != n or q_d.shape[0] != n or s.shape[0] != 2 * n
            or not 0 <= nsign <= m or out.shape[0] != m):
        raise ValueError("linear_sample: F must be (m, 6n), q, qd, q_d (n,), s (2n,), "
                         "0 <= nsign <= m, out (m,)")
    y = out
    for r in range(m):
        acc = 0.0
        for j in range(n):
            acc += (F[r, j] * (q_d[j] - q[j]) + F[r, n + j] * qd[j] + F[r, 2 * n + j] * q_d[j]
                    + F[r, 3 * n + j] * q[j] + F[r, 4 * n + j] * s[j]
                    + F[r, 5 * n + j] * s[n + j])
        y[r] = acc
    for r in range(m - nsign, m):
        v = y[r]
        y[r] = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@njit(cache=True)
def stacked_apply(W: np.ndarray, tau: np.ndarray, qdd: np.ndarray, qd: np.ndarray,
                  sigma: np.ndarray, out: np.ndarray) -> None:
    """out (r,) = W (tau, qdd, qd, sigma), seed 000 eq. (4.16) for W = `InputMap.stacked`."""
    n = tau.shape[0]
    k = sigma.shape[0]
    if (W.shape[1] != 3 * n + k or qdd.shape[0] != n or qd.shape[0] != n
            or out.shape[0] != W.shape[0]):
        raise ValueError("stacked_apply: W must be (r, 3n + k), tau, qdd, qd (n,), sigma (k,), "
                         "out (r,)")
    u = out
    for r in range(W.shape[0]):
        acc = 0.0
        for j in range(n):
            acc += W[r, j] * tau[j] + W[r, n + j] * qdd[j] + W[r, 2 * n + j] * qd[j]
        for j in range(k):
            acc += W[r, 3 * n + j] * sigma[j]
        u[r] = acc
