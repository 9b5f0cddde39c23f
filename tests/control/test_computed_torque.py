"""Computed torque (seed 001 §6.3.1): the tracking error obeys e'' + K_d e' + K_p e = 0.

Plants are independent (app.arm numpy dynamics in scipy, fixture ``sim``); the
reference is the closed-form solution of the linear error equation.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.control.base import Setpoint
from app.control.computed_torque import ComputedTorque, gains_from_poles
from app.control.model import RobotModel
from app.robots import load


def sine_trajectory(q0, amp, w):
    def ref(t):
        s, c = np.sin(w * t), np.cos(w * t)
        return Setpoint(q0 + amp * s, amp * w * c, -amp * w * w * s)
    return ref


def linear_error(t, e0, ed0, p1, p2):
    """Solution of e'' - (p1 + p2) e' + p1 p2 e = 0, distinct real poles."""
    c2 = (ed0 - p1 * e0) / (p2 - p1)
    c1 = e0 - c2
    return c1[None, :] * np.exp(p1 * t)[:, None] + c2[None, :] * np.exp(p2 * t)[:, None]


def test_gains_from_poles_place_the_error_poles():
    Kp, Kd = gains_from_poles(-8.0, -12.0)
    assert (Kp, Kd) == (96.0, 20.0)
    Kp, Kd = gains_from_poles(-3 + 4j, -3 - 4j)
    np.testing.assert_allclose(np.roots([1, Kd, Kp]), [-3 + 4j, -3 - 4j])
    with pytest.raises(ValueError):
        gains_from_poles(1.0, -2.0)


def test_error_dynamics_have_the_chosen_poles_on_the_rigid_arm(sim):
    robot = load("planar-2r")
    p1, p2 = -8.0, -12.0
    ctrl = ComputedTorque.from_poles(RobotModel(robot), (p1, p2))
    q_traj = sine_trajectory(robot.pose("home"), np.array([0.4, -0.5]), 3.0)
    e0 = np.array([0.1, -0.08])
    res = sim.run_loop(sim.rigid_rhs(robot), ctrl, q_traj(0).q_d + e0, q_traj, 1.2,
                       qd0=q_traj(0).qd_d)
    t = res["t"]
    e = res["q"] - np.array([q_traj(tk).q_d for tk in t])  # e = q - q_d (seed's sign)
    expected = linear_error(t, e0, np.zeros(2), p1, p2)
    assert np.max(np.abs(e - expected)) < 0.01 * np.max(np.abs(e0))


def test_error_dynamics_have_the_chosen_poles_on_the_drive_plant(sim):
    """Same law at the plant input: U_s = M*~ v + b*~ (seed 000 eq. 4.15a)."""
    robot = load("articulated-6r")
    p1, p2 = -10.0, -15.0
    ctrl = ComputedTorque.from_poles(RobotModel(robot), (p1, p2))
    q0 = np.radians([10.0, 40.0, -100.0, 10.0, 30.0, 0.0])
    q_traj = sine_trajectory(q0, np.radians([20, 10, 15, 30, 20, 40]), 2.0)
    e0 = np.radians([3.0, -2.0, 2.0, -3.0, 4.0, 2.0])
    res = sim.run_loop(sim.drive_rhs(robot), ctrl, q_traj(0).q_d + e0, q_traj, 0.6,
                       qd0=q_traj(0).qd_d)
    t = res["t"]
    e = res["q"] - np.array([q_traj(tk).q_d for tk in t])
    expected = linear_error(t, e0, np.zeros(6), p1, p2)
    assert np.max(np.abs(e - expected)) < 0.02 * np.max(np.abs(e0))


def test_set_gains_changes_the_error_dynamics_and_its_decay_rate(sim):
    robot = load("planar-2r")
    ctrl = ComputedTorque(RobotModel(robot), Kp=96.0, Kd=20.0)
    ctrl.set_gains(Kp=100.0, Kd=25.0)  # poles -5, -20
    q_d = robot.pose("home")
    e0 = np.array([0.05, -0.08])
    res = sim.run_loop(sim.rigid_rhs(robot), ctrl, q_d + e0, lambda t: Setpoint.hold(q_d), 1.0)
    t, e = res["t"], res["q"] - q_d
    expected = linear_error(t, e0, np.zeros(2), -5.0, -20.0)
    assert np.max(np.abs(e - expected)) < 0.01 * 0.08
    late = t > 0.3  # the -20 mode has died out: |e| ~ exp(-5 t)
    for j in range(2):
        rate = np.polyfit(t[late], np.log(np.abs(e[late, j])), 1)[0]
        assert rate == pytest.approx(-5.0, rel=0.05)
    with pytest.raises(KeyError):
        ctrl.set_gains(T=1.0)
