"""The closed-loop inverse kinematics law of seed 001 §3.3.1-3.3.2 at one instant, compiled.

A page that runs CLIK at Δt = 1 ms evaluates the law a thousand times per simulated
second: the numpy form (`app.arm.ik.clik_rate`: forward kinematics, the Jacobian, an
SVD, a solve, each a dozen small numpy calls) costs about 0.2 ms a call, so a live
session would cost ten times what the reference-model lab does. `clik_sample` is the
same law in one compiled call of a few microseconds; `app.arm.ik.tracking` stays where
the equations are written and is the reference this kernel is tested against
(tests/control/test_clik_kernel.py: equal to 1e-10 on every catalogue robot).

``clik_sample(dh, kinds, q, path, t, rows, gains, objective, limits, wrows, qd, info)``:

- dh (n, 4): per link the DH offset θ_i, d_i, a_i, α_i (seed 000 eq. (3.1)); kinds (n,)
  0 revolute (q adds to θ), 1 prismatic (q adds to d); q (n,) [rad, m];
- path (21,): the reference X_d(t) in K_0 (`path_array` of an `app.arm.ik.paths` Hold,
  Circle or Line, R_d held, ω_d = 0), t [s] its time;
- rows (m,): the task rows of [v; ω] (0-2 position, 3-5 orientation), e.g. (0, 1, 2)
  for a position-only task, (0, 1, 5) for a planar arm with its yaw;
- gains (4,): K [1/s], λ_max, the damping threshold ε on σ_min, k_0 [1/s];
- objective: -1 none, 0 the joint-limit distance, 1 the manipulability of rows
  ``wrows`` (`app.arm.ik.nullspace`); limits (2, n) the joint range (for objective 0);
- writes qd (n,) [rad/s, m/s] and info (15,): ‖e_p‖ [m], the rotation angle of
  R_d Rᵀ [rad], ‖e‖ of the task rows, σ_min, λ, w(q), ‖J_v qd‖ [m/s], ‖qd_null‖, the
  TCP o_n (3) [m], p_d(t) (3) [m], 1 if q lies in the joint ranges (revolute joints up
  to turns of 2π) else 0.

The law: e = (p_d − o_n, θ k) with θ k the angle-axis vector of R_d R_nᵀ (seed 001
§2.1.4; no representation singularity, and for a held R_d the angle decays as
e^{−Kt} like the analytic-Jacobian error of the seed), u = Ẋ_d + K e on the task
rows, J_t = J[rows] = U Σ Vᵀ, and

    qd = Σ_i σ_i / (σ_i² + λ²) (u_iᵀ u) v_i + (I − J_t⁺ J_t) k_0 ∇w(q),

the seed's J⁻¹ (square J_t), J⁺ = Jᵀ(JJᵀ)⁻¹ (redundant, with the null-space term of
§3.3.1, only for m < n and k_0 > 0) or least squares (m > n) at λ = 0, and damped
least squares with λ² = λ_max² (1 − (σ_min/ε)²) for σ_min < ε (Chiaverini, Siciliano
& Egeland 1994). With λ = 0 at an exact singularity (σ_i < 1e-9 σ_max) the
pseudo-inverse drops the lost direction instead of dividing by zero. ∇ of the
manipulability w = Π σ_j is Σ_i (Π_{j≠i} σ_j) u_iᵀ (∂J/∂q_k) v_i with the geometric
∂J/∂q_k of `app.arm.jacobian.jacobian_derivative`.

Planar elbow (a1 = 1 m, a2 = 0.5 m), tip 0.1 m short of a held target along x, K = 5 /s:
the tip heads for it at 0.5 m/s (the `app.arm.ik.tracking` example):

>>> from app.arm.ik import Hold
>>> dh = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.5, 0.0]])
>>> q = np.array([0.3, 1.2])
>>> tip = np.array([np.cos(0.3) + 0.5 * np.cos(1.5), np.sin(0.3) + 0.5 * np.sin(1.5), 0.0])
>>> qd, info = np.empty(2), np.empty(INFO)
>>> clik_sample(dh, np.zeros(2, np.int64), q, path_array(Hold(tip + (0.1, 0.0, 0.0))), 0.0,
...             np.array([0, 1]), np.array([5.0, 0.05, 0.05, 0.0]), -1,
...             np.array([[-3.0, -3.0], [3.0, 3.0]]), np.array([0, 1]), qd, info)
>>> [round(float(v), 12) for v in (info[0], info[6], info[14])]
[0.1, 0.5, 1.0]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["INFO", "clik_sample", "clik_steps", "dh_arrays", "path_array", "svd_small", "warm"]

INFO = 15  # entries of clik_sample's info
PATH = 21  # entries of a path_array


def path_array(path, R: np.ndarray | None = None) -> np.ndarray:
    """(21,) an `app.arm.ik.paths` Hold, Circle or Line for `clik_sample`: kind (0, 1, 2),
    ω = 2π/P [rad/s], 0, a, b, c (3 each), R_d (9, row-major; the path's R, else ``R``,
    else I). X_d(t): hold p = a; circle p = a + cos(ωt) b + sin(ωt) c (centre a, b = ρ e_1,
    c = ρ e_2); line p = a + s b, s = (1 − cos ωt)/2 (start a, b = end − start).

    >>> from app.arm.ik import Circle
    >>> path_array(Circle(np.zeros(3), 0.1, 2.0))[:6].round(6).tolist()
    [1.0, 3.141593, 0.0, -0.1, 0.0, 0.0]
    """
    from app.arm.ik import Circle, Hold, Line

    out = np.zeros(PATH)
    held = path.R if path.R is not None else (np.eye(3) if R is None else R)
    out[12:] = np.asarray(held, dtype=float).ravel()
    if isinstance(path, Hold):
        out[3:6] = path.p
    elif isinstance(path, Circle):
        e1, e2 = path.axes
        out[:2] = 1.0, 2.0 * math.pi / path.period
        out[3:6], out[6:9], out[9:12] = path.centre, path.radius * e1, path.radius * e2
    elif isinstance(path, Line):
        out[:2] = 2.0, 2.0 * math.pi / path.period
        out[3:6], out[6:9] = path.start, path.end - path.start
    else:
        raise ValueError(f"path must be a Hold, Circle or Line, got {type(path).__name__}")
    return out


@njit(cache=True)
def _reference(path: np.ndarray, t: float) -> np.ndarray:
    """(9,) X_d at t: p_d (3) [m], v_d (3) [m/s], ω_d = 0 (3) (see `path_array`)."""
    out = np.zeros(9)
    kind, w = path[0], path[1]
    a, b, c = path[3:6], path[6:9], path[9:12]
    if kind == 1.0:
        cw, sw = math.cos(w * t), math.sin(w * t)
        out[:3] = a + cw * b + sw * c
        out[3:6] = w * (-sw * b + cw * c)
    elif kind == 2.0:
        out[:3] = a + 0.5 * (1.0 - math.cos(w * t)) * b
        out[3:6] = 0.5 * w * math.sin(w * t) * b
    else:
        out[:3] = a
    return out


def dh_arrays(robot) -> tuple[np.ndarray, np.ndarray]:
    """(dh (n, 4), kinds (n,) int64) of an `app.arm.robot.Robot` for `clik_sample`.

    >>> from app.robots import load
    >>> dh, kinds = dh_arrays(load("rrt"))
    >>> dh.shape, kinds.tolist()
    ((3, 4), [0, 0, 1])
    """
    dh = np.array([[lk.theta, lk.d, lk.a, lk.alpha] for lk in robot.links], dtype=float)
    kinds = np.array([0 if lk.kind == "R" else 1 for lk in robot.links], dtype=np.int64)
    return dh, kinds


@njit(cache=True)
def _frames(dh: np.ndarray, kinds: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(n+1, 4, 4) T_0_i = A_1 ... A_i, seed 000 eq. (3.1)-(3.3)."""
    n = q.shape[0]
    F = np.zeros((n + 1, 4, 4))
    for a in range(4):
        F[0, a, a] = 1.0
    A = np.zeros((4, 4))
    A[3, 3] = 1.0
    for i in range(n):
        theta = dh[i, 0] + (q[i] if kinds[i] == 0 else 0.0)
        d = dh[i, 1] + (q[i] if kinds[i] == 1 else 0.0)
        ct, st = math.cos(theta), math.sin(theta)
        ca, sa = math.cos(dh[i, 3]), math.sin(dh[i, 3])
        A[0, 0], A[0, 1], A[0, 2], A[0, 3] = ct, -st * ca, st * sa, dh[i, 2] * ct
        A[1, 0], A[1, 1], A[1, 2], A[1, 3] = st, ct * ca, -ct * sa, dh[i, 2] * st
        A[2, 0], A[2, 1], A[2, 2], A[2, 3] = 0.0, sa, ca, d
        for r in range(4):
            for c in range(4):
                acc = 0.0
                for k in range(4):
                    acc += F[i, r, k] * A[k, c]
                F[i + 1, r, c] = acc
    return F


