"""Forward kinematics (app.arm.dh) against the seeds' printed matrices and Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from app.arm.dh import (
    dh_matrix,
    fkine,
    fkine_fast,
    frames,
    frames_fast,
    link_transform,
    world_frames,
)
from app.arm.robot import Robot
from app.robots import names
from app.robots.pinocchio_model import build_model

RNG = np.random.default_rng(20240611)


def random_q(robot: Robot, rng: np.random.Generator = RNG) -> np.ndarray:
    lo, hi = robot.q_limits
    return rng.uniform(lo, hi)


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    T = np.eye(4)
    i, j = {"x": (1, 2), "z": (0, 1)}[axis]
    T[i, i], T[i, j], T[j, i], T[j, j] = c, -s, s, c
    return T


def trans(axis: str, dist: float) -> np.ndarray:
    T = np.eye(4)
    T["xyz".index(axis), 3] = dist
    return T


def test_dh_matrix_is_rot_z_trans_z_trans_x_rot_x():
    """Seed 001 §2.2.2: A_i = Rot(z, theta) Trans(z, d) Trans(x, a) Rot(x, alpha)."""
    for theta, d, a, alpha in RNG.uniform(-3, 3, size=(20, 4)):
        expected = rot("z", theta) @ trans("z", d) @ trans("x", a) @ rot("x", alpha)
        np.testing.assert_allclose(dh_matrix(theta, d, a, alpha), expected, atol=1e-15)


def test_fig_3_4_fkine_is_the_printed_product_T_0_2(catalogue):
    """Seed 000 Fig. 3.4: T_0_2 printed in C_i, S_i, h1, h2 (catalogue planar-2r)."""
    robot = catalogue("planar-2r")
    h1, h2 = robot.links[0].a, robot.links[1].a
    for q1, q2 in [robot.pose("fig-3.4"), *RNG.uniform(-np.pi, np.pi, size=(20, 2))]:
        C1, S1, C2, S2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
        printed = np.array([
            [C1 * C2 - S1 * S2, -(C1 * S2 + S1 * C2), 0, h2 * (C1 * C2 - S1 * S2) + h1 * C1],
            [S1 * C2 + C1 * S2, -S1 * S2 + C1 * C2, 0, h2 * (S1 * C2 + C1 * S2) + h1 * S1],
            [0, 0, 1, 0],
            [0, 0, 0, 1]])
        np.testing.assert_allclose(fkine(robot, [q1, q2]), printed, atol=1e-15)


def test_fig_3_4_link_matrices_are_the_printed_A1_A2(catalogue):
    """Seed 000 Fig. 3.4: T_0_1 and T_1_2 printed with h1, h2."""
    robot = catalogue("planar-2r")
    q1, q2 = 0.7, -1.2
    for lk, qi in zip(robot.links, (q1, q2), strict=True):
        c, s, h = np.cos(qi), np.sin(qi), lk.a
        printed = np.array([[c, -s, 0, h * c], [s, c, 0, h * s], [0, 0, 1, 0], [0, 0, 0, 1]])
        np.testing.assert_allclose(link_transform(lk, qi), printed, atol=1e-15)


def test_cylindrical_fkine_is_A1_A2_A3_of_seed_001(catalogue):
    """Seed 001 §2.2.3: A_1, A_2 (alpha = -pi/2), A_3 written out; T_3^0 = A_1 A_2 A_3."""
    robot = catalogue("cylindrical-3")
    d1 = robot.links[0].d
    for theta1, d2, d3 in [(0.3, 0.4, 0.5), (-2.0, 0.15, 0.75), (3.0, 0.8, 0.3)]:
        c, s = np.cos(theta1), np.sin(theta1)
        A1 = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, d1], [0, 0, 0, 1]])
        A2 = np.array([[1, 0, 0, 0],
                       [0, np.cos(-np.pi / 2), -np.sin(-np.pi / 2), 0],
                       [0, np.sin(-np.pi / 2), np.cos(-np.pi / 2), d2],
                       [0, 0, 0, 1]])
        A3 = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d3], [0, 0, 0, 1]])
        np.testing.assert_allclose(fkine(robot, [theta1, d2, d3]), A1 @ A2 @ A3, atol=1e-15)
        # The arm reaches d3 horizontally along y_1 = (-s, c, 0) at height d1 + d2.
        np.testing.assert_allclose(fkine(robot, [theta1, d2, d3])[:3, 3],
                                   [-s * d3, c * d3, d1 + d2], atol=1e-15)


def test_fkine_and_frames_are_the_product_of_link_transforms(random_robot):
    """Seed 000 eq. (3.3) / (2.10b): T_0_i = A_1 ... A_i for every i."""
    for _ in range(10):
        q = random_q(random_robot)
        T = np.eye(4)
        expected = [T]
        for lk, qi in zip(random_robot.links, q, strict=True):
            T = T @ dh_matrix(*lk.dh(qi))
            expected.append(T)
        F = frames(random_robot, q)
        assert F.shape == (random_robot.n + 1, 4, 4)
        np.testing.assert_allclose(F, np.array(expected), atol=1e-14)
        np.testing.assert_allclose(fkine(random_robot, q), expected[-1], atol=1e-14)


def test_fast_forms_are_the_product_of_link_transforms(random_robot):
    """`fkine_fast`, `frames_fast` (the float recursion of seed 001 §2.2.1, for the hot
    callers) equal the readable product (3.3) to rounding: another order of summation."""
    for _ in range(10):
        q = random_q(random_robot)
        np.testing.assert_allclose(frames_fast(random_robot, q), frames(random_robot, q),
                                   rtol=0, atol=1e-14)
        np.testing.assert_allclose(fkine_fast(random_robot, q), fkine(random_robot, q),
                                   rtol=0, atol=1e-14)


@pytest.mark.parametrize("name", names())
def test_fkine_of_every_frame_matches_pinocchio(name, catalogue):
    """Every DH frame K_i equals Pinocchio's placement of frame "Ki" (independent engine)."""
    robot = catalogue(name)
    model = build_model(robot)
    data = model.createData()
    for _ in range(10):
        q = random_q(robot)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        F = frames(robot, q)
        for i in range(robot.n + 1):
            np.testing.assert_allclose(F[i], data.oMf[model.getFrameId(f"K{i}")].homogeneous,
                                       atol=1e-12, err_msg=f"{name} frame K{i}")


