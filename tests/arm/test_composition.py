"""Composition of rotations, change of coordinates and angular velocity (app.arm.composition).

Claims of LABS.md §4.1 (`frames`) and §5 euler-angles items 1-3. References
independent of the code under test: rotations about axes in space built with
scipy's rotation vectors, the seed's printed products entry by entry, and
central finite differences of R(t).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from app.arm.composition import (
    Step,
    angular_velocity,
    axis_angles,
    change_of_coordinates,
    compose,
    homogeneous_vector,
    in_frames,
    product_formula,
    rotation_about,
    spin,
)
from app.arm.jacobian import angle_rate_matrix
from app.arm.rotations import (
    angle_axis,
    euler_abc,
    euler_zyz,
    homogeneous,
    inverse_homogeneous,
    rot_x,
    rot_y,
    rot_z,
    rpy,
    skew,
    vee,
)

PI = np.pi
angle = st.floats(-PI, PI, allow_nan=False)
SETTINGS = settings(max_examples=100, deadline=None)
UNIT = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}
H = 1e-6   # central-difference step [s]


def about_space_axis(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation about an axis given in K_0 (scipy rotation vector): independent of app.arm."""
    return Rotation.from_rotvec(angle * np.asarray(axis, float)).as_matrix()


def physical(steps) -> np.ndarray:
    """Turn the body step by step about the axis where it lies in space (definition of §2.1.3).

    A rotation about a spatial axis always acts from the left on the orientation;
    a current axis is the axis of the frame reached so far, a fixed one that of K_0.
    """
    R = np.eye(3)
    for axis, a, about in steps:
        k = R @ UNIT[axis] if about == "current" else UNIT[axis]
        R = about_space_axis(k, a) @ R
    return R


def five_steps(theta, phi, alpha, beta, delta):
    """Seed 001 §2.1.3, example with five rotations."""
    return [Step("x", theta, "current", "θ"), Step("z", phi, "current", "φ"),
            Step("z", alpha, "fixed", "α"), Step("y", beta, "current", "β"),
            Step("x", delta, "fixed", "δ")]


def basic(axis: str, a: float) -> np.ndarray:
    return about_space_axis(UNIT[axis], a)


# -- claim 1: the composition rule ----------------------------------------------------


@SETTINGS
@given(a=st.lists(angle, min_size=5, max_size=5))
def test_five_step_sequence_is_Rx_delta_Rz_alpha_Rx_theta_Rz_phi_Ry_beta(a):
    theta, phi, alpha, beta, delta = a
    c = compose(five_steps(*a))
    seed = (basic("x", delta) @ basic("z", alpha) @ basic("x", theta) @ basic("z", phi)
            @ basic("y", beta))
    np.testing.assert_allclose(c.R, seed, atol=1e-12)
    product = np.linalg.multi_dot(c.factors)
    np.testing.assert_allclose(product, c.R, atol=1e-12)
    assert c.formula == "R = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β)"


def test_five_step_first_row_at_the_default_angles():
    """LABS.md §4.1 claim 1, (30, 45, 60, -20, 10) deg: first row (-0.0180, -0.8839, 0.4674)."""
    R = compose(five_steps(*np.radians([30, 45, 60, -20, 10]))).R
    np.testing.assert_allclose(R[0], [-0.0180, -0.8839, 0.4674], atol=5e-5)


@SETTINGS
@given(angles=st.lists(angle, min_size=1, max_size=5),
       axes=st.lists(st.sampled_from("xyz"), min_size=5, max_size=5),
       abouts=st.lists(st.sampled_from(["current", "fixed"]), min_size=5, max_size=5))
def test_current_right_fixed_left_equals_turning_about_the_axis_in_space(angles, axes, abouts):
    """The rule of §2.1.3 against its definition: every step turns about an axis in space."""
    steps = list(zip(axes, angles, abouts, strict=False))
    c = compose(steps)
    np.testing.assert_allclose(c.R, physical(steps), atol=1e-12)
    for k in range(len(steps)):   # every intermediate frame, and the axis drawn for each step
        np.testing.assert_allclose(c.frames[k + 1], physical(steps[:k + 1]), atol=1e-12)
        ref_axis = c.frames[k] @ UNIT[axes[k]] if abouts[k] == "current" else UNIT[axes[k]]
        np.testing.assert_allclose(c.axes[k], ref_axis, atol=1e-15)


