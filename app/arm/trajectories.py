"""Point-to-point joint trajectories (seed 001 §4.3.2).

Cubic and quintic polynomials through boundary positions, velocities (and
accelerations), linear segments with parabolic blends (LSPB) including the
minimum-time profile under acceleration (and velocity) limits, and
multi-segment trajectories through via points.

Every trajectory function samples at the times ``t`` [s] (scalar or array of
shape (N,)) and returns `Samples` ``(q, qd, qdd)``: shape (N,) for scalar
boundary values, (N, n) for vector ones of shape (n,) (one column per joint),
with the time axis dropped for a scalar ``t``.  Units follow q: rad (or m),
rad/s, rad/s^2.  Outside [t0, tf] a trajectory continues with its boundary
velocity (q = q0 + v0 (t - t0) before, q = qf + vf (t - tf) after, qdd = 0), so
it holds still where the boundary velocity is zero.

The seed's worked example (t0 = 0, tf = 1, q0 = 10, qf = -20, v0 = vf = 0):

>>> cubic_coefficients(10.0, 0.0, -20.0, 0.0, 0.0, 1.0).round(9).tolist()
[10.0, 0.0, -90.0, 60.0]
>>> q, qd, qdd = cubic(10.0, 0.0, -20.0, 0.0, 0.0, 1.0, [0.0, 0.5, 1.0])
>>> q.round(9).tolist(), qd.round(9).tolist(), qdd.round(9).tolist()
([10.0, -5.0, -20.0], [0.0, -45.0, 0.0], [-180.0, 0.0, 180.0])
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "Samples",
    "cubic_coefficients",
    "quintic_coefficients",
    "cubic",
    "quintic",
    "lspb",
    "lspb_min_time",
    "lspb_min_time_duration",
    "via_velocities",
    "via_points",
]


class Samples(NamedTuple):
    """Position, velocity and acceleration sampled at the requested times."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


ArrayLike = float | np.ndarray | list


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def _times(t: ArrayLike) -> tuple[np.ndarray, bool]:
    """Times as a 1-D float array, and whether the caller gave a scalar."""
    tt = np.asarray(t, dtype=float)
    if tt.ndim > 1:
        raise ValueError(f"t must be a scalar or a 1-D array of times, got shape {tt.shape}")
    return np.atleast_1d(tt), tt.ndim == 0


def _duration(t0: float, tf: float) -> float:
    T = float(tf) - float(t0)
    if not np.isfinite(T) or T <= 0.0:
        raise ValueError(f"the final time tf = {tf} must be later than t0 = {t0}")
    return T


def _boundary(*values: ArrayLike) -> list[np.ndarray]:
    """Boundary values broadcast to one common shape, () or (n,)."""
    arrs = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in values))
    if arrs[0].ndim > 1:
        raise ValueError(f"boundary values must be scalars or (n,) vectors, got {arrs[0].shape}")
    return [np.array(a) for a in arrs]


def _finish(s: Samples, scalar_t: bool) -> Samples:
    if scalar_t:
        return Samples(s.q[0], s.qd[0], s.qdd[0])
    return s


def _continue_outside(
    s: Samples, tt: np.ndarray, t0: float, tf: float, q0, v0, qf, vf
) -> Samples:
    """Replace samples outside [t0, tf] by constant-velocity continuation."""
    q, qd, qdd = (np.array(x) for x in s)
    shape = (-1,) + (1,) * (q.ndim - 1)
    for mask, qb, vb, tb in ((tt < t0, q0, v0, t0), (tt > tf, qf, vf, tf)):
        if np.any(mask):
            dt = (tt[mask] - tb).reshape(shape)
            q[mask] = qb + vb * dt
            qd[mask] = np.broadcast_to(vb, q[mask].shape)
            qdd[mask] = 0.0
    return Samples(q, qd, qdd)


