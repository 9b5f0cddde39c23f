"""The translating triangle of seed 001 §4.1.2: QO = O (+) (-A_0), checked against a direct
intersection test of the moved triangle with the rectangle and against the area closed form."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.planning.presets import TRIANGLE
from app.arm.planning.triangle import (
    c_obstacle,
    convex_hull,
    minkowski_area_box,
    minkowski_sum,
    point_in_convex_polygon,
    polygon_area,
    rectangle,
)

RNG = np.random.default_rng(5)


def _overlap(P: np.ndarray, Q: np.ndarray) -> bool:
    """Separating-axis test: two convex polygons meet iff no edge normal separates them."""
    for poly in (P, Q):
        edges = np.roll(poly, -1, axis=0) - poly
        for nx, ny in np.column_stack([-edges[:, 1], edges[:, 0]]):
            a, b = P @ (nx, ny), Q @ (nx, ny)
            if a.max() < b.min() - 1e-12 or b.max() < a.min() - 1e-12:
                return False
    return True


def test_c_obstacle_is_where_the_moved_triangle_meets_the_rectangle():
    tri = np.array(TRIANGLE["triangle"])
    rect = rectangle(TRIANGLE["rect_centre"], TRIANGLE["rect_half"])
    qo = c_obstacle(tri, rect)
    q = RNG.uniform(-0.2, 1.0, (3000, 2))
    inside = point_in_convex_polygon(q, qo)
    direct = np.array([_overlap(tri + qi, rect) for qi in q])
    np.testing.assert_array_equal(inside, direct)
    assert inside.any() and not inside.all()


def test_c_obstacle_area_is_the_box_sweep_closed_form():
    tri = np.array(TRIANGLE["triangle"])
    qo = c_obstacle(tri, rectangle(TRIANGLE["rect_centre"], TRIANGLE["rect_half"]))
    assert polygon_area(qo) == pytest.approx(minkowski_area_box(-tri, TRIANGLE["rect_half"]))
    # 0.2 x 0.15 triangle and a 0.3 x 0.2 rectangle, by hand:
    # 0.015 + 2 (0.15)(0.15) + 2 (0.1)(0.2) + 4 (0.15)(0.1) = 0.16 m^2
    assert polygon_area(qo) == pytest.approx(0.015 + 0.045 + 0.04 + 0.06)


def test_minkowski_sum_of_random_convex_polygons_holds_every_pairwise_sum():
    for _ in range(20):
        P = convex_hull(RNG.normal(size=(12, 2)))
        Q = convex_hull(RNG.normal(size=(9, 2)))
        S = minkowski_sum(P, Q)
        sums = (P[:, None] + Q[None]).reshape(-1, 2)
        assert point_in_convex_polygon(sums - 1e-9 * (sums - S.mean(0)), S).all()
        # every vertex of the sum is a sum of vertices
        assert all(np.min(np.linalg.norm(sums - v, axis=1)) < 1e-12 for v in S)
        assert polygon_area(S) >= polygon_area(P) + polygon_area(Q)   # Brunn-Minkowski


def test_convex_hull_is_counter_clockwise_and_convex():
    H = convex_hull(RNG.uniform(-1, 1, (200, 2)))
    e = np.roll(H, -1, axis=0) - H
    turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    assert np.all(turn > 0) and polygon_area(H) > 0


def test_bad_polygons_are_refused():
    with pytest.raises(ValueError, match="robot must be finite vertices"):
        c_obstacle(np.zeros((3, 3)), rectangle((0, 0), (1, 1)))
    with pytest.raises(ValueError, match="rectangle half-widths must be > 0"):
        rectangle((0, 0), (0.0, 1.0))
