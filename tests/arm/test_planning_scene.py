"""The 2R arm as segments and its clearance (seed 001 §4.1.2): forward kinematics against
app.arm.dh, the analytic clearance gradient against finite differences, QO membership."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import frames
from app.arm.planning.arm2r import Arm2R
from app.arm.planning.geometry import Box, Disc, segment_gap
from app.arm.planning.scene import CollisionError, PlanningScene
from app.arm.robot import Robot
from app.robots import load

RNG = np.random.default_rng(7)
SCENES = {
    "discs": (Disc((0.45, 0.35), 0.08), Disc((-0.4, 0.5), 0.08), Disc((0.0, -0.6), 0.08)),
    "boxes": (Box((0.45, 0.35), (0.08, 0.08)), Box((-0.4, 0.5), (0.12, 0.05), 0.5),
              Box((0.0, -0.6), (0.2, 0.08), -0.3)),
}


def test_link_segments_are_the_dh_frames_of_planar_2r():
    robot = load("planar-2r")
    arm = Arm2R.from_robot(robot)
    q = RNG.uniform(-np.pi, np.pi, (50, 2))
    joints = arm.joints(q)
    for qi, p in zip(q, joints, strict=True):
        np.testing.assert_allclose(p, frames(robot, qi)[:, :2, 3], atol=1e-14)
    seg = arm.segments(q)
    np.testing.assert_array_equal(seg[:, 0, 1], joints[:, 1])      # link 1 ends at the elbow
    np.testing.assert_array_equal(seg[:, 1, 0], joints[:, 1])      # where link 2 starts


def test_from_robot_reads_lengths_and_the_160_degree_limit():
    arm = Arm2R.from_robot(load("planar-2r"), limits=True)
    assert (arm.a1, arm.a2) == (0.5, 0.4)
    assert arm.limits[1] == pytest.approx((-np.radians(160.0), np.radians(160.0)))
    assert arm.in_limits(np.radians([[179.0, 159.0], [0.0, -161.0]])).tolist() == [True, False]


def test_from_robot_refuses_a_non_planar_chain():
    twisted = Robot.from_dh([[0, 0, 0.5, np.pi / 2], [0, 0, 0.4, 0]])
    with pytest.raises(ValueError, match="link 1 has alpha"):
        Arm2R.from_robot(twisted)
    with pytest.raises(ValueError, match="two revolute joints"):
        Arm2R.from_robot(Robot.from_dh([[0, 0, 0.5, 0]]))


def test_point_jacobian_equals_finite_differences_of_the_point():
    arm = Arm2R(0.5, 0.4)
    h = 1e-6
    for _ in range(20):
        q = RNG.uniform(-np.pi, np.pi, 2)
        for link, s in ((1, 0.3), (2, 0.25)):
            def point(q, link=link, s=s):
                p = arm.joints(q)
                u = (p[link] - p[link - 1]) / (arm.a1 if link == 1 else arm.a2)
                return p[link - 1] + s * u
            J = arm.point_jacobian(q, link, s)
            fd = np.column_stack([(point(q + h * e) - point(q - h * e)) / (2 * h)
                                  for e in np.eye(2)])
            np.testing.assert_allclose(J, fd, atol=1e-8)


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("thickness", [0.0, 0.03])
def test_clearance_gradient_equals_finite_differences(name, thickness):
    scene = PlanningScene(Arm2R(0.5, 0.4, thickness), SCENES[name])
    q = RNG.uniform(-np.pi, np.pi, (400, 2))
    rho, grad = scene.distance_gradients(q)
    h = 1e-7
    fd = np.stack([(scene.distances(q + h * e) - scene.distances(q - h * e)) / (2 * h)
                   for e in np.eye(2)], axis=-1)                  # (400, 3, 2)
    # away from contact and from the kinks where the nearest link switches
    seg = scene.arm.segments(q)
    link_gap = np.stack([np.abs(segment_gap(seg[:, 0, 0], seg[:, 0, 1], o)
                                - segment_gap(seg[:, 1, 0], seg[:, 1, 1], o))
                         for o in scene.obstacles], axis=-1)
    smooth = (rho > 1e-3) & (link_gap > 1e-4)
    assert smooth.sum() > 300
    np.testing.assert_allclose(grad[smooth], fd[smooth], atol=2e-6)
    np.testing.assert_allclose(rho, scene.distances(q), atol=1e-15)


def test_clearance_is_the_smallest_obstacle_distance_and_inf_without_obstacles():
    scene = PlanningScene(Arm2R(0.5, 0.4), SCENES["discs"])
    q = RNG.uniform(-np.pi, np.pi, (100, 2))
    np.testing.assert_array_equal(scene.clearance(q), scene.distances(q).min(axis=-1))
    empty = PlanningScene(Arm2R(0.5, 0.4))
    assert np.all(np.isinf(empty.clearance(q))) and not empty.in_collision(q).any()
    assert empty.distances(q).shape == (100, 0)


def test_thickness_turns_links_into_capsules():
    # link 1 along x_0; a disc 0.05 m above it, radius 0.03: the gap is 0.02 m
    disc = Disc((0.25, 0.08), 0.03)
    q = np.zeros(2)
    assert PlanningScene(Arm2R(0.5, 0.4), (disc,)).clearance(q) == pytest.approx(0.05)
    assert PlanningScene(Arm2R(0.5, 0.4, 0.06), (disc,)).clearance(q) == pytest.approx(0.02)
    assert PlanningScene(Arm2R(0.5, 0.4, 0.1), (disc,)).in_collision(q)


def test_outside_the_joint_ranges_counts_as_qo():
    arm = Arm2R(0.5, 0.4, limits=((-np.pi, np.pi), (-np.radians(160), np.radians(160))))
    scene = PlanningScene(arm)
    assert scene.in_collision(np.radians([[0.0, 170.0], [0.0, 150.0]])).tolist() == [True, False]
    with pytest.raises(CollisionError, match=r"goal q_f = \(0, 170\) deg .* the joint limits"):
        scene.require_free(np.radians([0.0, 170.0]), "goal q_f")


def test_a_start_in_collision_is_refused_naming_start_and_obstacle():
    scene = PlanningScene(Arm2R(0.5, 0.4), SCENES["discs"])
    q = np.radians([37.9, 0.0])                  # link 1 points at the first disc
    with pytest.raises(CollisionError, match=r"start q_s = \(37.9, 0\) deg is in collision "
                                             r"with obstacle 1 \(disc at \(0.45, 0.35\) m"):
        scene.require_free(q, "start q_s")
    with pytest.raises(ValueError, match="start q_s must be a finite configuration"):
        scene.require_free([0.0, np.nan], "start q_s")


def test_bad_arms_are_refused_with_a_message():
    with pytest.raises(ValueError, match="link length a2 must be > 0"):
        Arm2R(0.5, 0.0)
    with pytest.raises(ValueError, match="link thickness must be >= 0"):
        Arm2R(0.5, 0.4, -0.01)
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 2\)"):
        Arm2R(0.5, 0.4).joints([0.0, 0.0, 0.0])