@njit(cache=True)
def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def _jacobian(F: np.ndarray, kinds: np.ndarray) -> np.ndarray:
    """(6, n) geometric Jacobian in K_0 (seed 001 §3.2.4)."""
    n = kinds.shape[0]
    J = np.zeros((6, n))
    p = F[n, :3, 3]
    for i in range(n):
        z = F[i, :3, 2]
        if kinds[i] == 0:
            v = _cross(z, p - F[i, :3, 3])
            for a in range(3):
                J[a, i] = v[a]
                J[3 + a, i] = z[a]
        else:
            for a in range(3):
                J[a, i] = z[a]
    return J


@njit(cache=True)
def _jacobian_derivative(F: np.ndarray, kinds: np.ndarray) -> np.ndarray:
    """(n, 6, n) ∂J/∂q_k: joint k moves frames j >= k (`app.arm.jacobian`'s rule)."""
    n = kinds.shape[0]
    H = np.zeros((n, 6, n))
    p = F[n, :3, 3]
    for k in range(n):
        zk, ok = F[k, :3, 2], F[k, :3, 3]
        rev_k = kinds[k] == 0
        dp = _cross(zk, p - ok) if rev_k else zk.copy()
        for i in range(n):
            zi, oi = F[i, :3, 2], F[i, :3, 3]
            moved = i > k                       # frame i - 1 (0-based i) lies after joint k
            dz = _cross(zk, zi) if (moved and rev_k) else np.zeros(3)
            if moved:
                dr = _cross(zk, p - oi) if rev_k else np.zeros(3)
            else:
                dr = dp
            if kinds[i] == 0:
                dv = _cross(dz, p - oi) + _cross(zi, dr)
                for a in range(3):
                    H[k, a, i] = dv[a]
                    H[k, 3 + a, i] = dz[a]
            else:
                for a in range(3):
                    H[k, a, i] = dz[a]
    return H