def test_the_seed_examples_with_two_three_and_four_rotations():
    t, p, a, b = 0.3, -0.7, 1.1, 0.4
    two = [("x", t, "current", "θ"), ("z", p, "current", "φ")]
    three = [*two, ("z", a, "fixed", "α")]
    four = [*three, ("y", b, "current", "β")]
    assert product_formula(two) == "R = Rx(θ) Rz(φ)"
    assert product_formula(three) == "R = Rz(α) Rx(θ) Rz(φ)"
    assert product_formula(four) == "R = Rz(α) Rx(θ) Rz(φ) Ry(β)"
    np.testing.assert_allclose(compose(four).R, basic("z", a) @ basic("x", t) @ basic("z", p)
                               @ basic("y", b), atol=1e-15)


# -- claim 2: order matters -----------------------------------------------------------


def test_order_matters_frobenius_distance_of_ry30_rz45_and_rz45_ry30():
    """LABS.md §4.1 claim 2: ||Ry(30) Rz(45) - Rz(45) Ry(30)||_F = 0.5575."""
    yz = compose([("y", np.radians(30), "current"), ("z", np.radians(45), "current")]).R
    zy = compose([("z", np.radians(45), "current"), ("y", np.radians(30), "current")]).R
    assert np.linalg.norm(yz - zy) == pytest.approx(0.5575, abs=5e-5)


@SETTINGS
@given(phi=angle, theta=angle)
def test_the_printed_products_of_seed_001_and_the_fixed_current_swap(phi, theta):
    """R_{y0,phi} R_{z1,theta} and R_{z0,theta} R_{y1,phi} entry by entry (seed 001 §2.1.3);
    "phi about y0, then theta about fixed z0" = "theta about z0, then phi about current y1"."""
    cp, sp, ct, st_ = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    y_then_z = np.array([[cp * ct, -cp * st_, sp], [st_, ct, 0], [-sp * ct, sp * st_, cp]])
    z_then_y = np.array([[cp * ct, -st_, ct * sp], [st_ * cp, ct, sp * st_], [-sp, 0, cp]])
    np.testing.assert_allclose(compose([("y", phi), ("z", theta)]).R, y_then_z, atol=1e-15)
    np.testing.assert_allclose(compose([("z", theta), ("y", phi)]).R, z_then_y, atol=1e-15)
    fixed = compose([("y", phi, "current"), ("z", theta, "fixed")]).R
    np.testing.assert_allclose(fixed, z_then_y, atol=1e-12)


# -- the R~5 variant: delta about x_1 --------------------------------------------------


@SETTINGS
@given(a=st.lists(angle, min_size=5, max_size=5))
def test_r5_tilde_about_x1_by_the_seed_formula_equals_r5(a):
    """Seed 001 §2.1.3: R~5 = R_4^0 R5, R5 = (R_4^1)^-1 R_{x,delta} R_4^1 with
    R_4^1 = R_{z,phi} {(R_2^0)^-1 R_{z,alpha} R_2^0} R_{y,beta}, R_2^0 = R_{x,theta} R_{z,phi}.
    Step 1 turns about x_0, so x_1 = x_0 and the variant is R5 for every angle."""
    theta, phi, alpha, beta, delta = a
    R20 = rot_x(theta) @ rot_z(phi)
    R41 = rot_z(phi) @ (R20.T @ rot_z(alpha) @ R20) @ rot_y(beta)
    R40 = compose(five_steps(*a)[:4]).R
    R5_tilde = R40 @ (R41.T @ rot_x(delta) @ R41)
    np.testing.assert_allclose(R5_tilde, compose(five_steps(*a)).R, atol=1e-12)
    np.testing.assert_allclose(compose(five_steps(*a)[:1]).R[:, 0], UNIT["x"], atol=1e-15)


# -- claim 3: homogeneous inverse, free and position vectors ---------------------------


