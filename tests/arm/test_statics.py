"""Statics, ellipsoids and singular directions (app.arm.statics, app.arm.jacobian derivatives).

Claims of LABS.md §4.2 (`jacobian-statics`) 1, 3 and 4 against closed forms of the
planar elbow (seed 001 §1.4.3), finite differences of fkine and the moments of a
force about the joints.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import fkine
from app.arm.jacobian import (
    _FROM_MATRIX,
    RepresentationSingularityError,
    analytic_jacobian,
    angle_rate_matrix,
    generic_rank,
    is_singular,
    jacobian,
    jacobian_derivative,
    joint_torques_from_wrench,
    manipulability,
    manipulability_gradient,
    velocity_ellipsoid,
)
from app.arm.rotations import zyz_from_matrix
from app.arm.statics import (
    force_ellipsoid,
    singular_directions,
    singularity_kind,
    tool_jacobian,
    twist_to_base,
)

H = 1e-6


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(21)


def random_q(robot, rng):
    lo, hi = robot.q_limits
    return rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))


# -- claim 1: the planar elbow's determinant -----------------------------------------


def test_planar_2r_catalogue_lengths_and_det_J_is_a1_a2_sin_theta2(catalogue, rng):
    """Seed 001 §1.4.3: det J = a1 a2 sin(theta2) = 0.2 sin(theta2) m^2 (a1 = 0.5, a2 = 0.4)."""
    robot = catalogue("planar-2r")
    assert (robot.links[0].a, robot.links[1].a) == (0.5, 0.4)
    for q in rng.uniform(-np.pi, np.pi, (20, 2)):
        assert np.linalg.det(jacobian(robot, q)[:2]) == pytest.approx(0.2 * np.sin(q[1]),
                                                                      abs=1e-15)


def test_planar_2r_stretched_has_rank_one_and_the_lost_direction_along_the_arm(catalogue, rng):
    robot = catalogue("planar-2r")
    for q1 in rng.uniform(-np.pi, np.pi, 5):
        d = singular_directions(robot, [q1, 0.0])
        assert d.singular and d.rank == 1 and is_singular(robot, [q1, 0.0])
        radial = np.array([np.cos(q1), np.sin(q1), 0.0])
        assert abs(d.u_min @ radial) == pytest.approx(1.0, abs=1e-12)
        # no joint rate moves the tip along u_min
        np.testing.assert_allclose(d.u_min @ jacobian(robot, [q1, 0.0])[:3], 0.0, atol=1e-15)
        # the z direction is never reachable by the planar arm: lost as well
        assert d.lost.shape == (3, 2) and abs(d.lost[2, :]).max() == pytest.approx(1.0)
        regular = singular_directions(robot, [q1, 1.0])
        assert not regular.singular and regular.rank == 2


def test_singular_directions_of_the_6r_wrist_singularity(catalogue):
    """theta5 = 0: axes 4 and 6 align; the self-motion is qd4 = -qd6, the tool stands still."""
    robot = catalogue("articulated-6r")
    q = robot.pose("ready").copy()
    q[4] = 0.0
    d = singular_directions(robot, q)
    assert d.singular and d.rank == 5 and d.self_motion.shape == (6, 1)
    v = d.self_motion[:, 0] / d.self_motion[3, 0]
    np.testing.assert_allclose(v, [0, 0, 0, 1, 0, -1], atol=1e-9)
    np.testing.assert_allclose(jacobian(robot, q) @ d.self_motion, 0.0, atol=1e-12)
    np.testing.assert_allclose(d.u_min @ jacobian(robot, q), 0.0, atol=1e-12)


# -- claim 3: statics, the tool frame, power duality -----------------------------------


def test_planar_2r_statics_at_0_90_deg_with_10_N_down(catalogue):
    """Seed 000 eq. (3.6): f = (0, -10, 0) N at q = (0, 90 deg) gives tau = (-5.0, 0.0) N m
    (the force line passes through joint 2); the same wrench in K_W through (3.7)."""
    robot = catalogue("planar-2r")
    q = np.radians([0.0, 90.0])
    f0, n0 = np.array([0.0, -10.0, 0.0]), np.zeros(3)
    tau = joint_torques_from_wrench(robot, q, f0, n0)
    np.testing.assert_allclose(tau, [-5.0, 0.0], atol=1e-12)
    tip, elbow = fkine(robot, q)[:3, 3], np.array([robot.links[0].a, 0.0, 0.0])
    np.testing.assert_allclose(tau, [np.cross(tip, f0)[2], np.cross(tip - elbow, f0)[2]],
                               atol=1e-12)
    R_0_W = fkine(robot, q)[:3, :3]
    F_W = np.r_[R_0_W.T @ f0, R_0_W.T @ n0]
    np.testing.assert_allclose(tool_jacobian(robot, q).T @ F_W, tau, atol=1e-12)
    np.testing.assert_allclose(joint_torques_from_wrench(robot, q, F_W[:3], F_W[3:], "tool"),
                               tau, atol=1e-12)


def test_tool_jacobian_gives_the_twist_in_K_W_by_finite_differences(robot, rng):
    """[v^(W); omega^(W)] = R^T p_dot, vee(R^T R_dot) (fkine only) = J_W qd."""
    for _ in range(3):
        q, qd = random_q(robot, rng), rng.normal(size=robot.n)
        Tp, Tm, T = fkine(robot, q + H * qd), fkine(robot, q - H * qd), fkine(robot, q)
        R = T[:3, :3]
        v = R.T @ (Tp[:3, 3] - Tm[:3, 3]) / (2 * H)
        W = R.T @ (Tp[:3, :3] - Tm[:3, :3]) / (2 * H)
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(tool_jacobian(robot, q) @ qd, np.r_[v, w], atol=1e-7)
        np.testing.assert_allclose(twist_to_base(robot, q, np.r_[v, w]), jacobian(robot, q) @ qd,
                                   atol=1e-7)


def test_power_duality_xi_F_equals_qd_tau_in_both_frames(robot, rng):
    """xi^T F = qd^T tau to 1e-12, with xi = J qd, tau = J^T F (K_0) or J_W^T F^(W) (K_W)."""
    for _ in range(5):
        q, qd = random_q(robot, rng), rng.normal(size=robot.n)
        F = rng.normal(size=6) * np.r_[10, 10, 10, 1, 1, 1]
        J, J_W = jacobian(robot, q), tool_jacobian(robot, q)
        R = fkine(robot, q)[:3, :3]
        F_W = np.r_[R.T @ F[:3], R.T @ F[3:]]
        tau = joint_torques_from_wrench(robot, q, F[:3], F[3:])
        assert (J @ qd) @ F == pytest.approx(qd @ tau, abs=1e-12)
        assert (J_W @ qd) @ F_W == pytest.approx(qd @ (J_W.T @ F_W), abs=1e-12)
        np.testing.assert_allclose(J_W.T @ F_W, tau, atol=1e-12)


def test_twist_to_base_rejects_a_short_twist(catalogue):
    with pytest.raises(ValueError, match="6-vector"):
        twist_to_base(catalogue("planar-2r"), [0.0, 1.0], [1.0, 0.0, 0.0])


# -- ellipsoids -------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ["planar-2r", "articulated-6r", "rrt", "random-RRRRRRR"],
                         indirect=True)
def test_force_ellipsoid_axes_are_inverse_velocity_axes_and_need_unit_torque(robot, rng):
    """F = u_i / sigma_i is balanced by ||tau|| = ||J^T F|| = 1 (seed 000 eq. (3.6))."""
    for _ in range(5):
        q = random_q(robot, rng)
        vel, dirs_v = velocity_ellipsoid(robot, q)
        force, dirs_f = force_ellipsoid(robot, q)
        np.testing.assert_allclose(force * vel, 1.0, rtol=1e-12)
        np.testing.assert_allclose(dirs_f, dirs_v, atol=0)
        Jv = jacobian(robot, q)[:3]
        for length, u in zip(force, dirs_f.T, strict=True):
            assert np.linalg.norm(Jv.T @ (length * u)) == pytest.approx(1.0, rel=1e-9)


def test_force_ellipsoid_is_unbounded_along_a_lost_direction(catalogue):
    lengths, dirs = force_ellipsoid(catalogue("planar-2r"), [0.3, 0.0])
    assert np.isfinite(lengths[0]) and lengths[1] == np.inf
    assert abs(dirs[:, 1] @ [np.cos(0.3), np.sin(0.3), 0.0]) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="part must be"):
        force_ellipsoid(catalogue("planar-2r"), [0.3, 0.0], part="full")


# -- claim 4: analytic Jacobian, representation vs kinematic singularity ----------------


@pytest.mark.parametrize("convention", ["zyz", "abc"])
def test_J_is_diag_I_B_times_J_a(convention, catalogue, rng):
    """Seed 001 §3.2.5: J = diag(I, B(alpha)) J_a."""
    robot = catalogue("articulated-6r")
    for _ in range(10):
        q = random_q(robot, rng)
        try:
            Ja = analytic_jacobian(robot, q, convention)
        except RepresentationSingularityError:
            continue
        R = fkine(robot, q)[:3, :3]
        kind = singularity_kind(robot, q, convention)
        B = angle_rate_matrix(tuple(_FROM_MATRIX[convention](R)), convention)
        D = np.eye(6)
        D[3:, 3:] = B
        np.testing.assert_allclose(D @ Ja, jacobian(robot, q), atol=1e-12)
        assert kind.det_B == pytest.approx(np.linalg.det(B))


def test_tool_z_parallel_to_z0_is_a_representation_not_a_kinematic_singularity(catalogue):
    """ZYZ theta = 0 (z_6 = z_0) at a pose where J has rank 6: no J_a, but the arm is fine."""
    robot = catalogue("articulated-6r")
    q = np.radians([20.0, 90.0, -90.0, 0.0, 90.0, 10.0])   # forearm level, wrist pitched up
    R = fkine(robot, q)[:3, :3]
    np.testing.assert_allclose(R[:, 2], [0.0, 0.0, 1.0], atol=1e-12)
    assert zyz_from_matrix(R).singular and zyz_from_matrix(R).theta == 0.0
    assert np.linalg.matrix_rank(jacobian(robot, q)) == 6
    assert not is_singular(robot, q) and np.linalg.svd(jacobian(robot, q))[1].min() > 0.2
    with pytest.raises(RepresentationSingularityError, match="zyz"):
        analytic_jacobian(robot, q, "zyz")
    kind = singularity_kind(robot, q, "zyz")
    assert kind.representation and not kind.kinematic and kind.det_B == pytest.approx(0.0)
    assert "representation" in kind.message
    abc = singularity_kind(robot, q, "abc")          # the same pose is regular for A, B, C
    assert not abc.representation and abc.det_B == pytest.approx(np.cos(
        np.arcsin(R[2, 0])), abs=1e-12)
    wrist = robot.pose("ready").copy()
    wrist[4] = 0.0
    assert singularity_kind(robot, wrist, "abc").kinematic
    with pytest.raises(ValueError, match="unknown orientation convention"):
        singularity_kind(robot, q, "xyz")


# -- derivatives of J and of the manipulability -----------------------------------------


def test_jacobian_derivative_equals_finite_differences_of_J(robot, rng):
    for _ in range(3):
        q = random_q(robot, rng)
        dJ = jacobian_derivative(robot, q)
        assert dJ.shape == (robot.n, 6, robot.n)
        for k in range(robot.n):
            e = np.zeros(robot.n)
            e[k] = H
            fd = (jacobian(robot, q + e) - jacobian(robot, q - e)) / (2 * H)
            np.testing.assert_allclose(dJ[k], fd, atol=1e-7)


def test_manipulability_gradient_equals_finite_differences_and_the_elbow_closed_form(robot,
                                                                                     rng):
    for _ in range(3):
        q = random_q(robot, rng)
        if is_singular(robot, q, tol=1e-3):
            continue
        g = manipulability_gradient(robot, q)
        fd = [(manipulability(robot, q + e) - manipulability(robot, q - e)) / (2 * H)
              for e in np.eye(robot.n) * H]
        np.testing.assert_allclose(g, fd, atol=1e-7)


def test_planar_elbow_manipulability_gradient_is_a1_a2_cos_q2(catalogue, rng):
    robot = catalogue("planar-2r")
    for q in rng.uniform(0.1, 3.0, (5, 2)):
        np.testing.assert_allclose(manipulability_gradient(robot, q), [0, 0.2 * np.cos(q[1])],
                                   atol=1e-14)


def test_planar_3r_is_singular_only_where_its_in_plane_rank_drops(catalogue, rng):
    """Seed 001 §3.2.6: singular where rank J < max_q rank J. The 3R's v_z row is zero at
    every q (generic rank 2 of J_v), so only the stretched or folded arm is singular."""
    arm = catalogue("planar-3r")
    assert generic_rank(arm, "linear") == 2 and generic_rank(arm, "auto") == 2
    home = arm.pose("home")
    J_xy = jacobian(arm, home)[:2]
    assert not is_singular(arm, home) and not singular_directions(arm, home).singular
    assert manipulability(arm, home) == pytest.approx(np.sqrt(np.linalg.det(J_xy @ J_xy.T)))
    assert manipulability(arm, home, part="linear") == pytest.approx(0.0, abs=1e-15)
    d = singular_directions(arm, home)
    assert d.rank == 2 and abs(d.lost[2, 0]) == pytest.approx(1.0)   # v_z: never reachable
    stretched = arm.pose("stretched")
    assert is_singular(arm, stretched) and singular_directions(arm, stretched).singular
    assert abs(singular_directions(arm, stretched).u_min[0]) == pytest.approx(1.0)
    for q in rng.uniform(-2.5, 2.5, (5, 3)):
        w = manipulability(arm, q)
        J = jacobian(arm, q)[:2]
        assert w == pytest.approx(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)), abs=1e-12)
