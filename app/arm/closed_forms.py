"""Closed-form (Lagrange / free-body) models from the lectures, and the structural properties.

- The TR robot of seed 000 App. A (prismatic joint, then revolute joint; free-body
  diagram), eq. (A13).
- The two-link Cartesian (PP) robot of seed 001 §5.7.1 and its regressor (§5.8.3).
- The planar elbow (RR) of seed 001 §1.4.4 / §5.7.2 with the minimal parameters
  p_1..p_5 of §5.8.3 (p_4, p_5 without g, as in §1.4.4; g is an argument).
- Passivity dH/dt = qd^T tau (seed 001 §5.8.1) and skew symmetry of Mdot - 2C
  as residuals that vanish along any motion (`power_balance_residual`,
  `skew_symmetry_residual`).

The numeric models of `app.arm.dynamics` must reproduce every closed form here;
the tests check that.

Units: SI (m, kg, kg m^2, s, rad), torques N m, forces N.
"""

from __future__ import annotations

from math import cos, sin

import numpy as np

from app.arm.dynamics import (
    coriolis_matrix,
    friction,
    kinetic_energy,
    mass_matrix,
    potential_energy,
)
from app.arm.robot import Robot

__all__ = [
    "tr_robot_M",
    "tr_robot_b",
    "cartesian_pp_M",
    "cartesian_pp_G",
    "cartesian_pp_regressor",
    "elbow_D",
    "elbow_C",
    "elbow_G",
    "elbow_regressor",
    "energy",
    "dHdt",
    "power_balance_residual",
    "skew_symmetry_residual",
]


# -- seed 000 App. A: TR robot ------------------------------------------------------

def tr_robot_M(q: np.ndarray, m1: float, m2: float, l_sp2: float, I_zz2: float) -> np.ndarray:
    """M(q) (2, 2) of the TR robot, seed 000 App. A eq. (A13).

    M = [[m1 + m2, m2 l_SP2 cos q2], [m2 l_SP2 cos q2, I_zz,2 + m2 l_SP2^2]]
    (row 1 in kg, kg m; row 2 in kg m, kg m^2). q = (q1 [m], q2 [rad]).

    >>> tr_robot_M([0.1, 0.0], m1=5, m2=2, l_sp2=0.3, I_zz2=0.06).round(6).tolist()
    [[7.0, 0.6], [0.6, 0.24]]
    """
    c2 = cos(float(q[1]))
    return np.array([[m1 + m2, m2 * l_sp2 * c2], [m2 * l_sp2 * c2, I_zz2 + m2 * l_sp2**2]])


def tr_robot_b(
    q: np.ndarray, qd: np.ndarray, m1: float, m2: float, l_sp2: float,
    F_D1: float, F_D2: float, g: float,
) -> np.ndarray:
    """b(q, qd) (2,) of the TR robot, seed 000 App. A eq. (A13) [N, N m].

    b1 = F_D1 qd1 - m2 l_SP2 sin(q2) qd2^2,  b2 = F_D2 qd2 + m2 l_SP2 g sin q2.

    Gravity acts along -x_0, perpendicular to the slide z_0, so m1 and g do not
    enter b1 (m1 is accepted to mirror the seed's parameter list). Reading notes:
    (A11)'s second line is printed with tau_2 on the left but is tau_1; (A5)
    prints qdd2^2 where the centripetal term is qd2^2 (A2 has it right).

    >>> tr_robot_b([0, np.pi / 2], [0.5, 2.0], 5, 2, 0.3, 10, 0.05, 9.81).round(6).tolist()
    [2.6, 5.986]
    """
    s2 = sin(float(q[1]))
    qd1, qd2 = float(qd[0]), float(qd[1])
    return np.array([F_D1 * qd1 - m2 * l_sp2 * s2 * qd2**2, F_D2 * qd2 + m2 * l_sp2 * s2 * g])


# -- seed 001 §5.7.1 / §5.8.3: two-link Cartesian (PP) robot --------------------------

def cartesian_pp_M(m1: float, m2: float) -> np.ndarray:
    """D (2, 2) = diag(m1 + m2, m2) [kg] of the PP robot, seed 001 §5.7.1.

    >>> cartesian_pp_M(3, 2).tolist()
    [[5.0, 0.0], [0.0, 2.0]]
    """
    return np.array([[m1 + m2, 0.0], [0.0, float(m2)]])


def cartesian_pp_G(m1: float, m2: float, g: float) -> np.ndarray:
    """G (2,) = (g (m1 + m2), 0) [N] of the PP robot (P = g (m1 + m2) q1), seed 001 §5.7.1.

    >>> cartesian_pp_G(3, 2, 9.81).round(6).tolist()
    [49.05, 0.0]
    """
    return np.array([g * (m1 + m2), 0.0])


