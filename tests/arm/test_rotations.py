"""Rotations and orientation parameters against the seeds' closed forms and scipy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from app.arm.rotations import (
    abc_frames,
    abc_from_matrix,
    abc_to_rpy,
    angle_axis,
    angle_axis_from_matrix,
    euler_abc,
    euler_zyz,
    homogeneous,
    inverse_homogeneous,
    quaternion_from_matrix,
    rot_x,
    rot_y,
    rot_z,
    rpy,
    rpy_frames,
    rpy_from_matrix,
    rpy_to_abc,
    skew,
    vee,
    zyz_frames,
    zyz_from_matrix,
)

PI = np.pi
angle = st.floats(-PI, PI, allow_nan=False)
vec3 = st.lists(st.floats(-10.0, 10.0, allow_nan=False), min_size=3, max_size=3)
# away from the singular +-90 deg of B (ABC) and theta (RPY), and 0 / pi of theta (ZYZ)
tilt = st.floats(-PI / 2 + 1e-3, PI / 2 - 1e-3, allow_nan=False)
zyz_theta = st.floats(1e-3, PI - 1e-3, allow_nan=False)
SETTINGS = settings(max_examples=150, deadline=None)


def wrap(x: float) -> float:
    """Angle difference folded into [-pi, pi)."""
    return (x + PI) % (2 * PI) - PI


def assert_same_angle(a: float, b: float, tol: float = 1e-9) -> None:
    assert abs(wrap(a - b)) < tol, (a, b)


def assert_rotation(R: np.ndarray) -> None:
    assert R.shape == (3, 3)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


# --------------------------------------------------------------------------
# basic rotations, skew, homogeneous matrices
# --------------------------------------------------------------------------


def test_basic_rotations_turn_the_axes_counterclockwise():
    ex, ey, ez = np.eye(3)
    q = PI / 2
    np.testing.assert_allclose(rot_z(q) @ ex, ey, atol=1e-15)
    np.testing.assert_allclose(rot_x(q) @ ey, ez, atol=1e-15)
    np.testing.assert_allclose(rot_y(q) @ ez, ex, atol=1e-15)
    for R, axis in ((rot_x(0.7), ex), (rot_y(0.7), ey), (rot_z(0.7), ez)):
        np.testing.assert_allclose(R @ axis, axis, atol=1e-15)


@SETTINGS
@given(a=angle, b=angle, c=angle)
def test_every_rotation_is_orthonormal_with_det_one(a, b, c):
    for R in (rot_x(a), rot_y(b), rot_z(c), euler_abc(a, b, c), euler_zyz(a, b, c),
              rpy(a, b, c), angle_axis([a, b, c + 4.0], a)):
        assert_rotation(R)


@SETTINGS
@given(a=angle, b=angle)
def test_basic_rotations_compose_by_adding_angles(a, b):
    # seed 001 §2.1.2: R_{z,a} R_{z,b} = R_{z,a+b}, [R_{z,a}]^-1 = R_{z,-a}
    for rot in (rot_x, rot_y, rot_z):
        np.testing.assert_allclose(rot(a) @ rot(b), rot(a + b), atol=1e-12)
        np.testing.assert_allclose(rot(a).T, rot(-a), atol=1e-15)


@SETTINGS
@given(w=vec3, v=vec3)
def test_skew_is_antisymmetric_and_equals_the_cross_product(w, v):
    S = skew(w)
    np.testing.assert_array_equal(S, -S.T)
    np.testing.assert_allclose(S @ np.array(v), np.cross(w, v), atol=1e-12)
    np.testing.assert_allclose(vee(S), w, atol=0)


@SETTINGS
@given(a=angle, b=angle, c=angle, p=vec3)
def test_inverse_homogeneous_undoes_T_and_matches_matrix_inverse(a, b, c, p):
    T = homogeneous(euler_abc(a, b, c), p)
    Ti = inverse_homogeneous(T)
    np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(T @ Ti, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(Ti, np.linalg.inv(T), atol=1e-12)


def test_homogeneous_maps_points_and_free_vectors_as_seed_000_eq_2_6_2_7():
    R, p = rot_z(0.4) @ rot_x(-1.1), np.array([0.5, -2.0, 3.0])
    T = homogeneous(R, p)
    u = np.array([1.0, 2.0, -0.5])
    np.testing.assert_allclose(T @ np.append(u, 1.0), np.append(R @ u + p, 1.0))  # position
    np.testing.assert_allclose(T @ np.append(u, 0.0), np.append(R @ u, 0.0))  # free vector
    np.testing.assert_array_equal(T[3], [0.0, 0.0, 0.0, 1.0])


def test_homogeneous_composition_is_seed_000_eq_2_9():
    R1, p1 = rot_y(0.3), np.array([1.0, 0.0, 0.0])
    R2, p2 = rot_x(-0.8), np.array([0.0, 2.0, 0.5])
    T13 = homogeneous(R1, p1) @ homogeneous(R2, p2)
    np.testing.assert_allclose(T13, homogeneous(R1 @ R2, R1 @ p2 + p1), atol=1e-15)


# --------------------------------------------------------------------------
# seed 000 Z-Y-X Euler angles A, B, C
# --------------------------------------------------------------------------


@SETTINGS
@given(A=angle, B=angle, C=angle)
def test_euler_abc_is_seed_000_eq_2_12_entry_by_entry(A, B, C):
    cA, sA, cB, sB, cC, sC = np.cos(A), np.sin(A), np.cos(B), np.sin(B), np.cos(C), np.sin(C)
    seed = np.array([
        [cA * cB, -sA * cC - cA * sB * sC, sA * sC - cA * sB * cC],
        [sA * cB, cA * cC - sA * sB * sC, -cA * sC - sA * sB * cC],
        [sB, cB * sC, cB * cC],
    ])
    R = euler_abc(A, B, C)
    for i in range(3):
        for j in range(3):
            assert R[i, j] == pytest.approx(seed[i, j], abs=1e-14), (i, j)


@SETTINGS
@given(A=angle, B=angle, C=angle)
def test_euler_abc_is_intrinsic_zyx_with_negated_b_in_scipy(A, B, C):
    ref = Rotation.from_euler("ZYX", [A, -B, C]).as_matrix()
    np.testing.assert_allclose(euler_abc(A, B, C), ref, atol=1e-12)


@SETTINGS
@given(A=angle, B=tilt, C=angle)
def test_abc_from_matrix_inverts_euler_abc_away_from_gimbal_lock(A, B, C):
    sol = abc_from_matrix(euler_abc(A, B, C))
    assert not sol.singular
    a, b, c = sol
    assert_same_angle(a, A)
    assert b == pytest.approx(B, abs=1e-9)
    assert_same_angle(c, C)


@SETTINGS
@given(A=angle, B=tilt, C=angle)
def test_abc_second_branch_has_cos_b_negative_and_same_matrix(A, B, C):
    R = euler_abc(A, B, C)
    a, b, c = abc_from_matrix(R, branch=-1)
    assert np.cos(b) < 0.0
    np.testing.assert_allclose(euler_abc(a, b, c), R, atol=1e-12)
    assert_same_angle(a, A + PI)
    assert_same_angle(b, PI - B)
    assert_same_angle(c, C + PI)


@SETTINGS
@given(A=angle, C=angle, sign=st.sampled_from([1.0, -1.0]))
def test_abc_from_matrix_reproduces_R_at_gimbal_lock(A, C, sign):
    R = euler_abc(A, sign * PI / 2, C)
    sol = abc_from_matrix(R)
    assert sol.singular
    assert sol.B == sign * PI / 2 and sol.C == 0.0
    np.testing.assert_allclose(euler_abc(*sol), R, atol=1e-12)
    # only A + C (B = +90 deg) or A - C (B = -90 deg) is defined
    assert_same_angle(sol.A + sign * sol.C, A + sign * C)


def test_abc_frames_follow_the_three_steps_of_seed_000_section_2_5():
    A, B, C = 0.7, -0.4, 1.2
    R1, R2, RW = abc_frames(A, B, C)
    z_R = np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(R1[:, 2], z_R, atol=1e-15)  # step 1 about z_R
    np.testing.assert_allclose(R1.T @ R2, rot_y(-B), atol=1e-15)  # step 2: B about -y'
    np.testing.assert_allclose(R2[:, 0], RW[:, 0], atol=1e-15)  # x'' = x_W
    np.testing.assert_allclose(RW, euler_abc(A, B, C), atol=1e-15)
    # x' lies in the plane of z_R and x_W: y' is perpendicular to x_W
    assert abs(R1[:, 1] @ RW[:, 0]) < 1e-15
    # B is the elevation of x_W above the x-y plane of K_R
    assert np.arcsin(RW[2, 0]) == pytest.approx(B)


@SETTINGS
@given(A=angle, B=angle, C=angle)
def test_seed_000_abc_is_seed_001_rpy_with_negated_pitch(A, B, C):
    phi, theta, psi = abc_to_rpy(A, B, C)
    assert (phi, theta, psi) == (A, -B, C)
    np.testing.assert_allclose(rpy(phi, theta, psi), euler_abc(A, B, C), atol=1e-14)
    assert rpy_to_abc(phi, theta, psi) == (A, B, C)


def test_abc_and_rpy_differ_when_the_pitch_sign_is_ignored():
    assert not np.allclose(euler_abc(0.2, 0.5, 0.1), rpy(0.2, 0.5, 0.1))


# --------------------------------------------------------------------------
# seed 001 ZYZ Euler angles
# --------------------------------------------------------------------------


@SETTINGS
@given(phi=angle, theta=angle, psi=angle)
def test_euler_zyz_is_the_seed_001_closed_form(phi, theta, psi):
    cf, sf, ct, st_, cp, sp = (np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta),
                               np.cos(psi), np.sin(psi))
    seed = np.array([
        [cf * ct * cp - sf * sp, -cf * ct * sp - sf * cp, cf * st_],
        [sf * ct * cp + cf * sp, -sf * ct * sp + cf * cp, sf * st_],
        [-st_ * cp, st_ * sp, ct],
    ])
    np.testing.assert_allclose(euler_zyz(phi, theta, psi), seed, atol=1e-14)
    np.testing.assert_allclose(
        euler_zyz(phi, theta, psi), Rotation.from_euler("ZYZ", [phi, theta, psi]).as_matrix(),
        atol=1e-12)


@SETTINGS
@given(phi=angle, theta=zyz_theta, psi=angle)
def test_zyz_from_matrix_inverts_euler_zyz_on_both_branches(phi, theta, psi):
    R = euler_zyz(phi, theta, psi)
    sol = zyz_from_matrix(R)
    assert not sol.singular and 0.0 < sol.theta < PI
    assert_same_angle(sol.phi, phi)
    assert sol.theta == pytest.approx(theta, abs=1e-9)
    assert_same_angle(sol.psi, psi)
    other = zyz_from_matrix(R, branch=-1)
    assert -PI < other.theta < 0.0
    np.testing.assert_allclose(euler_zyz(*other), R, atol=1e-12)
    # the second solution is (phi + pi, -theta, psi + pi)
    assert_same_angle(other.phi, phi + PI)
    assert_same_angle(other.psi, psi + PI)


@SETTINGS
@given(phi=angle, psi=angle, theta=st.sampled_from([0.0, PI]), branch=st.sampled_from([1, -1]))
def test_zyz_from_matrix_reproduces_R_when_r33_is_plus_or_minus_one(phi, psi, theta, branch):
    R = euler_zyz(phi, theta, psi)
    sol = zyz_from_matrix(R, branch=branch)
    assert sol.singular and sol.theta == theta and sol.psi == 0.0
    np.testing.assert_allclose(euler_zyz(*sol), R, atol=1e-12)
    if theta == 0.0:
        assert_same_angle(sol.phi, phi + psi)  # seed: phi + psi = atan2(r21, r11)
    else:
        assert_same_angle(sol.phi, phi - psi)


def test_zyz_frames_turn_about_z0_then_ya_then_zb():
    phi, theta, psi = 0.3, 1.1, -0.6
    R1, R2, RW = zyz_frames(phi, theta, psi)
    np.testing.assert_allclose(R1, rot_z(phi), atol=1e-15)
    np.testing.assert_allclose(R2[:, 1], R1[:, 1], atol=1e-15)  # second turn about y_a
    np.testing.assert_allclose(RW[:, 2], R2[:, 2], atol=1e-15)  # third turn about z_b
    np.testing.assert_allclose(RW, euler_zyz(phi, theta, psi), atol=1e-15)


# --------------------------------------------------------------------------
# seed 001 roll, pitch, yaw
# --------------------------------------------------------------------------


@SETTINGS
@given(phi=angle, theta=angle, psi=angle)
def test_rpy_is_the_seed_001_closed_form(phi, theta, psi):
    cf, sf, ct, st_, cp, sp = (np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta),
                               np.cos(psi), np.sin(psi))
    seed = np.array([
        [cf * ct, -sf * cp + cf * st_ * sp, sf * sp + cf * st_ * cp],
        [sf * ct, cf * cp + sf * st_ * sp, -cf * sp + sf * st_ * cp],
        [-st_, ct * sp, ct * cp],
    ])
    np.testing.assert_allclose(rpy(phi, theta, psi), seed, atol=1e-14)
    # fixed (extrinsic) x, y, z turns by psi, theta, phi
    ref = Rotation.from_euler("xyz", [psi, theta, phi]).as_matrix()
    np.testing.assert_allclose(rpy(phi, theta, psi), ref, atol=1e-12)


@SETTINGS
@given(phi=angle, theta=tilt, psi=angle)
def test_rpy_from_matrix_inverts_rpy_on_both_branches(phi, theta, psi):
    R = rpy(phi, theta, psi)
    sol = rpy_from_matrix(R)
    assert not sol.singular
    assert_same_angle(sol.phi, phi)
    assert sol.theta == pytest.approx(theta, abs=1e-9)
    assert_same_angle(sol.psi, psi)
    other = rpy_from_matrix(R, branch=-1)
    assert np.cos(other.theta) < 0.0
    np.testing.assert_allclose(rpy(*other), R, atol=1e-12)


@SETTINGS
@given(phi=angle, psi=angle, sign=st.sampled_from([1.0, -1.0]))
def test_rpy_from_matrix_reproduces_R_at_cos_theta_zero(phi, psi, sign):
    R = rpy(phi, sign * PI / 2, psi)
    sol = rpy_from_matrix(R)
    assert sol.singular and sol.theta == sign * PI / 2 and sol.psi == 0.0
    np.testing.assert_allclose(rpy(*sol), R, atol=1e-12)
    assert_same_angle(sol.phi - sign * sol.psi, phi - sign * psi)


def test_rpy_frames_turn_about_fixed_axes_or_equivalently_current_axes():
    phi, theta, psi = 0.5, -0.7, 1.3
    F1, F2, FW = rpy_frames(phi, theta, psi)
    np.testing.assert_allclose(F1, rot_x(psi), atol=1e-15)  # roll about fixed x
    np.testing.assert_allclose(F2 @ F1.T, rot_y(theta), atol=1e-15)  # pitch about fixed y
    np.testing.assert_allclose(FW @ F2.T, rot_z(phi), atol=1e-15)  # yaw about fixed z
    C1, C2, CW = rpy_frames(phi, theta, psi, axes="current")
    np.testing.assert_allclose(C1, rot_z(phi), atol=1e-15)  # yaw about z
    np.testing.assert_allclose(C1.T @ C2, rot_y(theta), atol=1e-15)  # pitch about y'
    np.testing.assert_allclose(C2.T @ CW, rot_x(psi), atol=1e-15)  # roll about x''
    np.testing.assert_allclose(FW, CW, atol=1e-15)
    np.testing.assert_allclose(FW, rpy(phi, theta, psi), atol=1e-15)
    with pytest.raises(ValueError, match="axes"):
        rpy_frames(phi, theta, psi, axes="moving")


# --------------------------------------------------------------------------
# angle-axis (Rodrigues)
# --------------------------------------------------------------------------


@SETTINGS
@given(k=vec3, theta=angle)
def test_rodrigues_matches_seed_001_change_of_coordinates_and_scipy(k, theta):
    k = np.array(k)
    if np.linalg.norm(k) < 1e-3:
        k = k + np.array([0.0, 0.0, 1.0])
    u = k / np.linalg.norm(k)
    R = angle_axis(k, theta)
    # seed 001 §2.1.4: R = Rbar Rz(theta) Rbar^-1, Rbar = Rz(alpha) Ry(beta)
    alpha = np.arctan2(u[1], u[0])
    beta = np.arctan2(np.hypot(u[0], u[1]), u[2])
    Rbar = rot_z(alpha) @ rot_y(beta)
    np.testing.assert_allclose(R, Rbar @ rot_z(theta) @ Rbar.T, atol=1e-12)
    np.testing.assert_allclose(R, Rotation.from_rotvec(theta * u).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(R @ u, u, atol=1e-12)  # the axis stays put


def test_rodrigues_about_z_is_the_basic_rotation():
    np.testing.assert_allclose(angle_axis([0.0, 0.0, 1.0], 0.9), rot_z(0.9), atol=1e-15)
    with pytest.raises(ValueError, match="non-zero"):
        angle_axis([0.0, 0.0, 0.0], 1.0)


def _random_axis(rng: np.random.Generator) -> np.ndarray:
    k = rng.normal(size=3)
    return k / np.linalg.norm(k)


@pytest.mark.parametrize(
    "theta", [1e-13, 1e-10, 1e-6, 1e-3, 0.5, 1.5, 2.5, PI - 1e-3, PI - 1e-6, PI - 1e-10,
              PI - 1e-13])
def test_angle_axis_from_matrix_round_trips_including_near_zero_and_pi(theta):
    rng = np.random.default_rng(int(theta * 1e6) % 1000)
    for _ in range(20):
        k = _random_axis(rng)
        R = angle_axis(k, theta)
        sol = angle_axis_from_matrix(R)
        np.testing.assert_allclose(angle_axis(*sol), R, atol=1e-12)
        assert sol.theta == pytest.approx(theta, rel=1e-9, abs=1e-12)
        assert sol.singular == (np.sin(theta) < 1e-12)
        assert np.linalg.norm(sol.k) == pytest.approx(1.0)
        if not sol.singular:
            # the axis itself is well defined once R - R^T or R + R^T carries it
            np.testing.assert_allclose(sol.k, k, atol=max(1e-9, 1e-15 / theta))


def test_angle_axis_from_matrix_at_zero_rotation_returns_z_and_flag():
    sol = angle_axis_from_matrix(np.eye(3))
    assert sol.singular and sol.theta == 0.0
    np.testing.assert_array_equal(sol.k, [0.0, 0.0, 1.0])


@pytest.mark.parametrize("k", [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [1.0, 2.0, -2.0],
                               [-0.3, 0.1, 0.9]])
def test_angle_axis_from_matrix_at_half_turn_reads_axis_from_symmetric_part(k):
    k = np.array(k) / np.linalg.norm(k)
    R = angle_axis(k, PI)
    assert np.abs(R - R.T).max() < 1e-15  # R - R^T vanishes: no axis there
    sol = angle_axis_from_matrix(R)
    assert sol.singular and sol.theta == PI
    np.testing.assert_allclose(angle_axis(*sol), R, atol=1e-12)
    np.testing.assert_allclose(np.abs(sol.k @ k), 1.0, atol=1e-12)  # +-k
    assert sol.k[np.argmax(np.abs(sol.k))] > 0.0


@SETTINGS
@given(A=angle, B=angle, C=angle)
def test_angle_axis_from_matrix_agrees_with_scipy_rotvec(A, B, C):
    R = euler_abc(A, B, C)
    k, theta = angle_axis_from_matrix(R)
    ref = Rotation.from_matrix(R).as_rotvec()
    if 1e-6 < theta < PI - 1e-6:
        np.testing.assert_allclose(theta * k, ref, atol=1e-9)
    assert theta == pytest.approx(np.linalg.norm(ref), abs=1e-9)


def test_unpacking_gives_the_angles_only_and_keeps_the_flag():
    sol = abc_from_matrix(euler_abc(0.1, PI / 2, 0.2))
    A, B, C = sol
    assert (A, B, C) == (sol.A, sol.B, sol.C) and sol.singular
    assert len(tuple(zyz_from_matrix(np.eye(3)))) == 3
    assert len(tuple(angle_axis_from_matrix(np.eye(3)))) == 2


def test_invalid_branch_is_refused():
    for f in (abc_from_matrix, zyz_from_matrix, rpy_from_matrix):
        with pytest.raises(ValueError, match="branch"):
            f(np.eye(3), branch=2)


def test_quaternion_is_half_angle_and_axis_as_scipy_has_it():
    """(cos(theta/2), sin(theta/2) k) with w >= 0, against scipy, also at half turns."""
    rng = np.random.default_rng(12)
    for _ in range(200):
        k = rng.normal(size=3)
        k /= np.linalg.norm(k)
        theta = rng.choice([rng.uniform(0.0, np.pi), np.pi])
        q = quaternion_from_matrix(angle_axis(k, theta))
        np.testing.assert_allclose(q, [np.cos(theta / 2), *(np.sin(theta / 2) * k)],
                                   atol=1e-12)
        ref = Rotation.from_rotvec(theta * k).as_quat()[[3, 0, 1, 2]]
        assert min(np.abs(q - ref).max(), np.abs(q + ref).max()) < 1e-12