def _poly_samples(a: np.ndarray, tau: np.ndarray) -> Samples:
    """Evaluate q = sum_k a_k tau^k and its two derivatives; a is (m+1,) or (m+1, n)."""
    k = np.arange(a.shape[0], dtype=float)
    P = tau[:, None] ** k  # (N, m+1)
    # d/dtau tau^k = k tau^(k-1): shift the power table by one column.
    Pd = np.zeros_like(P)
    Pd[:, 1:] = P[:, :-1] * k[1:]
    Pdd = np.zeros_like(P)
    Pdd[:, 2:] = P[:, :-2] * (k[2:] * (k[2:] - 1.0))
    return Samples(P @ a, Pd @ a, Pdd @ a)


def _poly_matrix(t0: float, tf: float, order: int) -> np.ndarray:
    """Seed 001 §4.3.2 interpolation matrix: rows are q, q', (q'') at t0, then at tf."""
    k = np.arange(order + 1, dtype=float)
    n_der = (order + 1) // 2
    rows = []
    for tb in (float(t0), float(tf)):
        for d in range(n_der):
            # d-th derivative of t^k: k!/(k-d)! t^(k-d) for k >= d
            fall = np.ones_like(k)
            for j in range(d):
                fall = fall * (k - j)
            powers = np.where(k >= d, tb ** np.maximum(k - d, 0.0), 0.0)
            rows.append(fall * powers)
    return np.array(rows)


# --------------------------------------------------------------------------
# polynomials
# --------------------------------------------------------------------------


def cubic_coefficients(
    q0: ArrayLike, v0: ArrayLike, qf: ArrayLike, vf: ArrayLike, t0: float, tf: float
) -> np.ndarray:
    """Coefficients a0..a3 of q(t) = a0 + a1 t + a2 t^2 + a3 t^3, (4,) or (4, n).

    Seed 001 §4.3.2: solves
    ``[q0, v0, qf, vf]^T = [[1, t0, t0^2, t0^3], [0, 1, 2 t0, 3 t0^2],
    [1, tf, tf^2, tf^3], [0, 1, 2 tf, 3 tf^2]] [a0, a1, a2, a3]^T``
    (determinant (tf - t0)^4, non-zero for tf != t0).  Coefficients are in
    absolute time t, as in the seed.

    >>> cubic_coefficients(10.0, 0.0, -20.0, 0.0, 0.0, 1.0).round(9).tolist()
    [10.0, 0.0, -90.0, 60.0]
    >>> cubic_coefficients([0.0, 1.0], 0.0, [1.0, 1.0], 0.0, 0.0, 1.0).round(9).tolist()
    [[0.0, 1.0], [0.0, 0.0], [3.0, 0.0], [-2.0, 0.0]]
    """
    _duration(t0, tf)
    q0, v0, qf, vf = _boundary(q0, v0, qf, vf)
    return np.linalg.solve(_poly_matrix(t0, tf, 3), np.stack([q0, v0, qf, vf]))


def quintic_coefficients(
    q0: ArrayLike,
    v0: ArrayLike,
    a0: ArrayLike,
    qf: ArrayLike,
    vf: ArrayLike,
    af: ArrayLike,
    t0: float,
    tf: float,
) -> np.ndarray:
    """Coefficients a0..a5 of the quintic q(t) = sum a_k t^k, (6,) or (6, n).

    Seed 001 §4.3.2: the 6 x 6 system of q, dq/dt, d2q/dt2 at t0 and tf
    (boundary accelerations alpha_0 = a0, alpha_f = af).  Coefficients in
    absolute time t.

    Seed example with alpha_0 = alpha_f = 0: q = 10 - 300 t^3 + 450 t^4 - 180 t^5
    (i.e. q0 + (qf - q0)(10 t^3 - 15 t^4 + 6 t^5); the seed shows only the plot).

    >>> quintic_coefficients(10.0, 0.0, 0.0, -20.0, 0.0, 0.0, 0.0, 1.0).round(9).tolist()
    [10.0, 0.0, 0.0, -300.0, 450.0, -180.0]
    """
    _duration(t0, tf)
    vals = _boundary(q0, v0, a0, qf, vf, af)
    return np.linalg.solve(_poly_matrix(t0, tf, 5), np.stack(vals))


