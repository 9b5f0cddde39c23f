"""dh-kinematics lab: its signals are the app.arm functions, and the DH sliders rebuild the arm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.arm import dh, jacobian, rotations
from app.arm.dh import dh_matrix
from app.robots import load
from app.session import Session

ROBOTS = ["planar-2r", "tr-robot", "rrt", "cylindrical-3", "articulated-6r"]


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
