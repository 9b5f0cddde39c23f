"""The translating triangle: a C-obstacle as a Minkowski sum (seed 001 §4.1.2).

Seed 001 §4.1.2's first example: an end effector shaped as a triangle moves
in the plane with a fixed orientation among a rectangular obstacle, and QO is
"the closed set with the dashed boundary" of its figure. Here Q = R^2: q is
the position of the triangle's reference point, A(q) = q + A_0 with A_0 the
triangle's vertices relative to that point. A(q) meets O exactly when
q + a = o for some a in A_0, o in O, so

    QO = O (+) (-A_0) = {o - a : o in O, a in A_0},

the Minkowski sum of the obstacle and the reflected triangle. For convex
polygons it is the convex hull of all vertex sums (Lozano-Pérez 1983;
de Berg et al., Computational Geometry, §13.3).

Polygons are (m, 2) vertex arrays [m] in counter-clockwise order.

A unit square obstacle and a triangle with its reference point at a vertex:
QO is a pentagon of area 1 + 1/2 + 1 + 1 = 3.5 (see `minkowski_area_box`):

>>> tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
>>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
>>> qo = c_obstacle(tri, square)
>>> qo.tolist(), polygon_area(qo)
([[0.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, 0.0]], 3.5)
"""

from __future__ import annotations

import numpy as np

__all__ = ["convex_hull", "minkowski_sum", "c_obstacle", "polygon_area",
           "point_in_convex_polygon", "rectangle", "minkowski_area_box"]


def _polygon(P: np.ndarray, name: str) -> np.ndarray:
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2 or len(P) < 1 or not np.all(np.isfinite(P)):
        raise ValueError(f"{name} must be finite vertices of shape (m, 2), got {P.shape}")
    return P


def convex_hull(points: np.ndarray) -> np.ndarray:
    """(h, 2) the convex hull, counter-clockwise from the lowest-leftmost point.

    Andrew's monotone chain; collinear points on the hull are dropped.

    >>> convex_hull(np.array([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 0]])).tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
    """
    P = np.unique(_polygon(points, "points"), axis=0)           # sorted by x, then y
    if len(P) <= 2:
        return P

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 1e-12:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(P), half(P[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    start = np.lexsort((hull[:, 0], hull[:, 1]))[0]              # lowest, then leftmost
    return np.roll(hull, -start, axis=0)


def minkowski_sum(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """(h, 2) P (+) Q = {p + q} of two convex polygons: the hull of all vertex sums."""
    P, Q = _polygon(P, "P"), _polygon(Q, "Q")
    return convex_hull((P[:, None, :] + Q[None, :, :]).reshape(-1, 2))


def c_obstacle(robot: np.ndarray, obstacle: np.ndarray) -> np.ndarray:
    """(h, 2) QO = O (+) (-A_0) for a convex robot A_0 translating among a convex obstacle O.

    robot: (m, 2) vertices of A_0 relative to its reference point [m];
    obstacle: (k, 2) vertices of O [m]. Seed 001 §4.1.2.
    """
    return minkowski_sum(obstacle, -_polygon(robot, "robot"))


def polygon_area(P: np.ndarray) -> float:
    """Area [m^2] of a simple polygon (m, 2), counter-clockwise positive (shoelace)."""
    P = _polygon(P, "P")
    x, y = P[:, 0], P[:, 1]
    return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def point_in_convex_polygon(p: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(...,) True where points p (..., 2) lie in the closed convex polygon P (ccw).

    >>> unit = rectangle((0.5, 0.5), (0.5, 0.5))
    >>> point_in_convex_polygon([[0.5, 0.5], [1.5, 0.5]], unit).tolist()
    [True, False]
    """
    P = _polygon(P, "P")
    p = np.asarray(p, dtype=float)
    a, b = P, np.roll(P, -1, axis=0)
    e = b - a                                                   # (m, 2) edges
    rel = p[..., None, :] - a                                   # (..., m, 2)
    cross = e[:, 0] * rel[..., 1] - e[:, 1] * rel[..., 0]
    return np.all(cross >= -1e-12, axis=-1)


def rectangle(centre: tuple[float, float], half: tuple[float, float]) -> np.ndarray:
    """(4, 2) an axis-aligned rectangle, counter-clockwise from the lower-left corner [m]."""
    cx, cy = centre
    hx, hy = half
    if not (hx > 0 and hy > 0):
        raise ValueError(f"rectangle half-widths must be > 0 m, got {half!r}")
    return np.array([[cx - hx, cy - hy], [cx + hx, cy - hy], [cx + hx, cy + hy],
                     [cx - hx, cy + hy]])


def minkowski_area_box(K: np.ndarray, half: tuple[float, float]) -> float:
    """Area [m^2] of K (+) box for a convex polygon K and a box of half-widths (h_x, h_y).

    Cavalieri, sweeping K along each side: area(K) + 2 h_x w_y(K) + 2 h_y w_x(K)
    + 4 h_x h_y, with w_x, w_y the widths of K along x and y. A closed form
    the tests hold `c_obstacle` to.
    """
    K = _polygon(K, "K")
    hx, hy = half
    wx, wy = np.ptp(K[:, 0]), np.ptp(K[:, 1])
    return abs(polygon_area(convex_hull(K))) + 2 * hx * wy + 2 * hy * wx + 4 * hx * hy