def cubic(
    q0: ArrayLike,
    v0: ArrayLike,
    qf: ArrayLike,
    vf: ArrayLike,
    t0: float,
    tf: float,
    t: ArrayLike,
) -> Samples:
    """Cubic point-to-point trajectory sampled at t (seed 001 §4.3.2).

    Meets q(t0) = q0, q'(t0) = v0, q(tf) = qf, q'(tf) = vf; the acceleration
    jumps at t0 and tf (the seed: "unacceptable due to very high
    accelerations").  Evaluated in local time t - t0 for accuracy.

    Seed example: the largest speed is 45 at t = 0.5, the acceleration starts
    at -180.

    >>> q, qd, qdd = cubic(10.0, 0.0, -20.0, 0.0, 0.0, 1.0, np.linspace(0.0, 1.0, 101))
    >>> float(np.abs(qd).max()), float(qdd[0])
    (45.0, -180.0)
    """
    T = _duration(t0, tf)
    q0, v0, qf, vf = _boundary(q0, v0, qf, vf)
    tt, scalar = _times(t)
    a = cubic_coefficients(q0, v0, qf, vf, 0.0, T)
    s = _poly_samples(a, np.clip(tt - t0, 0.0, T))
    return _finish(_continue_outside(s, tt, t0, tf, q0, v0, qf, vf), scalar)


def quintic(
    q0: ArrayLike,
    v0: ArrayLike,
    a0: ArrayLike,
    qf: ArrayLike,
    vf: ArrayLike,
    af: ArrayLike,
    t0: float,
    tf: float,
    t: ArrayLike,
) -> Samples:
    """Quintic point-to-point trajectory sampled at t (seed 001 §4.3.2).

    Meets position, velocity and acceleration (a0, af) at t0 and tf, so the
    acceleration is continuous when a0 = af = 0.

    Seed example: peak speed 1.875 * 30 = 56.25 at t = 0.5, peak acceleration
    30 * 10 / sqrt(3) = 173.2 at t = 1/2 -+ sqrt(3)/6, starting from 0.

    >>> t = [0.0, 0.5, 0.5 - 3**0.5 / 6]
    >>> q, qd, qdd = quintic(10.0, 0.0, 0.0, -20.0, 0.0, 0.0, 0.0, 1.0, t)
    >>> q.round(6).tolist(), qd.round(9).tolist(), qdd.round(6).tolist()
    ([10.0, -5.0, 7.990381], [0.0, -56.25, -25.0], [0.0, 0.0, -173.205081])
    """
    T = _duration(t0, tf)
    q0, v0, a0, qf, vf, af = _boundary(q0, v0, a0, qf, vf, af)
    tt, scalar = _times(t)
    a = quintic_coefficients(q0, v0, a0, qf, vf, af, 0.0, T)
    s = _poly_samples(a, np.clip(tt - t0, 0.0, T))
    return _finish(_continue_outside(s, tt, t0, tf, q0, v0, qf, vf), scalar)


# --------------------------------------------------------------------------
# linear segments with parabolic blends
# --------------------------------------------------------------------------


