"""The ViaPath scenario (seed 001 §4.3.1-4.3.2): the cubic through via points with zero via
velocities, against app.arm.trajectories.via_points, and on the straight line between
consecutive vias (what a planner checked)."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.trajectories import via_points
from app.sim.scenario import ViaPath

QS = np.array([[0.0, 1.0], [0.5, -0.5], [2.0, -0.2], [2.5, 3.5]])
TS = np.array([0.5, 1.5, 2.0, 4.0])


def test_via_path_is_via_points_with_zero_via_velocities():
    sc = ViaPath(QS, TS)
    t = np.linspace(0.0, 5.0, 2001)
    q, qd, qdd = via_points(QS, TS, t, vs=0.0)
    got = np.array([[a.copy() for a in sc.setpoint(x)] for x in t])   # (T, 3, n)
    np.testing.assert_allclose(got[:, 0], q, atol=1e-12)
    np.testing.assert_allclose(got[:, 1], qd, atol=1e-12)
    inner = (t > TS[0]) & (t < TS[-1])
    np.testing.assert_allclose(got[inner, 2], qdd[inner], atol=1e-9)
    assert sc.duration == pytest.approx(3.5) and np.allclose(sc.start, QS[0])


def test_each_segment_stays_on_its_straight_line_and_rests_at_the_vias():
    sc = ViaPath(QS, TS)
    for i in range(len(QS) - 1):
        for t in np.linspace(TS[i], TS[i + 1], 17):
            sp = sc.setpoint(t)
            s = (sp.q_d - QS[i]) / (QS[i + 1] - QS[i])
            assert s[0] == pytest.approx(s[1], abs=1e-12) and -1e-12 <= s[0] <= 1 + 1e-12
        assert np.allclose(sc.setpoint(TS[i]).qd_d, 0.0, atol=1e-12)
    assert np.array_equal(sc.setpoint(100.0).q_d, QS[-1])
    assert np.array_equal(sc.setpoint(-1.0).qd_d, np.zeros(2))


@pytest.mark.parametrize("qs, ts", [([[0.0]], [0.0]), ([[0.0], [1.0]], [1.0, 1.0]),
                                    ([[0.0], [1.0]], [0.0, np.nan])])
def test_bad_via_paths_are_refused(qs, ts):
    with pytest.raises(ValueError, match="via path"):
        ViaPath(qs, ts)
