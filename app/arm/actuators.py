"""Actuators and gears: the drive model between control voltage and joint torque.

Seed 000 §4.2-4.3 (and App. C): servo motors with a current loop deliver
M_A = K_M U_s (4.6); the motor shafts obey J_A dOmega/dt = K_M U_s - M_R(Omega)
- M_L (4.7); a stiff, lossless gear train maps speeds qd = T_G Omega (4.8) and
torques tau = S_G M_L (4.9), so T_G = (S_G^T)^-1 (4.10, 4.11). Combined with
the arm tau = M(q) qdd + b(q, qd) (4.4a):

    U_s = M*(q) qdd + b*(q, qd)                                   (4.15a)
    M*  = K_M^-1 [S_G^-1 M(q) + J_A T_G^-1]                        (4.15b)
    b*  = K_M^-1 [S_G^-1 b(q, qd) + M_R(qd)]                       (4.15b)
    qdd = M*^-1 (U_s - b*)                                        (4.17)

J_A is the diagonal matrix of motor inertias, stored as the (n,) vector
``drive.J_A``. App. C eq. (C2) prints "J_A qdd" inside M*: a typo, the term
is J_A T_G^-1 as in (4.14)/(4.15b) (App. C's own (C1) has it right).

Seed 001 §7.3-7.4 model the DC motor itself (armature L, R, back emf K_b,
torque constant K_m, rotor J_m, friction B_m, gear ratio r): `DCMotor`.
Seed 001 §6.1 folds geared DC motors into the arm's Euler-Lagrange equations:
M(q) = D(q) + diag(r_k^2 J_mk), B = r_k^2 B_k, u_k = r_k K_mk V_k
(`geared_mass_matrix`, `geared_damping`, `geared_input`, `geared_forward`).
With S_G = diag(r), K_M = K_m / R, J_A = J_m and F_v = B the two seeds'
models coincide (`DCMotor.as_drive`).

Units: SI; motor side Omega [rad/s], M_A, M_L, M_R [N m], U_s [V],
K_M [N m/V]; joint side qd [rad/s or m/s], tau [N m or N].
Shapes: n joints; vectors (n,), matrices (n, n).

Worked example used below: one joint, gear S_G = 100, K_M = 0.5 N m/V,
J_A = 1e-4 kg m^2, F_v = 1e-3 N m s/rad, F_c = 0.05 N m, arm M = 2 kg m^2.

>>> from app.arm.robot import Drive
>>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
>>> round(float(reflected_inertia(d1)[0, 0]), 12)      # 100^2 * 1e-4
1.0
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.arm.robot import Drive

__all__ = [
    "T_G", "check_gears", "motor_speed", "joint_torque", "motor_torque", "saturate",
    "M_R", "joint_friction", "M_star", "b_star", "inverse_model", "inverse_model_from_tau",
    "forward_model", "reflected_inertia",
    "DCMotor", "geared_mass_matrix", "geared_damping", "geared_input", "geared_forward",
]


# -- gear train (seed 000 §4.2.2) ---------------------------------------------------


def T_G(drive: Drive) -> np.ndarray:
    """(n, n) speed gear matrix T_G = (S_G^T)^-1 [rad/rad], seed 000 eq. (4.11).

    Reis RV6 wrist (seed 000 §4.2.2): S_G block [[15, -15], [0, 15]] gives
    T_G block [[1/15, 0], [1/15, 1/15]].

    >>> from app.arm.robot import Drive
    >>> d = Drive(K_M=[1, 1], J_A=[0, 0], S_G=[[15, -15], [0, 15]])
    >>> (T_G(d) * 15).round(12).tolist()
    [[1.0, 0.0], [1.0, 1.0]]
    """
    return np.linalg.inv(np.asarray(drive.S_G).T)


def check_gears(drive: Drive, *, rtol: float = 1e-9) -> None:
    """Raise ValueError unless S_G is well conditioned and T_G S_G^T = I (eq. 4.11).

    The power balance M_L^T Omega = tau^T qd (4.10) holds for every motion
    exactly when T_G S_G^T = I; `Drive` already refuses a singular S_G.

    >>> from app.arm.robot import Drive
    >>> check_gears(Drive(K_M=[1], J_A=[0], S_G=[[160.0]]))   # passes silently
    """
    S = np.asarray(drive.S_G)
    cond = np.linalg.cond(S)
    if not np.isfinite(cond) or cond > 1.0 / rtol:
        raise ValueError(f"S_G is (nearly) singular, condition number {cond:.3g}")
    residual = np.abs(T_G(drive) @ S.T - np.eye(drive.n)).max()
    if residual > rtol * max(1.0, cond):
        raise ValueError(f"T_G S_G^T differs from I by {residual:.3g} (eq. 4.11)")


def motor_speed(drive: Drive, qd: np.ndarray) -> np.ndarray:
    """(n,) motor speeds Omega = T_G^-1 qd = S_G^T qd [rad/s], seed 000 eq. (4.8).

    RV6 wrist: joint 5 alone at 1 rad/s needs motors 5 and 6 to turn at +15
    and -15 rad/s (the differential gear, Fig. 4.12).

    >>> from app.arm.robot import Drive
    >>> d = Drive(K_M=[1, 1], J_A=[0, 0], S_G=[[15, -15], [0, 15]])
    >>> motor_speed(d, [1.0, 0.0]).tolist()
    [15.0, -15.0]
    """
    return np.asarray(drive.S_G).T @ np.asarray(qd, dtype=float)


def joint_torque(drive: Drive, M_L: np.ndarray) -> np.ndarray:
    """(n,) joint torques tau = S_G M_L from motor load torques M_L [N m], eq. (4.9).

    RV6 wrist: 1 N m on motor 6 alone gives -15 N m on joint 5, +15 N m on joint 6.

    >>> from app.arm.robot import Drive
    >>> d = Drive(K_M=[1, 1], J_A=[0, 0], S_G=[[15, -15], [0, 15]])
    >>> joint_torque(d, [0.0, 1.0]).tolist()
    [-15.0, 15.0]
    """
    return np.asarray(drive.S_G) @ np.asarray(M_L, dtype=float)


# -- motors (seed 000 §4.2.1) -------------------------------------------------------


def motor_torque(drive: Drive, U_s: np.ndarray) -> np.ndarray:
    """(n,) motor torques M_A = K_M U_s [N m] from command voltages [V], eq. (4.6).

    >>> from app.arm.robot import Drive
    >>> motor_torque(Drive(K_M=[0.5], J_A=[0], S_G=[[1.0]]), [4.0]).tolist()
    [2.0]
    """
    return np.asarray(drive.K_M) * np.asarray(U_s, dtype=float)


def saturate(drive: Drive, U_s: np.ndarray) -> np.ndarray:
    """(n,) U_s clipped to +-U_max [V] (the amplifier's command range, seed 000 §4.2.1).

    >>> from app.arm.robot import Drive
    >>> saturate(Drive(K_M=[1, 1], J_A=[0, 0], S_G=np.eye(2), U_max=[10, 10]), [12, -3]).tolist()
    [10.0, -3.0]
    """
    u_max = np.asarray(drive.U_max)
    return np.clip(np.asarray(U_s, dtype=float), -u_max, u_max)


def M_R(drive: Drive, qd: np.ndarray) -> np.ndarray:
    """(n,) motor friction torques M_R = F_v Omega + F_c sign(Omega) [N m] at Omega(qd).

    Seed 000 eq. (4.7) ("velocity dependent as well as static friction
    losses"), evaluated at Omega = T_G^-1 qd (4.8), as (4.14) writes M_R(qd).
    sign(0) = 0: no Coulomb torque at rest.

    Worked example: S_G = 100, qd = 0.5 rad/s -> Omega = 50 rad/s,
    M_R = 1e-3 * 50 + 0.05 = 0.1 N m.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> M_R(d1, [0.5]).round(12).tolist()
    [0.1]
    """
    omega = motor_speed(drive, qd)
    return np.asarray(drive.F_v) * omega + np.asarray(drive.F_c) * np.sign(omega)


def joint_friction(drive: Drive, qd: np.ndarray) -> np.ndarray:
    """(n,) the motor friction seen at the joints, S_G M_R(qd) [N m], from eq. (4.12).

    tau = S_G [K_M U_s - M_R - J_A dOmega/dt] (4.12): a joint-space plant that
    applies S_G K_M U_s must subtract this.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> joint_friction(d1, [0.5]).round(12).tolist()
    [10.0]
    """
    return np.asarray(drive.S_G) @ M_R(drive, qd)


# -- whole electromechanics (seed 000 §4.3) ----------------------------------------------


def M_star(drive: Drive, M: np.ndarray) -> np.ndarray:
    """(n, n) M* = K_M^-1 [S_G^-1 M + J_A T_G^-1] [V s^2/rad], seed 000 eq. (4.15b).

    M is the (n, n) arm inertia matrix M(q) [kg m^2]; J_A is diagonal and
    T_G^-1 = S_G^T. (App. C eq. (C2) prints J_A qdd for J_A T_G^-1: a typo.)

    Worked example: (2 / 100 + 1e-4 * 100) / 0.5 = 0.06.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> M_star(d1, [[2.0]]).round(12).tolist()
    [[0.06]]
    """
    S = np.asarray(drive.S_G)
    M = np.asarray(M, dtype=float).reshape(drive.n, drive.n)
    inner = np.linalg.solve(S, M) + np.asarray(drive.J_A)[:, None] * S.T
    return inner / np.asarray(drive.K_M)[:, None]


def b_star(drive: Drive, b: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """(n,) b* = K_M^-1 [S_G^-1 b + M_R(qd)] [V], seed 000 eq. (4.15b).

    b is the arm's (n,) bias vector b(q, qd) of (4.4a) [N m].

    Worked example: b = 5 N m, qd = 0.5: (5 / 100 + 0.1) / 0.5 = 0.3 V.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> b_star(d1, [5.0], [0.5]).round(12).tolist()
    [0.3]
    """
    inner = np.linalg.solve(np.asarray(drive.S_G), np.asarray(b, dtype=float)) + M_R(drive, qd)
    return inner / np.asarray(drive.K_M)


def inverse_model(drive: Drive, M: np.ndarray, b: np.ndarray, qdd: np.ndarray,
                  qd: np.ndarray) -> np.ndarray:
    """(n,) command voltages U_s = M* qdd + b* [V], seed 000 eqs. (4.14), (4.15a).

    Worked example: qdd = 10 rad/s^2: 0.06 * 10 + 0.3 = 0.9 V.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> inverse_model(d1, [[2.0]], [5.0], [10.0], [0.5]).round(12).tolist()
    [0.9]
    """
    return M_star(drive, M) @ np.asarray(qdd, dtype=float) + b_star(drive, b, qd)


def inverse_model_from_tau(drive: Drive, tau: np.ndarray, qdd: np.ndarray,
                           qd: np.ndarray) -> np.ndarray:
    """(n,) U_s = K_M^-1 S_G^-1 tau + K_M^-1 [J_A T_G^-1 qdd + M_R(qd)] [V], eq. (4.16).

    tau = M qdd + b is the arm's inverse model (e.g. from recursive
    Newton-Euler), so this is App. C's (C1). Worked example: tau = 2 * 10 + 5:
    25 / 50 + (1e-4 * 100 * 10 + 0.1) / 0.5 = 0.9 V, as `inverse_model`.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> inverse_model_from_tau(d1, [25.0], [10.0], [0.5]).round(12).tolist()
    [0.9]
    """
    S = np.asarray(drive.S_G)
    rotor = np.asarray(drive.J_A) * (S.T @ np.asarray(qdd, dtype=float))
    inner = np.linalg.solve(S, np.asarray(tau, dtype=float)) + rotor + M_R(drive, qd)
    return inner / np.asarray(drive.K_M)


def forward_model(drive: Drive, M: np.ndarray, b: np.ndarray, U_s: np.ndarray,
                  qd: np.ndarray) -> np.ndarray:
    """(n,) joint accelerations qdd = M*^-1 (U_s - b*) [rad/s^2], seed 000 eq. (4.17).

    Worked example: U_s = 0.9 V: (0.9 - 0.3) / 0.06 = 10 rad/s^2.

    >>> from app.arm.robot import Drive
    >>> d1 = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[100.0]], F_v=[1e-3], F_c=[0.05])
    >>> forward_model(d1, [[2.0]], [5.0], [0.9], [0.5]).round(12).tolist()
    [10.0]
    """
    rhs = np.asarray(U_s, dtype=float) - b_star(drive, b, qd)
    return np.linalg.solve(M_star(drive, M), rhs)


def reflected_inertia(drive: Drive) -> np.ndarray:
    """(n, n) joint-side inertia of the motors S_G J_A S_G^T [kg m^2] (= S_G J_A T_G^-1).

    Multiplying (4.15a) by S_G K_M gives S_G K_M U_s = [M + S_G J_A T_G^-1] qdd
    + ..., so the rotors add S_G J_A S_G^T to the arm's M(q) (seed 000 §4.3;
    seed 001 §6.1's diag(r_k^2 J_mk) for diagonal gears). Symmetric positive
    semidefinite; off-diagonal for the RV6 wrist differential.

    >>> from app.arm.robot import Drive
    >>> d = Drive(K_M=[1, 1], J_A=[1e-4, 1e-4], S_G=[[15, -15], [0, 15]])
    >>> (reflected_inertia(d) * 1e4).round(9).tolist()
    [[450.0, -225.0], [-225.0, 225.0]]
    """
    S = np.asarray(drive.S_G)
    return (S * np.asarray(drive.J_A)) @ S.T


# -- DC motor (seed 001 §7.3-7.4) --------------------------------------------------------


def _polymul(*polys: Sequence[float]) -> np.ndarray:
    out = np.array([1.0])
    for p in polys:
        out = np.convolve(out, np.asarray(p, dtype=float))
    return out


@dataclass(frozen=True)
class DCMotor:
    """Permanent-magnet DC motor with gear, seed 001 §7.3-7.4.

    L: armature inductance [H];  R: armature resistance [Ohm]
    K_b: back-emf constant, V_b = K_b dtheta_m/dt [V s/rad]
    K_m: torque constant, tau_m = K_m i [N m/A]
    J_m: rotor + gear inertia J_a + J_g [kg m^2];  B_m: viscous friction [N m s/rad]
    r:   gear ratio, theta_m = r q (seed 001 §6.1) [-]

    Equations (§7.4): L di/dt + R i = V - K_b dtheta_m/dt,
    J_m theta_m'' + B_m theta_m' = K_m i - tau_l / r.
    Transfer functions are (num, den) polynomial coefficients in s, highest
    power first (numpy.polyval order).
    """

    L: float
    R: float
    K_b: float
    K_m: float
    J_m: float
    B_m: float
    r: float = 1.0

    def current_to_torque(self, i: float | np.ndarray) -> float | np.ndarray:
        """tau_m = K_m i [N m] (seed 001 §7.3).

        >>> DCMotor(L=1e-3, R=1.0, K_b=0.05, K_m=0.05, J_m=1e-5, B_m=1e-5).current_to_torque(2.0)
        0.1
        """
        return self.K_m * i

    def back_emf(self, theta_m_dot: float | np.ndarray) -> float | np.ndarray:
        """V_b = K_b dtheta_m/dt [V] (seed 001 §7.3, Faraday's law)."""
        return self.K_b * theta_m_dot

    @property
    def B_e(self) -> float:
        """Electrical damping B_e = K_m K_b / R [N m s/rad] for L/R ~ 0 (seed 001 §7.4)."""
        return self.K_m * self.K_b / self.R

    @property
    def voltage_gain(self) -> float:
        """K_m / R [N m/V]: tau_m = (K_m / R) V - B_e dtheta_m/dt for L = 0 (§7.4).

        This is seed 001 §6.1's "motor constant" K_mk (voltage to torque) and
        seed 000's K_M (4.6) for a voltage-driven motor.
        """
        return self.K_m / self.R

    @property
    def B_total(self) -> float:
        """B_m + B_e [N m s/rad]: §6.1's B_k, "viscous friction and back emf" combined."""
        return self.B_m + self.B_e

    def _char(self) -> np.ndarray:
        """(L s + R)(J_m s + B_m) + K_m K_b, the electromechanical characteristic polynomial."""
        p = _polymul([self.L, self.R], [self.J_m, self.B_m])
        p[-1] += self.K_m * self.K_b
        return p

    def tf_voltage_to_speed(self) -> tuple[np.ndarray, np.ndarray]:
        """Omega_m(s)/V(s) = K_m / [(L s + R)(J_m s + B_m) + K_m K_b] (seed 001 §7.4).

        The armature model; DC gain K_m / (R B_m + K_m K_b) [rad/(V s)].

        >>> m = DCMotor(L=0.0, R=2.0, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=0.0)
        >>> num, den = m.tf_voltage_to_speed()
        >>> float(num[-1] / den[-1])        # 1 / K_b with no friction
        10.0
        """
        return np.array([self.K_m]), self._char()

    def tf_voltage_to_angle(self) -> tuple[np.ndarray, np.ndarray]:
        """Theta_m(s)/V(s) = K_m / ([(L s + R)(J_m s + B_m) + K_m K_b] s) (seed 001 §7.4)."""
        return np.array([self.K_m]), np.append(self._char(), 0.0)

    def tf_load_to_angle(self) -> tuple[np.ndarray, np.ndarray]:
        """Theta_m(s)/tau_l(s) = -(L s + R) / (r [(L s + R)(J_m s + B_m) + K_m K_b] s) (§7.4)."""
        return (-np.array([self.L, self.R]) / self.r, np.append(self._char(), 0.0))

    def tf_voltage_to_angle_reduced(self) -> tuple[np.ndarray, np.ndarray]:
        """L = 0: Theta_m/V = K_m / ([R (J_m s + B_m) + K_m K_b] s) (seed 001 §7.4, §7.5).

        The simplified second-order model R J_m s^2 + (R B_m + K_m K_b) s:
        an integrator and the mechanical pole s = -(R B_m + K_m K_b) / (R J_m).

        >>> m = DCMotor(L=0.0, R=2.0, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=1e-4)
        >>> num, den = m.tf_voltage_to_angle_reduced()
        >>> np.roots(den).round(6).tolist()            # -(2e-4 + 0.01) / 2e-4
        [-51.0, 0.0]
        """
        return (np.array([self.K_m]),
                np.array([self.R * self.J_m, self.R * self.B_m + self.K_m * self.K_b, 0.0]))

    def tf_load_to_angle_reduced(self) -> tuple[np.ndarray, np.ndarray]:
        """L = 0: Theta_m/tau_l = -R / (r [R (J_m s + B_m) + K_m K_b] s).

        Seed 001 §7.4 prints -1 / (r [(J_m s + B_m) + K_m K_b] s): setting L = 0
        in the full disturbance transfer function gives -R / (r [R (J_m s + B_m)
        + K_m K_b] s), i.e. the printed form lacks R (it would need K_m K_b / R).
        """
        return (np.array([-self.R / self.r]),
                np.array([self.R * self.J_m, self.R * self.B_m + self.K_m * self.K_b, 0.0]))

    def as_drive(self) -> Drive:
        """This motor as a one-joint seed 000 `Drive` (L = 0, voltage-driven).

        K_M = K_m / R, J_A = J_m, S_G = r, F_v = B_m + K_m K_b / R, F_c = 0: then
        seed 000 (4.17) and seed 001 §6.1 give the same motion.
        """
        return Drive(K_M=[self.voltage_gain], J_A=[self.J_m], S_G=[[self.r]],
                     F_v=[self.B_total], F_c=[0.0])


# -- geared DC motors in the arm dynamics (seed 001 §6.1) -------------------------------


def geared_mass_matrix(D: np.ndarray, motors: Sequence[DCMotor]) -> np.ndarray:
    """(n, n) M(q) = D(q) + diag(r_k^2 J_mk) [kg m^2], seed 001 §6.1.

    >>> m = DCMotor(L=0.0, R=1.0, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=0.0, r=100.0)
    >>> geared_mass_matrix([[2.0]], [m]).round(12).tolist()
    [[3.0]]
    """
    J = np.array([mk.r**2 * mk.J_m for mk in motors])
    return np.asarray(D, dtype=float) + np.diag(J)


def geared_damping(motors: Sequence[DCMotor]) -> np.ndarray:
    """(n,) B = (r_k^2 B_k) [N m s/rad], seed 001 §6.1, B_k = B_m + K_m K_b / R (§7.4).

    >>> m = DCMotor(L=0.0, R=1.0, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=0.0, r=100.0)
    >>> geared_damping([m]).round(12).tolist()          # 100^2 * 0.01
    [100.0]
    """
    return np.array([mk.r**2 * mk.B_total for mk in motors])


def geared_input(motors: Sequence[DCMotor], V: np.ndarray) -> np.ndarray:
    """(n,) joint input u_k = r_k K_mk V_k [N m], seed 001 §6.1 (K_mk = K_m / R, §7.4).

    >>> m = DCMotor(L=0.0, R=1.0, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=0.0, r=100.0)
    >>> geared_input([m], [2.0]).round(12).tolist()
    [20.0]
    """
    gains = np.array([mk.r * mk.voltage_gain for mk in motors])
    return gains * np.asarray(V, dtype=float)


def geared_forward(D: np.ndarray, h: np.ndarray, qd: np.ndarray, V: np.ndarray,
                   motors: Sequence[DCMotor]) -> np.ndarray:
    """(n,) qdd from M(q) qdd + C(q, qd) qd + B qd + g(q) = u, seed 001 §6.1.

    D: (n, n) arm inertia D(q); h: (n,) C(q, qd) qd + g(q) [N m]; V: (n,) motor
    voltages [V]. Worked example: D = 2, h = 0, qd = 0.1, V = 2 with the motor
    above: (20 - 100 * 0.1) / 3 = 3.333 rad/s^2.

    >>> m = DCMotor(L=0.0, R=1.0, K_b=0.1, K_m=0.1, J_m=1e-4, B_m=0.0, r=100.0)
    >>> geared_forward([[2.0]], [0.0], [0.1], [2.0], [m]).round(6).tolist()
    [3.333333]
    """
    rhs = (geared_input(motors, V) - geared_damping(motors) * np.asarray(qd, dtype=float)
           - np.asarray(h, dtype=float))
    return np.linalg.solve(geared_mass_matrix(D, motors), rhs)