def _lspb_samples(
    q0: np.ndarray, qf: np.ndarray, t0: float, T: float, tb: np.ndarray, tt: np.ndarray
) -> Samples:
    """LSPB of duration T with blend time tb per joint (0 < tb <= T/2 where q0 != qf).

    Blend acceleration a = V / tb with cruise velocity V = (qf - q0) / (T - tb):
    q = q0 + a tau^2 / 2 (tau <= tb), q0 + V (tau - tb/2) (cruise),
    qf - a (T - tau)^2 / 2 (tau >= T - tb).
    """
    dq = qf - q0
    moving = dq != 0.0
    tb = np.where(moving, tb, T / 3.0)
    V = dq / (T - tb)
    acc = V / tb
    tau = np.clip(tt - t0, 0.0, T)
    shape = (-1,) + (1,) * dq.ndim
    tau = tau.reshape(shape)
    rest = T - tau
    first = tau <= tb
    last = rest < tb
    q = np.where(first, q0 + 0.5 * acc * tau**2,
                 np.where(last, qf - 0.5 * acc * rest**2, q0 + V * (tau - 0.5 * tb)))
    qd = np.where(first, acc * tau, np.where(last, acc * rest, V * np.ones_like(tau)))
    qdd = np.where(first, acc * np.ones_like(tau), np.where(last, -acc * np.ones_like(tau), 0.0))
    return Samples(q, qd, qdd)


def lspb(
    q0: ArrayLike, qf: ArrayLike, t0: float, tf: float, t: ArrayLike, *, v: ArrayLike | None = None
) -> Samples:
    """Linear segment with parabolic blends from q0 to qf, at rest at both ends.

    Seed 001 §4.3.2 (LSPB, shown there as a figure; the formulas are the
    standard ones): constant acceleration for the blend time tb, cruise at
    speed v, constant deceleration for tb, with ``tb = T - |qf - q0| / v``,
    T = tf - t0.  A blend exists only for ``|qf - q0| / T < v <= 2 |qf - q0| / T``
    (v at the upper end is the bang-bang profile, tb = T/2); otherwise
    ValueError.  v is the cruise speed magnitude [rad/s], scalar or per joint;
    joints with q0 == qf stay at rest whatever v.

    Default (v=None): the seed gives no rule, so tb = T/3 is used, i.e.
    v = 1.5 |qf - q0| / T, the middle of the feasible band.

    >>> q, qd, qdd = lspb(0.0, 1.0, 0.0, 1.0, [0.0, 0.25, 0.5, 1.0], v=1.25)
    >>> q.round(12).tolist(), qd.round(12).tolist(), qdd.round(12).tolist()
    ([0.0, 0.1875, 0.5, 1.0], [0.0, 1.25, 1.25, 0.0], [6.25, 0.0, 0.0, -6.25])
    >>> lspb(0.0, 1.0, 0.0, 1.0, 0.5, v=0.9)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: lspb: cruise speed v = 0.9 too small ... i.e. 1 < v <= 2
    """
    T = _duration(t0, tf)
    q0, qf = _boundary(q0, qf)
    tt, scalar = _times(t)
    dist = np.abs(qf - q0)
    if v is None:
        tb = np.full(dist.shape, T / 3.0)
    else:
        vv = np.broadcast_to(np.asarray(v, dtype=float), dist.shape)
        lo, hi = dist / T, 2.0 * dist / T
        for vj, dj, lj, hj in zip(vv.ravel(), dist.ravel(), lo.ravel(), hi.ravel(), strict=True):
            if dj > 0.0 and not lj < vj <= hj * (1.0 + 1e-12):
                word = "too small" if vj <= lj else "too large"
                raise ValueError(
                    f"lspb: cruise speed v = {vj:g} {word} for |qf - q0| = {dj:g} in T = {T:g} s: "
                    f"need |qf - q0|/T < v <= 2 |qf - q0|/T, i.e. {lj:g} < v <= {hj:g}"
                )
        safe_v = np.where(vv > 0.0, vv, 1.0)  # joints at rest ignore v
        tb = np.where(dist > 0.0, np.minimum(T - dist / safe_v, T / 2.0), T / 3.0)
    return _finish(_lspb_samples(q0, qf, t0, T, tb, tt), scalar)


def _check_limits(a_max: ArrayLike, v_max: ArrayLike | None, shape) -> tuple[np.ndarray, ...]:
    a = np.broadcast_to(np.asarray(a_max, dtype=float), shape)
    if np.any(~(a > 0.0)) or not np.all(np.isfinite(a)):
        raise ValueError(f"a_max must be positive and finite, got {a_max!r}")
    if v_max is None:
        return a, np.full(shape, np.inf)
    vm = np.broadcast_to(np.asarray(v_max, dtype=float), shape)
    if np.any(~(vm > 0.0)):
        raise ValueError(f"v_max must be positive, got {v_max!r}")
    return a, vm


