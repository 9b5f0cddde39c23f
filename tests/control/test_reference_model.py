"""Reference-model control (seed 000 §5.1) on independently simulated plants.

The plants are scipy solve_ivp integrations of app.arm's numpy dynamics
(conftest.py, fixture ``sim``), the controller is sampled at 1 kHz with a zero-order hold,
and the references are the closed-form step responses of (5.5) and (5.7),
written out here, not the controller's q_ref integrator.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.reference_model import ReferenceModelController, pt1_step, pt2_step
from app.robots import load


def pt2_closed_form(t, T, d):
    """1/(1 + 2 d T s + T^2 s^2) step response, d < 1 (eq. 5.5), written out."""
    w0 = 1.0 / T
    wd = w0 * np.sqrt(1 - d * d)
    phi = np.arccos(d)
    return 1.0 - np.exp(-d * w0 * t) / np.sqrt(1 - d * d) * np.sin(wd * t + phi)


def step_run(sim, robot, ctrl, step, t_end, rhs=None, pose="home"):
    q0 = robot.pose(pose)
    res = sim.run_loop(rhs or sim.rigid_rhs(robot), ctrl, q0, lambda t: Setpoint.hold(q0 + step),
                       t_end, signals=("q_ref", "e", "U_s"))
    return q0, res


@pytest.mark.parametrize("T, d", [(0.1, 0.7), (0.08, 0.4)])
def test_pt2_reference_is_followed_with_exact_model(sim, T, d):
    robot = load("planar-2r")
    step = np.array([0.3, -0.4])
    ctrl = ReferenceModelController(RobotModel(robot), kind="PT2", T=T, d=d)
    q0, res = step_run(sim, robot, ctrl, step, 1.0)
    expected = q0 + pt2_closed_form(res["t"], T, d)[:, None] * step
    assert np.max(np.abs(res["q"] - expected) / np.abs(step)) < 0.01
    # the overshoot is the PT2's exp(-pi d / sqrt(1 - d^2)), not a property of the arm
    overshoot = np.max((res["q"] - q0) / step, axis=0) - 1.0
    np.testing.assert_allclose(overshoot, np.exp(-np.pi * d / np.sqrt(1 - d * d)), atol=0.01)


def test_pt1_reference_has_no_overshoot_and_matches_first_order(sim):
    robot = load("planar-2r")
    T = 0.1
    step = np.array([-0.5, 0.6])
    ctrl = ReferenceModelController(RobotModel(robot), kind="PT1", T=T)
    q0, res = step_run(sim, robot, ctrl, step, 0.8)
    frac = (res["q"] - q0) / step
    assert np.max(frac) <= 1.0 + 1e-4  # no overshoot
    np.testing.assert_allclose(frac, np.repeat(1 - np.exp(-res["t"] / T)[:, None], 2, 1),
                               atol=0.01)


def test_pt1_without_the_qd_impulse_is_the_critically_damped_pt2(sim):
    """(5.6) with qd_d = 0 at a step: qdd + 2/T qd + q/T^2 = q_d/T^2, i.e. 1/(1 + T s)^2."""
    robot = load("planar-2r")
    T = 0.1
    step = np.array([0.4, 0.2])
    ctrl = ReferenceModelController(RobotModel(robot), kind="PT1", T=T, pt1_qd="setpoint")
    q0, res = step_run(sim, robot, ctrl, step, 0.6)
    t = res["t"]
    np.testing.assert_allclose((res["q"] - q0) / step,
                               np.repeat((1 - (1 + t / T) * np.exp(-t / T))[:, None], 2, 1),
                               atol=0.005)


def test_q_ref_is_the_exact_reference_response(sim):
    robot = load("planar-2r")
    for kind, T, d in (("PT2", 0.1, 0.6), ("PT2", 0.1, 1.0), ("PT2", 0.05, 1.8), ("PT1", 0.1, 1)):
        ctrl = ReferenceModelController(RobotModel(robot), kind=kind, T=T, d=d)
        step = np.array([0.2, -0.1])
        q0, res = step_run(sim, robot, ctrl, step, 0.3)
        shape = pt2_step(res["t"], T, d) if kind == "PT2" else pt1_step(res["t"], T)
        np.testing.assert_allclose(res["q_ref"], q0 + shape[:, None] * step, atol=1e-10)
        if kind == "PT2" and d < 1:
            np.testing.assert_allclose(shape, pt2_closed_form(res["t"], T, d), atol=1e-12)
        # the published error is q_ref - q
        np.testing.assert_allclose(res["e"], res["q_ref"] - res["q"], atol=1e-12)


def test_pt2_reference_is_followed_on_the_drive_plant(sim):
    """RV6 drive (S_G with the wrist differential), U_s = M*~ r0 + b*~ (eq. 5.14)."""
    robot = load("articulated-6r")
    T, d = 0.1, 0.8
    step = np.radians([10.0, -8.0, 12.0, 15.0, -10.0, 20.0])
    ctrl = ReferenceModelController(RobotModel(robot), kind="PT2", T=T, d=d)
    q0, res = step_run(sim, robot, ctrl, step, 0.5, rhs=sim.drive_rhs(robot))
    expected = q0 + pt2_closed_form(res["t"], T, d)[:, None] * step
    assert np.max(np.abs(res["q"] - expected) / np.abs(step)) < 0.01


def test_a_wrong_model_no_longer_gives_the_reference_behaviour(sim):
    """(5.14) uses M~, b~: with 30 % too little inertia and mass the loop leaves the PT2."""
    robot = load("planar-2r")
    T, d = 0.1, 0.7
    step = np.array([0.3, -0.4])
    ctrl = ReferenceModelController(RobotModel(robot.scaled_inertia(0.7)), kind="PT2", T=T, d=d)
    q0, res = step_run(sim, robot, ctrl, step, 1.0)
    expected = q0 + pt2_closed_form(res["t"], T, d)[:, None] * step
    assert np.max(np.abs(res["q"] - expected) / np.abs(step)) > 0.03


def test_coefficients_are_eq_5_9_and_5_10_and_change_live():
    m = RobotModel(load("planar-2r"))
    ctrl = ReferenceModelController(m, kind="PT2", T=[0.1, 0.2], d=[0.5, 1.0])
    c = ctrl.coefficients()
    np.testing.assert_allclose(c["A0"], [100.0, 25.0])
    np.testing.assert_allclose(c["B0"], c["A0"])
    np.testing.assert_allclose(c["A1"], [10.0, 10.0])
    np.testing.assert_allclose(c["B1"], 0.0)
    np.testing.assert_allclose(c["B2"], 0.0)
    ctrl.set_gains(kind="PT1", T=0.05)
    c = ctrl.coefficients()
    np.testing.assert_allclose(c["A0"], [400.0, 400.0])
    np.testing.assert_allclose(c["A1"], [40.0, 40.0])
    np.testing.assert_allclose(c["B1"], [20.0, 20.0])
    with pytest.raises(ValueError):
        ctrl.set_gains(T=-1.0)
    with pytest.raises(KeyError):
        ctrl.set_gains(Kp=1.0)


def test_time_constant_changed_mid_run_changes_the_response(sim):
    """A live T change (no reset): the next step follows the new PT2."""
    robot = load("planar-2r")
    m = RobotModel(robot)
    ctrl = ReferenceModelController(m, kind="PT2", T=0.1, d=0.7)
    q0 = robot.pose("home")
    step = np.array([0.2, 0.2])

    def setpoint(t):
        if abs(t - 1.0) < 1e-9:
            ctrl.set_gains(T=0.05)
        return Setpoint.hold(q0 + (step if t < 1.0 - 1e-9 else 2 * step))

    res = sim.run_loop(sim.rigid_rhs(robot), ctrl, q0, setpoint, 1.5)
    t = res["t"]
    late = t >= 1.0
    expected = q0 + step + pt2_closed_form(t[late] - 1.0, 0.05, 0.7)[:, None] * step
    assert np.max(np.abs(res["q"][late] - expected) / np.abs(step)) < 0.02


def test_a_new_sampling_period_rederives_the_exact_q_ref(sim):
    robot = load("planar-2r")
    ctrl = ReferenceModelController(RobotModel(robot), kind="PT2", T=0.1, d=0.6)
    ctrl.dt = 4e-3
    step = np.array([0.2, -0.1])
    q0, res = step_run(sim, robot, ctrl, step, 0.3)
    assert res["t"][1] == pytest.approx(4e-3)
    np.testing.assert_allclose(res["q_ref"], q0 + pt2_step(res["t"], 0.1, 0.6)[:, None] * step,
                               atol=1e-10)
    with pytest.raises(ValueError):
        ctrl.dt = 0.0


def test_switching_pt2_to_pt1_live_gives_no_kick():
    """PT1's discrete qd_d only sees steps of q_d, not the kind switch itself."""
    m = RobotModel(load("planar-2r"))
    ctrl = ReferenceModelController(m, kind="PT2", T=0.1)
    q = np.array([0.1, 0.2])
    ctrl.reset(Measurement(0.0, q, np.zeros(2)))
    q_d = np.array([0.3, 0.0])
    ctrl.update(Measurement(0.0, q, np.zeros(2)), Setpoint.hold(q_d))
    ctrl.set_gains(kind="PT1")
    ctrl.update(Measurement(1e-3, q, np.zeros(2)), Setpoint.hold(q_d))
    np.testing.assert_allclose(ctrl.signals()["r0"], (q_d - q) / 0.1**2, atol=1e-9)


