"""The Jacobian (app.arm.jacobian) against finite differences, Pinocchio and seed closed forms."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from app.arm.dh import fkine
from app.arm.jacobian import (
    RepresentationSingularityError,
    analytic_jacobian,
    angle_rate_matrix,
    is_singular,
    jacobian,
    joint_torques_from_wrench,
    manipulability,
    velocity_ellipsoid,
)
from app.arm.robot import Robot
from app.robots import names
from app.robots.pinocchio_model import build_model

H = 1e-6  # central-difference step [rad or m]


def random_q(robot: Robot, rng: np.random.Generator) -> np.ndarray:
    lo, hi = robot.q_limits
    return rng.uniform(lo, hi)


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh generator per test: results do not depend on test order."""
    return np.random.default_rng(7)


def fd_jacobian(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(6, n) from fkine alone: dp/dq and vee(dR/dq R^T) by central differences."""
    R = fkine(robot, q)[:3, :3]
    cols = []
    for i in range(robot.n):
        dq = np.zeros(robot.n)
        dq[i] = H
        Tp, Tm = fkine(robot, q + dq), fkine(robot, q - dq)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * H)
        S = (Tp[:3, :3] - Tm[:3, :3]) / (2 * H) @ R.T
        w = 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])
        cols.append(np.concatenate([v, w]))
    return np.array(cols).T


def scipy_angles(R: np.ndarray, convention: str) -> np.ndarray:
    """The orientation angles by scipy (an independent extraction)."""
    rot = Rotation.from_matrix(R)
    if convention == "zyz":
        return rot.as_euler("ZYZ")                 # intrinsic z-y'-z'', theta in [0, pi]
    a, b, c = rot.as_euler("ZYX")                  # R = Rz(a) Ry(b) Rx(c)
    if convention == "abc":
        return np.array([a, -b, c])                # seed 000: R = Rz(A) Ry(-B) Rx(C)
    return np.array([a, b, c])                     # rpy: R = Rz(phi) Ry(theta) Rx(psi)


def wrap(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2 * np.pi) - np.pi


def test_geometric_jacobian_equals_finite_differences_of_fkine(robot, rng):
    """Seed 001 §3.2.1: v = d o_n/dt and S(omega) = dR/dt R^T, here by differences."""
    for _ in range(10):
        q = random_q(robot, rng)
        np.testing.assert_allclose(jacobian(robot, q), fd_jacobian(robot, q), atol=1e-8)


@pytest.mark.parametrize("name", names())
def test_geometric_jacobian_equals_pinocchio_local_world_aligned(name, rng, catalogue):
    """Pinocchio's frame Jacobian of K_n (LOCAL_WORLD_ALIGNED) is J of seed 001 §3.2.4."""
    robot = catalogue(name)
    model = build_model(robot)
    data = model.createData()
    frame = model.getFrameId(f"K{robot.n}")
    for _ in range(10):
        q = random_q(robot, rng)
        J_pin = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        J_pin = np.asarray(J_pin).reshape(6, robot.n)
        J = jacobian(robot, q)
        scale = max(1.0, np.abs(J_pin).max())
        np.testing.assert_allclose(J, J_pin, rtol=1e-9, atol=1e-9 * scale)


def test_planar_elbow_jacobian_is_the_closed_form_of_seed_001_1_4_3(rng, catalogue):
    """Seed 001 §1.4.3: J = [[-a1 s1 - a2 s12, -a2 s12], [a1 c1 + a2 c12, a2 c12]].

    And det J = a1 a2 sin(theta2).
    """
    robot = catalogue("planar-2r")
    a1, a2 = robot.links[0].a, robot.links[1].a
    for t1, t2 in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)
        printed = np.array([[-a1 * s1 - a2 * s12, -a2 * s12], [a1 * c1 + a2 * c12, a2 * c12]])
        J = jacobian(robot, [t1, t2])
        np.testing.assert_allclose(J[:2], printed, atol=1e-15)
        np.testing.assert_allclose(J[2:5], 0.0, atol=1e-15)  # v_z, omega_x, omega_y
        np.testing.assert_allclose(J[5], [1.0, 1.0])        # omega_z = qd1 + qd2
        assert np.linalg.det(J[:2]) == pytest.approx(a1 * a2 * np.sin(t2), abs=1e-14)


@pytest.mark.parametrize("convention", ["zyz", "abc", "rpy"])
@pytest.mark.parametrize("robot", ["articulated-6r", "rrt", "random-PRRRPR", "random-RRRRRR",
                                   "random-RRRRRRR"], indirect=True)
