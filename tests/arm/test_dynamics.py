"""Seed 000 §4.1 / App. C dynamics checked against closed forms and finite differences.

References used here are independent of the RNE code: hand-derived closed forms
(pendulum, vertical slider, rotating slider with Coriolis 2 m r qd1 qd2), finite
differences of the potential energy and of the centre-of-mass positions, the
superposition principle of App. C, and virtual work for the external force.
(The Pinocchio cross-check is tests/robots/test_pinocchio_model.py.)
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm import dynamics as dyn
from app.arm.robot import Link, Robot

G0 = 9.81
UP_Y = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])  # gravity -y_0


def _rot(rpy: np.ndarray) -> np.ndarray:
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def random_robot(seed: int, kinds: str, *, point_masses: bool = False) -> Robot:
    rng = np.random.default_rng(seed)
    links = []
    for kind in kinds:
        A = rng.normal(size=(3, 3))
        inertia = np.zeros((3, 3)) if point_masses else 0.05 * (A @ A.T) + 0.01 * np.eye(3)
        links.append(Link(kind=kind, theta=rng.uniform(-3, 3), d=rng.uniform(-0.5, 0.5),
                          a=rng.uniform(-0.5, 0.5), alpha=rng.uniform(-3, 3),
                          m=rng.uniform(0.2, 5.0), s=rng.normal(scale=0.2, size=3),
                          I=inertia, fd=rng.uniform(0.0, 2.0)))
    T_w_0 = np.eye(4)
    T_w_0[:3, :3] = _rot(rng.uniform(-np.pi, np.pi, size=3))
    return Robot(name=f"random-{kinds}", links=tuple(links), T_w_0=T_w_0)


KINDS = ["R", "P", "RR", "RP", "PRR", "RRPRPR", "RRRRRR"]


@pytest.fixture(params=KINDS)
def robot(request) -> Robot:
    return random_robot(KINDS.index(request.param), request.param)


def random_state(robot: Robot, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, robot.n), rng.normal(scale=2.0, size=robot.n),
            rng.normal(scale=3.0, size=robot.n))


# -- closed forms ----------------------------------------------------------------------

def test_one_link_pendulum_matches_its_closed_form():
    """tau = (I_zz + m lc^2) qdd + F_D qd + m g lc cos q for a link swinging in a vertical plane."""
    m, length, lc, izz, fd = 1.7, 0.8, 0.3, 0.02, 0.4
    link = Link(a=length, m=m, s=(lc - length, 0, 0), I=np.diag([0.001, izz, izz]), fd=fd)
    pend = Robot("pendulum", (link,), T_w_0=UP_Y)
    for q, qd, qdd in [(0.3, -1.2, 2.5), (2.0, 4.0, -1.0), (-1.1, 0.0, 0.0)]:
        expected = (izz + m * lc**2) * qdd + fd * qd + m * G0 * lc * np.cos(q)
        assert dyn.rne(pend, [q], [qd], [qdd])[0] == pytest.approx(expected, rel=1e-12)


def test_vertical_slider_needs_m_times_qdd_plus_g():
    """A prismatic joint along z_0 = up: tau = m (qdd + g) + F_D qd (seed 000 §4.1.1)."""
    slider = Robot("slider", (Link(kind="P", m=3.0, s=(0, 0.1, -0.2), I=0.01 * np.eye(3),
                                   fd=5.0),))
    assert dyn.rne(slider, [0.4], [0.5], [2.0])[0] == pytest.approx(3.0 * (2.0 + G0) + 2.5)


def test_rotating_slider_has_centrifugal_and_coriolis_terms():
    """R then radial P in a horizontal plane, point mass m2 at radius r = q2:

    tau1 = (I1 + m2 r^2) qdd1 + 2 m2 r qd1 qd2,  tau2 = m2 (qdd2 - r qd1^2)
    (the (1 - h) terms of (4.1), incl. 2 omega x d/dt p).
    """
    i1, m2 = 0.3, 2.0
    arm = Robot("r-p", (
        Link(kind="R", alpha=np.pi / 2, m=1.0, I=np.diag([0.1, i1, 0.2])),  # z_0 = y_1
        Link(kind="P", m=m2),
    ))
    r, qd1, qd2, qdd1, qdd2 = 0.7, 1.5, -0.8, 2.0, 0.6
    tau = dyn.rne(arm, [0.4, r], [qd1, qd2], [qdd1, qdd2])
    np.testing.assert_allclose(tau, [(i1 + m2 * r**2) * qdd1 + 2 * m2 * r * qd1 * qd2,
                                     m2 * (qdd2 - r * qd1**2)], rtol=1e-12)


def test_viscous_friction_adds_to_its_own_joint_only():
    """F_D is internal to the joint (App. A (A9), (A11), (C4)): friction of joint 2 of a
    planar arm must not show up in tau_1, although z_1 is parallel to z_0."""
    arm = Robot("2r", (Link(a=0.5, m=1.0, s=(-0.25, 0, 0), fd=0.7),
                       Link(a=0.4, m=1.0, s=(-0.2, 0, 0), fd=1.9)), T_w_0=UP_Y)
    q, qd, qdd = [0.3, 0.8], [1.3, -2.1], [0.2, 0.5]
    diff = dyn.rne(arm, q, qd, qdd) - dyn.rne(arm, q, qd, qdd, friction=False)
    np.testing.assert_allclose(diff, [0.7 * 1.3, 1.9 * -2.1], atol=1e-12)


# -- App. C structure ----------------------------------------------------------------------

def test_mass_matrix_columns_are_rne_with_unit_accelerations(robot):
    """(C8): column j = tau for qd = 0, g = 0, qdd = e_j (friction off)."""
    q, _, _ = random_state(robot)
    columns = [dyn.rne(robot, q, np.zeros(robot.n), e, g=0, friction=False)
               for e in np.eye(robot.n)]
    np.testing.assert_allclose(dyn.mass_matrix(robot, q), np.column_stack(columns),
                               rtol=1e-12, atol=1e-12)


def test_rne_superposes_into_M_qdd_plus_b(robot):
    """(C3): tau(q, qd, qdd) = M(q) qdd + b(q, qd)."""
    for seed in range(5):
        q, qd, qdd = random_state(robot, seed)
        np.testing.assert_allclose(dyn.rne(robot, q, qd, qdd),
                                   dyn.mass_matrix(robot, q) @ qdd + dyn.bias(robot, q, qd),
                                   rtol=1e-11, atol=1e-11)


def test_bias_splits_into_gravity_coriolis_and_friction(robot):
    """(C4): b = G(q) + C(q, qd) + F_D qd."""
    q, qd, _ = random_state(robot)
    parts = dyn.gravity(robot, q) + dyn.coriolis(robot, q, qd) + dyn.friction(robot, qd)
    np.testing.assert_allclose(dyn.bias(robot, q, qd), parts, rtol=1e-12, atol=1e-12)


def test_mass_matrix_is_symmetric_positive_definite(robot):
    """Seed 001 §5.8.2: all n RNE columns of (C8) (none mirrored) form a symmetric,
    positive definite M (links with positive definite inertia tensors)."""
    for seed in range(5):
        q = random_state(robot, seed)[0]
        M = np.column_stack([dyn.rne(robot, q, np.zeros(robot.n), e, g=0, friction=False)
                             for e in np.eye(robot.n)])
        np.testing.assert_allclose(M, M.T, rtol=1e-12, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_coriolis_is_quadratic_in_joint_velocity(robot):
    """(C5): C(q, qd) = D(q) f_C(qd) with f_C the products qd_i qd_j."""
    q, qd, _ = random_state(robot)
    np.testing.assert_allclose(dyn.coriolis(robot, q, 3.0 * qd), 9.0 * dyn.coriolis(robot, q, qd),
                               rtol=1e-11, atol=1e-11)


def test_christoffel_coriolis_matrix_times_qd_equals_rne_coriolis(robot):
    """Seed 001 §5.6.2 C(q, qd) from derivatives of M reproduces the RNE Coriolis vector."""
    q, qd, _ = random_state(robot, 2)
    ref = dyn.coriolis(robot, q, qd)
    assert np.abs(dyn.coriolis_matrix(robot, q, qd) @ qd - ref).max() < 1e-7 * max(
        1.0, np.abs(ref).max())


def test_gravity_is_the_gradient_of_the_potential_energy(robot):
    """Seed 001 §5.6.1: g_k(q) = dP/dq_k, P from the centre-of-mass heights."""
    q, _, _ = random_state(robot, 4)
    h = 1e-6
    grad = [(dyn.potential_energy(robot, q + h * e) - dyn.potential_energy(robot, q - h * e))
            / (2 * h) for e in np.eye(robot.n)]
    np.testing.assert_allclose(dyn.gravity(robot, q), grad, rtol=1e-7, atol=1e-7)


def test_gravity_magnitude_can_be_overridden_and_switched_off(robot):
    q, _, _ = random_state(robot, 5)
    G = dyn.gravity(robot, q)
    np.testing.assert_allclose(dyn.gravity(robot, q, g=0.0), 0.0, atol=1e-15)
    np.testing.assert_allclose(dyn.gravity(robot, q, g=2 * G0), 2 * G, rtol=1e-12, atol=1e-12)


def test_kinetic_energy_of_point_masses_is_half_m_v_squared():
    """K = 1/2 qd^T M qd equals sum 1/2 m_i |v_s,i|^2, v_s,i by differencing r_s,i(q(t))."""
    robot = random_robot(11, "RPRRP", point_masses=True)
    q, qd, _ = random_state(robot, 6)
    h = 1e-6
    v = (dyn.com_positions(robot, q + h * qd) - dyn.com_positions(robot, q - h * qd)) / (2 * h)
    masses = np.array([lk.m for lk in robot.links])
    expected = 0.5 * float(masses @ (v**2).sum(axis=1))
    assert dyn.kinetic_energy(robot, q, qd) == pytest.approx(expected, rel=1e-8)


def test_forward_dynamics_inverts_the_inverse_model(robot):
    """Eq. (4.5) undoes (4.4a): rne(q, qd, forward_dynamics(q, qd, tau)) = tau."""
    q, qd, qdd = random_state(robot, 8)
    tau = dyn.rne(robot, q, qd, qdd)
    np.testing.assert_allclose(dyn.forward_dynamics(robot, q, qd, tau), qdd, rtol=1e-9, atol=1e-9)


def test_external_force_on_tool_costs_its_virtual_work(robot):
    """f_ext on the TCP (in K_0): tau = -J_v^T f_ext (seed 001 §5.6.1 sign), J_v of the
    origin of K_n by finite differences (a massless copy's last centre of mass at s = 0)."""
    q, qd, qdd = random_state(robot, 9)
    f_ext = np.array([3.0, -7.0, 11.0])
    tip = robot.with_link(robot.n - 1, s=(0.0, 0.0, 0.0))
    h = 1e-6
    Jv = np.column_stack([(dyn.com_positions(tip, q + h * e)[-1]
                           - dyn.com_positions(tip, q - h * e)[-1]) / (2 * h)
                          for e in np.eye(robot.n)])
    tau = dyn.rne(robot, q, qd, qdd, f_ext=f_ext) - dyn.rne(robot, q, qd, qdd)
    np.testing.assert_allclose(tau, -Jv.T @ f_ext, rtol=1e-7, atol=1e-7)