def lspb_min_time_duration(
    q0: ArrayLike, qf: ArrayLike, *, a_max: ArrayLike, v_max: ArrayLike | None = None
) -> float:
    """Shortest duration T [s] of a rest-to-rest motion under |qdd| <= a_max (|qd| <= v_max).

    Seed 001 §4.3.2 (LSPB "when time optimality is desirable"): bang-bang,
    T = 2 sqrt(|qf - q0| / a_max), while its peak speed sqrt(a_max |qf - q0|)
    stays within v_max; otherwise the LSPB cruising at v_max,
    T = |qf - q0| / v_max + v_max / a_max.  For vectors: the slowest joint.

    >>> lspb_min_time_duration(0.0, 1.0, a_max=4.0)
    1.0
    >>> lspb_min_time_duration(0.0, 1.0, a_max=4.0, v_max=1.0)
    1.25
    """
    q0, qf = _boundary(q0, qf)
    dist = np.abs(qf - q0)
    a, vm = _check_limits(a_max, v_max, dist.shape)
    bang = 2.0 * np.sqrt(dist / a)
    with np.errstate(divide="ignore", invalid="ignore"):
        cruise = dist / vm + vm / a
    T = np.where(np.sqrt(a * dist) <= vm, bang, cruise)
    return float(np.max(T))


def lspb_min_time(
    q0: ArrayLike,
    qf: ArrayLike,
    t0: float,
    t: ArrayLike,
    *,
    a_max: ArrayLike,
    v_max: ArrayLike | None = None,
) -> Samples:
    """Minimum-time rest-to-rest LSPB under acceleration (and speed) limits.

    Seed 001 §4.3.2 (LSPB for time optimality).  The duration is
    `lspb_min_time_duration`; it ends at tf = t0 + T.  For vectors, every joint
    arrives at the common tf of the slowest joint with its own a_max as blend
    acceleration: ``tb = (T - sqrt(T^2 - 4 |qf - q0| / a_max)) / 2`` (from
    |qf - q0| = a_max tb (T - tb)), so no joint exceeds its limits.

    >>> q, qd, qdd = lspb_min_time(0.0, 1.0, 0.0, [0.0, 0.25, 0.5, 1.0], a_max=4.0)
    >>> q.tolist(), qd.tolist(), qdd.tolist()
    ([0.0, 0.125, 0.5, 1.0], [0.0, 1.0, 2.0, 0.0], [4.0, 4.0, 4.0, -4.0])
    """
    T = lspb_min_time_duration(q0, qf, a_max=a_max, v_max=v_max)
    q0, qf = _boundary(q0, qf)
    tt, scalar = _times(t)
    if T == 0.0:
        z = np.zeros((tt.size,) + q0.shape)
        return _finish(Samples(z + q0, z.copy(), z.copy()), scalar)
    dist = np.abs(qf - q0)
    a, _ = _check_limits(a_max, v_max, dist.shape)
    tb = 0.5 * (T - np.sqrt(np.maximum(T * T - 4.0 * dist / a, 0.0)))
    return _finish(_lspb_samples(q0, qf, t0, T, tb, tt), scalar)


# --------------------------------------------------------------------------
# via points
# --------------------------------------------------------------------------


