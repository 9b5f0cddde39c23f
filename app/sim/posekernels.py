"""The scene's per-frame pose arithmetic, compiled (numba).

A pose frame of an arm needs the world DH frames K_0..K_n (MuJoCo's sites) as
4 x 4 matrices and, for every scene node, one product with the node's constant
attachment C in the frame it is rigid in (`app.lab.scene.ArmScene`). In numpy that
is an allocation, three strided copies, a gather and a batched matmul per arm
(twice for a lab with a ghost arm, every frame: hot); here it is two compiled calls.

``site_frames(xpos, xmat, ids) -> (k, 4, 4)``
    Homogeneous poses [R p; 0 1] of MuJoCo sites ``ids`` (k,) from ``data.site_xpos``
    (S, 3) and ``data.site_xmat`` (S, 9) (row-major R).
``attach(F, src, C) -> (N, 4, 4)``
    out[i] = F[src[i]] @ C[i] for frames F (m, 4, 4), src (N,) and C (N, 4, 4).

>>> F = np.tile(np.eye(4), (2, 1, 1)); F[1, :3, 3] = (1.0, 2.0, 3.0)
>>> C = np.tile(np.eye(4), (1, 1, 1)); C[0, 0, 3] = 0.5
>>> attach(F, np.array([1]), C)[0, :3, 3].tolist()
[1.5, 2.0, 3.0]
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["attach", "site_frames"]


@njit(cache=True)
def site_frames(xpos: np.ndarray, xmat: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """(k, 4, 4) world poses of the sites ``ids`` from site_xpos (S, 3), site_xmat (S, 9)."""
    k, s = ids.shape[0], xpos.shape[0]
    if xmat.shape[0] != s or xpos.shape[1] != 3 or xmat.shape[1] != 9:
        raise ValueError("site_frames: xpos must be (S, 3) and xmat (S, 9)")
    out = np.zeros((k, 4, 4))
    for i in range(k):
        j = ids[i]
        if not 0 <= j < s:
            raise ValueError("site_frames: a site id is outside the arrays")
        for a in range(3):
            for b in range(3):
                out[i, a, b] = xmat[j, 3 * a + b]
            out[i, a, 3] = xpos[j, a]
        out[i, 3, 3] = 1.0
    return out


@njit(cache=True)
def attach(F: np.ndarray, src: np.ndarray, C: np.ndarray) -> np.ndarray:
    """(N, 4, 4) out[i] = F[src[i]] @ C[i]."""
    n, m = src.shape[0], F.shape[0]
    if C.shape[0] != n:
        raise ValueError("attach: C must be (N, 4, 4) like src")
    out = np.empty((n, 4, 4))
    for i in range(n):
        f = src[i]
        if not 0 <= f < m:
            raise ValueError("attach: a frame index is outside F")
        for a in range(4):
            for b in range(4):
                acc = 0.0
                for c in range(4):
                    acc += F[f, a, c] * C[i, c, b]
                out[i, a, b] = acc
    return out