@SETTINGS
@given(a=st.lists(angle, min_size=3, max_size=3),
       p=st.lists(st.floats(-1, 1, allow_nan=False), min_size=3, max_size=3))
def test_homogeneous_inverse_is_eq_2_8_and_undoes_T(a, p):
    A = compose([("x", a[0]), ("z", a[1], "fixed"), ("y", a[2])]).R
    T = homogeneous(A, p)
    Ti = inverse_homogeneous(T)
    np.testing.assert_allclose(Ti[:3, :3], A.T, atol=0)
    np.testing.assert_allclose(Ti[:3, 3], -A.T @ np.asarray(p), atol=1e-15)
    np.testing.assert_allclose(T @ Ti, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)


def test_free_vector_ignores_a_pure_translation_position_vector_shifts_by_it():
    """Seed 000 eqs. (2.6), (2.7): w = 0 keeps its coordinates, w = 1 moves by p."""
    p = np.array([0.4, 0.2, 0.3])
    shift = homogeneous(np.eye(3), p)
    a, u = np.array([0.0, 0.2, 0.0]), np.array([0.1, 0.0, 0.0])
    np.testing.assert_array_equal(shift @ homogeneous_vector(a, "free"), np.append(a, 0.0))
    np.testing.assert_allclose(shift @ homogeneous_vector(u, "position"), np.append(u + p, 1.0))
    # and back: in K_1 the free vector has the same coordinates, the point those minus p
    frames = np.array([np.eye(4), shift])
    free, point = (in_frames(frames, homogeneous_vector(v, k)) for v, k in
                   ((a, "free"), (u + p, "position")))
    np.testing.assert_allclose(free[:, :3], [a, a])
    np.testing.assert_allclose(point[:, :3], [u + p, u], atol=1e-15)
    with pytest.raises(ValueError, match="kind must be 'position'"):
        homogeneous_vector(a, "point")


def test_in_frames_agrees_with_solving_T_x_equals_v():
    rng = np.random.default_rng(4)
    Ts = np.array([homogeneous(physical([("x", t, "current"), ("y", s, "fixed")]), rng.normal(
        size=3)) for t, s in rng.uniform(-PI, PI, (4, 2))])
    v = np.append(rng.normal(size=3), 1.0)
    np.testing.assert_allclose(in_frames(Ts, v), [np.linalg.solve(T, v) for T in Ts],
                               atol=1e-12)


# -- claim 4: angular velocity of a moving sequence ---------------------------------------


def moving(steps, rates, t):
    return [Step(s.axis, s.angle + r * t, s.about, s.symbol) for s, r in
            zip(steps, rates, strict=True)]


@pytest.mark.parametrize("rate_deg", [30.0, -90.0])
def test_omega_from_R_dot_R_T_equals_sum_of_relative_angular_velocities(rate_deg):
    """Seed 001 §3.1.4: vee(R_dot R^T) (finite difference) = sum R_0_{k-1} omega_{k-1,k};
    R_0_{k-1} is the product of the factors to the left of factor k in the final product."""
    steps = five_steps(*np.radians([30, 45, 60, -20, 10]))
    rates = np.full(5, np.radians(rate_deg))
    R = compose(steps).R
    R_dot = (compose(moving(steps, rates, H)).R - compose(moving(steps, rates, -H)).R) / (2 * H)
    S = spin(R, R_dot)
    np.testing.assert_allclose(S + S.T, 0.0, atol=1e-9)
    w = angular_velocity(steps, rates)
    np.testing.assert_allclose(w.omega, vee(S), atol=1e-7)
    np.testing.assert_allclose(w.terms.sum(axis=0), w.omega, atol=1e-15)
    assert w.order == (4, 2, 0, 1, 3)
    # the tempting alternative, the orientation after k-1 steps of the sequence, is wrong here
    c = compose(steps)
    wrong = sum(c.frames[k] @ UNIT[s.axis] * rates[k] for k, s in enumerate(steps)
                if s.about == "current") + sum(UNIT[s.axis] * rates[k] for k, s in
                                               enumerate(steps) if s.about == "fixed")
    assert np.linalg.norm(wrong - w.omega) > 1e-2


