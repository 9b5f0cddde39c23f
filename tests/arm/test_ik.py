"""Inverse kinematics (app.arm.ik): every solution is checked by forward kinematics.

CLIK start set (documented, used by the convergence tests): every named pose
of the robot ("zero" plus its catalogue poses, e.g. home/ready/stretched) and
10 random starts drawn uniformly within the joint limits with
np.random.default_rng(seed), seed = 0..9. Targets: T_0_n = fkine(q_t) with
q_t uniform within the limits, rng seeds 100..104.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import fkine, frames
from app.arm.ik import (
    StructureError,
    UnreachableError,
    clik,
    ik_articulated,
    ik_planar_2r,
    ik_planar_2r_robot,
    wrap_angle,
)
from app.arm.robot import Robot
from app.robots import names


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(11)


def tip_2r(t1: float, t2: float, a1: float, a2: float) -> np.ndarray:
    """Seed 001 §1.4.1: x = a1 c1 + a2 c12, y = a1 s1 + a2 s12 (independent of app.arm.dh)."""
    return np.array([a1 * np.cos(t1) + a2 * np.cos(t1 + t2),
                     a1 * np.sin(t1) + a2 * np.sin(t1 + t2)])


def min_angle_distance(solutions: np.ndarray, q: np.ndarray) -> float:
    return float(np.abs(wrap_angle(solutions - q)).max(axis=1).min())


# -- planar elbow ------------------------------------------------------------------


def test_planar_2r_both_solutions_reach_the_target(rng):
    """Seed 001 §1.4.2: D = cos(theta2), theta1 = atan2(y, x) - atan2(a2 s2, a1 + a2 c2)."""
    a1, a2 = 0.7, 0.4
    for _ in range(200):
        r, phi = rng.uniform(a1 - a2 + 1e-3, a1 + a2 - 1e-3), rng.uniform(-np.pi, np.pi)
        x, y = r * np.cos(phi), r * np.sin(phi)
        sol = ik_planar_2r(x, y, a1, a2)
        assert len(sol) == 2 and sol.branches == (("up",), ("down",))
        for t1, t2 in sol.q:
            np.testing.assert_allclose(tip_2r(t1, t2, a1, a2), [x, y], atol=1e-12)
        # the two solutions are mirror images: theta2 of opposite sign
        assert sol.q[0, 1] == pytest.approx(-sol.q[1, 1], abs=1e-12)


def test_planar_2r_elbow_up_lies_left_of_the_base_to_tip_ray(rng):
    """"up" = elbow on the counter-clockwise side of the ray base -> tip (above it for +x)."""
    a1, a2 = 0.5, 0.4
    for _ in range(50):
        x, y = rng.uniform(-0.6, 0.6, 2)
        if not 0.11 < np.hypot(x, y) < 0.89:
            continue
        sol = ik_planar_2r(x, y, a1, a2)
        for (t1, _), (label,) in zip(sol.q, sol.branches, strict=True):
            elbow = a1 * np.array([np.cos(t1), np.sin(t1)])
            side = x * elbow[1] - y * elbow[0]   # z of (tip x elbow)
            assert (side > 0) == (label == "up")
    sol = ik_planar_2r(0.9 * np.cos(0.1), 0.0, a1, a2)
    assert np.sin(sol.q[0, 0]) > 0   # tip on +x_0: the "up" elbow is above the x_0 axis


def test_planar_2r_boundary_has_one_flagged_solution():
    """|D| = 1: stretched (r = a1 + a2) or folded (r = |a1 - a2|), one solution each."""
    stretched = ik_planar_2r(0.0, 1.5, 1.0, 0.5)
    assert len(stretched) == 1 and stretched.singular == (("elbow",),)
    np.testing.assert_allclose(stretched.q, [[np.pi / 2, 0.0]], atol=1e-12)
    folded = ik_planar_2r(-0.5, 0.0, 1.0, 0.5)
    assert len(folded) == 1 and folded.branches == (("folded",),)
    np.testing.assert_allclose(tip_2r(*folded.q[0], 1.0, 0.5), [-0.5, 0.0], atol=1e-12)
    base = ik_planar_2r(0.0, 0.0, 0.5, 0.5, theta1_free=0.3)
    assert base.singular == (("elbow", "base"),)
    np.testing.assert_allclose(base.q, [[0.3, np.pi]], atol=1e-12)


@pytest.mark.parametrize("x, y", [(1.6, 0.0), (0.0, -0.49), (1.2, 1.2)])
def test_planar_2r_unreachable_target_is_a_clear_error(x, y):
    with pytest.raises(UnreachableError, match=r"outside the workspace 0.5 m <= r <= 1.5 m"):
        ik_planar_2r(x, y, 1.0, 0.5)


def test_planar_2r_robot_finds_the_joint_vector_that_made_the_pose(rng, catalogue):
    robot = catalogue("planar-2r")
    lo, hi = robot.q_limits
    for _ in range(100):
        q = rng.uniform(lo, hi)
        T = fkine(robot, q)
        by_position = ik_planar_2r_robot(robot, T[:3, 3])
        assert len(by_position) == 2 and min_angle_distance(by_position.q, q) < 1e-9
        for qi in by_position.q:
            np.testing.assert_allclose(fkine(robot, qi)[:3, 3], T[:3, 3], atol=1e-12)
        by_pose = ik_planar_2r_robot(robot, T)    # the orientation picks the elbow
        assert len(by_pose) == 1 and min_angle_distance(by_pose.q, q) < 1e-9


def test_planar_2r_robot_honours_theta_offsets_and_rejects_other_structures(catalogue):
    shifted = Robot.from_dh([[0.4, 0.1, 0.5, 0.0], [-0.2, 0.05, 0.4, 0.0]])
    q = np.array([0.3, 1.1])
    T = fkine(shifted, q)
    assert min_angle_distance(ik_planar_2r_robot(shifted, T).q, q) < 1e-12
    off_plane = T[:3, 3] + [0.0, 0.0, 0.1]
    with pytest.raises(UnreachableError, match="moves in the plane z_0 = 0.15 m"):
        ik_planar_2r_robot(shifted, off_plane)
    with pytest.raises(StructureError, match="parallel axes"):
        ik_planar_2r_robot(catalogue("rrt"), [0.1, 0.2, 0.3])


# -- articulated arm -----------------------------------------------------------------


#: DH variants of the catalogue arm the closed form claims to cover: link index -> edits.
VARIANTS: dict[str, dict[int, dict[str, float]]] = {
    "catalogue": {},
    "offsets a1 e a3": {0: {"a": 0.15}, 1: {"d": 0.1}, 2: {"a": 0.05, "d": -0.03}},
    "theta offsets": {0: {"theta": 0.3}, 1: {"theta": -0.4}, 2: {"theta": 1.2},
                      3: {"theta": 0.5}, 4: {"theta": -0.7}, 5: {"theta": 1.0}},
    "mirrored twists": {0: {"alpha": -np.pi / 2}, 2: {"alpha": -np.pi / 2},
                        3: {"alpha": np.pi / 2}, 4: {"alpha": -np.pi / 2}},
    "tool a6 alpha6": {5: {"a": 0.05, "alpha": 0.4}},
}


@pytest.mark.parametrize("name", list(VARIANTS))
def test_articulated_every_solution_reproduces_the_pose_and_contains_the_original(name, rng,
                                                                                  catalogue):
    """Seed 001 §2.3.2 decoupling: all (up to 8) solutions satisfy fkine to 1e-9."""
    robot = catalogue("articulated-6r")
    for i, change in VARIANTS[name].items():
        robot = robot.with_link(i, **change)
    counts = set()
    for _ in range(60):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = fkine(robot, q)
        sol = ik_articulated(robot, T)
        counts.add(len(sol))
        assert sol.q.shape == (len(sol), 6)
        assert np.all(sol.q > -np.pi) and np.all(sol.q <= np.pi)
        for qi in sol.q:
            np.testing.assert_allclose(fkine(robot, qi), T, atol=1e-9)
        assert min_angle_distance(sol.q, q) < 1e-8, "the joint vector that made T is missing"
        assert len(set(sol.branches)) == len(sol)
    assert 8 in counts


def test_articulated_branches_are_named_by_geometry_and_sorted(rng, catalogue):
    """front: q1 faces the wrist centre; up: elbow above the shoulder-wrist line; flip: q5 < 0."""
    robot = catalogue("articulated-6r")   # a1 = e = 0, offsets 0 on joints 1, 2, 5
    order = [(s, e, w) for s in ("front", "back") for e in ("up", "down")
             for w in ("noflip", "flip")]
    for _ in range(30):
        q = rng.uniform(-np.pi, np.pi, 6)
        sol = ik_articulated(robot, fkine(robot, q))
        assert list(sol.branches) == [b for b in order if b in sol.branches]
        for qi, (shoulder, elbow, wrist) in zip(sol.q, sol.branches, strict=True):
            F = frames(robot, qi)
            o1, o2, oc = F[1, :3, 3], F[2, :3, 3], F[4, :3, 3]
            facing = np.cos(qi[0]) * oc[0] + np.sin(qi[0]) * oc[1]   # x_1 . o_c
            assert (facing > 0) == (shoulder == "front")
            line, rel = oc - o1, o2 - o1
            height = (rel - (rel @ line) / (line @ line) * line)[2]
            assert (height > 0) == (elbow == "up")
            assert (qi[4] < 0) == (wrist == "flip")


def test_articulated_wrist_singularity_returns_a_flagged_valid_solution(catalogue):
    """theta5 = 0: z_3 and z_5 aligned, only q4 + q6 defined; q_ref picks q4."""
    robot = catalogue("articulated-6r")
    q = np.array([0.3, 1.0, -0.8, 0.4, 0.0, 0.2])
    T = fkine(robot, q)
    sol = ik_articulated(robot, T, q_ref=q)
    flagged = [i for i, s in enumerate(sol.singular) if "wrist" in s]
    assert flagged, "the wrist singularity is not flagged"
    for i in flagged:
        assert sol.q[i, 4] == pytest.approx(0.0, abs=1e-9)
    for qi in sol.q:
        np.testing.assert_allclose(fkine(robot, qi), T, atol=1e-12)
    assert min_angle_distance(sol.q, q) < 1e-12
    default = ik_articulated(robot, T)   # without q_ref: q4 = 0 carries q4 + q6
    i = next(i for i, s in enumerate(default.singular) if "wrist" in s)
    assert default.q[i, 3] == 0.0 and default.q[i, 5] == pytest.approx(0.6)


def test_articulated_shoulder_and_elbow_singularities_are_flagged(catalogue):
    robot = catalogue("articulated-6r")
    stretched = robot.pose("stretched")   # wrist centre on z_0, arm straight, wrist straight
    sol = ik_articulated(robot, fkine(robot, stretched))
    assert len(sol) == 1 and set(sol.singular[0]) == {"shoulder", "elbow", "wrist"}
    np.testing.assert_allclose(fkine(robot, sol.q[0]), fkine(robot, stretched), atol=1e-12)
    # elbow stretched (q3 = 0), shoulder and wrist regular: 2 shoulders x 1 elbow x 2 wrists
    q = np.array([0.3, 1.0, 0.0, 0.4, 0.6, 0.2])
    sol = ik_articulated(robot, fkine(robot, q))
    assert len(sol) == 4 and all(s == ("elbow",) for s in sol.singular)
    assert {b[1] for b in sol.branches} == {"stretched"}
    assert min_angle_distance(sol.q, q) < 1e-12
    # shoulder only: wrist centre on z_0 with a bent elbow
    bent = np.array([0.7, 2.0, -1.2, 0.3, 0.9, -0.4])
    T = fkine(robot, bent)
    oc = T[:3, 3] - robot.links[5].d * T[:3, 2]
    # move the target sideways so that the wrist centre is on the axis of joint 1
    T[:2, 3] -= oc[:2]
    sol = ik_articulated(robot, T, q_ref=bent)
    assert all("shoulder" in s for s in sol.singular) and len(sol) == 4
    for qi in sol.q:
        np.testing.assert_allclose(fkine(robot, qi), T, atol=1e-9)
        assert qi[0] == pytest.approx(bent[0])


def test_articulated_limits_flag_uses_2pi_equivalents(catalogue):
    robot = catalogue("articulated-6r")   # q2 in [-45, 225] deg
    q = np.radians([10.0, 200.0, -60.0, 20.0, 30.0, 40.0])
    sol = ik_articulated(robot, fkine(robot, q))
    i = int(np.argmin(np.abs(wrap_angle(sol.q - q)).max(axis=1)))
    assert sol.q[i, 1] == pytest.approx(np.radians(-160.0))   # wrapped ...
    assert sol.within_limits[i]                                # ... but 200 deg is allowed
    lo, hi = robot.q_limits
    for qi, ok in zip(sol.q, sol.within_limits, strict=True):
        shifted = lo + np.mod(qi - lo, 2 * np.pi)
        assert ok == bool(np.all(shifted <= hi + 1e-9))


def test_articulated_rejects_other_structures_and_unreachable_targets(catalogue):
    arm = catalogue("articulated-6r")
    with pytest.raises(StructureError, match="6 revolute joints"):
        ik_articulated(catalogue("planar-2r"), np.eye(4))
    with pytest.raises(StructureError, match="a_4 = a_5 = d_5 = 0"):
        ik_articulated(arm.with_link(4, d=0.05), np.eye(4))
    with pytest.raises(StructureError, match="alpha_2 = 0"):
        ik_articulated(arm.with_link(1, alpha=0.3), np.eye(4))
    far = np.eye(4)
    far[:3, 3] = [2.0, 0.0, 0.5]
    with pytest.raises(UnreachableError, match="out of reach"):
        ik_articulated(arm, far)


# -- CLIK ------------------------------------------------------------------------------


def starts(robot: Robot) -> dict[str, np.ndarray]:
    """The documented start set (module docstring)."""
    lo, hi = robot.q_limits
    out = {name: robot.pose(name) for name in ("zero", *robot.poses)}
    out.update({f"random-{s}": np.random.default_rng(s).uniform(lo, hi) for s in range(10)})
    return out


@pytest.mark.parametrize("name", names())
def test_clik_converges_from_every_documented_start(name, catalogue):
    """Seed 001 §3.3.2: the closed loop drives e = X_d - f(q) to zero (full pose targets)."""
    robot = catalogue(name)
    lo, hi = robot.q_limits
    for seed in range(100, 105):
        T = fkine(robot, np.random.default_rng(seed).uniform(lo, hi))
        for start, q0 in starts(robot).items():
            rep = clik(robot, T, q0)
            assert rep.converged, f"{name}: target {seed} from {start}: {rep.message}"
            np.testing.assert_allclose(fkine(robot, rep.q), T, atol=1e-9)
            assert rep.position_error == pytest.approx(
                np.linalg.norm(fkine(robot, rep.q)[:3, 3] - T[:3, 3]), abs=1e-15)
            assert rep.history.shape == (rep.iterations + 1, 2)
            assert rep.history[-1, 0] == rep.position_error


@pytest.mark.parametrize("name", ["planar-2r", "rrt", "cylindrical-3", "flexible-link"])
def test_clik_position_only_for_arms_with_fewer_than_six_joints(name, catalogue):
    robot = catalogue(name)
    lo, hi = robot.q_limits
    for seed in range(100, 103):
        p = fkine(robot, np.random.default_rng(seed).uniform(lo, hi))[:3, 3]
        for q0 in list(starts(robot).values())[:6]:
            rep = clik(robot, p, q0)
            assert rep.converged and np.isnan(rep.orientation_error)
            np.testing.assert_allclose(fkine(robot, rep.q)[:3, 3], p, atol=1e-9)


def test_clik_weighted_task_converges_for_a_consistent_target(catalogue):
    robot = catalogue("rrt")
    T = fkine(robot, robot.pose("home") + [0.3, -0.2, 0.1])
    rep = clik(robot, T, robot.pose("home"), weights=[1, 1, 1, 0.1, 0.1, 0.1])
    assert rep.converged
    np.testing.assert_allclose(fkine(robot, rep.q), T, atol=1e-9)


def test_clik_reports_failure_honestly_for_an_unreachable_target(catalogue):
    """Beyond reach: not converged, and the arm ends near the closest point (stretched).

    Near the stretched arm the distance error is second order in q2, so the
    last 0.2 mm are approached slowly and the loop stops as stalled.
    """
    robot = catalogue("planar-2r")
    reach = robot.links[0].a + robot.links[1].a
    target = np.array([1.2, 0.5, 0.0])
    rep = clik(robot, target, robot.pose("home"))
    assert not rep.converged and "stalled" in rep.message
    assert rep.position_error == pytest.approx(np.linalg.norm(target) - reach, abs=1e-3)
    assert rep.history[-1, 0] < rep.history[0, 0]
    arm = catalogue("articulated-6r")
    T = fkine(arm, arm.pose("ready"))
    T[:3, 3] += [2.0, 1.0, 0.0]
    rep = clik(arm, T, arm.pose("ready"))
    shoulder = np.array([0.0, 0.0, arm.links[0].d])
    max_reach = arm.links[1].a + arm.links[3].d + arm.links[5].d
    assert not rep.converged
    assert rep.position_error >= np.linalg.norm(T[:3, 3] - shoulder) - max_reach - 1e-9


def test_clik_reaches_a_singular_target_and_fixed_damping_works(catalogue):
    arm = catalogue("articulated-6r")
    T = fkine(arm, arm.pose("stretched"))   # shoulder, elbow and wrist singular at once
    rep = clik(arm, T, arm.pose("ready"))
    assert rep.converged, rep.message
    np.testing.assert_allclose(fkine(arm, rep.q), T, atol=1e-9)
    T = fkine(arm, arm.pose("ready") + 0.2)
    fixed = clik(arm, T, arm.pose("ready"), damping=0.01)
    assert fixed.converged, fixed.message


def test_clik_respect_limits_keeps_prismatic_joints_in_range(catalogue):
    robot = catalogue("cylindrical-3")   # d2 in [0.1, 0.8], d3 in [0.3, 0.8]
    T = fkine(robot, [0.5, 0.4, 0.5])
    T[2, 3] += 1.0                        # 1 m higher: the carriage would leave its rail
    free = clik(robot, T, robot.pose("home"))
    assert free.converged and not free.within_limits
    kept = clik(robot, T, robot.pose("home"), respect_limits=True)
    assert not kept.converged and kept.within_limits


def test_clik_rejects_bad_arguments(catalogue):
    robot = catalogue("planar-2r")
    with pytest.raises(ValueError, match="got q0 of length 3"):
        clik(robot, [0.5, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="damping must be"):
        clik(robot, [0.5, 0.0, 0.0], [0.0, 0.1], damping="strong")
    with pytest.raises(ValueError, match="target must be"):
        clik(robot, [0.5, 0.0], [0.0, 0.1])
    with pytest.raises(ValueError, match="weights must have 3 entries"):
        clik(robot, [0.5, 0.0, 0.0], [0.0, 0.1], weights=[1, 1, 1, 1, 1, 1])