def via_velocities(qs: ArrayLike, ts: ArrayLike) -> np.ndarray:
    """Velocities at via points by the heuristic rule, (m,) or (m, n) -> same shape.

    The seed (§4.3.2) asks for velocities at every point but gives no rule;
    this is the common heuristic (Craig, Introduction to Robotics, §7.3):
    zero at the first and last point; at an interior point the average of the
    two adjacent segment slopes if they have the same sign, else zero (the
    joint turns round there).

    >>> via_velocities([0.0, 1.0, 3.0, 2.0], [0.0, 1.0, 2.0, 3.0]).tolist()
    [0.0, 1.5, 0.0, 0.0]
    """
    qs, ts = _via_inputs(qs, ts)
    dt = np.diff(ts).reshape((-1,) + (1,) * (qs.ndim - 1))
    slope = np.diff(qs, axis=0) / dt
    v = np.zeros_like(qs)
    left, right = slope[:-1], slope[1:]
    v[1:-1] = np.where(np.sign(left) * np.sign(right) > 0.0, 0.5 * (left + right), 0.0)
    return v


def _via_inputs(qs: ArrayLike, ts: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    qs = np.asarray(qs, dtype=float)
    ts = np.asarray(ts, dtype=float)
    if ts.ndim != 1 or ts.size < 2 or qs.shape[:1] != ts.shape or qs.ndim > 2:
        raise ValueError(
            f"via points: need qs of shape (m,) or (m, n) and ts of shape (m,), m >= 2; "
            f"got {qs.shape} and {ts.shape}"
        )
    if np.any(np.diff(ts) <= 0.0):
        raise ValueError(f"via points: times ts must increase strictly, got {ts.tolist()}")
    return qs, ts


def via_points(
    qs: ArrayLike,
    ts: ArrayLike,
    t: ArrayLike,
    *,
    kind: str = "cubic",
    vs: ArrayLike | None = None,
    accs: ArrayLike | None = None,
) -> Samples:
    """Piecewise cubic or quintic trajectory through via points qs at times ts.

    Seed 001 §4.3.2 (a path given as points, "a combination of pieces
    connecting pairs of close points"): segment i is the `cubic` (or
    `quintic`) from (qs[i], vs[i]) at ts[i] to (qs[i+1], vs[i+1]) at ts[i+1],
    so q and qd are continuous at every via.  vs defaults to `via_velocities`
    (heuristic rule); for kind="quintic", accs (accelerations at the points)
    defaults to zero, so qdd is continuous too.  qs is (m,) or (m, n).

    >>> q, qd, _ = via_points([0.0, 1.0, 3.0], [0.0, 1.0, 2.0], [0.0, 1.0, 1.5, 2.0])
    >>> q.round(9).tolist(), qd.round(9).tolist()
    ([0.0, 1.0, 2.1875, 3.0], [0.0, 1.5, 2.625, 0.0])
    """
    if kind not in ("cubic", "quintic"):
        raise ValueError(f"via points: kind must be 'cubic' or 'quintic', got {kind!r}")
    qs, ts = _via_inputs(qs, ts)
    vs = via_velocities(qs, ts) if vs is None else np.broadcast_to(
        np.asarray(vs, dtype=float), qs.shape)
    accs = np.zeros_like(qs) if accs is None else np.broadcast_to(
        np.asarray(accs, dtype=float), qs.shape)
    tt, scalar = _times(t)
    seg = np.clip(np.searchsorted(ts, tt, side="right") - 1, 0, ts.size - 2)
    out = [np.zeros((tt.size,) + qs.shape[1:]) for _ in range(3)]
    for i in np.unique(seg):
        sel = seg == i
        T = ts[i + 1] - ts[i]
        if kind == "cubic":
            a = cubic_coefficients(qs[i], vs[i], qs[i + 1], vs[i + 1], 0.0, T)
        else:
            a = quintic_coefficients(qs[i], vs[i], accs[i], qs[i + 1], vs[i + 1], accs[i + 1],
                                     0.0, T)
        s = _poly_samples(a, np.clip(tt[sel] - ts[i], 0.0, T))
        for o, x in zip(out, s, strict=True):
            o[sel] = x
    s = _continue_outside(Samples(*out), tt, ts[0], ts[-1], qs[0], vs[0], qs[-1], vs[-1])
    return _finish(s, scalar)