@SETTINGS
@given(a=st.lists(angle, min_size=4, max_size=4),
       rates=st.lists(st.floats(-3, 3, allow_nan=False), min_size=4, max_size=4),
       abouts=st.lists(st.sampled_from(["current", "fixed"]), min_size=4, max_size=4))
def test_angular_velocity_matches_finite_differences_for_any_sequence(a, rates, abouts):
    steps = [Step(ax, ang, ab) for ax, ang, ab in zip("zxyz", a, abouts, strict=True)]
    R = compose(steps).R
    R_dot = (compose(moving(steps, rates, H)).R - compose(moving(steps, rates, -H)).R) / (2 * H)
    np.testing.assert_allclose(angular_velocity(steps, rates).omega, vee(spin(R, R_dot)),
                               atol=1e-7)


def test_angular_velocity_rejects_a_wrong_number_of_rates():
    with pytest.raises(ValueError, match="one entry per step"):
        angular_velocity([("x", 0.1), ("y", 0.2)], [1.0])
    with pytest.raises(ValueError, match="at least one Step"):
        compose([])
    with pytest.raises(ValueError, match="Step.about must be"):
        Step("x", 0.1, "moving")
    with pytest.raises(ValueError, match="finite angle"):
        Step("x", float("nan"))


# -- change of coordinates of a linear map ----------------------------------------------


@SETTINGS
@given(a=st.lists(angle, min_size=3, max_size=3))
def test_change_of_coordinates_maps_representations_consistently(a):
    """Seed 001 §2.1.3: a^1 = A^1 b^1 whenever a^0 = A^0 b^0, with A^1 = (R_1^0)^T A^0 R_1^0;
    seed 001 §3.1.2: S^1(a) = (R_1^0)^T S^0(a) R_1^0 = S(a^1), R S(a) R^T = S(R a)."""
    rng = np.random.default_rng(int(abs(a[0]) * 1e6))
    R01 = physical([("z", a[0], "current"), ("y", a[1], "current"), ("x", a[2], "fixed")])
    A0, b0 = rng.normal(size=(3, 3)), rng.normal(size=3)
    A1 = change_of_coordinates(A0, R01)
    np.testing.assert_allclose(A1 @ (R01.T @ b0), R01.T @ (A0 @ b0), atol=1e-12)
    v = rng.normal(size=3)
    np.testing.assert_allclose(change_of_coordinates(skew(v), R01), skew(R01.T @ v), atol=1e-12)
    np.testing.assert_allclose(R01 @ skew(v) @ R01.T, skew(R01 @ v), atol=1e-12)


# -- euler-angles gaps: angle-axis, angle rates, the seed 000 §2.5 print -----------------


def test_angle_axis_111_by_120_deg_is_the_axis_permutation():
    """LABS.md §5 euler-angles 1: k = (1, 1, 1)/sqrt(3), theta = 120 deg (exact to rounding)."""
    P = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    k = np.ones(3) / np.sqrt(3)
    np.testing.assert_allclose(angle_axis(k, np.radians(120)), P, atol=1e-15)
    np.testing.assert_allclose(rotation_about(k, np.radians(120)), P, atol=1e-15)
    alpha, beta = axis_angles(k)
    assert alpha == pytest.approx(PI / 4) and beta == pytest.approx(np.arccos(1 / np.sqrt(3)))


@SETTINGS
@given(k=st.lists(st.floats(-1, 1, allow_nan=False), min_size=3, max_size=3), theta=angle)
def test_rotation_by_change_of_coordinates_equals_rodrigues_and_scipy(k, theta):
    """Seed 001 §2.1.4: Rbar R_{z,theta} Rbar^-1 = kk^T + c(I - kk^T) + s S(k)."""
    k = np.asarray(k)
    if np.linalg.norm(k) < 1e-3:
        k = k + np.array([0.0, 0.0, 1.0])
    ref = about_space_axis(k / np.linalg.norm(k), theta)
    np.testing.assert_allclose(rotation_about(k, theta), ref, atol=1e-12)
    np.testing.assert_allclose(angle_axis(k, theta), ref, atol=1e-12)
    with pytest.raises(ValueError, match="non-zero"):
        rotation_about([0.0, 0.0, 0.0], theta)


