"""Closed-form IK for a page (app.arm.ik.solve): LABS.md §4.3 claims 1-3.

References: the seed 001 §1.4.1 forward kinematics of the elbow written out,
fkine of every solution, the wrist-centre geometry of seed 001 §2.3.2, and the
catalogue's joint ranges read from the robot data.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import fkine, frames
from app.arm.ik import (
    StructureError,
    UnreachableError,
    decoupled_position,
    ik_articulated,
    solve_ik,
    wrap_angle,
)


def tip_2r(t1, t2, a1=0.5, a2=0.4):
    return np.array([a1 * np.cos(t1) + a2 * np.cos(t1 + t2),
                     a1 * np.sin(t1) + a2 * np.sin(t1 + t2)])


# -- claim 1: the planar elbow ---------------------------------------------------------


def test_planar_elbow_to_0_6_0_3_has_D_0_1_and_the_two_elbows(catalogue):
    """Seed 001 §1.4.2: D = 0.1, theta2 = +-84.26 deg, (62.96, -84.26) up, (-9.83, 84.26) down."""
    robot = catalogue("planar-2r")
    a1, a2 = robot.links[0].a, robot.links[1].a
    D = (0.6**2 + 0.3**2 - a1**2 - a2**2) / (2 * a1 * a2)
    assert D == pytest.approx(0.1, abs=1e-15)
    assert np.degrees(np.arccos(D)) == pytest.approx(84.26, abs=5e-3)
    rep = solve_ik(robot, [0.6, 0.3, 0.0])
    assert rep.status == "ok" and rep.solutions.branches == (("up",), ("down",))
    np.testing.assert_allclose(np.degrees(rep.solutions.q), [[62.96, -84.26], [-9.83, 84.26]],
                               atol=5e-3)
    for qi in rep.solutions.q:
        np.testing.assert_allclose(tip_2r(*qi), [0.6, 0.3], atol=1e-12)
    assert rep.residual.max() < 1e-12 and rep.nearest in (0, 1)
    assert rep.message == "2 solutions, 2 within the joint ranges"


@pytest.mark.parametrize("r", [0.95, 1.2, 0.09, 0.0])
def test_planar_elbow_targets_outside_the_annulus_are_unreachable(r, catalogue):
    rep = solve_ik(catalogue("planar-2r"), [r * np.cos(0.7), r * np.sin(0.7), 0.0])
    assert rep.status == "unreachable" and len(rep.solutions) == 0 and rep.nearest is None
    assert "outside the workspace 0.1 m <= r <= 0.9 m" in rep.message


@pytest.mark.parametrize("r", [0.11, 0.15, 0.184])
def test_planar_elbow_inner_ring_is_reachable_only_beyond_q2_160_deg(r, catalogue):
    """0.1 < r < r(160 deg) = sqrt(a1^2 + a2^2 + 2 a1 a2 cos 160 deg) = 0.1847 m."""
    robot = catalogue("planar-2r")
    assert robot.links[1].q_max == pytest.approx(np.radians(160.0))
    assert robot.links[1].q_min == pytest.approx(np.radians(-160.0))
    r_min = np.sqrt(0.41 + 0.4 * np.cos(np.radians(160.0)))
    assert r_min == pytest.approx(0.1847, abs=5e-5) and r < r_min
    rep = solve_ik(robot, [r, 0.0, 0.0])
    assert rep.status == "outside joint range" and len(rep.solutions) == 2
    assert not rep.solutions.within_limits.any() and rep.nearest is None
    assert "q2 = " in rep.message and "(range -160..160 deg)" in rep.message
    for qi in rep.solutions.q:
        np.testing.assert_allclose(tip_2r(*qi), [r, 0.0], atol=1e-12)
    assert solve_ik(robot, [0.19, 0.0, 0.0]).status == "ok"


# -- claim 2: kinematic decoupling at the ready pose -------------------------------------


def test_all_8_solutions_at_ready_and_the_two_within_the_limits(catalogue):
    """Seed 001 §2.3.2: 8 solutions, each reproducing T_d to 1e-9; ready and its wrist flip
    (20, 60, -100, -150, 50, -170) deg lie in the catalogue's ranges, the other 6 do not."""
    arm = catalogue("articulated-6r")
    ready = arm.pose("ready")
    T = fkine(arm, ready)
    rep = solve_ik(arm, T, q_ref=ready)
    sol = rep.solutions
    assert len(sol) == 8 and rep.status == "ok"
    for qi in sol.q:
        np.testing.assert_allclose(fkine(arm, qi), T, atol=1e-9)
    assert rep.residual.max() < 1e-9
    inside = sol.q[sol.within_limits]
    assert inside.shape == (2, 6)
    flip = np.radians([20.0, 60.0, -100.0, -150.0, 50.0, -170.0])
    for expected in (ready, flip):
        assert np.abs(wrap_angle(inside - expected)).max(axis=1).min() < 1e-9
    assert np.abs(wrap_angle(sol.q[rep.nearest] - ready)).max() < 1e-9
    assert rep.message == "8 solutions, 2 within the joint ranges, 6 outside"
    lo, hi = arm.q_limits
    for qi, ok in zip(sol.q, sol.within_limits, strict=True):   # the flag, from the data
        shifted = lo + np.mod(qi - lo, 2 * np.pi)
        assert ok == bool(np.all(shifted <= hi + 1e-9))


