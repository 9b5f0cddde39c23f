"""Placing DH frames (app.arm.dh_frames): LABS.md §5 dh-kinematics item 1.

Every catalogue robot's own frames satisfy DH1 and DH2 and give its DH table
back; frames proposed from the joint axes alone make a DH model whose joint
axes coincide with the robot's at every configuration.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import dh_matrix, frames
from app.arm.dh_frames import check_dh_frame, frame_from_axes, propose_dh_frame
from app.arm.ik import wrap_angle
from app.arm.robot import Link, Robot
from app.arm.rotations import homogeneous, rot_z


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(13)


def random_q(robot, rng):
    lo, hi = robot.q_limits
    return rng.uniform(lo, hi)


def test_the_robots_own_frames_pass_and_give_the_dh_table_back(robot, rng):
    """Seed 001 §2.2.2: DH1, DH2 hold for frames built from a DH table; the read-off
    (theta_i, d_i, a_i, alpha_i) is the table at q and its DH matrix is A_i."""
    for _ in range(3):
        q = random_q(robot, rng)
        F = frames(robot, q)
        table = robot.dh_table(q)
        for i in range(1, robot.n + 1):
            c = check_dh_frame(F[i - 1], F[i])
            assert c.ok and c.dh1 and c.dh2 and c.message == "", (i, c.message)
            theta, d, a, alpha = c.params
            ref = table[i - 1]
            assert wrap_angle(theta - ref[0]) == pytest.approx(0.0, abs=1e-9)
            assert wrap_angle(alpha - ref[3]) == pytest.approx(0.0, abs=1e-9)
            np.testing.assert_allclose([d, a], ref[1:3], atol=1e-9)
            np.testing.assert_allclose(dh_matrix(*c.params), np.linalg.inv(F[i - 1]) @ F[i],
                                       atol=1e-9)


def test_a_turned_x_axis_or_a_shifted_origin_violate_the_conditions(catalogue, rng):
    arm = catalogue("articulated-6r")
    F = frames(arm, random_q(arm, rng))
    for i in range(1, 7):
        prev, Ti = F[i - 1], F[i]
        # shifted along the common normal of x_i and z_{i-1}: DH2 fails by exactly that much
        n = np.cross(Ti[:3, 0], prev[:3, 2])
        shifted = Ti.copy()
        shifted[:3, 3] += 0.05 * n / np.linalg.norm(n)
        c = check_dh_frame(prev, shifted)
        assert c.dh1 and not c.dh2 and c.distance == pytest.approx(0.05, abs=1e-12)
        assert "DH2 violated" in c.message and c.params is None
        # x_i turned about z_i by 20 deg: DH1 fails unless z_i is parallel to z_{i-1}
        turned = Ti.copy()
        turned[:3, :3] = Ti[:3, :3] @ rot_z(np.radians(20.0))
        c = check_dh_frame(prev, turned)
        if abs(prev[:3, 2] @ Ti[:3, 2]) < 0.999:
            assert not c.dh1 and "DH1 violated" in c.message and not c.ok


def test_parallel_axes_leave_the_origin_free_along_z_i(catalogue):
    """Seed 001 §2.2.2 (b): for parallel z axes any common perpendicular will do: o_i
    shifted along z_i keeps DH1 and DH2; only d_i changes."""
    arm = catalogue("planar-2r")
    F = frames(arm, [0.4, -0.7])
    moved = F[2].copy()
    moved[:3, 3] += 0.1 * F[2][:3, 2]
    c = check_dh_frame(F[1], moved)
    assert c.ok and c.params[1] == pytest.approx(0.1) and c.params[2] == pytest.approx(0.4)


def test_frames_proposed_from_the_joint_axes_make_an_equivalent_dh_model(robot, rng):
    """The procedure's frames, placed on the robot's joint axes at one q, pass the check;
    the DH model read from them has the robot's joint axes (as lines) at every other q."""
    q = random_q(robot, rng)
    F = frames(robot, q)
    placed = [F[0]]
    links = []
    for i in range(1, robot.n + 1):
        T = propose_dh_frame(placed[-1], F[i][:3, 3], F[i][:3, 2])
        c = check_dh_frame(placed[-1], T)
        assert c.ok, c.message
        np.testing.assert_allclose(np.cross(T[:3, 2], F[i][:3, 2]), 0.0, atol=1e-9)
        assert np.linalg.norm(np.cross(T[:3, 3] - F[i][:3, 3], F[i][:3, 2])) < 1e-9
        theta, d, a, alpha = c.params
        lk = robot.links[i - 1]
        if lk.kind == "R":
            links.append(Link("R", theta=theta - q[i - 1], d=d, a=a, alpha=alpha))
        else:
            links.append(Link("P", theta=theta, d=d - q[i - 1], a=a, alpha=alpha))
        placed.append(T)
    model = Robot(name="proposed", links=tuple(links))
    for _ in range(3):
        q2 = random_q(robot, rng)
        G, H = frames(robot, q2), frames(model, q2)
        for i in range(robot.n):   # joint axes z_0 .. z_{n-1} coincide as lines
            np.testing.assert_allclose(np.cross(G[i][:3, 2], H[i][:3, 2]), 0.0, atol=1e-9)
            gap = H[i][:3, 3] - G[i][:3, 3]
            assert np.linalg.norm(np.cross(gap, G[i][:3, 2])) < 1e-9


def test_proposal_cases_skew_parallel_intersecting_collinear():
    base = np.eye(4)
    skew = propose_dh_frame(base, [0.5, 0.0, 0.2], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(skew[:3, 3], [0.5, 0.0, 0.2])        # foot of the normal
    np.testing.assert_allclose(skew[:3, 0], [1.0, 0.0, 0.0])        # from z_0 to z_1
    par = propose_dh_frame(base, [0.3, 0.4, 0.7], [0.0, 0.0, -1.0])
    np.testing.assert_allclose(par[:3, 3], [0.3, 0.4, 0.0])         # d = 0
    np.testing.assert_allclose(par[:3, 0], [0.6, 0.8, 0.0])
    hit = propose_dh_frame(base, [1.0, 0.0, 0.5], [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(hit[:3, 3], [0.0, 0.0, 0.5], atol=1e-15)
    np.testing.assert_allclose(hit[:3, 0], np.cross([0, 0, 1.0], [-1.0, 0, 0]))
    turned = homogeneous(rot_z(0.3), [0.0, 0.0, 0.0])
    same = propose_dh_frame(turned, [0.0, 0.0, 0.9], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(same[:3, :3], turned[:3, :3], atol=1e-15)   # x_i = x_{i-1}
    for T in (skew, par, hit):
        assert check_dh_frame(base, T).ok


def test_bad_frames_are_refused():
    with pytest.raises(ValueError, match="perpendicular"):
        frame_from_axes([0, 0, 0], [0, 0, 1], [0, 1, 1])
    with pytest.raises(ValueError, match=r"\(4, 4\) homogeneous frame"):
        check_dh_frame(np.eye(3), np.eye(4))
    with pytest.raises(ValueError, match="orthonormal"):
        check_dh_frame(np.eye(4), np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="non-zero"):
        propose_dh_frame(np.eye(4), [0, 0, 0], [0, 0, 0])