def quintic_setpoint(q0: np.ndarray, delta: np.ndarray, tf: float):
    """q_d(t) = q0 + delta s(t/tf), s = 10 x^3 - 15 x^4 + 6 x^5 (seed 001 §4.3.2), written out."""
    def setpoint(t: float) -> Setpoint:
        x = min(max(t / tf, 0.0), 1.0)
        s = 10 * x**3 - 15 * x**4 + 6 * x**5
        sd = (30 * x**2 - 60 * x**3 + 30 * x**4) / tf if t < tf else 0.0
        sdd = (60 * x - 180 * x**2 + 120 * x**3) / tf**2 if t < tf else 0.0
        return Setpoint(q0 + delta * s, delta * sd, delta * sdd)
    return setpoint


def test_general_model_with_b_zero_is_the_pt2():
    """(5.2) with b1 = b2 = 0 is (5.4): the same U_s and q_ref sample by sample."""
    m = RobotModel(load("planar-2r"))
    pt2 = ReferenceModelController(m, kind="PT2", T=[0.1, 0.2], d=[0.7, 1.0])
    gen = ReferenceModelController(m, kind="general", T=[0.1, 0.2], d=[0.7, 1.0])
    sp = quintic_setpoint(np.zeros(2), np.array([0.4, -0.3]), 0.5)
    rng = np.random.default_rng(1)
    for c in (pt2, gen):
        c.reset(Measurement(0.0, np.zeros(2), np.zeros(2)))
    for k in range(50):
        meas = Measurement(k * 1e-3, 0.01 * rng.standard_normal(2), rng.standard_normal(2))
        u1, u2 = pt2.update(meas, sp(k * 1e-3)), gen.update(meas, sp(k * 1e-3))
        np.testing.assert_allclose(u2, u1, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(gen.signals()["q_ref"], pt2.signals()["q_ref"], atol=1e-14)


def test_b2_one_b1_a1_tracks_a_quintic_exactly_while_the_pt2_lags_by_2dT_qd(sim):
    """Seed 000 §5.1 (5.2)/(5.3), §5.2 (5.16): B2 = I, B1 = A1, B0 = A0 gives
    e'' + A1 e' + A0 e = 0 for e = q_d - q: from rest on q_d the error stays at the
    sampling floor (the zero-order hold delays r0 by h/2: an acceleration error of about
    jerk h/2, which the error dynamics turn into at most jerk h/(2 A0)); the PT2 with the
    same T, d lags by the series of 1 - 1/(1 + 2 d T s + T^2 s^2), led by 2 d T qd_d (at
    mid-move, where qdd_d = 0)."""
    robot = load("planar-2r")
    T, d, tf = 0.05, 1.0, 1.0
    q0, delta = robot.pose("home"), np.array([0.6, -0.4])
    sp = quintic_setpoint(q0, delta, tf)
    gen = ReferenceModelController(RobotModel(robot), kind="general", T=T, d=d,
                                   b1=2 * d / T, b2=1.0)
    res = sim.run_loop(sim.rigid_rhs(robot), gen, q0, sp, 1.2, signals=("q_ref",))
    q_d = np.array([sp(t).q_d for t in res["t"]])
    jerk = 60.0 * np.abs(delta).max() / tf**3  # the quintic's largest third derivative
    assert np.max(np.abs(q_d - res["q"])) < jerk * gen.dt / (2 * gen.A0[0]) < 1e-4
    np.testing.assert_allclose(res["q_ref"], q_d, atol=1e-12)  # Q/Q_d = 1: q_ref = q_d
    pt2 = ReferenceModelController(RobotModel(robot), kind="PT2", T=T, d=d)
    res = sim.run_loop(sim.rigid_rhs(robot), pt2, q0, sp, 1.2)
    mid = np.argmin(np.abs(res["t"] - tf / 2))
    lag = q_d[mid] - res["q"][mid]
    # for a polynomial q_d the PT2's error (after its transient) is the finite series
    # E/Q_d = 1 - 1/(1 + b s + a s^2) = sum_k c_k s^k (b = 2 d T, a = T^2): c_1 = b,
    # c_2 = a - b^2, c_3 = b^3 - 2 a b, ...; at mid-move qdd_d = 0, the jerk -30 delta/tf^3
    a, b = T * T, 2 * d * T
    g = [1.0, -b]
    for _ in range(4):
        g.append(-b * g[-1] - a * g[-2])
    x = 0.5  # q_d^(k) at mid-move, k = 1..5, of q0 + delta s(t/tf)
    derivs = [30 * x**2 - 60 * x**3 + 30 * x**4, 60 * x - 180 * x**2 + 120 * x**3,
              60 - 360 * x + 360 * x**2, -360 + 720 * x, 720.0]
    series = sum(-g[k] * derivs[k - 1] / tf**k for k in range(1, 6)) * delta
    np.testing.assert_allclose(lag, series, rtol=2e-3)
    qd_mid = sp(res["t"][mid]).qd_d
    np.testing.assert_allclose(lag, 2 * d * T * qd_mid, rtol=0.08)  # its leading term
