"""The Frobenius check of the flexible joint, for display: X_k, [X1..X4], Lie brackets, y-chain.

Seed 001 §8.1.4 (Lie bracket, repeated brackets), §8.1.5 (Lie derivative), §8.2.5-8.2.6
(involutivity, Frobenius), §8.3.2-8.3.3 (feedback linearization of the single-link
flexible joint). The model is `app.control.flexible.plant_rhs`, x' = f(x) + g u with
x = (q1, q1', q2, q2') (link, motor reflected), g = (0, 0, 0, 1/J):

    [f, g](x) = (dg/dx) f(x) - (df/dx) g(x)                         (§8.1.4)
    X1 = ad_f^0 g = g,   X_{k+1} = ad_f^k g = [f, X_k]                (§8.3.2)

Seed 001 §8.3.3 Step 2 (B_l = B_m = 0) gets, derived again here:

    X1 = (0, 0, 0, 1/J),  X2 = -(1/J)(0, 0, 1, 0),
    X3 = (1/J)(0, k/I, 0, -k/J),  X4 = (-k/(J I), 0, k/J^2, 0),

constant fields, so [X_i, X_j] = 0: involutive. With the friction of §7.7 they stay
constant (the x1-column of df/dx, the only one that depends on x, meets X_k only
through its first entry, which is 0 for k <= 3):

    X2 = (0, 0, -1/J, B_m/J^2),
    X3 = (0, k/(J I), -B_m/J^2, -k/J^2 + B_m^2/J^3),
    X4 = (-k/(J I), k B_l/(I^2 J) + k B_m/(I J^2), k/J^2 - B_m^2/J^3, B_m^3/J^4 - 2 k B_m/J^3).

[X1 X2 X3 X4] is anti-triangular (zeros above the anti-diagonal), so

    det [X1 X2 X3 X4] = (1/J)(-1/J)(k/(J I))(-k/(J I)) = k^2/(J^4 I^2)

whatever B_l, B_m, Mgl: rank 4 iff k != 0 (with k = 0, X3 and X4 fall into span{X1, X2}:
rank 2). Then (Step 3) L_{X1} T1 = L_{X2} T1 = L_{X3} T1 = 0, L_{X4} T1 != 0 is solved by
T1 = x1, with L_{X4} x1 = -k/(J I); y = T(x) = `flexible.fl_coordinates` and
y1' = y2, y2' = y3, y3' = y4, y4' = v under u = alpha + beta v (`chain_residual` checks
that on a record).

Seed slips, derived here: Step 3 prints ad_f^3 g = (-k/(JI), 0, -k/J^2, 0); Step 2's (and
this module's) third entry +k/J^2 is right (the sign does not change the conclusion).
§8.3.2 asks for Delta = span{X1..Xn} involutive; the PDEs L_{X_i} T1 = 0, i < n, need
span{X1..X_{n-1}} involutive (n-1 fields, one solution T1), a full-rank n-field
distribution being trivially involutive. Both hold here: every bracket is 0.
§8.3.2's last line writes u = beta + alpha v; §8.3.1's u = alpha + beta v is meant.

Numerics: `lie_bracket` takes central-difference Jacobians. `ad_fields_numeric` and
`field_brackets` nest it (X4 is three brackets deep, [X3, X4] four), and every level
multiplies the rounding noise by about |f|/h, so their step is large, h = 1 by default:
f is affine in x2..x4, only sin x1 is curved, and the recursion meets the x1-direction
only through entries that are exactly 0, so the differences carry no truncation error
here and h = 1 leaves rounding only (brackets about 1e-9 of the fields' scale; with
friction h = 1e-2 leaves brackets as large as the fields). For other fields choose h
against their curvature.

Public API
----------
``jacobian(F, x, *, h=1e-6) -> (n, n)``; ``lie_bracket(f, g, x, *, h=1e-6) -> (n,)``;
``lie_derivative(T, f, x, *, h=1e-6) -> float`` (L_f T = dT/dx f);
``involutivity_residual(fields, x, *, h=1e-6) -> float`` (largest part of a bracket
[X_i, X_j] outside span{X(x)}, relative to the bracket; 0: involutive);
``drift(params, x) -> (4,)`` f; ``input_field(params) -> (4,)`` g;
``ad_fields(params) -> (4, 4)`` columns X1..X4 (closed form); ``ad_fields_numeric(params,
x, *, h=1.0) -> (4, 4)`` (bracket recursion); ``frobenius_det(params) -> float``
k^2/(J^4 I^2); ``field_brackets(params, x, *, h=1.0) -> (4, 4, 4)`` [X_i, X_j](x);
``pde_conditions(params, x, *, T1=None) -> (4,)`` L_{X_i} T1 (default T1 = x1);
``chain_residual(t, y, v) -> (4,)`` relative residuals of y1' = y2, ..., y4' = v.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from app.control.flexible import plant_rhs
from app.robots.flexible_link import FlexibleJointParams

__all__ = ["jacobian", "lie_bracket", "lie_derivative", "involutivity_residual", "drift",
           "input_field", "ad_fields", "ad_fields_numeric", "frobenius_det", "field_brackets",
           "pde_conditions", "chain_residual"]

Field = Callable[[np.ndarray], np.ndarray]


def jacobian(F: Field, x, *, h: float = 1e-6) -> np.ndarray:
    """(m, n) dF/dx at x by central differences with step h.

    >>> jacobian(lambda x: np.array([x[0] * x[1], np.sin(x[0])]), np.array([0.0, 2.0])).round(6)
    array([[2., 0.],
           [1., 0.]])
    """
    x = np.asarray(x, dtype=float)
    if not h > 0:
        raise ValueError(f"h must be > 0, got {h}")
    cols = [(np.asarray(F(x + h * e)) - np.asarray(F(x - h * e))) / (2 * h)
            for e in np.eye(x.size)]
    return np.array(cols).T


def lie_bracket(f: Field, g: Field, x, *, h: float = 1e-6) -> np.ndarray:
    """(n,) [f, g](x) = (dg/dx) f(x) - (df/dx) g(x), seed 001 §8.1.4.

    The seed's example f = A x, g = B x: [f, g] = (B A - A B) x.

    >>> A, B = np.array([[0.0, 1.0], [-2.0, -3.0]]), np.array([[1.0, 0.0], [0.0, 2.0]])
    >>> x = np.array([1.0, -1.0])
    >>> lie_bracket(lambda z: A @ z, lambda z: B @ z, x).round(6), (B @ A - A @ B) @ x
    (array([ 1., -2.]), array([ 1., -2.]))
    """
    x = np.asarray(x, dtype=float)
    return jacobian(g, x, h=h) @ np.asarray(f(x)) - jacobian(f, x, h=h) @ np.asarray(g(x))


def lie_derivative(T: Callable[[np.ndarray], float], f: Field, x, *, h: float = 1e-6) -> float:
    """L_f T(x) = (dT/dx) f(x), seed 001 §8.1.5 (the rate of T along x' = f(x)).

    >>> round(lie_derivative(lambda x: x[0] ** 2, lambda x: np.array([1.0, 0.0]), [3.0, 0.0]), 6)
    6.0
    """
    x = np.asarray(x, dtype=float)
    grad = jacobian(lambda z: np.atleast_1d(T(z)), x, h=h)[0]
    return float(grad @ np.asarray(f(x)))


def involutivity_residual(fields: Sequence[Field], x, *, h: float = 1e-6) -> float:
    """max over i < j of |[X_i, X_j] - P [X_i, X_j]| / |[X_i, X_j]| at x (P: projection on
    span{X_1(x)..X_m(x)}); 0 when every bracket lies in the span (seed 001 §8.2.5) or is 0.

    Brackets below 1e-9 of the fields' scale count as 0.

    >>> g1 = lambda x: np.array([np.cos(x[2]), np.sin(x[2]), 0.0])   # a rolling wheel:
    >>> g2 = lambda x: np.array([0.0, 0.0, 1.0])                     # not involutive
    >>> round(involutivity_residual([g1, g2], np.array([0.0, 0.0, 0.3])), 6)
    1.0
    """
    x = np.asarray(x, dtype=float)
    M = np.column_stack([np.asarray(X(x), dtype=float) for X in fields])
    scale = max(float(np.max(np.abs(M))), 1e-300)
    worst = 0.0
    for i in range(len(fields)):
        for j in range(i + 1, len(fields)):
            b = lie_bracket(fields[i], fields[j], x, h=h)
            nb = float(np.linalg.norm(b))
            if nb <= 1e-9 * scale:
                continue
            rest = b - M @ np.linalg.lstsq(M, b, rcond=None)[0]
            worst = max(worst, float(np.linalg.norm(rest)) / nb)
    return worst


def drift(p: FlexibleJointParams, x) -> np.ndarray:
    """(4,) f(x) of seed 001 §8.3.3 Step 1 (with §7.7's B_l, B_m): `plant_rhs` at u = 0."""
    return plant_rhs(p, np.asarray(x, dtype=float), 0.0)


def input_field(p: FlexibleJointParams) -> np.ndarray:
    """(4,) g = (0, 0, 0, 1/J) [1/(kg m^2)], seed 001 §8.3.3 Step 1."""
    return np.array([0.0, 0.0, 0.0, 1.0 / p.J])


def ad_fields(p: FlexibleJointParams) -> np.ndarray:
    """(4, 4) [X1 X2 X3 X4], X_{k+1} = ad_f^k g (columns), seed 001 §8.3.3 Step 2 (+ friction).

    >>> from app.robots.flexible_link import FLEX
    >>> ad_fields(FLEX).round(1)
    array([[   0. ,    0. ,    0. , -1198.6],
           [   0. ,    0. , 1198.6,    0. ],
           [   0. ,  -10. ,    0. , 2000. ],
           [  10. ,    0. , -2000. ,    0. ]])
    """
    I, J, k, Bl, Bm = p.I, p.J, p.k, p.B_l, p.B_m
    X1 = [0.0, 0.0, 0.0, 1.0 / J]
    X2 = [0.0, 0.0, -1.0 / J, Bm / J**2]
    X3 = [0.0, k / (J * I), -Bm / J**2, -k / J**2 + Bm**2 / J**3]
    X4 = [-k / (J * I), k * Bl / (I**2 * J) + k * Bm / (I * J**2), k / J**2 - Bm**2 / J**3,
          Bm**3 / J**4 - 2.0 * k * Bm / J**3]
    return np.array([X1, X2, X3, X4]).T


def _numeric_fields(p: FlexibleJointParams, h: float) -> list[Field]:
    """X1..X4 as callables built by the bracket recursion X_{k+1} = [f, X_k] (no closed form)."""
    f = lambda x: drift(p, x)  # noqa: E731
    fields: list[Field] = [lambda x: input_field(p)]
    for _ in range(3):
        fields.append(lambda x, Xk=fields[-1]: lie_bracket(f, Xk, x, h=h))
    return fields


def ad_fields_numeric(p: FlexibleJointParams, x, *, h: float = 1.0) -> np.ndarray:
    """(4, 4) [X1 X2 X3 X4](x) by nested finite-difference Lie brackets (seed 001 §8.3.2)."""
    x = np.asarray(x, dtype=float)
    return np.column_stack([X(x) for X in _numeric_fields(p, h)])


def frobenius_det(p: FlexibleJointParams) -> float:
    """det [X1 X2 X3 X4] = k^2/(J^4 I^2) (derived; any B_l, B_m, Mgl); nonzero iff k != 0.

    >>> from app.robots.flexible_link import FLEX
    >>> f"{frobenius_det(FLEX):.6e}"
    '1.436550e+08'
    """
    return p.k**2 / (p.J**4 * p.I**2)


def field_brackets(p: FlexibleJointParams, x, *, h: float = 1.0) -> np.ndarray:
    """(4, 4, 4) B[i, j] = [X_i, X_j](x), the fields from the bracket recursion (numeric).

    Seed 001 §8.3.3: all zero (constant fields), hence involutive.
    """
    x = np.asarray(x, dtype=float)
    X = _numeric_fields(p, h)
    B = np.zeros((4, 4, 4))
    for i in range(4):
        for j in range(i + 1, 4):
            B[i, j] = lie_bracket(X[i], X[j], x, h=h)
            B[j, i] = -B[i, j]
    return B


def pde_conditions(p: FlexibleJointParams, x, *,
                   T1: Callable[[np.ndarray], float] | None = None) -> np.ndarray:
    """(4,) L_{X_i} T1(x), i = 1..4, seed 001 §8.3.3 Step 3 (T1 = x1: (0, 0, 0, -k/(J I))).

    >>> from app.robots.flexible_link import FLEX
    >>> pde_conditions(FLEX, np.zeros(4)).round(1)
    array([    0. ,     0. ,     0. , -1198.6])
    """
    x = np.asarray(x, dtype=float)
    T1 = (lambda z: z[0]) if T1 is None else T1
    M = ad_fields(p)
    return np.array([lie_derivative(T1, lambda z, c=M[:, i]: c, x) for i in range(4)])


def chain_residual(t, y, v) -> np.ndarray:
    """(4,) max |y_i' - y_{i+1}| / max |y_{i+1}| (y_5 = v) along a record: the Brunovsky chain
    y1' = y2, y2' = y3, y3' = y4, y4' = v of seed 001 §8.3.1 (y' by second-order
    differences, np.gradient).

    t: (K,) [s]; y: (K, 4) linearising coordinates (`fl_coordinates` per sample); v: (K,).

    >>> t = np.linspace(0.0, 1.0, 2001)
    >>> y = np.column_stack([np.sin(t), np.cos(t), -np.sin(t), -np.cos(t)])
    >>> bool(np.all(chain_residual(t, y, np.sin(t)) < 1e-6))
    True
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    v = np.asarray(v, dtype=float)
    if t.ndim != 1 or y.shape != (t.size, 4) or v.shape != t.shape:
        raise ValueError(f"need t (K,), y (K, 4), v (K,), got {t.shape}, {y.shape}, {v.shape}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    nxt = np.column_stack([y[:, 1:], v])
    dy = np.gradient(y, t, axis=0, edge_order=2)
    scale = np.maximum(np.max(np.abs(nxt), axis=0), 1e-300)
    return np.max(np.abs(dy - nxt), axis=0) / scale