@pytest.mark.parametrize("convention, R_of, det_B", [
    ("zyz", lambda a: euler_zyz(*a), lambda a: -np.sin(a[1])),
    ("abc", lambda a: euler_abc(*a), lambda a: np.cos(a[1])),
    ("rpy", lambda a: rpy(*a), lambda a: -np.cos(a[1])),
])
def test_omega_is_B_alpha_times_angle_rates(convention, R_of, det_B):
    """LABS.md §5 euler-angles 2 (seed 001 §3.1.4, §3.2.5): vee(R_dot R^T) = B(alpha) alpha_dot
    to 1e-7, det B = -sin theta (ZYZ), cos B (seed 000 A, B, C)."""
    rng = np.random.default_rng(8)
    for _ in range(20):
        a, rates = rng.uniform(-PI, PI, 3), rng.normal(size=3)
        S = spin(R_of(a), (R_of(a + H * rates) - R_of(a - H * rates)) / (2 * H))
        np.testing.assert_allclose(S + S.T, 0.0, atol=1e-9)
        B = angle_rate_matrix(a, convention)
        np.testing.assert_allclose(B @ rates, vee(S), atol=1e-7)
        assert np.linalg.det(B) == pytest.approx(det_B(a), abs=1e-12)


def test_zyz_omega_is_the_printed_vector_and_the_sum_over_current_axes():
    """Seed 001 §3.1.4 prints omega_ZYZ = (c_phi s_theta psid - s_phi thetad,
    s_phi s_theta psid + c_phi thetad, c_theta psid + phid)."""
    phi, theta, psi, pd, td, sd = 0.4, 1.1, -0.6, 0.3, -0.8, 1.7
    printed = [np.cos(phi) * np.sin(theta) * sd - np.sin(phi) * td,
               np.sin(phi) * np.sin(theta) * sd + np.cos(phi) * td, np.cos(theta) * sd + pd]
    np.testing.assert_allclose(angle_rate_matrix([phi, theta, psi], "zyz") @ [pd, td, sd],
                               printed, atol=1e-15)
    steps = [("z", phi, "current"), ("y", theta, "current"), ("z", psi, "current")]
    np.testing.assert_allclose(angular_velocity(steps, [pd, td, sd]).omega, printed, atol=1e-15)


def test_seed_000_section_2_5_printed_factors_are_garbled_the_product_is_not():
    """Seed 000 §2.5 prints 0A = Rz(A) and twice a B matrix (1A = 2A = Ry(-B)), then
    *A = 1A 2A 0A; neither reproduces eq. (2.12). The correct product is Rz(A) Ry(-B) Rx(C)."""
    A, B, C = 0.5, -0.3, 1.2
    cA, sA, cB, sB, cC, sC = np.cos(A), np.sin(A), np.cos(B), np.sin(B), np.cos(C), np.sin(C)
    eq_2_12 = np.array([[cA * cB, -sA * cC - cA * sB * sC, sA * sC - cA * sB * cC],
                        [sA * cB, cA * cC - sA * sB * sC, -cA * sC - sA * sB * cC],
                        [sB, cB * sC, cB * cC]])
    printed_0A = np.array([[cA, -sA, 0], [sA, cA, 0], [0, 0, 1]])
    printed_B = np.array([[cB, 0, -sB], [0, 1, 0], [sB, 0, cB]])
    np.testing.assert_allclose(printed_B, rot_y(-B), atol=1e-15)
    assert not np.allclose(printed_B @ printed_B @ printed_0A, eq_2_12, atol=1e-3)
    assert not np.allclose(printed_0A @ printed_B @ printed_B, eq_2_12, atol=1e-3)
    steps = [("z", A, "current"), ("y", -B, "current"), ("x", C, "current")]
    np.testing.assert_allclose(compose(steps).R, eq_2_12, atol=1e-15)
    np.testing.assert_allclose(euler_abc(A, B, C), eq_2_12, atol=1e-15)
