"""Discrete PID (seed 001 §7.5-7.6) and PD / PD + gravity (§6.2).

References: the continuous-time PID loop integrated by scipy, the exact ZOH
solution of a first-order plant, the seed's own D[k] recursion, and the
equilibrium K_p e = g(q) of PD under gravity.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from app.arm.dynamics import gravity
from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.pid import PD, PID, PDGravity
from app.robots import load


def first_order_loop(ctrl, *, tau, Kpl, r, t_end, sensor=None):
    """PID on y' = (-y + Kpl u)/tau, exact ZOH solution between samples.

    sensor(t, y) -> measured y (default: y). Returns t, y, u, D at the samples.
    """
    h = ctrl.dt
    a = np.exp(-h / tau)
    y = 0.0
    out = {"t": [], "y": [], "u": [], "D": []}
    ctrl.reset(Measurement(0.0, np.zeros(1), np.zeros(1)))
    for k in range(int(round(t_end / h)) + 1):
        t = k * h
        ym = y if sensor is None else sensor(t, y)
        u = ctrl.update(Measurement(t, np.array([ym]), np.zeros(1)),
                        Setpoint.hold(np.array([r])))[0]
        for key, v in (("t", t), ("y", y), ("u", u), ("D", ctrl.signals()["u_D"][0])):
            out[key].append(v)
        y = a * y + Kpl * (1 - a) * u
    return {k: np.array(v) for k, v in out.items()}


def continuous_pid_loop(*, K, Ti, Td, N, tau, Kpl, r, t):
    """The continuous loop: u = K (r - y) + I + D, I' = K/Ti e, (Td/N) D' + D = -K Td y'."""
    Tf = Td / N

    def f(_, x):
        y, I, D = x
        u = K * (r - y) + I + D
        yd = (-y + Kpl * u) / tau
        return [yd, K / Ti * (r - y), (-K * Td * yd - D) / Tf]

    return solve_ivp(f, (0, t[-1]), [0.0, 0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-12).y[0]


def test_discrete_pid_converges_to_the_continuous_pid():
    gains = dict(K=2.0, Ti=0.8, Td=0.2, N=10.0)
    plant = dict(tau=0.5, Kpl=1.5, r=1.0)
    errs = []
    for h in (2e-3, 1e-3):
        res = first_order_loop(PID(1, **gains, dt=h), **plant, t_end=4.0)
        y_ct = continuous_pid_loop(**gains, **plant, t=res["t"])
        errs.append(np.max(np.abs(res["y"] - y_ct)))
    assert errs[1] < 0.01  # within 1 % of the step
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=0.25)  # first order in h


def test_d_term_is_the_seeds_backward_euler_filter():
    """D[k] = Td/(Td + N h) (D[k-1] + K N (e_D[k] - e_D[k-1])), e_D = -y (c = 0)."""
    K, Td, N, h = 3.0, 0.1, 8.0, 1e-3
    ctrl = PID(1, K=K, Td=Td, N=N, dt=h)
    ctrl.reset(Measurement(0.0, np.zeros(1), np.zeros(1)))
    y = np.sin(np.linspace(0, 3, 200)) + 0.1 * np.cos(np.linspace(0, 40, 200))
    D_prev, eD_prev = 0.0, -y[0]
    for k, yk in enumerate(y):
        ctrl.update(Measurement(k * h, np.array([yk]), np.zeros(1)), Setpoint.hold(np.zeros(1)))
        D = Td / (Td + N * h) * (D_prev + K * N * (-yk - eD_prev))
        assert ctrl.signals()["u_D"][0] == pytest.approx(D, abs=1e-12)
        D_prev, eD_prev = D, -yk


def test_derivative_filter_attenuates_a_measurement_step():
    """A 0.1 sensor jump: the D kick is K Td dy/(Tf + h); the area -K Td dy stays."""
    K, Td, h, dy = 2.0, 0.1, 1e-3, 0.1

    def sensor(t, y):
        return y + (dy if t >= 1.0 else 0.0)

    peaks, areas = {}, {}
    for N in (5.0, 1000.0):
        ctrl = PID(1, K=K, Td=Td, N=N, dt=h)
        res = first_order_loop(ctrl, tau=1e9, Kpl=0.0, r=0.0, t_end=2.0, sensor=sensor)
        D = res["D"][res["t"] >= 1.0]
        peaks[N] = np.max(np.abs(D))
        areas[N] = np.sum(D) * h
        assert peaks[N] == pytest.approx(K * Td * dy / (Td / N + h), rel=1e-9)
        assert areas[N] == pytest.approx(-K * Td * dy, rel=1e-3)
    assert peaks[5.0] < 0.1 * peaks[1000.0]


