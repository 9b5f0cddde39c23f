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

``diagonal_sample(C, S, q, qd, q_d, s, out)``: out (r n + k,) =
    y = F (q_d - q, qd, q_d, q, s) for an F whose first r n rows are (n, n) DIAGONAL
    blocks (per-joint laws), given as their diagonals C (r, 6, n): row i of block row
    j is sum_b C[j, b, i] z_b[i] over the six stacked (n,) vectors z_b; q, qd, q_d (n,),
    s (2n,) the controller's own state. The k last rows are signs of a dense product
    with qd: y[r n + l] = sign(sum_i S[l, i] qd[i]) (-1, 0 or 1), S (k, n), k = 0 or
    more. The tracking error enters as the difference q_d - q, as in
    `ReferenceModelController._derive`. A diagonal block costs n products, not n^2:
    the reference-model sample of a 6-joint arm is 180 instead of 1080 (`diagonal_blocks`
    takes C out of F).
``stacked_apply(W, tau, qdd, qd, sigma, out)``: out (r,) =
    u = W (tau, qdd, qd, sigma) for W (r, 3n + k), tau, qdd, qd (n,), sigma (k,)
    (k = 0: no Coulomb column block): seed 000 eq. (4.16) as `InputMap.stacked`.

``mrac_sample(C, P, q, qd, q_d, x, K, mu, flags, y, u, w)``: one MRAC sample of seed 000
    §5.3 (`app.control.mrac`, whose module docstring has the laws): y (r n,) = F (q, qd,
    q_d, x) by diagonals C (r, 3 + b, n) (x (b n,) the filter states), u (n,) = K_P y0 +
    K_V y1 (Fig. 5.8), and w (6n,) = (e_a (2n,), K+ (2n,), alpha (n,), beta (n,)): the
    adaptation error, the gains after one forward-Euler step of the rule clipped to their
    bounds (K itself when not adapting), and M_nom / K_P, (K_V + F_D) / K_P at the K
    used. K = (K_P, K_V) (2n,); P (10, n) the per-joint constants (lam, h K_P0, gamma_P,
    gamma_V, K_P_min, K_V_min, K_P_max, K_V_max, M_nom, F_D); mu >= 0 the normalisation;
    flags bit 0: Lyapunov rule (else MIT), bit 1: adapt.