@njit(cache=True)
def _orientation_error(Rd: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(3,) θ k of R_d Rᵀ (`app.arm.ik.closed_loop._orientation_error`, branch for branch)."""
    Re = Rd @ R.T
    w = 0.5 * np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])
    s = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
    c = 0.5 * (Re[0, 0] + Re[1, 1] + Re[2, 2] - 1.0)
    theta = math.atan2(s, c)
    if theta < 1e-9:
        return w
    if c > -0.9:
        return w * (theta / s)
    B = 0.5 * (Re + Re.T)
    for a in range(3):
        B[a, a] -= c
    j = 0
    for a in range(1, 3):
        if B[a, a] > B[j, j]:
            j = a
    axis = B[:, j] / math.sqrt(B[j, j] * (1.0 - c))
    axis = axis / math.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2)
    if axis[0] * w[0] + axis[1] * w[1] + axis[2] * w[2] < 0.0:
        axis = -axis
    return theta * axis


@njit(cache=True)
def svd_small(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U (m, r), σ (r,) descending, Vᵀ (r, n)), r = min(m, n), of a small A (m, n) by
    one-sided Jacobi rotations (Hestenes 1958): the columns of the tall one of A, Aᵀ are
    turned pairwise until orthogonal (|x_iᵀ x_j| <= 1e-15 ‖x_i‖ ‖x_j‖), their norms are σ.
    For a 6 x 6 Jacobian about three times faster than LAPACK's gesdd through numba (no
    workspace queries), and as accurate (tests/control/test_clik_kernel.py)."""
    m, n = A.shape
    wide = m < n
    X = np.ascontiguousarray(A.T) if wide else A.copy()
    p, k = X.shape
    V = np.eye(k)
    for _ in range(40):
        rotated = False
        for i in range(k - 1):
            for j in range(i + 1, k):
                a = b = g = 0.0
                for r in range(p):
                    a += X[r, i] * X[r, i]
                    b += X[r, j] * X[r, j]
                    g += X[r, i] * X[r, j]
                if g == 0.0 or abs(g) <= 1e-15 * math.sqrt(a * b):
                    continue
                rotated = True
                zeta = (b - a) / (2.0 * g)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                sn = c * t
                for r in range(p):
                    xi, xj = X[r, i], X[r, j]
                    X[r, i], X[r, j] = c * xi - sn * xj, sn * xi + c * xj
                for r in range(k):
                    vi, vj = V[r, i], V[r, j]
                    V[r, i], V[r, j] = c * vi - sn * vj, sn * vi + c * vj
        if not rotated:
            break
    sig = np.empty(k)
    for i in range(k):
        acc = 0.0
        for r in range(p):
            acc += X[r, i] * X[r, i]
        sig[i] = math.sqrt(acc)
    order = np.argsort(-sig)
    W = np.zeros((p, k))
    Vs = np.empty((k, k))
    s = np.empty(k)
    floor = 1e-14 * sig[order[0]]
    for c_ in range(k):
        i = order[c_]
        s[c_] = sig[i]
        for r in range(k):
            Vs[r, c_] = V[r, i]
        if sig[i] > floor:
            for r in range(p):
                W[r, c_] = X[r, i] / sig[i]
        else:       # a lost direction: the unit vector e_r least inside the columns before
            best, best_norm = np.zeros(p), -1.0
            for e in range(p):
                w = np.zeros(p)
                w[e] = 1.0
                for j in range(c_):
                    d = W[e, j]
                    for r in range(p):
                        w[r] -= d * W[r, j]
                norm = math.sqrt(np.sum(w * w))
                if norm > best_norm:
                    best, best_norm = w, norm
            W[:, c_] = best / best_norm
    if wide:        # Aᵀ = W Σ Vsᵀ  =>  A = Vs Σ Wᵀ
        return Vs, s, np.ascontiguousarray(W.T)
    return W, s, np.ascontiguousarray(Vs.T)


@njit(cache=True)
def _manipulability(J: np.ndarray, H: np.ndarray, wrows: np.ndarray, grad: np.ndarray) -> float:
    """w = Π σ_i of J[wrows] and, into grad (n,), its gradient (seed 001 §3.3.3)."""
    k, n = wrows.shape[0], J.shape[1]
    Jw = np.empty((k, n))
    for r in range(k):
        Jw[r] = J[wrows[r]]
    U, s, Vt = svd_small(Jw)
    r_ = s.shape[0]
    w = 1.0
    for i in range(r_):
        w *= s[i]
    for kk in range(n):
        g = 0.0
        for i in range(r_):
            others = 1.0
            for j in range(r_):
                if j != i:
                    others *= s[j]
            acc = 0.0
            for a in range(k):
                for b in range(n):
                    acc += U[a, i] * H[kk, wrows[a], b] * Vt[i, b]
            g += others * acc
        grad[kk] = g
    return w


@njit(cache=True)
def _check(dh: np.ndarray, kinds: np.ndarray, q: np.ndarray, path: np.ndarray,
           rows: np.ndarray, gains: np.ndarray, limits: np.ndarray, wrows: np.ndarray,
           qd: np.ndarray, info: np.ndarray) -> None:
    n, m = q.shape[0], rows.shape[0]
    if (dh.shape[0] != n or dh.shape[1] != 4 or kinds.shape[0] != n or path.shape[0] != PATH
            or gains.shape[0] != 4 or limits.shape[0] != 2 or limits.shape[1] != n
            or qd.shape[0] != n or info.shape[0] != INFO or m == 0):
        raise ValueError("clik_sample: dh must be (n, 4), kinds, q, qd (n,), path (21,), "
                         "gains (4,), limits (2, n), info (15,), rows non-empty")
    for r in range(m):
        if not 0 <= rows[r] < 6:
            raise ValueError("clik_sample: task rows are indices 0..5 of [v; w]")
    for r in range(wrows.shape[0]):
        if not 0 <= wrows[r] < 6:
            raise ValueError("clik_sample: objective rows are indices 0..5 of [v; w]")


@njit(cache=True)
def clik_sample(dh: np.ndarray, kinds: np.ndarray, q: np.ndarray, path: np.ndarray, t: float,
                rows: np.ndarray, gains: np.ndarray, objective: int, limits: np.ndarray,
                wrows: np.ndarray, qd: np.ndarray, info: np.ndarray) -> None:
    """qd = J_t⁺_λ (Ẋ_d + K e) + (I − J_t⁺ J_t) k_0 ∇w and info (see the module doc)."""
    _check(dh, kinds, q, path, rows, gains, limits, wrows, qd, info)
    _law(dh, kinds, q, path, t, rows, gains, objective, limits, wrows, qd, info)


@njit(cache=True)
def clik_steps(dh: np.ndarray, kinds: np.ndarray, q: np.ndarray, path: np.ndarray, t: float,
               dt: float, k: int, midpoint: bool, rows: np.ndarray, gains: np.ndarray,
               objective: int, limits: np.ndarray, wrows: np.ndarray, qd: np.ndarray,
               have_qd: bool, info: np.ndarray) -> np.ndarray:
    """q after ``k`` steps of dt [s] from (q, t): explicit Euler q + dt qd(q, t) (the seed's
    discrete CLIK) or, ``midpoint``, q + dt qd(q + dt/2 qd(q, t), t + dt/2). ``qd``: the
    law at (q, t) if ``have_qd`` (the last call's), else computed; on return qd and info
    hold the law at the new (q, t + k dt), the objective's value always evaluated there
    (its gradient inside the steps only where k_0 > 0 needs it)."""
    _check(dh, kinds, q, path, rows, gains, limits, wrows, qd, info)
    n = q.shape[0]
    inner = objective if gains[3] > 0.0 else -1
    x = q.copy()
    if not have_qd:
        _law(dh, kinds, x, path, t, rows, gains, inner, limits, wrows, qd, info)
    stage = np.empty(n)
    for step in range(k):
        tk = t + step * dt
        if midpoint:
            mid = x + 0.5 * dt * qd
            _law(dh, kinds, mid, path, tk + 0.5 * dt, rows, gains, inner, limits, wrows, stage,
                 info)
            x = x + dt * stage
        else:
            x = x + dt * qd
        last = step == k - 1
        _law(dh, kinds, x, path, t + (step + 1) * dt, rows, gains, objective if last else inner,
             limits, wrows, qd, info)
    return x


@njit(cache=True)
def _law(dh: np.ndarray, kinds: np.ndarray, q: np.ndarray, path: np.ndarray, t: float,
         rows: np.ndarray, gains: np.ndarray, objective: int, limits: np.ndarray,
         wrows: np.ndarray, qd: np.ndarray, info: np.ndarray) -> None:
    n, m = q.shape[0], rows.shape[0]
    K, lam_max, eps, k0 = gains[0], gains[1], gains[2], gains[3]
    F = _frames(dh, kinds, q)
    J = _jacobian(F, kinds)
    p = F[n, :3, 3]
    xd = _reference(path, t)          # p_d, v_d, ω_d
    Rd = path[12:].reshape(3, 3)
    e = np.empty(6)
    e[:3] = xd[:3] - p
    e[3:] = _orientation_error(np.ascontiguousarray(Rd), np.ascontiguousarray(F[n, :3, :3]))
    Jt = np.empty((m, n))
    u = np.empty(m)
    e_norm = 0.0
    for r in range(m):
        Jt[r] = J[rows[r]]
        u[r] = xd[3 + rows[r]] + K * e[rows[r]]
        e_norm += e[rows[r]] ** 2
    U, s, Vt = svd_small(Jt)
    rk = s.shape[0]
    sigma_min = s[rk - 1]
    lam2 = 0.0
    if eps > 0.0 and sigma_min < eps:
        ratio = sigma_min / eps
        lam2 = lam_max * lam_max * (1.0 - ratio * ratio)
    tol = 1e-9 * s[0]
    task = np.zeros(n)
    for i in range(rk):
        if lam2 > 0.0:
            f = s[i] / (s[i] * s[i] + lam2)
        elif s[i] > tol:
            f = 1.0 / s[i]
        else:
            f = 0.0
        c = 0.0
        for r in range(m):
            c += U[r, i] * u[r]
        for b in range(n):
            task[b] += f * c * Vt[i, b]
    grad = np.zeros(n)
    w = 0.0
    if objective == 0:
        for b in range(n):
            mid, width = 0.5 * (limits[0, b] + limits[1, b]), limits[1, b] - limits[0, b]
            x = (q[b] - mid) / width
            w -= 0.5 * x * x / n
            grad[b] = -x / (width * n)
    elif objective == 1:
        w = _manipulability(J, _jacobian_derivative(F, kinds), wrows, grad)
    null = np.zeros(n)
    if objective >= 0 and k0 > 0.0 and m < n:
        null = k0 * grad
        for i in range(rk):
            if s[i] > tol:
                c = 0.0
                for b in range(n):
                    c += Vt[i, b] * k0 * grad[b]
                for b in range(n):
                    null[b] -= c * Vt[i, b]
    v2 = 0.0
    for a in range(3):
        acc = 0.0
        for b in range(n):
            acc += J[a, b] * (task[b] + null[b])
        v2 += acc * acc
    nn = 0.0
    for b in range(n):
        qd[b] = task[b] + null[b]
        nn += null[b] * null[b]
    info[0] = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
    info[1] = math.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2)
    info[2] = math.sqrt(e_norm)
    info[3] = sigma_min
    info[4] = math.sqrt(lam2)
    info[5] = w
    info[6] = math.sqrt(v2)
    info[7] = math.sqrt(nn)
    info[8], info[9], info[10] = p[0], p[1], p[2]
    info[11], info[12], info[13] = xd[0], xd[1], xd[2]
    inside = 1.0
    for b in range(n):
        lo, hi, x = limits[0, b], limits[1, b], q[b]
        if kinds[b] == 0:
            x = lo + (x - lo) % (2.0 * math.pi)
        if x < lo - 1e-9 or x > hi + 1e-9:
            inside = 0.0
    info[14] = inside


