"""Drive model (seed 000 §4.2-4.3) and DC motor (seed 001 §6.1, §7.3-7.4) claims.

M and b are random SPD matrices / vectors, independent of the dynamics module;
DC-motor transfer functions are checked against hand-derived gains and poles
and against a time simulation of the raw §7.4 equations.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import lsim

from app.arm import actuators as act
from app.arm.robot import Drive
from app.robots.articulated_6r import T_G_PRINTED, rv6_drive

RNG = np.random.default_rng(7)


def random_spd(n: int) -> np.ndarray:
    A = RNG.normal(size=(n, n))
    return A @ A.T + n * np.eye(n)


def random_drive(n: int) -> Drive:
    S = np.diag(RNG.uniform(10, 200, n)) + np.triu(RNG.normal(size=(n, n)), 1) * 5
    return Drive(K_M=RNG.uniform(0.2, 1.5, n), J_A=RNG.uniform(1e-5, 1e-3, n), S_G=S,
                 F_v=RNG.uniform(0, 1e-3, n), F_c=RNG.uniform(0, 0.1, n))


# -- gears ---------------------------------------------------------------------


def test_rv6_speed_gear_is_inverse_transpose_of_torque_gear_eq_4_11():
    drive = rv6_drive()
    act.check_gears(drive)
    assert np.allclose(act.T_G(drive) @ drive.S_G.T, np.eye(6), atol=1e-15)
    assert np.allclose(act.T_G(drive), T_G_PRINTED, atol=1e-15)


def test_check_gears_refuses_a_nearly_singular_gear():
    nearly = Drive(K_M=[1, 1], J_A=[0, 0], S_G=[[1.0, 1.0], [1.0, 1.0 + 1e-10]])
    with pytest.raises(ValueError, match="singular"):
        act.check_gears(nearly)


@pytest.mark.parametrize("drive", [rv6_drive(), random_drive(4)], ids=["rv6", "random"])
def test_lossless_gear_power_balance_eq_4_10(drive):
    """M_L^T Omega = tau^T qd with tau = S_G M_L, qd = T_G Omega."""
    for _ in range(10):
        M_L, omega = RNG.normal(size=drive.n), RNG.normal(size=drive.n) * 100
        tau = act.joint_torque(drive, M_L)
        qd = act.T_G(drive) @ omega
        assert np.isclose(M_L @ omega, tau @ qd, rtol=1e-12)
        assert np.allclose(act.motor_speed(drive, qd), omega)          # (4.8) inverted


def test_rv6_differential_couples_motor_6_into_joints_5_and_6():
    drive = rv6_drive()
    e6 = np.eye(6)[5]
    # a motor-6 torque alone: tau_5 = -15 M_L6, tau_6 = +15 M_L6 (S_G row 5 / 6)
    assert np.allclose(act.joint_torque(drive, 2.0 * e6), [0, 0, 0, 0, -30.0, 30.0])
    # joint 6 alone turns motor 6 only; joint 5 alone turns motors 5 and 6
    assert np.allclose(act.motor_speed(drive, e6), 15.0 * e6)
    assert np.allclose(act.motor_speed(drive, np.eye(6)[4]), [0, 0, 0, 0, 15.0, -15.0])
    # from rest, a voltage on motor 6 accelerates joints 5 AND 6 (diagonal arm inertia)
    M = np.diag([3.0, 3.0, 1.0, 0.05, 0.02, 0.01])
    qdd = act.forward_model(drive, M, np.zeros(6), 1.0 * e6, np.zeros(6))
    assert np.allclose(qdd[:4], 0.0, atol=1e-12)
    assert qdd[4] < 0 < qdd[5]


# -- whole electromechanics ----------------------------------------------------------


@pytest.mark.parametrize("drive", [rv6_drive(), random_drive(3)], ids=["rv6", "random"])
def test_forward_model_inverts_inverse_model_on_random_states(drive):
    for _ in range(20):
        M, b = random_spd(drive.n), RNG.normal(size=drive.n) * 10
        qd, qdd = RNG.normal(size=drive.n), RNG.normal(size=drive.n) * 5
        U = act.inverse_model(drive, M, b, qdd, qd)
        assert np.allclose(act.forward_model(drive, M, b, U, qd), qdd, rtol=1e-9, atol=1e-9)


def test_forward_model_equals_joint_space_form_with_reflected_inertia():
    """S_G K_M (4.15a): [M + S_G J_A S_G^T] qdd = S_G K_M U_s - b - S_G M_R (derived by hand)."""
    drive = rv6_drive()
    for _ in range(10):
        M, b = random_spd(6), RNG.normal(size=6) * 10
        qd, U = RNG.normal(size=6), RNG.uniform(-10, 10, 6)
        S = drive.S_G
        rhs = S @ (drive.K_M * U) - b - S @ act.M_R(drive, qd)
        expected = np.linalg.solve(M + act.reflected_inertia(drive), rhs)
        assert np.allclose(act.forward_model(drive, M, b, U, qd), expected, rtol=1e-9)


def test_inverse_model_from_tau_equals_inverse_model_eq_4_16():
    drive = random_drive(4)
    for _ in range(10):
        M, b = random_spd(4), RNG.normal(size=4)
        qd, qdd = RNG.normal(size=4), RNG.normal(size=4)
        tau = M @ qdd + b
        assert np.allclose(act.inverse_model_from_tau(drive, tau, qdd, qd),
                           act.inverse_model(drive, M, b, qdd, qd), rtol=1e-10)


def test_reflected_inertia_is_S_G_J_A_T_G_inverse_and_symmetric():
    for drive in (rv6_drive(), random_drive(5)):
        R = act.reflected_inertia(drive)
        assert np.allclose(R, drive.S_G @ np.diag(drive.J_A) @ np.linalg.inv(act.T_G(drive)))
        assert np.allclose(R, R.T) and np.linalg.eigvalsh(R).min() > 0


def test_motor_friction_is_viscous_plus_coulomb_at_motor_speed():
    drive = Drive(K_M=[1.0], J_A=[0.0], S_G=[[50.0]], F_v=[2e-3], F_c=[0.1])
    assert act.M_R(drive, [0.0]).tolist() == [0.0]
    assert act.M_R(drive, [0.2]) == pytest.approx([2e-3 * 10 + 0.1])   # Omega = 10 rad/s
    assert act.M_R(drive, [-0.2]) == pytest.approx([-(2e-3 * 10 + 0.1)])


# -- DC motor, seed 001 §7.3-7.4 -------------------------------------------------------

MOTOR = act.DCMotor(L=2e-3, R=1.2, K_b=0.06, K_m=0.06, J_m=2e-5, B_m=1e-5, r=50.0)


def test_dc_motor_speed_transfer_function_dc_gain_and_poles():
    m = MOTOR
    num, den = m.tf_voltage_to_speed()
    assert np.polyval(num, 0) / np.polyval(den, 0) == pytest.approx(
        m.K_m / (m.R * m.B_m + m.K_m * m.K_b))
    # poles of L J s^2 + (L B + R J) s + (R B + K_m K_b), quadratic formula by hand
    a, b, c = m.L * m.J_m, m.L * m.B_m + m.R * m.J_m, m.R * m.B_m + m.K_m * m.K_b
    disc = np.sqrt(complex(b * b - 4 * a * c))
    def key(z):
        return (round(z.real, 6), round(z.imag, 6))

    assert sorted(np.roots(den), key=key) == pytest.approx(
        sorted([(-b - disc) / (2 * a), (-b + disc) / (2 * a)], key=key))


def test_dc_motor_step_response_of_raw_equations_matches_transfer_function():
    """Integrate L i' + R i = V - K_b w, J_m w' + B_m w = K_m i for a 1 V step."""
    m, V = MOTOR, 1.0

    def rhs(_t, x):
        i, w = x
        return [(V - m.R * i - m.K_b * w) / m.L, (m.K_m * i - m.B_m * w) / m.J_m]

    t = np.linspace(0.0, 0.05, 501)
    sol = solve_ivp(rhs, (0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-9, atol=1e-12)
    _, y, _ = lsim(m.tf_voltage_to_speed(), np.full_like(t, V), t)
    assert np.allclose(sol.y[1], y, atol=1e-3 * y.max())
    assert sol.y[1][-1] == pytest.approx(V * m.K_m / (m.R * m.B_m + m.K_m * m.K_b), rel=1e-3)


def test_reduced_dc_model_is_the_small_inductance_limit():
    full = act.DCMotor(L=1e-9, R=MOTOR.R, K_b=MOTOR.K_b, K_m=MOTOR.K_m, J_m=MOTOR.J_m,
                       B_m=MOTOR.B_m, r=MOTOR.r)
    s = 1j * np.logspace(0, 3, 7)
    for exact, reduced in ((full.tf_voltage_to_angle(), full.tf_voltage_to_angle_reduced()),
                           (full.tf_load_to_angle(), full.tf_load_to_angle_reduced())):
        ge = np.polyval(exact[0], s) / np.polyval(exact[1], s)
        gr = np.polyval(reduced[0], s) / np.polyval(reduced[1], s)
        assert np.allclose(ge, gr, rtol=1e-5)
    num, den = MOTOR.tf_voltage_to_angle_reduced()
    mech_pole = -(MOTOR.R * MOTOR.B_m + MOTOR.K_m * MOTOR.K_b) / (MOTOR.R * MOTOR.J_m)
    assert sorted(np.roots(den).real) == pytest.approx([mech_pole, 0.0])


def test_load_disturbance_low_frequency_gain_by_hand():
    """s Theta_m / tau_l -> -R / (r (R B_m + K_m K_b)) as s -> 0."""
    num, den = MOTOR.tf_load_to_angle()
    s = 1e-6
    sg = s * np.polyval(num, s) / np.polyval(den, s)
    m = MOTOR
    assert sg == pytest.approx(-m.R / (m.r * (m.R * m.B_m + m.K_m * m.K_b)), rel=1e-4)


# -- seed 001 §6.1 vs seed 000 §4.3 ----------------------------------------------------


def test_geared_dc_motor_model_equals_seed000_drive_model():
    """M = D + r^2 J_m, B = r^2 B_k, u = r K_m V (§6.1) vs qdd = M*^-1 (U - b*) (4.17)."""
    motors = [MOTOR, act.DCMotor(L=0.0, R=0.8, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=2e-5, r=120.0)]
    drive = Drive(K_M=[mk.voltage_gain for mk in motors], J_A=[mk.J_m for mk in motors],
                  S_G=np.diag([mk.r for mk in motors]), F_v=[mk.B_total for mk in motors],
                  F_c=[0.0, 0.0])
    for _ in range(10):
        D, h = random_spd(2), RNG.normal(size=2)
        qd, V = RNG.normal(size=2), RNG.uniform(-10, 10, 2)
        assert np.allclose(act.geared_forward(D, h, qd, V, motors),
                           act.forward_model(drive, D, h, V, qd), rtol=1e-10)
    one = MOTOR.as_drive()
    assert act.forward_model(one, [[0.4]], [1.0], [3.0], [0.2]) == pytest.approx(
        act.geared_forward([[0.4]], [1.0], [0.2], [3.0], [MOTOR]))