def test_analytic_jacobian_equals_finite_differences_of_the_angles(robot, convention, rng):
    """Seed 001 §3.2.5 / seed 000 eq. (3.4): rows 4-6 are d(angles)/dq of R_0_n(q)."""
    checked = 0
    while checked < 8:
        q = random_q(robot, rng)
        alpha = scipy_angles(fkine(robot, q)[:3, :3], convention)
        if abs(np.linalg.det(angle_rate_matrix(alpha, convention))) < 0.2:
            continue  # close to the representation singularity: differences ill-conditioned
        fd = np.empty((3, robot.n))
        for i in range(robot.n):
            dq = np.zeros(robot.n)
            dq[i] = H
            up = scipy_angles(fkine(robot, q + dq)[:3, :3], convention)
            down = scipy_angles(fkine(robot, q - dq)[:3, :3], convention)
            fd[:, i] = wrap(up - down) / (2 * H)
        Ja = analytic_jacobian(robot, q, convention)
        np.testing.assert_allclose(Ja[:3], jacobian(robot, q)[:3], atol=1e-15)
        np.testing.assert_allclose(Ja[3:], fd, atol=1e-6)
        checked += 1


def test_abc_rate_matrix_maps_angle_rates_to_omega_of_eq_2_12(rng):
    """omega from d/dt [Rz(A) Ry(-B) Rx(C)] R^T equals B_abc(A, B, C) (A, B, C)_dot."""
    def R(a):
        return Rotation.from_euler("ZYX", [a[0], -a[1], a[2]]).as_matrix()
    for _ in range(10):
        a, rates = rng.uniform(-1.4, 1.4, 3), rng.normal(size=3)
        S = (R(a + H * rates) - R(a - H * rates)) / (2 * H) @ R(a).T
        omega = np.array([S[2, 1], S[0, 2], S[1, 0]])
        np.testing.assert_allclose(angle_rate_matrix(a, "abc") @ rates, omega, atol=1e-8)
        assert np.linalg.det(angle_rate_matrix(a, "abc")) == pytest.approx(np.cos(a[1]))


def test_analytic_jacobian_reports_the_representation_singularity(catalogue):
    """ZYZ is singular at theta = 0 (planar elbow: R = Rz), seed 000 ABC at B = 90 deg."""
    elbow = catalogue("planar-2r")
    with pytest.raises(RepresentationSingularityError, match="zyz.*representation singularity"):
        analytic_jacobian(elbow, [0.3, 0.4], "zyz")
    # x_2 = z_0 at q2 = 90 deg: l_z = sin B = 1.
    pointing_up = Robot.from_dh([[0, 0, 0, np.pi / 2], [0, 0, 1.0, 0]])
    with pytest.raises(RepresentationSingularityError, match="abc angles"):
        analytic_jacobian(pointing_up, [0.3, np.pi / 2], "abc")
    assert np.isfinite(analytic_jacobian(pointing_up, [0.3, 1.0], "abc")).all()
    with pytest.raises(ValueError, match="unknown orientation convention"):
        analytic_jacobian(elbow, [0.3, 0.4], "xyz")


def test_wrench_torques_do_the_same_virtual_work_as_the_wrench(robot, rng):
    """Seed 000 eq. (3.6): tau^T dq = f^T dp + n^T dphi for a small motion dq (from fkine)."""
    for _ in range(5):
        q = random_q(robot, rng)
        f, n = rng.normal(size=3) * 10, rng.normal(size=3)
        dq = rng.normal(size=robot.n)
        dq /= np.linalg.norm(dq)
        work_joints = joint_torques_from_wrench(robot, q, f, n) @ dq
        xi = fd_jacobian(robot, q) @ dq  # (dp; dphi) per unit step, from fkine only
        assert work_joints == pytest.approx(f @ xi[:3] + n @ xi[3:], rel=1e-7, abs=1e-7)


@pytest.mark.parametrize("name", names())
def test_tool_frame_wrench_is_mapped_with_blockdiag_R_0_W(name, rng, catalogue):
    """Seed 000 eq. (3.7): the same wrench given in K_W gives the same joint torques."""
    robot = catalogue(name)
    q = random_q(robot, rng)
    R_0_W = fkine(robot, q)[:3, :3]
    f_0, n_0 = rng.normal(size=3), rng.normal(size=3)
    tau_0 = joint_torques_from_wrench(robot, q, f_0, n_0, frame="0")
    tau_W = joint_torques_from_wrench(robot, q, R_0_W.T @ f_0, R_0_W.T @ n_0, frame="tool")
    np.testing.assert_allclose(tau_W, tau_0, atol=1e-12)
    np.testing.assert_allclose(tau_0, jacobian(robot, q).T @ np.r_[f_0, n_0], atol=1e-12)


def test_planar_elbow_wrench_torques_are_the_moments_about_the_joints(rng, catalogue):
    """Statics by hand: tau_i = z . ((tip - o_{i-1}) x f) + n_z for a force at the tip."""
    robot = catalogue("planar-2r")
    a1 = robot.links[0].a
    for q in rng.uniform(-np.pi, np.pi, size=(10, 2)):
        f, n = np.r_[rng.normal(size=2), 0.0], np.array([0.0, 0.0, rng.normal()])
        tip = fkine(robot, q)[:3, 3]
        elbow = a1 * np.array([np.cos(q[0]), np.sin(q[0]), 0.0])
        expected = [np.cross(tip, f)[2] + n[2], np.cross(tip - elbow, f)[2] + n[2]]
        np.testing.assert_allclose(joint_torques_from_wrench(robot, q, f, n), expected,
                                   atol=1e-12)