def warm() -> None:
    """Compile (or load from the cache) every kernel of this module for the types the
    runtime passes, the helpers too: loaded from the on-disk cache, a caller carries its
    helpers' code and the helpers themselves stay uncompiled until first called."""
    dh = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.5, 0.0]])
    kinds, q = np.zeros(2, np.int64), np.array([0.3, 1.2])
    path, rows = np.zeros(PATH), np.array([0, 1], dtype=np.int64)
    path[12:] = np.eye(3).ravel()
    gains, limits = np.array([5.0, 0.05, 0.05, 1.0]), np.array([[-3.0, -3.0], [3.0, 3.0]])
    qd, info = np.empty(2), np.empty(INFO)
    clik_sample(dh, kinds, q, path, 0.0, rows, gains, 1, limits, rows, qd, info)
    clik_steps(dh, kinds, q, path, 0.0, 1e-3, 2, True, rows, gains, 0, limits, rows, qd, False,
               info)
    _check(dh, kinds, q, path, rows, gains, limits, rows, qd, info)
    _law(dh, kinds, q, path, 0.0, rows, gains, -1, limits, rows, qd, info)
    F = _frames(dh, kinds, q)
    J = _jacobian(F, kinds)
    _cross(F[0, :3, 2], F[1, :3, 2])
    _manipulability(J, _jacobian_derivative(F, kinds), rows, np.empty(2))
    _orientation_error(np.eye(3), np.eye(3))
    _reference(path, 0.0)
    svd_small(J)
