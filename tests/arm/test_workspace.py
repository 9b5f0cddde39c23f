"""The sampled workspace (app.arm.workspace): LABS.md §5 dh-kinematics item 4.

Reference: the elbow's radius r(q2) = sqrt(a1^2 + a2^2 + 2 a1 a2 cos q2)
(cosine theorem, seed 001 §1.4.2), extreme at the ends of the q2 range.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import fkine
from app.arm.workspace import MAX_GRID, radial_range, sample_workspace


def test_planar_2r_annulus_spans_0_185_to_0_9_m_under_the_q2_limit(catalogue):
    """|q2| <= 160 deg: r in [r(160 deg), a1 + a2] = [0.1847, 0.9] m; full turn: [0.1, 0.9] m."""
    arm = catalogue("planar-2r")
    a1, a2 = arm.links[0].a, arm.links[1].a
    r160 = np.sqrt(a1**2 + a2**2 + 2 * a1 * a2 * np.cos(np.radians(160.0)))
    limited = sample_workspace(arm, samples=81)
    assert limited.points.shape == (81 * 81, 3) and limited.q.shape == (81 * 81, 2)
    r_min, r_max = radial_range(limited.points)
    assert r_min == pytest.approx(r160, abs=1e-12) and round(r_min, 3) == 0.185
    assert r_max == pytest.approx(0.9, abs=1e-12)
    free = radial_range(sample_workspace(arm, samples=81, limits=False).points)
    assert free == pytest.approx((abs(a1 - a2), a1 + a2), abs=1e-12)
    # random samples stay inside the annulus and fill it
    r = np.linalg.norm(sample_workspace(arm, samples=4000, method="random").points, axis=1)
    assert r.min() >= r160 - 1e-12 and r.max() <= 0.9 + 1e-12
    assert r.min() < r160 + 0.02 and r.max() > 0.88


def test_every_sample_is_the_tcp_of_its_joint_vector(catalogue):
    arm = catalogue("articulated-6r")
    ws = sample_workspace(arm, samples=50, method="random", seed=3)
    lo, hi = arm.q_limits
    assert np.all(ws.q >= lo) and np.all(ws.q <= hi)
    for q, p in zip(ws.q, ws.points, strict=True):
        np.testing.assert_allclose(p, fkine(arm, q)[:3, 3], atol=1e-15)
    shoulder = np.array([0.0, 0.0, arm.links[0].d])
    reach = arm.links[1].a + arm.links[3].d + arm.links[5].d
    assert radial_range(ws.points, shoulder)[1] <= reach + 1e-12


def test_prismatic_travel_is_kept_without_limits(catalogue):
    cyl = catalogue("cylindrical-3")   # RPP: z = d1 + d2, radius d3
    ws = sample_workspace(cyl, samples=9, limits=False)
    lo, hi = cyl.q_limits
    assert ws.q[:, 1].min() == lo[1] and ws.q[:, 2].max() == hi[2]
    radius = np.hypot(ws.points[:, 0], ws.points[:, 1])
    np.testing.assert_allclose(radius, ws.q[:, 2], atol=1e-12)


def test_bad_sampling_requests_are_refused(catalogue):
    arm = catalogue("articulated-6r")
    with pytest.raises(ValueError, match=f"more than {MAX_GRID}"):
        sample_workspace(arm, samples=20)
    with pytest.raises(ValueError, match="samples must be an integer >= 2"):
        sample_workspace(arm, samples=1)
    with pytest.raises(ValueError, match="method must be"):
        sample_workspace(arm, samples=3, method="sobol")
    with pytest.raises(ValueError, match="at least one point"):
        radial_range(np.zeros((0, 3)))