def test_seed_position_formulas_with_the_atan2_order_corrected(catalogue):
    """Seed 001 §2.3.2 prints theta1 = atan2(x_c, y_c) (Spong's order); with atan2(y, x) as
    in its §2.1.4 the arm turns to 53.13 deg for x_c = 0.3, y_c = 0.4, not 36.87 deg."""
    arm = catalogue("articulated-6r")
    d1, a2, a3 = arm.links[0].d, arm.links[1].a, arm.links[3].d
    rows = decoupled_position(0.3, 0.4, 0.6, d1, a2, a3)
    assert np.degrees(rows[0, 0]) == pytest.approx(53.13, abs=5e-3)
    assert np.degrees(np.arctan2(0.3, 0.4)) == pytest.approx(36.87, abs=5e-3)   # as printed
    for t1, t2, t3 in rows:   # the seed's arm geometry puts the wrist centre there
        reach = a2 * np.cos(t2) + a3 * np.cos(t2 + t3)
        oc = [np.cos(t1) * reach, np.sin(t1) * reach, d1 + a2 * np.sin(t2) + a3 * np.sin(t2 + t3)]
        np.testing.assert_allclose(oc, [0.3, 0.4, 0.6], atol=1e-12)
    # the catalogue arm (forearm carried as d4) at ready: the seed's front-shoulder angles
    ready = arm.pose("ready")
    xc, yc, zc = frames(arm, ready)[4, :3, 3]
    seed = decoupled_position(xc, yc, zc, d1, a2, a3)
    assert np.abs(wrap_angle(seed - ready[:3])).max(axis=1).min() < 1e-12
    front = ik_articulated(arm, fkine(arm, ready)).q[:4, :3]
    for row in seed:
        assert np.abs(wrap_angle(front - row)).max(axis=1).min() < 1e-12
    with pytest.raises(UnreachableError, match="out of reach|arm reaches"):
        decoupled_position(2.0, 0.0, 0.5, d1, a2, a3)


# -- claim 3: the wrist singularity -----------------------------------------------------


@pytest.mark.parametrize("delta_deg", [30.0, -30.0])
def test_wrist_singularity_is_flagged_and_q4_plus_delta_q6_minus_delta_reach_the_same_pose(
        delta_deg, catalogue):
    """Seed 000 Fig. 3.11: at theta5 = 0 infinitely many (q4, q6) give the orientation."""
    arm = catalogue("articulated-6r")
    q = arm.pose("ready").copy()
    q[4] = 0.0
    T = fkine(arm, q)
    rep = solve_ik(arm, T, q_ref=q)
    wrist = [i for i, s in enumerate(rep.solutions.singular) if "wrist" in s]
    assert wrist, "theta5 = 0 is not flagged"
    for i in wrist:
        qi = rep.solutions.q[i].copy()
        qi[3] += np.radians(delta_deg)
        qi[5] -= np.radians(delta_deg)
        np.testing.assert_allclose(fkine(arm, qi), T, atol=1e-9)
    shifted = q.copy()
    shifted[3] += np.radians(delta_deg)
    shifted[5] -= np.radians(delta_deg)
    np.testing.assert_allclose(fkine(arm, shifted), T, atol=1e-9)
    shifted[5] += 2 * np.radians(delta_deg)   # q4 + delta with q6 + delta does not
    assert np.abs(fkine(arm, shifted) - T).max() > 1e-2


def test_solve_ik_refuses_robots_without_a_closed_form_and_bad_targets(catalogue):
    with pytest.raises(StructureError, match="no closed-form inverse kinematics"):
        solve_ik(catalogue("rrt"), np.eye(4))
    with pytest.raises(ValueError, match=r"target must be T_0_6 \(4, 4\)"):
        solve_ik(catalogue("articulated-6r"), [0.3, 0.1, 0.5])
    with pytest.raises(ValueError, match=r"T_0_n \(4, 4\) or p \(3,\)"):
        solve_ik(catalogue("planar-2r"), [0.3, 0.1])
