"""The per-sample arithmetic of the model-based laws, compiled (numba): accelerations.

Hot: each runs once per controller sample (1 kHz) in the real-time loop, through a
controller's `bind` (app.control.base.Controller.bind). At that rate a sampled law on a
6-joint arm costs numpy's per-call overhead, not its flops, so each kernel evaluates
one block of a law in a single compiled call. The laws themselves are written where a
student reads them, in numpy, as the controllers' ``update`` (`app.control.
reference_model`, `app.control.mrac`) and in `app.arm.actuators` (eq. 4.16); the
kernels are tested equal to those (tests/control/test_bound_forms.py, bit for bit;
tests/sim/test_loop.py, a whole closed-loop run bit for bit).

Kernels (all arrays float64, C-contiguous; each writes its result into arrays the
caller allocates once: an array made and returned by compiled code costs more to box
than the arithmetic):

``diagonal_sample(C, S, q, qd, q_d, s, out)``: out (r n + k,) =
    y = F (q_d - q, qd, q_d, q, s) for an F whose first r n rows are (n, n) DIAGONAL
    blocks (per-joint laws), given as their diagonals C (r, 6, n): row i of block row
    j is sum_b C[j, b, i] z_b[i] over the six stacked (n,) vectors z_b, summed in that
    order; q, qd, q_d (n,), s (2n,) the controller's own state. The k last rows are
    signs of a dense product with qd: y[r n + l] = sign(sum_i S[l, i] qd[i]) (-1, 0 or
    1), S (k, n), k = 0 or more. The tracking error enters as the difference q_d - q, as
    in `ReferenceModelController._derive`, whose blocks are the reference model's
    (5.11) and its exact ZOH step. A diagonal block costs n products, not n^2
    (`diagonal_blocks` takes C out of F).
``stacked_apply(W, tau, qdd, qd, sigma, out)``: out (r,) =
    u = W (tau, qdd, qd, sigma) for W (r, 3n + k), tau, qdd, qd (n,), sigma (k,)
    (k = 0: no Coulomb column block): seed 000 eq. (4.16) as `InputMap.stacked`.
``mrac_sample(P, Z, q, qd, q_d, x, K, mu, flags, x_next, K_next, sig, u)``: one MRAC
    sample of seed 000 §5.3, the lines of `app.control.mrac.MRAC.update` in the same
    order of operations: u (n,) = K_P (q_d - q) - K_V q' (Fig. 5.8); sig (4n,) = (eps,
    eps_f, alpha, beta); K_next (2n,) the gains (K_P, K_V) after one forward-Euler step
    of the rule, clipped to their bounds (K itself when not adapting); x_next the filter
    states one exact ZOH step on: x = (q_R, q_R') (2n,) for the Lyapunov rule, (q_R,
    q_R', z_P, z_P', z_V, z_V') (6n,) for the MIT rule. P (10, n) the per-joint constants
    (lam, h K_P0, gamma_P, gamma_V, K_P_min, K_V_min, K_P_max, K_V_max, M_nom, F_D); Z
    (6, n) the ZOH coefficients (Phi_00, Phi_01, Phi_10, Phi_11, Gamma_0, Gamma_1) of
    `app.control.reference_model.pt2_zoh`; mu >= 0 the normalisation; flags bit 0:
    Lyapunov rule (else MIT), bit 1: adapt.

Shapes are checked (ValueError): the loops read no element outside the arrays. An
output must not share memory with an input (the rows are written while the inputs are
read). `diagonal_sample` and `stacked_apply` are the sums of the numpy products they
replace in another order of summation (tests/control/test_kernels.py: equal to 1e-12
relative, signs exact); `diagonal_sample`'s order is the one `ReferenceModelController.
update` writes its lines in, and `mrac_sample` is `MRAC.update` operation for operation,
so those two are equal to their readable laws bit for bit.
Compiled on first use and cached beside this file (``cache=True``). They keep the
GIL (no ``nogil``): so short a kernel that drops it hands it to a waiting thread of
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
def mrac_sample(P: np.ndarray, Z: np.ndarray, q: np.ndarray, qd: np.ndarray,
                q_d: np.ndarray, x: np.ndarray, K: np.ndarray, mu: float, flags: int,
                x_next: np.ndarray, K_next: np.ndarray, sig: np.ndarray,
                u: np.ndarray) -> None:
    """One MRAC sample of seed 000 §5.3, line for line as `MRAC.update` (see there)."""
    n = q.shape[0]
    lyapunov, adapt = flags & 1, flags & 2
    b = 2 if lyapunov else 6
    if (P.shape[0] != 10 or P.shape[1] != n or Z.shape[0] != 6 or Z.shape[1] != n
            or qd.shape[0] != n or q_d.shape[0] != n or x.shape[0] != b * n
            or x_next.shape[0] != b * n or K.shape[0] != 2 * n or K_next.shape[0] != 2 * n
            or sig.shape[0] != 4 * n or u.shape[0] != n):
        raise ValueError("mrac_sample: P must be (10, n), Z (6, n), q, qd, q_d, u (n,), "
                         "x and x_next (2n,) (Lyapunov) or (6n,) (MIT), K and K_next (2n,), "
                         "sig (4n,)")
    for i in range(n):
        q_R, qd_R = x[i], x[n + i]
        K_P, K_V = K[i], K[n + i]
        w1 = q_d[i] - q[i]
        u[i] = K_P * w1 - K_V * qd[i]
        eps = q_R - q[i]
        eps_d = qd_R - qd[i]
        eps_f = P[0, i] * eps + eps_d
        if lyapunov:
            e, phi_P, phi_V = eps_f, w1, qd[i]
        else:
            z_P, z_Pd, z_V, z_Vd = x[2 * n + i], x[3 * n + i], x[4 * n + i], x[5 * n + i]
            e, phi_P, phi_V = eps, z_P, z_V
        sig[i], sig[n + i] = eps, eps_f
        sig[2 * n + i] = P[8, i] / K_P
        sig[3 * n + i] = (K_V + P[9, i]) / K_P
        if adapt:
            step = P[1, i] / (1.0 + mu * (phi_P * phi_P + phi_V * phi_V))
            K_P = _clip(K_P + step * P[2, i] * e * phi_P, P[4, i], P[6, i])
            K_V = _clip(K_V - step * P[3, i] * e * phi_V, P[5, i], P[7, i])
        K_next[i], K_next[n + i] = K_P, K_V
        x_next[i] = Z[4, i] * q_d[i] + Z[0, i] * q_R + Z[1, i] * qd_R
        x_next[n + i] = Z[5, i] * q_d[i] + Z[2, i] * q_R + Z[3, i] * qd_R
        if not lyapunov:
            x_next[2 * n + i] = Z[4, i] * w1 + Z[0, i] * z_P + Z[1, i] * z_Pd
            x_next[3 * n + i] = Z[5, i] * w1 + Z[2, i] * z_P + Z[3, i] * z_Pd
            x_next[4 * n + i] = Z[4, i] * qd[i] + Z[0, i] * z_V + Z[1, i] * z_Vd
            x_next[5 * n + i] = Z[5, i] * qd[i] + Z[2, i] * z_V + Z[3, i] * z_Vd


@njit(cache=True, inline="always")
def _clip(k: float, lo: float, hi: float) -> float:
    """np.clip(k, lo, hi) for one float: NaN kept, as is k when it equals a bound."""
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
