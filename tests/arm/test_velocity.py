"""Resolved rates and the Cartesian jog (app.arm.velocity).

LABS.md §4.2 claim 2 (radial jog of the planar elbow) against the closed form
theta2_dot = -r r_dot / (a1 a2 sin theta2), derived from r^2 = a1^2 + a2^2 +
2 a1 a2 cos theta2; seed 001 §3.3.1 (weighted pseudo-inverse, null space) against
the constrained minimum-norm problem solved by its KKT system.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import fkine
from app.arm.jacobian import jacobian
from app.arm.velocity import SingularJacobianError, jog, jog_rates, jog_step, resolved_rate


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(5)


def radial_rate_closed_form(a1, a2, theta2, r_dot):
    r = np.sqrt(a1**2 + a2**2 + 2 * a1 * a2 * np.cos(theta2))
    return -r * r_dot / (a1 * a2 * np.sin(theta2)), r


# -- resolved_rate ------------------------------------------------------------------------


def test_weighted_pseudo_inverse_is_the_minimum_weighted_norm_solution(rng):
    """Seed 001 §3.3.1: W^-1 J^T (J W^-1 J^T)^-1 xi minimises qd^T W qd subject to J qd = xi
    (KKT system [[W, J^T], [J, 0]] [qd; mu] = [0; xi])."""
    for m, n in ((2, 3), (3, 6), (6, 7), (6, 6)):
        J, xi = rng.normal(size=(m, n)), rng.normal(size=m)
        A = rng.normal(size=(n, n))
        W = A @ A.T + n * np.eye(n)
        kkt = np.block([[W, J.T], [J, np.zeros((m, m))]])
        ref = np.linalg.solve(kkt, np.r_[np.zeros(n), xi])[:n]
        np.testing.assert_allclose(resolved_rate(J, xi, W), ref, atol=1e-10)
        np.testing.assert_allclose(resolved_rate(J, xi, np.diag(W).copy()),
                                   resolved_rate(J, xi, np.diag(np.diag(W))), atol=1e-12)
        np.testing.assert_allclose(resolved_rate(J, xi), np.linalg.pinv(J) @ xi, atol=1e-10)


def test_null_space_term_moves_the_joints_but_not_the_task(rng):
    J, xi, b = rng.normal(size=(3, 6)), rng.normal(size=3), rng.normal(size=6)
    W = np.diag(rng.uniform(0.5, 2.0, 6))
    qd0, qd = resolved_rate(J, xi, W), resolved_rate(J, xi, W, b)
    np.testing.assert_allclose(J @ qd, xi, atol=1e-12)
    assert np.linalg.norm(qd - qd0) > 0.1
    np.testing.assert_allclose(J @ (qd - qd0), 0.0, atol=1e-12)


def test_square_J_gives_the_inverse_and_fewer_joints_least_squares(rng):
    J, xi = rng.normal(size=(6, 6)), rng.normal(size=6)
    np.testing.assert_allclose(resolved_rate(J, xi), np.linalg.solve(J, xi), atol=1e-10)
    tall = rng.normal(size=(3, 2))
    np.testing.assert_allclose(resolved_rate(tall, xi[:3]), np.linalg.lstsq(tall, xi[:3],
                                                                            rcond=None)[0])


def test_resolved_rate_refuses_singular_J_and_bad_shapes():
    with pytest.raises(SingularJacobianError, match="lost rank"):
        resolved_rate(np.array([[1.0, 2.0], [2.0, 4.0]]), [1.0, 0.0])
    with pytest.raises(ValueError, match="xi must have 2 entries"):
        resolved_rate(np.eye(2), [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="positive definite"):
        resolved_rate(np.eye(2), [1.0, 0.0], W=[1.0, -1.0])
    with pytest.raises(ValueError, match="b must have 2 entries"):
        resolved_rate(np.eye(2), [1.0, 0.0], b=[1.0])


# -- claim 2: the radial jog of the planar elbow ------------------------------------------


def test_radial_jog_at_theta2_0_1_rad_needs_theta2_dot_minus_2_251(catalogue):
    """r_dot = 0.05 m/s at theta2 = 0.1 rad (r = 0.8989 m): theta2_dot = -2.251 rad/s, +-1%."""
    robot = catalogue("planar-2r")
    q = np.array([0.3, 0.1])
    p = fkine(robot, q)[:3, 3]
    qd = jog_rates(robot, q, (0.05 * p / np.linalg.norm(p))[:2])   # (v_x, v_y)
    ref, r = radial_rate_closed_form(0.5, 0.4, 0.1, 0.05)
    assert r == pytest.approx(0.8989, abs=5e-5) and ref == pytest.approx(-2.251, abs=5e-4)
    assert qd[1] == pytest.approx(-2.251, rel=0.01)
    assert qd[1] == pytest.approx(ref, rel=1e-12)
    # the tip direction does not turn: theta1 + atan2(a2 s2, a1 + a2 c2) is constant
    c2, s2 = np.cos(0.1), np.sin(0.1)
    assert qd[0] == pytest.approx(-qd[1] * 0.4 * (0.4 + 0.5 * c2) / r**2, rel=1e-12)
    assert s2 > 0


def test_radial_jog_formula_holds_over_the_annulus(catalogue, rng):
    robot = catalogue("planar-2r")
    for q1, q2 in zip(rng.uniform(-np.pi, np.pi, 20), rng.uniform(0.05, 3.0, 20), strict=True):
        p = fkine(robot, [q1, q2])[:3, 3]
        for r_dot in (0.05, -0.1):
            qd = jog_rates(robot, [q1, q2], (r_dot * p / np.linalg.norm(p))[:2])
            assert qd[1] == pytest.approx(radial_rate_closed_form(0.5, 0.4, q2, r_dot)[0],
                                          rel=1e-10)


def test_radial_jog_stops_with_singularity_ahead_where_qd_reaches_qd_max(catalogue):
    """Integrated at 1 ms from theta2 = 0.5 rad: the stop comes where |theta2_dot| = qd_max,
    i.e. at sin(theta2) = r r_dot / (a1 a2 qd_max), before the stretched arm."""
    robot = catalogue("planar-2r")
    q0 = np.array([0.2, 0.5])
    p = fkine(robot, q0)[:3, 3]
    xi, qd_max, dt = (0.05 * p / np.linalg.norm(p))[:2], np.radians(180.0), 1e-3
    tr = jog(robot, q0, xi, dt, 20.0, qd_max=qd_max)
    assert tr.stopped and tr.message.startswith("singularity ahead: |qd2|")
    # the predicted stop lies within the last step (theta2 moves ~3 mrad per step there)
    r = np.linalg.norm(fkine(robot, tr.q[-1])[:3, 3])
    theta2_stop = np.arcsin(r * 0.05 / (0.2 * qd_max))
    assert tr.q[-1, 1] < theta2_stop <= tr.q[-2, 1]
    assert 0.0 < tr.q[-1, 1] and theta2_stop == pytest.approx(0.0716, abs=1e-4)
    assert abs(tr.qd[-1, 1]) > qd_max >= np.abs(tr.qd[:-1]).max()
    np.testing.assert_array_equal(tr.t, np.arange(len(tr.t)) * dt)
    # the tip moved along the commanded ray at 0.05 m/s; explicit Euler loses speed to the
    # curvature of the map where the joint steps grow (2.2 % in the last step, 0.2 % mean)
    tips = np.array([fkine(robot, qi)[:3, 3] for qi in tr.q])
    u = p / np.linalg.norm(p)
    np.testing.assert_allclose(np.cross(tips, u)[:, 2], 0.0, atol=2e-6)
    speed = np.diff(tips @ u) / dt
    np.testing.assert_allclose(speed, 0.05, rtol=3e-2)
    assert (tips[-1] - tips[0]) @ u / tr.t[-1] == pytest.approx(0.05, rel=3e-3)


def test_planar_arms_jog_in_their_plane_and_the_3r_with_its_yaw(catalogue):
    """A planar arm's J has zero v_z, omega_x, omega_y rows: "auto" takes (v_x, v_y); the 3R
    with (v_x, v_y, omega_z) is square, and the tip follows the command exactly."""
    arm = catalogue("planar-3r")
    q = arm.pose("home")
    J = jacobian(arm, q)
    np.testing.assert_allclose(J[[2, 3, 4]], 0.0, atol=1e-15)
    xi = np.array([0.05, -0.02, 0.3])
    qd = jog_rates(arm, q, xi, part="planar")
    np.testing.assert_allclose(qd, np.linalg.solve(J[[0, 1, 5]], xi), atol=1e-12)
    qd2 = jog_rates(arm, q, xi[:2])            # "auto": the minimum-norm in-plane rates
    np.testing.assert_allclose(J[:2] @ qd2, xi[:2], atol=1e-12)
    np.testing.assert_allclose(qd2, np.linalg.pinv(J[:2]) @ xi[:2], atol=1e-12)
    tool = jog_rates(arm, q, xi, part="planar", frame="tool")
    R = fkine(arm, q)[:3, :3]
    np.testing.assert_allclose(J[[0, 1, 5]] @ tool, [*(R[:2, :2] @ xi[:2]), xi[2]], atol=1e-12)


def test_tool_frame_jog_is_the_base_jog_with_blockdiag_R(catalogue, rng):
    """Seed 000 eq. (3.7): xi^(0) = blockdiag(R_0_W, R_0_W) xi^(W)."""
    robot = catalogue("articulated-6r")
    q = robot.pose("ready")
    R = fkine(robot, q)[:3, :3]
    xi_W = rng.normal(size=6) * 0.1
    np.testing.assert_allclose(jog_rates(robot, q, xi_W, frame="tool"),
                               jog_rates(robot, q, np.r_[R @ xi_W[:3], R @ xi_W[3:]]),
                               atol=1e-12)
    qd = jog_rates(robot, q, xi_W, frame="tool")
    np.testing.assert_allclose(jacobian(robot, q) @ qd, np.r_[R @ xi_W[:3], R @ xi_W[3:]],
                               atol=1e-12)


def test_jog_step_at_an_exact_singularity_stops_and_bad_input_is_refused(catalogue):
    robot = catalogue("planar-2r")
    s = jog_step(robot, [0.0, 0.0], [0.05, 0.0], 1e-3, qd_max=np.pi)
    assert s.stopped and "singularity ahead" in s.message and np.all(s.q == [0.0, 0.0])
    with pytest.raises(ValueError, match=r"xi must have 2 entries for the task rows \(v_x, v_y\)"):
        jog_rates(robot, [0.0, 1.0], [0.05, 0.0, 0.0])
    with pytest.raises(ValueError, match="frame must be"):
        jog_rates(robot, [0.0, 1.0], [0.05, 0.0], frame="world")
    with pytest.raises(ValueError, match="qd_max must be > 0"):
        jog_step(robot, [0.0, 1.0], [0.05, 0.0], 1e-3, qd_max=0.0)
    with pytest.raises(ValueError, match="dt must be > 0"):
        jog_step(robot, [0.0, 1.0], [0.05, 0.0], 0.0, qd_max=1.0)
    with pytest.raises(ValueError, match="rows must be distinct indices"):
        jog_rates(robot, [0.0, 1.0], [0.05, 0.0], part=(0, 0))
    with pytest.raises(ValueError, match="part must be"):
        jog_rates(robot, [0.0, 1.0], [0.05, 0.0], part="xy")