def test_anti_windup_limits_the_overshoot_after_saturation():
    plant = dict(tau=2.0, Kpl=1.0, r=1.0, t_end=10.0)
    overshoot = {}
    for aw in ("none", "back-calculation", "clamping"):
        ctrl = PID(1, K=3.0, Ti=0.5, u_min=-1.5, u_max=1.5, anti_windup=aw)
        res = first_order_loop(ctrl, **plant)
        assert np.all(np.abs(res["u"]) <= 1.5 + 1e-12)
        assert res["y"][-1] == pytest.approx(1.0, abs=0.01)
        overshoot[aw] = res["y"].max() - 1.0
    # the same loop without saturation overshoots little: the big one is windup
    res_free = first_order_loop(PID(1, K=3.0, Ti=0.5), **plant)
    assert overshoot["none"] > 3.0 * overshoot["back-calculation"]
    assert overshoot["none"] > 3.0 * overshoot["clamping"]
    assert overshoot["none"] > 1.5 * (res_free["y"].max() - 1.0)


def test_feedforward_is_J_qdd_d_plus_B_qd_d():
    ctrl = PID(2, K=0.0 + 1e-9, ff_J=[2.0, 3.0], ff_B=[0.5, 0.1])
    u = ctrl.update(Measurement(0.0, np.zeros(2), np.zeros(2)),
                    Setpoint(np.zeros(2), np.array([1.0, 2.0]), np.array([4.0, -1.0])))
    np.testing.assert_allclose(u, [2.0 * 4 + 0.5 * 1, 3.0 * -1 + 0.1 * 2])


def test_parallel_gains_map_to_the_standard_form_and_change_live():
    a = PID.parallel(2, Kp=[2.0, 4.0], Ki=[1.0, 0.0], Kd=[0.5, 0.4])
    np.testing.assert_allclose(a.K, [2.0, 4.0])
    np.testing.assert_allclose(a.Ti, [2.0, np.inf])
    np.testing.assert_allclose(a.Td, [0.25, 0.1])
    a.set_gains(Ki=[2.0, 2.0])
    np.testing.assert_allclose(a.Ti, [1.0, 2.0])
    np.testing.assert_allclose(a.Kd, [0.5, 0.4])
    with pytest.raises(ValueError):
        a.set_gains(Ti=-1.0)
    np.testing.assert_allclose(a.Ti, [1.0, 2.0])  # nothing changed
    with pytest.raises(KeyError):
        a.set_gains(T=1.0)


def _pd_run(sim, ctrl, robot, q_d, t_end=3.0):
    q0 = robot.pose("home")
    return sim.run_loop(sim.rigid_rhs(robot), ctrl, q0, lambda t: Setpoint.hold(q_d), t_end)


def test_pd_with_gravity_compensation_reaches_the_set_point(sim):
    robot = load("planar-2r")
    q_d = np.array([0.3, 0.6])
    for at in ("q", "q_d"):  # PD + g(q) and PD+ with g(q_d) (seed 001 §6.2.2)
        ctrl = PDGravity(RobotModel(robot), Kp=[60.0, 30.0], Kd=[15.0, 6.0], gravity_at=at,
                          dt=2e-3)
        res = _pd_run(sim, ctrl, robot, q_d)
        np.testing.assert_allclose(res["q"][-1], q_d, atol=1e-4)


def test_pd_without_gravity_settles_where_kp_e_balances_gravity(sim):
    """Seed 001 §6.2: plain PD under gravity stops where K_p (q_d - q) = g(q)."""
    robot = load("planar-2r")
    q_d = np.array([0.3, 0.6])
    Kp = np.array([60.0, 30.0])
    res = _pd_run(sim, PD(RobotModel(robot), Kp=Kp, Kd=[15.0, 6.0], dt=2e-3), robot, q_d,
                  t_end=4.0)
    q_inf = res["q"][-1]
    assert np.max(np.abs(q_inf - q_d)) > 0.05  # a real steady-state error
    np.testing.assert_allclose(Kp * (q_d - q_inf), gravity(robot, q_inf), atol=1e-3)
