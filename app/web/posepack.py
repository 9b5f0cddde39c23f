"""A pose frame's arithmetic, compiled (numba): quaternions and the packed float32 data.

Every tab-frame turns the scene's world poses T (N, 4, 4) into the flat float32
vector viser's batched nodes read: per instance its position (a capsule cap sits
``cap`` along the node's z) and its unit quaternion (w, x, y, z), per label a
position lifted 2 cm, gathered into the layout's entry order
(`app.web.scene.SceneLayout`). Hot: every tab-frame of every session. In numpy that
is a dozen calls with fancy indexing, each paying numpy's per-call overhead; here it
is one compiled call.

``wxyz(R) -> (N, 4)``
    Unit quaternions, w >= 0, of rotation matrices R (N, 3, 3) by Shepperd's method:
    of 4w^2 = 1 + r00 + r11 + r22, 4x^2 = 1 + r00 - r11 - r22, 4y^2 = 1 - r00 + r11 - r22,
    4z^2 = 1 - r00 - r11 + r22 the largest is the pivot q_k (the first on a tie), the
    other components come from the off-diagonal sums and differences
    (4wx = r21 - r12, 4wy = r02 - r20, 4wz = r10 - r01, 4xy = r10 + r01,
    4xz = r02 + r20, 4yz = r12 + r21) divided by 4 q_k, so no division is by a small
    number (exact at half turns too); the sign makes w >= 0 (and the pivot > 0 when
    w = 0).
``pack(T, inst, cap, labels, lift, gather) -> (K,) float32``
    flat = (positions T[inst, :3, 3] + cap T[inst, :3, 2] (M, 3), wxyz(T[inst, :3, :3])
    (M, 4), label positions T[labels, :3, 3] + lift (L, 3)), raveled, then flat[gather].
``moved(data, last, starts, tol) -> (k,) int``
    The entries (entry e spans data[starts[e]:starts[e + 1]], the last one to the end)
    in which some |data - last| > tol: what a tab has to be sent.
``merge(sent, data, starts, picks) -> (K,) float32``
    A copy of ``sent`` with the entries ``picks`` taken from ``data``: what the tab has
    after they are sent.

Rotation about z by 90 degrees, and a half turn about (1, 1, 0)/sqrt(2):

>>> R = np.array([[[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], [[0.0, 1, 0], [1, 0, 0], [0, 0, -1]]])
>>> np.round(wxyz(R), 6).tolist()
[[0.707107, 0.0, 0.0, 0.707107], [0.0, 0.707107, 0.707107, 0.0]]
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["merge", "moved", "pack", "wxyz"]


@njit(cache=True, inline="always")
def _wxyz_into(T: np.ndarray, k: int, out: np.ndarray, o: int) -> None:
    """out[o:o+4] = the quaternion of T[k, :3, :3] (T (N, >=3, >=3))."""
    r00, r01, r02 = T[k, 0, 0], T[k, 0, 1], T[k, 0, 2]
    r10, r11, r12 = T[k, 1, 0], T[k, 1, 1], T[k, 1, 2]
    r20, r21, r22 = T[k, 2, 0], T[k, 2, 1], T[k, 2, 2]
    cw = 1.0 + r00 + r11 + r22
    cx = 1.0 + r00 - r11 - r22
    cy = 1.0 - r00 + r11 - r22
    cz = 1.0 - r00 - r11 + r22
    if cw >= cx and cw >= cy and cw >= cz:
        c, q0, q1, q2, q3 = cw, cw, r21 - r12, r02 - r20, r10 - r01
    elif cx >= cy and cx >= cz:
        c, q0, q1, q2, q3 = cx, r21 - r12, cx, r10 + r01, r02 + r20
    elif cy >= cz:
        c, q0, q1, q2, q3 = cy, r02 - r20, r10 + r01, cy, r12 + r21
    else:
        c, q0, q1, q2, q3 = cz, r10 - r01, r02 + r20, r12 + r21, cz
    s = 2.0 * np.sqrt(max(c, 1e-300))  # 4 q_k / (2 sqrt(4 q_k^2)) = q_k / |q_k|
    if q0 < 0.0:
        s = -s
    out[o], out[o + 1], out[o + 2], out[o + 3] = q0 / s, q1 / s, q2 / s, q3 / s


@njit(cache=True)
def wxyz(R: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z), w >= 0, of rotations R (N, 3, 3)."""
    n = R.shape[0]
    flat = np.empty(4 * n)
    for i in range(n):
        _wxyz_into(R, i, flat, 4 * i)
    return flat.reshape(n, 4)


@njit(cache=True)
def pack(T: np.ndarray, inst: np.ndarray, cap: np.ndarray, labels: np.ndarray, lift: float,
         gather: np.ndarray) -> np.ndarray:
    """(K,) float32: positions, quaternions of the instances, label positions, gathered."""
    m, n_labels, n = inst.shape[0], labels.shape[0], T.shape[0]
    size = 7 * m + 3 * n_labels
    if cap.shape[0] != m:
        raise ValueError("pack: cap must be (M,) like inst")
    for i in range(m):
        if not 0 <= inst[i] < n:
            raise ValueError("pack: an instance index is outside T")
    for j in range(n_labels):
        if not 0 <= labels[j] < n:
            raise ValueError("pack: a label index is outside T")
    for g in range(gather.shape[0]):
        if not 0 <= gather[g] < size:
            raise ValueError("pack: a gather index is outside the packed data")
    flat = np.empty(size)
    for i in range(m):
        k = inst[i]
        for a in range(3):
            flat[3 * i + a] = T[k, a, 3] + cap[i] * T[k, a, 2]
        _wxyz_into(T, k, flat, 3 * m + 4 * i)
    for j in range(n_labels):
        k = labels[j]
        for a in range(3):
            flat[7 * m + 3 * j + a] = T[k, a, 3] + lift
    out = np.empty(gather.shape[0], dtype=np.float32)
    for g in range(gather.shape[0]):
        out[g] = flat[gather[g]]
    return out


@njit(cache=True)
def moved(data: np.ndarray, last: np.ndarray, starts: np.ndarray, tol: float) -> np.ndarray:
    """(k,) indices of the entries of ``data`` that differ from ``last`` by more than tol."""
    n, k = data.shape[0], starts.shape[0]
    if last.shape[0] != n:
        raise ValueError("moved: data and last must have the same length")
    out = np.empty(k, dtype=np.int64)
    m = 0
    for e in range(k):
        a = starts[e]
        b = starts[e + 1] if e + 1 < k else n
        if not 0 <= a <= b <= n:
            raise ValueError("moved: entry starts must rise within the data")
        for i in range(a, b):
            if abs(data[i] - last[i]) > tol:
                out[m] = e
                m += 1
                break
    return out[:m]


@njit(cache=True)
def merge(sent: np.ndarray, data: np.ndarray, starts: np.ndarray,
          picks: np.ndarray) -> np.ndarray:
    """(K,) ``sent`` with the entries ``picks`` replaced by those of ``data``."""
    n, k = data.shape[0], starts.shape[0]
    if sent.shape[0] != n:
        raise ValueError("merge: sent and data must have the same length")
    out = sent.copy()
    for j in range(picks.shape[0]):
        e = picks[j]
        if not 0 <= e < k:
            raise ValueError("merge: an entry index is outside the layout")
        a = starts[e]
        b = starts[e + 1] if e + 1 < k else n
        for i in range(a, b):
            out[i] = data[i]
    return out