def test_planar_elbow_manipulability_is_a1_a2_abs_sin_q2(rng, catalogue):
    """Seed 001 §3.3.3 with J_v of the elbow: w = |det J| = a1 a2 |sin q2|."""
    robot = catalogue("planar-2r")
    a1, a2 = robot.links[0].a, robot.links[1].a
    for q in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        expected = a1 * a2 * abs(np.sin(q[1]))
        assert manipulability(robot, q) == pytest.approx(expected, abs=1e-14)
        assert manipulability(robot, q, part="linear") == pytest.approx(expected, abs=1e-14)


@pytest.mark.parametrize("robot", ["articulated-6r", "cylindrical-3", "rrt", "random-R",
                                   "random-RP", "random-RRP", "random-PRRRPR", "random-RRRRRR",
                                   "random-RRRRRRR"], indirect=True)
def test_manipulability_is_sqrt_det_J_JT_of_finite_difference_jacobian(robot, rng):
    """w = sqrt(det(J J^T)) (n >= rows) or sqrt(det(J^T J)) (n < rows); |det J| if square."""
    for part, rows in (("full", slice(0, 6)), ("linear", slice(0, 3)), ("angular", slice(3, 6))):
        q = random_q(robot, rng)
        J = fd_jacobian(robot, q)[rows]
        gram = J @ J.T if J.shape[0] <= J.shape[1] else J.T @ J
        # Compare w^2 with det: sqrt would magnify the differencing noise at rank loss.
        assert manipulability(robot, q, part=part) ** 2 == pytest.approx(np.linalg.det(gram),
                                                                         rel=1e-6, abs=1e-10)
    if robot.n == 6:
        q = random_q(robot, rng)
        assert manipulability(robot, q) == pytest.approx(abs(np.linalg.det(jacobian(robot, q))))


@pytest.mark.parametrize("robot", ["planar-2r", "cylindrical-3", "articulated-6r", "random-RP"],
                         indirect=True)
def test_velocity_ellipsoid_axes_are_the_eigen_pairs_of_Jv_JvT(robot, rng):
    """Seed 001 §3.3.3: xi^T (J J^T)^-1 xi <= 1 has semi-axes sqrt(eig(J J^T)).

    They point along the eigenvectors of J_v J_v^T.
    """
    for _ in range(5):
        q = random_q(robot, rng)
        Jv = fd_jacobian(robot, q)[:3]
        lengths, dirs = velocity_ellipsoid(robot, q)
        k = min(3, robot.n)
        assert lengths.shape == (k,) and dirs.shape == (3, k)
        eigval, eigvec = np.linalg.eigh(Jv @ Jv.T)
        order = np.argsort(eigval)[::-1][:k]
        np.testing.assert_allclose(lengths, np.sqrt(np.clip(eigval[order], 0, None)), atol=1e-7)
        for j in range(k):
            gaps = np.abs(np.delete(lengths, j) - lengths[j])
            if lengths[j] > 1e-3 and gaps.min(initial=1.0) > 1e-3:  # a unique axis
                assert abs(dirs[:, j] @ eigvec[:, order[j]]) == pytest.approx(1.0, abs=1e-6)
        # Extreme joint rates: ||qd|| = 1 along V reaches exactly the longest semi-axis.
        samples = rng.normal(size=(robot.n, 2000))
        samples /= np.linalg.norm(samples, axis=0)
        assert np.linalg.norm(Jv @ samples, axis=0).max() <= lengths[0] + 1e-7


def test_planar_elbow_is_singular_exactly_at_q2_0_and_pi(rng, catalogue):
    """Seed 001 §1.4.3: J^-1 does not exist iff sin(theta2) = 0."""
    robot = catalogue("planar-2r")
    for q1 in rng.uniform(-np.pi, np.pi, 5):
        assert is_singular(robot, [q1, 0.0]) and is_singular(robot, [q1, np.pi])
        assert not is_singular(robot, [q1, 1e-3]) and not is_singular(robot, [q1, -2.0])


def test_articulated_arm_singularities_are_detected(catalogue):
    """Seed 001 §3.2.6: wrist (theta5 = 0), elbow (stretched) and shoulder (o_c on z_0)."""
    robot = catalogue("articulated-6r")
    ready = robot.pose("ready")
    assert not is_singular(robot, ready)
    wrist = ready.copy()
    wrist[4] = 0.0
    elbow = ready.copy()
    elbow[2] = 0.0  # q3 = 0: upper arm and forearm in one line
    assert is_singular(robot, wrist) and is_singular(robot, elbow)
    assert is_singular(robot, robot.pose("stretched"))
    assert manipulability(robot, wrist) == pytest.approx(0.0, abs=1e-12)
    for q in (wrist, elbow):
        assert abs(np.linalg.det(fd_jacobian(robot, q))) < 1e-8