def cartesian_pp_regressor(qdd: np.ndarray, g: float) -> np.ndarray:
    """Y (2, 2) with Y p = tau, p = (m1 + m2, m2), seed 001 §5.8.3 (PP example).

    Y = [[qdd1 + g, 0], [0, qdd2]]. (The seed's identification line
    m1 = tau1/(qdd1 - g) - tau2/qdd2 has a sign typo: it is tau1/(qdd1 + g).)

    >>> (cartesian_pp_regressor([1.0, 2.0], 9.81) @ [5.0, 2.0]).round(6).tolist()
    [54.05, 4.0]
    """
    return np.array([[float(qdd[0]) + g, 0.0], [0.0, float(qdd[1])]])


# -- seed 001 §1.4.4 / §5.7.2 / §5.8.3: planar elbow ------------------------------------

def elbow_D(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """D(q) (2, 2) of the planar elbow, seed 001 §1.4.4, §5.7.2 [kg m^2].

    D = [[p1 + p2 + 2 p3 cos q2, p2 + p3 cos q2], [p2 + p3 cos q2, p2]].
    §5.8.3 prints D_22 = p3; it is p2 (= m2 lc2^2 + I2 = d_22 of §5.7.2).

    >>> elbow_D([0.0, np.pi / 2], [1.0, 0.5, 0.2, 0, 0]).round(6).tolist()
    [[1.5, 0.5], [0.5, 0.5]]
    """
    p1, p2, p3 = float(p[0]), float(p[1]), float(p[2])
    c2 = cos(float(q[1]))
    return np.array([[p1 + p2 + 2.0 * p3 * c2, p2 + p3 * c2], [p2 + p3 * c2, p2]])


def elbow_C(q: np.ndarray, qd: np.ndarray, p: np.ndarray) -> np.ndarray:
    """C(q, qd) (2, 2) of the planar elbow, seed 001 §1.4.4, §5.8.3 [kg m^2 / s].

    C = p3 sin q2 [[-qd2, -qd2 - qd1], [qd1, 0]] (the Christoffel form of §5.6.2).

    >>> elbow_C([0.0, np.pi / 2], [1.0, 2.0], [1.0, 0.5, 0.2, 0, 0]).round(6).tolist()
    [[-0.4, -0.6], [0.2, 0.0]]
    """
    h = float(p[2]) * sin(float(q[1]))
    qd1, qd2 = float(qd[0]), float(qd[1])
    return h * np.array([[-qd2, -qd2 - qd1], [qd1, 0.0]])


def elbow_G(q: np.ndarray, p: np.ndarray, g: float) -> np.ndarray:
    """G(q) (2,) of the planar elbow, seed 001 §1.4.4 [N m] (gravity along -y_0).

    G = g [p4 cos q1 + p5 cos(q1 + q2), p5 cos(q1 + q2)], p4 = m1 lc1 + m2 l1,
    p5 = m2 lc2 (§5.8.3 folds g into p4, p5 instead).

    >>> elbow_G([0.0, 0.0], [0, 0, 0, 1.25, 0.3], 9.81).round(6).tolist()
    [15.2055, 2.943]
    """
    q1, q2 = float(q[0]), float(q[1])
    c12 = cos(q1 + q2)
    return g * np.array([float(p[3]) * cos(q1) + float(p[4]) * c12, float(p[4]) * c12])


def elbow_regressor(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, g: float) -> np.ndarray:
    """Regressor Y (2, 5) with D qdd + C qd + G = Y p, seed 001 §5.8.3.

    Y = [[qdd1, qdd1 + qdd2, (2 qdd1 + qdd2) c2 - (2 qd1 qd2 + qd2^2) s2, g c1, g c12],
         [0,    qdd1 + qdd2, qdd1 c2 + qd1^2 s2,                        0,    g c12]]

    Derived from §1.4.4's D, C, G. The seed's printed Y drops the p1 column of
    row 1 and, following its D_22 = p3 typo, gives row 2 as (0, qdd1,
    qdd1 c2 + qdd2 + qd1^2 s2, 0, c12); with D_22 = p2 the qdd2 moves to the p2
    column. Here p4, p5 exclude g, so g multiplies their columns.

    >>> p = np.array([1.0, 0.5, 0.2, 1.25, 0.3])
    >>> (elbow_regressor([0, 0], [0, 0], [1.0, 0.0], 9.81) @ p).round(6).tolist()
    [17.1055, 3.643]
    """
    q1, q2 = float(q[0]), float(q[1])
    qd1, qd2 = float(qd[0]), float(qd[1])
    a1, a2 = float(qdd[0]), float(qdd[1])
    c1, c2, s2, c12 = cos(q1), cos(q2), sin(q2), cos(q1 + q2)
    return np.array([
        [a1, a1 + a2, (2.0 * a1 + a2) * c2 - (2.0 * qd1 * qd2 + qd2**2) * s2, g * c1, g * c12],
        [0.0, a1 + a2, a1 * c2 + qd1**2 * s2, 0.0, g * c12],
    ])


# -- seed 001 §5.8.1: passivity and skew symmetry -----------------------------------------

def energy(robot: Robot, q: np.ndarray, qd: np.ndarray) -> float:
    """Total mechanical energy H = 1/2 qd^T M qd + P(q) [J], seed 001 §5.8.1.

    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> round(energy(pp, [0.5, 0.0], [1.0, 0.0]), 6)     # 5/2 + 9.81 * 5 * 0.5
    27.025
    """
    return kinetic_energy(robot, q, qd) + potential_energy(robot, q)


def dHdt(robot: Robot, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, h: float = 1e-5) -> float:
    """dH/dt [W] along the motion (q, qd, qdd), by a central difference in time.

    H is evaluated at t +- h on the second-order Taylor path q +- h qd + h^2/2 qdd,
    qd +- h qdd, so the estimate is exact to O(h^2) and uses no model structure
    (no M, C or G identities): an independent check of seed 001 §5.8.1.

    Free fall of the PP robot (qdd1 = -g): dH/dt = 0.

    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> abs(dHdt(pp, [0.5, 0.0], [1.0, 0.0], [-9.81, 0.0])) < 1e-6
    True
    """
    q, qd, qdd = (np.asarray(v, dtype=float).reshape(robot.n) for v in (q, qd, qdd))
    plus = energy(robot, q + h * qd + 0.5 * h * h * qdd, qd + h * qdd)
    minus = energy(robot, q - h * qd + 0.5 * h * h * qdd, qd - h * qdd)
    return (plus - minus) / (2.0 * h)


def power_balance_residual(
    robot: Robot, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray
) -> float:
    """dH/dt - qd^T (tau - F_D qd) [W]; zero along every motion, seed 001 §5.8.1.

    §5.8.1 shows dH/dt = qd^T tau for the friction-free arm (passivity); viscous
    friction of seed 000 (4.2) dissipates qd^T F_D qd on top. (q, qd, qdd, tau)
    must satisfy the equations of motion, e.g. qdd from `forward_dynamics`.

    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> abs(power_balance_residual(pp, [0, 0], [1.0, 2.0], [0.0, 1.0], [49.05, 2.0])) < 1e-6
    True
    """
    qd = np.asarray(qd, dtype=float).reshape(robot.n)
    tau = np.asarray(tau, dtype=float).reshape(robot.n)
    return dHdt(robot, q, qd, qdd) - float(qd @ (tau - friction(robot, qd)))


def skew_symmetry_residual(
    model: Robot | np.ndarray, q: np.ndarray, qd: np.ndarray, x: np.ndarray, h: float = 1e-6
) -> float:
    """x^T (Mdot - 2 C) x for any x; zero by skew symmetry, seed 001 §5.8.1.

    model: a `Robot` (Mdot by a central difference of `mass_matrix` along qd,
           C from `coriolis_matrix`), or the planar-elbow parameters p (5,)
           (Ddot = -p3 sin(q2) qd2 [[2, 1], [1, 0]] exactly, C = `elbow_C`).

    >>> p = np.array([1.0, 0.5, 0.2, 1.25, 0.3])
    >>> abs(skew_symmetry_residual(p, [0.1, 0.7], [1.0, -2.0], [0.3, 0.9])) < 1e-12
    True
    """
    x = np.asarray(x, dtype=float)
    if isinstance(model, Robot):
        q = np.asarray(q, dtype=float).reshape(model.n)
        qd = np.asarray(qd, dtype=float).reshape(model.n)
        Mdot = (mass_matrix(model, q + h * qd) - mass_matrix(model, q - h * qd)) / (2.0 * h)
        C = coriolis_matrix(model, q, qd)
    else:
        p = np.asarray(model, dtype=float)
        Mdot = -p[2] * sin(float(q[1])) * float(qd[1]) * np.array([[2.0, 1.0], [1.0, 0.0]])
        C = elbow_C(q, qd, p)
    return float(x @ (Mdot - 2.0 * C) @ x)
