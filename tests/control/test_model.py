"""The controller's own model (Pinocchio) against app.arm's numpy RNE / Walker-Orin and
app.arm.actuators' M*, b* (seed 000 eq. 4.4a, 4.15b, 4.16)."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm import actuators, dynamics
from app.control.model import RobotModel
from app.control.output import InputMap
from app.robots import load

ROBOTS = ["planar-2r", "tr-robot", "rrt", "cylindrical-3", "articulated-6r"]


def states(robot, k=4, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi = robot.q_limits
    for _ in range(k):
        q = rng.uniform(np.maximum(lo, -2.0), np.minimum(hi, 2.0))
        yield q, rng.normal(size=robot.n), rng.normal(size=robot.n)


@pytest.mark.parametrize("name", ROBOTS)
def test_rigid_model_equals_numpy_rne_and_walker_orin(name):
    robot = load(name)
    m = RobotModel(robot)
    for q, qd, qdd in states(robot):
        M = m.M(q)
        np.testing.assert_allclose(M, dynamics.mass_matrix(robot, q), atol=1e-9)
        np.testing.assert_array_equal(M, M.T)
        np.testing.assert_allclose(m.b(q, qd), dynamics.bias(robot, q, qd), atol=1e-9)
        np.testing.assert_allclose(m.g(q), dynamics.gravity(robot, q), atol=1e-9)
        np.testing.assert_allclose(m.tau(q, qd, qdd), dynamics.rne(robot, q, qd, qdd), atol=1e-9)


def test_viscous_friction_is_part_of_b():
    robot = load("rrt")  # fd = 0.5, 0.5, 5.0
    frictionless = robot
    for i in range(robot.n):
        frictionless = frictionless.with_link(i, fd=0.0)
    m, m0 = RobotModel(robot), RobotModel(frictionless)
    q, qd = np.array([0.2, -0.5, 0.1]), np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(m.b(q, qd) - m0.b(q, qd), [0.5, -1.0, 2.5], atol=1e-12)
    np.testing.assert_allclose(m.friction_diag, [0.5, 0.5, 5.0])


def test_drive_model_equals_actuators_m_star_b_star_and_inverse_model():
    robot = load("articulated-6r")
    m = RobotModel(robot)
    dr = robot.drive
    assert m.has_drive
    for q, qd, qdd in states(robot, seed=3):
        M = dynamics.mass_matrix(robot, q)
        b = dynamics.bias(robot, q, qd)
        np.testing.assert_allclose(m.M_star(q), actuators.M_star(dr, M), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(m.inertia(q), actuators.M_star(dr, M), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(m.b_star(q, qd), actuators.b_star(dr, b, qd), atol=1e-10)
        np.testing.assert_allclose(m.bias(q, qd), actuators.b_star(dr, b, qd), atol=1e-10)
        U = actuators.inverse_model(dr, M, b, qdd, qd)
        np.testing.assert_allclose(m.inverse(q, qd, qdd), U, atol=1e-10)


def test_input_map_is_eq_4_16():
    robot = load("articulated-6r")
    imap = InputMap(robot)
    rng = np.random.default_rng(7)
    tau, qd, qdd = rng.normal(size=(3, 6)) * [[50.0], [1.0], [5.0]]
    np.testing.assert_allclose(imap(tau, qd, qdd),
                               actuators.inverse_model_from_tau(robot.drive, tau, qdd, qd),
                               atol=1e-12)
    # the gear map alone: S_G K_M U = tau
    np.testing.assert_allclose(robot.drive.S_G @ (robot.drive.K_M * imap(tau)), tau, atol=1e-10)


def test_torque_plant_input_is_the_torque():
    robot = load("planar-2r")
    m = RobotModel(robot)
    q, qd, qdd = np.array([0.3, -0.4]), np.array([1.0, 2.0]), np.array([-3.0, 0.5])
    np.testing.assert_allclose(m.inverse(q, qd, qdd), dynamics.rne(robot, q, qd, qdd), atol=1e-10)
    np.testing.assert_allclose(m.gravity_input(q), dynamics.gravity(robot, q), atol=1e-10)
    with pytest.raises(ValueError, match="no drive"):
        m.M_star(q)


def test_controller_model_may_differ_from_the_plant():
    robot = load("planar-2r")
    heavy = RobotModel(robot.with_payload(2.0, (0.0, 0.0, 0.0)))
    nominal = RobotModel(robot)
    q = robot.pose("home")
    assert heavy.M(q)[1, 1] > nominal.M(q)[1, 1] + 2.0 * 0.4**2 * 0.99
