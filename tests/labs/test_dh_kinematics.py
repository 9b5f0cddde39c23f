"""dh-kinematics lab: its signals are the app.arm functions, and the DH sliders rebuild the arm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.arm import dh, jacobian, rotations
from app.arm.dh import dh_matrix
from app.robots import load
from app.session import Session

ROBOTS = ["planar-2r", "rr-sphere", "tr-robot", "rrt", "cylindrical-3", "articulated-6r",
          "planar-3r"]


def unit(robot, i: int) -> float:
    return math.degrees(1.0) if robot.links[i].kind == "R" else 100.0


@pytest.mark.parametrize("name", ROBOTS)
def test_signals_equal_the_kinematics_functions(name):
    robot = load(name)
    rng = np.random.default_rng(len(name))
    s = Session.open("dh-kinematics", robot=name)
    for _ in range(5):
        lo, hi = robot.q_limits
        q = rng.uniform(np.maximum(lo, -3.0), np.minimum(hi, 3.0))
        s.set(**{f"q{i + 1}": round(float(q[i] * unit(robot, i)), 6) for i in range(robot.n)})
        q = np.array([round(float(q[i] * unit(robot, i)), 6) / unit(robot, i)
                      for i in range(robot.n)])
        st = s.state()
        np.testing.assert_allclose(st["q"], q, atol=1e-12)
        np.testing.assert_allclose(st["T_0_n"], dh.fkine(robot, q), atol=1e-12)
        np.testing.assert_allclose(st["frames"], dh.frames(robot, q), atol=1e-12)
        np.testing.assert_allclose(st["tcp"], dh.fkine(robot, q)[:3, 3], atol=1e-12)
        abc = rotations.abc_from_matrix(dh.fkine(robot, q)[:3, :3])
        np.testing.assert_allclose(st["abc"], np.degrees(list(abc)), atol=1e-9)
        np.testing.assert_allclose(st["J"], jacobian.jacobian(robot, q), atol=1e-12)
        assert st["manipulability"] == pytest.approx(jacobian.manipulability(robot, q), abs=1e-12)
        assert st["singular"] == float(jacobian.is_singular(robot, q))


def test_dh_sliders_rebuild_the_chain_as_the_product_of_dh_matrices():
    """T_0_n = A_1 ... A_n with the edited table (seed 000 eqs. (3.1), (3.3))."""
    s = Session.open("dh-kinematics", robot="articulated-6r")
    s.set(d1=0.7, a2=0.6, alpha4=-80.0, theta3=100.0, q2=30.0, q3=-40.0, q5=20.0)
    p = s.params
    T = np.eye(4)
    robot = load("articulated-6r")
    for i in range(6):
        k = i + 1
        theta = math.radians(p[f"theta{k}"] + p[f"q{k}"])
        T = T @ dh_matrix(theta, p[f"d{k}"], p[f"a{k}"], math.radians(p[f"alpha{k}"]))
    np.testing.assert_allclose(s.state()["T_0_n"], T, atol=1e-12)
    assert robot.links[1].a == pytest.approx(0.45)  # the catalogue robot is untouched
    table = np.array(s.state()["dh"])
    assert table[1, 2] == pytest.approx(0.6) and table[0, 1] == pytest.approx(0.7)


def test_prismatic_joint_values_are_in_centimetres():
    s = Session.open("dh-kinematics", robot="cylindrical-3")
    s.set(q2=55.0)
    assert s.state()["q"][1] == pytest.approx(0.55)
    z_before = s.state()["tcp"][2]
    s.set(q2=65.0)
    assert s.state()["tcp"][2] - z_before == pytest.approx(0.10)  # d_2 slides along z_0


def test_stretched_arm_is_singular_with_an_event_and_zero_manipulability():
    s = Session.open("dh-kinematics", robot="articulated-6r")
    assert s.state()["singular"] == 0.0
    s.set(q3=0.0)  # upper arm and forearm in one line: the elbow singularity
    st = s.state()
    assert st["singular"] == 1.0 and st["manipulability"] < 1e-9
    assert abs(np.linalg.det(np.array(st["J"]))) < 1e-12
    assert [e["kind"] for e in s.events()] == ["singular"]


def test_robot_change_loads_its_table_and_home_pose():
    s = Session.open("dh-kinematics")
    s.set(robot="rrt")
    robot = load("rrt")
    p = s.params
    for i, lk in enumerate(robot.links, start=1):
        assert p[f"d{i}"] == pytest.approx(lk.d) and p[f"a{i}"] == pytest.approx(lk.a)
        assert p[f"alpha{i}"] == pytest.approx(math.degrees(lk.alpha))
    np.testing.assert_allclose(s.state()["q"], robot.pose("home"), atol=1e-9)
    assert np.array(s.state()["J"]).shape == (6, 3)
    h = s.history(["tcp"])
    assert all(len(v) == 3 for v in h["tcp"])


@pytest.mark.parametrize("name", ROBOTS)
def test_the_page_shows_this_robots_joints_in_their_units_and_its_dh_table_in_degrees(name):
    """q_i sliders: deg for a revolute joint, cm for a prismatic one, range = the joint's
    limits; DH links beyond n are gone; the DH table panel is the table at q with the
    headers θ, d, a, α in deg, m, m, deg, one row per link; J has one column per joint."""
    robot = load(name)
    s = Session.open("dh-kinematics", robot=name)
    spec = s.spec
    lo, hi = robot.q_limits
    for i in range(1, 7):
        assert spec.has(f"q{i}") == spec.has(f"a{i}") == (i <= robot.n)
    for i, lk in enumerate(robot.links):
        p = spec.param(f"q{i + 1}")
        assert p.unit == ("deg" if lk.kind == "R" else "cm")
        assert (p.min, p.max) == pytest.approx((lo[i] * unit(robot, i), hi[i] * unit(robot, i)))
        assert p.min <= s.params[p.name] <= p.max
    table = next(p for p in spec.panels if p.id == "dh")
    assert table.cols == ("θ", "d", "a", "α") and table.col_units == ("deg", "m", "m", "deg")
    assert table.rows == tuple(f"link {i}" for i in range(1, robot.n + 1))
    shown = np.array(s.state()["dh"]) * np.array(table.col_scale)
    q = np.array(s.state()["q"])
    np.testing.assert_allclose(shown[:, [1, 2]], robot.dh_table(q)[:, [1, 2]], atol=1e-12)
    np.testing.assert_allclose(shown[:, 0], np.degrees(robot.dh_table(q)[:, 0]), atol=1e-9)
    J = next(p for p in spec.panels if p.id == "J")
    assert J.cols == tuple(f"q{i}" for i in range(1, robot.n + 1))
    assert np.array(s.state()["J"]).shape == (6, robot.n)


# -- the robot list: seed 000 Fig. 3.5 and the redundant planar arm -------------------------

def test_the_robot_list_has_the_rr_sphere_and_the_planar_3r():
    assert {"rr-sphere", "planar-3r"} <= set(Session.open("dh-kinematics").spec.param(
        "robot").options)


def test_rr_sphere_has_perpendicular_intersecting_axes_and_a_spherical_tcp():
    """Seed 000 Fig. 3.5 with alpha1 = 90 deg: z_1 is perpendicular to z_0 and meets it at
    the shoulder (0, 0, d1); the TCP stays a2 from it."""
    s = Session.open("dh-kinematics", robot="rr-sphere")
    robot = load("rr-sphere")
    d1, a2 = robot.links[0].d, robot.links[1].a
    rng = np.random.default_rng(5)
    for q1, q2 in rng.uniform([-170, -45], [170, 225], size=(6, 2)):
        s.set(q1=round(q1, 3), q2=round(q2, 3))
        F = np.array(s.state()["frames"])
        assert abs(F[0][:3, 2] @ F[1][:3, 2]) < 1e-15
        np.testing.assert_allclose(F[1][:3, 3], [0.0, 0.0, d1], atol=1e-15)
        assert np.linalg.norm(np.array(s.state()["tcp"]) - [0.0, 0.0, d1]) == pytest.approx(a2)
    np.testing.assert_allclose(np.degrees(np.array(s.state()["dh"])[0, 3]), 90.0)


# -- the shoulder singularity (seed 001 §2.3.2) ---------------------------------------------

def test_shoulder_preset_puts_the_wrist_centre_on_z0_and_j_loses_one_rank():
    s = Session.open("dh-kinematics")
    s.preset("shoulder singularity (wrist centre on z_0)")
    st = s.state()
    robot = load("articulated-6r")
    np.testing.assert_allclose(st["q"], robot.pose("shoulder"), atol=1e-12)
    T = np.array(st["T_0_n"])
    wrist = T[:3, 3] - robot.links[5].d * T[:3, 2]          # o_c = o_6 - d_6 z_6
    np.testing.assert_allclose(wrist[:2], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.array(st["frames"])[4][:3, 3], wrist, atol=1e-12)
    sigma = np.linalg.svd(np.array(st["J"]), compute_uv=False)
    assert sigma[-1] < 1e-12 and sigma[-2] > 0.05           # rank 5: one direction lost
    assert st["singular"] == 1.0 and st["manipulability"] < 1e-12
    assert [e["kind"] for e in s.events()].count("singular") == 1
    # the elbow (q3) and the wrist (q5) are bent: this is neither of the other two
    assert abs(st["q"][2]) > 0.5 and abs(st["q"][4]) > 0.5


# -- the workspace cloud (seed 001 §1.3, §4.1.2) --------------------------------------------

def test_planar_2r_workspace_is_the_annulus_of_its_joint_limit():
    """|q2| <= 160 deg: r from sqrt(a1^2 + a2^2 + 2 a1 a2 cos 160 deg) = 0.1847 m to
    a1 + a2 = 0.9 m (LABS.md: [0.185, 0.9] m)."""
    s = Session.open("dh-kinematics", robot="planar-2r")
    robot = load("planar-2r")
    a1, a2 = robot.links[0].a, robot.links[1].a
    assert robot.q_limits[1][1] == pytest.approx(math.radians(160.0))
    points = s.scene_data()["workspace"]
    r = np.linalg.norm(points, axis=1)
    r_min = math.sqrt(a1 ** 2 + a2 ** 2 + 2 * a1 * a2 * math.cos(math.radians(160.0)))
    assert r.min() == pytest.approx(r_min, abs=1e-12) and r_min == pytest.approx(0.1847, abs=1e-4)
    assert r.max() == pytest.approx(a1 + a2, abs=1e-12)
    np.testing.assert_allclose(points[:, 2], 0.0, atol=1e-15)     # the plane of the arm
    np.testing.assert_allclose(s.scene_poses()["workspace"], robot.T_w_0)
    kinds = {n.name: n.kind for n in s.scene_nodes()[1]}
    assert kinds["workspace"] == "points"


@pytest.mark.parametrize("name", ROBOTS)
def test_workspace_points_are_reachable_tcp_positions_and_bounded(name):
    s = Session.open("dh-kinematics", robot=name)
    robot = load(name)
    points = s.scene_data()["workspace"]
    assert 1000 <= len(points) <= 2000
    lo, hi = robot.q_limits
    reach = sum(abs(lk.a) + abs(lk.d) + max(abs(lk.q_min), abs(lk.q_max)) * (lk.kind == "P")
                for lk in robot.links)
    assert np.linalg.norm(points, axis=1).max() <= reach + 1e-9
    if name == "rr-sphere":  # a sphere of radius a2 about the shoulder
        d = np.linalg.norm(points - [0.0, 0.0, robot.links[0].d], axis=1)
        np.testing.assert_allclose(d, robot.links[1].a, atol=1e-12)


def test_workspace_is_sampled_on_robot_change_not_per_frame(monkeypatch):
    import app.lab.kinematics_scene as ks

    calls = []
    real = ks.cloud
    monkeypatch.setattr(ks, "cloud", lambda robot: calls.append(robot.name) or real(robot))
    s = Session.open("dh-kinematics")
    assert calls == ["articulated-6r"]
    for q in (10.0, 20.0, 30.0):
        s.set(q1=q)
        s.run(0.1)
        s.scene_data(), s.scene_poses()
    s.set(workspace=False)
    assert "workspace" not in s.scene_data()
    assert "workspace" not in [n.name for n in s.scene_nodes()[1]]
    assert calls == ["articulated-6r"]
    s.set(robot="planar-2r")
    s.set(a2=0.3)  # an edited table is another robot
    assert calls == ["articulated-6r", "planar-2r", "planar-2r"]


# -- the frame-assignment exercise (seed 000 §3.2, seed 001 §2.2.2) -------------------------

ASSIGN = "assign frames"


def placed(s):
    """(T_0_{i-1}, the student's T_0_i) from the page's frames and the ex_K node (world)."""
    robot = load(s.params["robot"])
    i = s.params["link"]
    prev = np.array(s.state()["frames"])[i - 1]
    return prev, np.linalg.inv(robot.T_w_0) @ s.scene_poses()["ex_K"]


def test_the_exercise_hides_until_chosen_and_then_hides_the_arms_own_frame():
    s = Session.open("dh-kinematics", robot="rr-sphere")
    assert not s.spec.has("x_angle")
    names = [n.name for n in s.scene_nodes()[1]]
    assert "K1" in names and not any(n.startswith("ex_") for n in names)
    s.set(mode=ASSIGN)
    names = [n.name for n in s.scene_nodes()[1]]
    assert "K1" not in names and {"ex_K", "ex_label", "ex_x", "ex_z", "ex_z_prev"} <= set(names)
    assert s.spec.param("link").max == 2
    s.set(link=2)
    names = [n.name for n in s.scene_nodes()[1]]
    assert "K1" in names and "K2" not in names and "tcp" not in names


def test_rr_sphere_k1_passes_dh1_and_dh2_only_at_the_crossing_with_x_normal_to_both_axes():
    """Intersecting axes (seed 001 §2.2.2 case c): o_1 at the crossing, x_1 = ±z_0 × z_1;
    then A_1 = T_0^-1 T_1 is the DH matrix of the numbers read off (seed 000 (3.1))."""
    s = Session.open("dh-kinematics", robot="rr-sphere", mode=ASSIGN)
    check = np.array(s.state()["ex_check"])[0]
    assert check[2] == 0.0 and check[3] == 0.0                       # default: both fail
    assert "intersecting" in s.events()[-1]["message"]
    assert np.all(np.isnan(np.array(s.state()["ex_dh"], dtype=float)[0]))
    for phi in (90.0, -90.0):
        s.set(x_angle=phi, o_shift=0.0)
        check = np.array(s.state()["ex_check"])[0]
        assert check[2] == 1.0 and check[3] == 1.0
        prev, T = placed(s)
        x, z0, z1 = T[:3, 0], prev[:3, 2], T[:3, 2]
        np.testing.assert_allclose(np.abs(x @ np.cross(z0, z1)), 1.0, atol=1e-12)
        theta, d, a, alpha = np.array(s.state()["ex_dh"])[0]
        np.testing.assert_allclose(np.linalg.inv(prev) @ T, dh_matrix(theta, d, a, alpha),
                                   atol=1e-12)
        assert d == pytest.approx(load("rr-sphere").links[0].d) and abs(a) < 1e-12
    # phi = -90 deg is the catalogue's own K_1: its DH row comes back
    np.testing.assert_allclose(np.array(s.state()["ex_dh"])[0], np.array(s.state()["dh"])[0],
                               atol=1e-12)
    assert "meets DH1 and DH2" in s.events()[-1]["message"]
    s.set(o_shift=0.05)                                                # off the crossing
    check = np.array(s.state()["ex_check"])[0]
    assert check[2] == 1.0 and check[3] == 0.0 and check[1] == pytest.approx(0.05)


def test_parallel_axes_leave_the_origin_free_but_x_must_point_at_the_previous_axis():
    """Planar elbow, K_2 (seed 001 §2.2.2 case b): any common normal, so every s passes
    and d_2 = s; x_2 turned by phi misses z_1 by a2 |sin phi| (DH2), DH1 always holds."""
    s = Session.open("dh-kinematics", robot="planar-2r", mode=ASSIGN, link=2)
    a2 = load("planar-2r").links[1].a
    for phi, s_ in ((0.0, 0.0), (0.0, 0.3), (180.0, -0.2), (30.0, 0.1), (-75.0, 0.0)):
        s.set(x_angle=phi, o_shift=s_)
        check = np.array(s.state()["ex_check"])[0]
        assert check[2] == 1.0 and check[0] < 1e-15                     # DH1
        assert check[1] == pytest.approx(a2 * abs(math.sin(math.radians(phi))), abs=1e-12)
        assert check[3] == float(phi in (0.0, 180.0))
        if check[3]:
            row = np.array(s.state()["ex_dh"])[0]
            assert row[1] == pytest.approx(s_) and abs(row[2]) == pytest.approx(a2)
    assert "parallel" in s.events()[-1]["message"]


def test_skew_axes_have_one_common_normal_and_the_page_reads_off_the_twist():
    """alpha_1 = 60 deg on the planar elbow makes z_0 and z_1 skew (seed 001 §2.2.2 case a):
    x_1 along the common normal at its foot on z_1 reads (q1, 0, a1, 60 deg)."""
    s = Session.open("dh-kinematics", robot="planar-2r", alpha1=60.0, q1=20.0)
    s.set(mode=ASSIGN, link=1, x_angle=0.0, o_shift=0.0)
    check = np.array(s.state()["ex_check"])[0]
    assert check[2] == check[3] == 1.0 and "skew" in s.events()[-1]["message"]
    np.testing.assert_allclose(np.array(s.state()["ex_dh"])[0],
                               [math.radians(20.0), 0.0, 0.5, math.radians(60.0)], atol=1e-12)
    s.set(o_shift=0.1)
    assert np.array(s.state()["ex_check"])[0][3] == 0.0


@pytest.mark.parametrize("name", ROBOTS)
def test_the_procedures_frame_passes_and_its_row_rebuilds_the_link(name):
    """The hint (propose_dh_frame, seed 001 §2.2.2 Step 2) satisfies DH1 and DH2 for every
    link of every robot; its row of numbers gives A_i back by (3.1)."""
    robot = load(name)
    s = Session.open("dh-kinematics", robot=name, mode=ASSIGN, hint=True)
    for i in range(1, robot.n + 1):
        s.set(link=i)
        prev = np.array(s.state()["frames"])[i - 1]
        hint = np.linalg.inv(robot.T_w_0) @ s.scene_poses()["ex_hint"]
        row = np.array(s.state()["ex_dh"])[1]
        np.testing.assert_allclose(np.linalg.inv(prev) @ hint, dh_matrix(*row), atol=1e-9)


def test_a_new_robot_starts_the_exercise_at_link_1():
    s = Session.open("dh-kinematics", mode=ASSIGN, link=5)
    s.set(robot="planar-2r")
    assert s.params["link"] == 1 and s.spec.param("link").max == 2


def test_the_page_links_to_jacobian_statics_for_jw_and_statics():
    import labs

    text = Session.open("dh-kinematics").spec.text
    assert "(/labs/jacobian-statics/)" in text and "J_W" in text
    assert "jacobian-statics" in labs.ORDER