@pytest.mark.parametrize("name", names())
def test_frames_are_rigid_motions(name, catalogue):
    """Each T_0_i is in SE(3): orthonormal rotation with det +1, last row (0, 0, 0, 1)."""
    robot = catalogue(name)
    for _ in range(10):
        for T in frames(robot, random_q(robot)):
            R = T[:3, :3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
            assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
            np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


@pytest.mark.parametrize("name", names())
def test_world_frames_put_the_base_at_T_w_0(name, catalogue):
    robot = catalogue(name)
    q = random_q(robot)
    W = world_frames(robot, q)
    np.testing.assert_allclose(W[0], robot.T_w_0, atol=1e-15)
    np.testing.assert_allclose(W, robot.T_w_0 @ frames(robot, q), atol=1e-15)


def test_fkine_follows_an_edited_dh_table_immediately():
    """The dh-kinematics lab rebuilds the robot on a slider move: no stale cached DH data."""
    robot = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    assert fkine(robot, [0.0, 0.0])[0, 3] == pytest.approx(1.5)
    longer = robot.with_link(1, a=0.8)
    assert fkine(longer, [0.0, 0.0])[0, 3] == pytest.approx(1.8)
    assert fkine(robot, [0.0, 0.0])[0, 3] == pytest.approx(1.5)
    twisted = robot.with_link(0, alpha=np.pi / 2, d=0.3)
    np.testing.assert_allclose(fkine(twisted, [0.0, np.pi / 2])[:3, 3], [1.0, 0.0, 0.8],
                               atol=1e-15)


def test_prismatic_joint_adds_to_d_and_revolute_to_theta():
    """Seed 000 §3.3.3: q_i = theta_i (revolute) or d_i (prismatic), offsets add."""
    robot = Robot.from_dh([[0.2, 0.1, 0.3, 0.0], [0.0, 0.4, 0.0, 0.0]], kinds="RP")
    q = np.array([0.5, 0.25])
    expected = dh_matrix(0.7, 0.1, 0.3, 0.0) @ dh_matrix(0.0, 0.65, 0.0, 0.0)
    np.testing.assert_allclose(fkine(robot, q), expected, atol=1e-15)


def test_wrong_number_of_joint_values_is_a_clear_error():
    robot = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]], name="two")
    with pytest.raises(ValueError, match="two has 2 joints, got q of length 3"):
        fkine(robot, [0.0, 0.0, 0.0])