Shapes are checked (ValueError): the loops read no element outside the arrays. ``out``
must not share memory with an input (the rows are written while the inputs are read).
Each is the same sums as the numpy expressions it replaces, in another order of
summation (tests/control/test_kernels.py: equal to 1e-12 relative, signs exact).
Compiled on first use and cached beside this file (``cache=True``). They keep the
GIL (no ``nogil``): a microsecond kernel that drops it hands it to a waiting thread of
the worker (viser's loop) and then waits up to a switch interval to get it back.

>>> C = np.zeros((1, 6, 1)); C[0, 0, 0] = 2.0     # n = 1: y0 = 2 (q_d - q)
>>> S = np.array([[-1.0]])                           # y1 = sign(-qd)
>>> y = np.empty(2)
>>> diagonal_sample(C, S, np.array([1.0]), np.array([3.0]), np.array([1.5]),
...                 np.array([0.0, 0.0]), y)
>>> y.tolist()
[1.0, -1.0]
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["diagonal_blocks", "diagonal_sample", "mrac_sample", "stacked_apply"]


@njit(cache=True)
def diagonal_sample(C: np.ndarray, S: np.ndarray, q: np.ndarray, qd: np.ndarray,
                    q_d: np.ndarray, s: np.ndarray, out: np.ndarray) -> None:
    """out (r n + k,) = (C (q_d - q, qd, q_d, q, s) by diagonals, sign(S qd))."""
    rb, n, k = C.shape[0], q.shape[0], S.shape[0]
    if (C.shape[1] != 6 or C.shape[2] != n or S.shape[1] != n or qd.shape[0] != n
            or q_d.shape[0] != n or s.shape[0] != 2 * n or out.shape[0] != rb * n + k):
        raise ValueError("diagonal_sample: C must be (r, 6, n), S (k, n), q, qd, q_d (n,), "
                         "s (2n,), out (r n + k,)")
    for i in range(n):
        e, v, d, p, s0, s1 = q_d[i] - q[i], qd[i], q_d[i], q[i], s[i], s[n + i]
        for j in range(rb):
            out[j * n + i] = (C[j, 0, i] * e + C[j, 1, i] * v + C[j, 2, i] * d
                              + C[j, 3, i] * p + C[j, 4, i] * s0 + C[j, 5, i] * s1)
    for row in range(k):
        acc = 0.0
        for i in range(n):
            acc += S[row, i] * qd[i]
        out[rb * n + row] = 1.0 if acc > 0.0 else (-1.0 if acc < 0.0 else 0.0)


def diagonal_blocks(F: np.ndarray, rows: int, n: int, cols: int = 6) -> np.ndarray:
    """(rows, cols, n) diagonals C of the first ``rows`` block rows of F (rows n, cols n)
    for `diagonal_sample` (cols = 6) or `mrac_sample`; ValueError if a block has an entry
    off its diagonal.

    >>> F = np.zeros((1, 6)); F[0, 1] = 2.0
    >>> diagonal_blocks(F, 1, 1)[0, :, 0].tolist()
    [0.0, 2.0, 0.0, 0.0, 0.0, 0.0]
    """
    blocks = F[:rows * n].reshape(rows, n, cols, n)        # [j, i, b, l] = F[j n + i, b n + l]
    C = np.ascontiguousarray(np.einsum("jibi->jbi", blocks))
    rebuilt = np.zeros_like(blocks)
    idx = np.arange(n)
    rebuilt[:, idx, :, idx] = np.moveaxis(C, 2, 0)
    if not np.array_equal(rebuilt, blocks):
        raise ValueError("diagonal_blocks: F has entries off its blocks' diagonals")
    return C


@njit(cache=True)
def mrac_sample(C: np.ndarray, P: np.ndarray, q: np.ndarray, qd: np.ndarray,
                q_d: np.ndarray, x: np.ndarray, K: np.ndarray, mu: float, flags: int,
                y: np.ndarray, u: np.ndarray, w: np.ndarray) -> None:
    """y = F (q, qd, q_d, x), u = K_P y0 + K_V y1, w = (e_a, K+, alpha, beta): MRAC §5.3."""
    rb, nb, n = C.shape[0], C.shape[1], q.shape[0]
    if (nb < 3 or C.shape[2] != n or P.shape[0] != 10 or P.shape[1] != n
            or qd.shape[0] != n or q_d.shape[0] != n or x.shape[0] != (nb - 3) * n
            or K.shape[0] != 2 * n or y.shape[0] != rb * n or u.shape[0] != n
            or w.shape[0] != 6 * n or rb < (6 if flags & 1 else 8)):
        raise ValueError("mrac_sample: C must be (r, 3 + b, n), P (10, n), q, qd, q_d (n,), "
                         "x (b n,), K (2n,), y (r n,), u (n,), w (6n,), r >= 6 (8: MIT)")
    for i in range(n):
        for j in range(rb):
            acc = C[j, 0, i] * q[i] + C[j, 1, i] * qd[i] + C[j, 2, i] * q_d[i]
            for b in range(3, nb):
                acc += C[j, b, i] * x[(b - 3) * n + i]
            y[j * n + i] = acc
    lyapunov, adapt = flags & 1, flags & 2
    for i in range(n):
        kp, kv = K[i], K[n + i]
        u[i] = kp * y[i] + kv * y[n + i]                    # u = K_P w1 - K_V q'
        w[4 * n + i] = P[8, i] / kp                          # alpha = M_nom / K_P
        w[5 * n + i] = (kv + P[9, i]) / kp                   # beta = (K_V + F_D) / K_P
        if lyapunov:                                         # eps_f = lam eps + eps'
            e_p = P[0, i] * y[2 * n + i] + y[4 * n + i]
            e_v = P[0, i] * y[3 * n + i] + y[5 * n + i]
            phi_p, phi_v = y[i], y[n + i]                    # (w1, -q')
        else:                                                # (eps, eps), (z_P, -z_V)
            e_p, e_v = y[2 * n + i], y[3 * n + i]
            phi_p, phi_v = y[6 * n + i], y[7 * n + i]
        w[i], w[n + i] = e_p, e_v
        if not adapt:
            w[2 * n + i], w[3 * n + i] = kp, kv
            continue
        hs = P[1, i]
        if mu != 0.0:                                        # 1 / (1 + mu (w1^2 + w2^2))
            hs = hs / (1.0 + mu * (phi_p * phi_p + phi_v * phi_v))
        w[2 * n + i] = _euler_step(kp, hs * P[2, i], e_p * phi_p, P[4, i], P[6, i])
        w[3 * n + i] = _euler_step(kv, hs * P[3, i], e_v * phi_v, P[5, i], P[7, i])


@njit(cache=True, inline="always")
def _euler_step(k: float, rate: float, g: float, lo: float, hi: float) -> float:
    """min(max(k + rate g, lo), hi), NaN kept (as np.minimum(np.maximum(...)))."""
    k = k + rate * g
    if k < lo:
        k = lo
    if k > hi:
        k = hi
    return k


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
    for r in range(W.shape[0]):
        acc = 0.0
        for j in range(n):
            acc += W[r, j] * tau[j] + W[r, n + j] * qdd[j] + W[r, 2 * n + j] * qd[j]
        for j in range(k):
            acc += W[r, 3 * n + j] * sigma[j]
        out[r] = acc
