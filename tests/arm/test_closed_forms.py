"""The lectures' closed-form models equal the numeric RNE / Walker-Orin models, and the
structural properties of seed 001 §5.8 hold along simulated motions.

- seed 000 App. A (A13): M(q), b(q, qd) of the TR robot == mass_matrix / bias of
  the catalogue's "tr-robot" (its DH realisation).
- seed 001 §5.7.1: PP Cartesian robot, M = diag(m1 + m2, m2), G = (g (m1 + m2), 0).
- seed 001 §1.4.4 / §5.7.2 / §5.8.3: planar elbow D, C, G with p1..p5 == the
  numeric model of "planar-2r"; D_22 = p2 (the seed prints p3); the regressor.
- seed 001 §5.8.1: H(t) - H(0) = int qd^T tau dt on trajectories integrated with
  scipy from forward_dynamics; dH/dt - qd^T tau = 0; Mdot - 2C skew-symmetric.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from app.arm import closed_forms as cf
from app.arm import dynamics as dyn
from app.arm.robot import Link, Robot
from app.robots import load
from app.robots.planar_2r import elbow_parameters
from app.robots.tr_robot import parameters as tr_parameters

RNG = np.random.default_rng(2024)


def random_states(n: int, count: int = 20):
    for _ in range(count):
        yield (RNG.uniform(-np.pi, np.pi, n), RNG.normal(scale=2.0, size=n),
               RNG.normal(scale=3.0, size=n))


# -- seed 000 App. A -------------------------------------------------------------------

def test_tr_robot_mass_matrix_is_appendix_A13():
    robot, par = load("tr-robot"), tr_parameters()
    for q, _, _ in random_states(2):
        q[0] = q[0] / 10.0  # slide position [m]
        ref = cf.tr_robot_M(q, par["m1"], par["m2"], par["l_SP2"], par["I_zz2"])
        np.testing.assert_allclose(dyn.mass_matrix(robot, q), ref, rtol=1e-12, atol=1e-12)


def test_tr_robot_bias_with_friction_and_gravity_is_appendix_A13():
    robot, par = load("tr-robot"), tr_parameters()
    for q, qd, _ in random_states(2):
        ref = cf.tr_robot_b(q, qd, par["m1"], par["m2"], par["l_SP2"], par["F_D1"],
                            par["F_D2"], robot.g)
        np.testing.assert_allclose(dyn.bias(robot, q, qd), ref, rtol=1e-12, atol=1e-12)


def test_tr_robot_rne_gives_the_free_body_torques_A9_A11():
    """tau_1 (A11, printed as tau_2) and tau_2 (A9) from the free-body diagram."""
    robot, par = load("tr-robot"), tr_parameters()
    m1, m2, l, izz = par["m1"], par["m2"], par["l_SP2"], par["I_zz2"]
    for q, qd, qdd in random_states(2):
        s2, c2 = np.sin(q[1]), np.cos(q[1])
        tau1 = ((m1 + m2) * qdd[0] + par["F_D1"] * qd[0] - m2 * l * s2 * qd[1] ** 2
                + m2 * l * c2 * qdd[1])
        tau2 = ((izz + m2 * l**2) * qdd[1] + par["F_D2"] * qd[1]
                + m2 * l * (s2 * robot.g + c2 * qdd[0]))
        np.testing.assert_allclose(dyn.rne(robot, q, qd, qdd), [tau1, tau2], rtol=1e-12)


# -- seed 001 §5.7.1: PP Cartesian --------------------------------------------------------

def pp_robot(m1: float = 3.0, m2: float = 2.0) -> Robot:
    """Seed 001 §5.7.1 DH: (theta, d, a, alpha) = (0, q1, 0, -pi/2), (0, q2, 0, 0)."""
    return Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[m1, m2])


def test_cartesian_pp_robot_matches_seed001_5_7_1():
    robot = pp_robot()
    for q, qd, qdd in random_states(2, 5):
        np.testing.assert_allclose(dyn.mass_matrix(robot, q), cf.cartesian_pp_M(3.0, 2.0),
                                   atol=1e-12)
        np.testing.assert_allclose(dyn.gravity(robot, q), cf.cartesian_pp_G(3.0, 2.0, robot.g),
                                   atol=1e-12)
        np.testing.assert_allclose(dyn.coriolis(robot, q, qd), 0.0, atol=1e-12)
        Y = cf.cartesian_pp_regressor(qdd, robot.g)
        np.testing.assert_allclose(Y @ [5.0, 2.0], dyn.rne(robot, q, qd, qdd), atol=1e-12)


# -- seed 001 planar elbow ----------------------------------------------------------------

@pytest.fixture(params=["catalogue", "with-payload"])
def elbow(request) -> Robot:
    robot = load("planar-2r")
    return robot if request.param == "catalogue" else robot.with_payload(0.8, (0.0, 0.0, 0.0))


def test_elbow_D_C_G_equal_the_numeric_model(elbow):
    p = elbow_parameters(elbow)
    for q, qd, _ in random_states(2):
        np.testing.assert_allclose(dyn.mass_matrix(elbow, q), cf.elbow_D(q, p), rtol=1e-12)
        np.testing.assert_allclose(dyn.gravity(elbow, q), cf.elbow_G(q, p, elbow.g),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(dyn.coriolis(elbow, q, qd), cf.elbow_C(q, qd, p) @ qd,
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(dyn.coriolis_matrix(elbow, q, qd), cf.elbow_C(q, qd, p),
                                   atol=1e-7)


def test_elbow_D22_is_p2_not_the_seeds_p3():
    """Seed 001 §5.8.3 prints D_22 = p3; it is p2 = m2 lc2^2 + I2 (d_22 of §5.7.2)."""
    robot = load("planar-2r")
    forearm = robot.links[1]
    lc2 = forearm.a + forearm.s[0]
    p2 = forearm.m * lc2**2 + forearm.I[2, 2]
    p = elbow_parameters(robot)
    q = np.array([0.4, 1.1])
    assert cf.elbow_D(q, p)[1, 1] == pytest.approx(p2, rel=1e-12)
    assert dyn.mass_matrix(robot, q)[1, 1] == pytest.approx(p2, rel=1e-12)
    assert abs(p2 - p[2]) > 0.05  # the typo would be visible: p3 = m2 l1 lc2


def test_elbow_regressor_reproduces_D_qdd_plus_C_qd_plus_G(elbow):
    p = elbow_parameters(elbow)
    for q, qd, qdd in random_states(2):
        Y = cf.elbow_regressor(q, qd, qdd, elbow.g)
        closed = cf.elbow_D(q, p) @ qdd + cf.elbow_C(q, qd, p) @ qd + cf.elbow_G(q, p, elbow.g)
        np.testing.assert_allclose(Y @ p, closed, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(Y @ p, dyn.rne(elbow, q, qd, qdd), rtol=1e-12, atol=1e-12)


def test_elbow_Ddot_minus_2C_is_skew_symmetric():
    p = elbow_parameters(load("planar-2r"))
    for q, qd, x in random_states(2):
        assert abs(cf.skew_symmetry_residual(p, q, qd, x)) < 1e-13


# -- seed 001 §5.8.1 on general robots ---------------------------------------------------------

def random_arm(seed: int, kinds: str, friction: bool) -> Robot:
    rng = np.random.default_rng(seed)
    links = []
    for kind in kinds:
        A = rng.normal(size=(3, 3))
        links.append(Link(kind=kind, theta=rng.uniform(-3, 3), d=rng.uniform(-0.4, 0.4),
                          a=rng.uniform(-0.4, 0.4), alpha=rng.uniform(-3, 3),
                          m=rng.uniform(0.5, 3.0), s=rng.normal(scale=0.15, size=3),
                          I=0.02 * (A @ A.T) + 0.01 * np.eye(3),
                          fd=rng.uniform(0.2, 1.0) if friction else 0.0))
    return Robot(name=f"random-{kinds}", links=tuple(links))


def test_Mdot_minus_2C_is_skew_symmetric_for_general_arms():
    for robot in (load("planar-2r"), random_arm(1, "RPRR", False), load("articulated-6r")):
        for q, qd, x in random_states(robot.n, 5):
            scale = np.abs(dyn.mass_matrix(robot, q)).max() * np.abs(qd).max() * (x @ x)
            assert abs(cf.skew_symmetry_residual(robot, q, qd, x)) < 1e-6 * scale


def simulate(robot: Robot, tau_of_t, q0: np.ndarray, T: float = 1.0):
    """Integrate (4.5) with the work done by the drives minus friction as an extra state."""
    n = robot.n

    def rhs(t, x):
        q, qd = x[:n], x[n:2 * n]
        tau = tau_of_t(t)
        qdd = dyn.forward_dynamics(robot, q, qd, tau)
        return np.concatenate([qd, qdd, [qd @ (tau - dyn.friction(robot, qd))]])

    x0 = np.concatenate([q0, np.zeros(n), [0.0]])
    return solve_ivp(rhs, (0.0, T), x0, method="DOP853", rtol=1e-11, atol=1e-11,
                     dense_output=True)


CASES = {
    "planar-2r, sinusoidal torques": (lambda: load("planar-2r"),
                                      lambda t: np.array([2.0 * np.sin(3 * t), np.cos(2 * t)])),
    "planar-2r, free swing": (lambda: load("planar-2r"), lambda t: np.zeros(2)),
    "RPR arm, no friction": (lambda: random_arm(5, "RPR", False),
                             lambda t: np.array([np.sin(t), 3.0 * np.cos(4 * t), -0.5])),
    "tr-robot, with friction": (lambda: load("tr-robot"),
                                lambda t: np.array([20.0 * np.sin(2 * t), 1.0])),
}


@pytest.mark.parametrize("case", list(CASES))
def test_energy_changes_by_the_work_of_the_drives(case):
    """H(t) - H(0) = int qd^T (tau - F_D qd) dt (seed 001 §5.8.1; = int qd^T tau without
    friction), and the pointwise residual dH/dt - qd^T (tau - F_D qd) vanishes."""
    make, tau_of_t = CASES[case]
    robot = make()
    n = robot.n
    q0 = np.linspace(0.3, -0.4, n)
    sol = simulate(robot, tau_of_t, q0)
    assert sol.success
    H0 = cf.energy(robot, q0, np.zeros(n))
    for t in np.linspace(0.1, 1.0, 10):
        x = sol.sol(t)
        q, qd, work = x[:n], x[n:2 * n], x[-1]
        H = cf.energy(robot, q, qd)
        scale = max(1.0, abs(H - H0), float(np.abs(dyn.mass_matrix(robot, q)).max()))
        assert H - H0 == pytest.approx(work, abs=1e-7 * scale)
        tau = tau_of_t(t)
        qdd = dyn.forward_dynamics(robot, q, qd, tau)
        power = abs(float(qd @ tau)) + 1.0
        assert abs(cf.power_balance_residual(robot, q, qd, qdd, tau)) < 1e-6 * power
