"""Joint torque -> plant input: the servo voltages U_s of a drive plant, seed 000 eq. (4.16).

A controller that designs a joint torque tau must hand the plant its own
input. For a torque-driven arm that is tau itself. For an arm with motors and
gears (`app.arm.robot.Drive`, seed 000 §4.2-4.3) it is the servo command
voltage vector

    U_s = K_M^-1 S_G^-1 tau + K_M^-1 [J_A T_G^-1 qdd + M_R(Omega)],   Omega = T_G^-1 qd

(seed 000 eq. (4.16), with T_G = (S_G^T)^-1 from (4.11), so T_G^-1 = S_G^T), where
M_R(Omega) = F_v Omega + F_c sign(Omega) is the motor friction of eq. (4.7). The
first term is the gear and motor-constant map; the bracket is the motor-side
inertia and friction, added when the controller knows the motion qd, qdd.

The constant matrices K_M^-1 S_G^-1 and K_M^-1 J_A T_G^-1 are formed once at
construction (no inverse inside the loop). With both qd and qdd given, (4.16) is
ONE matrix-vector product (numpy's per-call overhead, not the flops, is the cost
of 6-vectors): with sigma = sign(T_G^-1 qd),

    U_s = [K_M^-1 S_G^-1 | K_M^-1 J_A T_G^-1 | K_M^-1 F_v T_G^-1 | K_M^-1 F_c] (tau, qdd, qd, sigma)

(`stacked`; a controller model folds its joint friction F_D qd into the qd block,
`RobotModel.inverse`).

Public API
----------
``InputMap(robot)``
    ``.has_drive`` (bool), ``.n`` (int),
    ``.A_tau`` (n, n) = K_M^-1 S_G^-1 (identity without a drive),
    ``.A_acc`` (n, n) = K_M^-1 J_A T_G^-1 (zeros without a drive),
    ``.T_G_inv`` (n, n) = S_G^T, motor speeds Omega = T_G^-1 qd (zeros without a drive),
    ``.has_coulomb`` (bool) whether M_R has a Coulomb part F_c sign(Omega),
    ``.motor_friction(qd) -> (n,)`` K_M^-1 M_R(T_G^-1 qd) [V] (zeros without a drive),
    ``.friction_diag`` (n,) diagonal of the viscous part d(K_M^-1 M_R)/d qd,
    ``__call__(tau, qd=None, qdd=None) -> (n,)`` plant input (eq. 4.16),
    ``stacked(F_D=None) -> (n, 3n | 4n)`` the blocks of (4.16) side by side (F_D (n,):
    joint viscous friction F_D qd added to tau), ``apply(W, tau, qdd, qd, sigma=None) -> (n,)``
    U_s = W (tau, qdd, qd[, sigma]) for such a W (sigma = sign(T_G^-1 qd), computed
    here unless the caller has it).
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Robot
from app.control.kernels import stacked_apply

__all__ = ["InputMap"]

_NO_SIGMA = np.zeros(0)  # no Coulomb column block in W


class InputMap:
    """The map from a joint torque to the plant input, seed 000 eq. (4.16).

    robot:  the robot as the controller believes it; ``robot.drive`` decides
            whether the plant input is U_s [V] (drive) or tau [N m | N].
    """

    def __init__(self, robot: Robot) -> None:
        self.n = robot.n
        drive = robot.drive
        self.has_drive = drive is not None
        if drive is None:
            self.A_tau = np.eye(self.n)
            self.A_acc = np.zeros((self.n, self.n))
            self.T_G_inv = np.zeros((self.n, self.n))  # no motors: Omega = 0
            self._Fv_K = np.zeros(self.n)
            self._Fc_K = np.zeros(self.n)
            self.U_max = np.full(self.n, np.inf)
        else:
            K_inv = 1.0 / drive.K_M
            # K_M^-1 S_G^-1: solve S_G X = I once, then scale rows by 1/K_M (eq. 4.16).
            self.A_tau = K_inv[:, None] * np.linalg.solve(drive.S_G, np.eye(self.n))
            # T_G^-1 = S_G^T (eq. 4.11); K_M^-1 J_A T_G^-1 (eq. 4.14).
            self.T_G_inv = np.array(drive.S_G.T)
            self.A_acc = (K_inv * drive.J_A)[:, None] * self.T_G_inv
            self._Fv_K = K_inv * drive.F_v
            self._Fc_K = K_inv * drive.F_c
            self.U_max = np.array(drive.U_max)
        self.has_coulomb = bool(np.any(self._Fc_K != 0.0))
        # Viscous part of K_M^-1 M_R(T_G^-1 qd) as a matrix: K_M^-1 F_v S_G^T.
        self._Fv_matrix = self._Fv_K[:, None] * self.T_G_inv
        self.friction_diag = np.diag(self._Fv_matrix).copy()
        self._W = self.stacked()

    def stacked(self, F_D: np.ndarray | None = None) -> np.ndarray:
        """(n, 3n), (n, 4n) with Coulomb friction: W with U_s = W (tau, qdd, qd[, sigma]).

        Seed 000 eq. (4.16) with M_R(Omega) = F_v Omega + F_c sign(Omega) (4.7),
        Omega = T_G^-1 qd, sigma = sign(Omega):
        W = [K_M^-1 S_G^-1 | K_M^-1 J_A T_G^-1 | K_M^-1 F_v T_G^-1 | K_M^-1 F_c].
        F_D (n,): joint viscous friction, tau -> tau + F_D qd (eq. 4.2), i.e. the qd
        block gains K_M^-1 S_G^-1 F_D. Without a drive: [I | 0 | F_D].
        """
        qd_block = self._Fv_matrix.copy()
        if F_D is not None:
            qd_block += self.A_tau * np.asarray(F_D, dtype=float)[None, :]
        blocks = [self.A_tau, self.A_acc, qd_block]
        if self.has_coulomb:
            blocks.append(np.diag(self._Fc_K))
        return np.hstack(blocks)

    def apply(self, W: np.ndarray, tau: np.ndarray, qdd: np.ndarray, qd: np.ndarray,
              sigma: np.ndarray | None = None) -> np.ndarray:
        """(n,) U_s = W (tau, qdd, qd[, sigma]) for W = `stacked` (eq. 4.16).

        sigma: (n,) sign(Omega), Omega = T_G^-1 qd (computed here if None; used only
        with Coulomb friction).
        """
        if not self.has_coulomb:
            sigma = _NO_SIGMA
        elif sigma is None:
            sigma = np.sign(np.dot(self.T_G_inv, qd))  # sign(Omega), Omega = T_G^-1 qd
        u = np.empty(W.shape[0])
        stacked_apply(W, tau, qdd, qd, sigma, u)
        return u

    def motor_friction(self, qd: np.ndarray) -> np.ndarray:
        """(n,) K_M^-1 M_R(Omega) [V], Omega = T_G^-1 qd (seed 000 eq. 4.7, 4.8, 4.15b).

        qd: (n,) joint velocities [rad/s | m/s]. Zeros for a torque plant.
        """
        u = self._Fv_matrix @ qd
        if self.has_coulomb:
            u += self._Fc_K * np.sign(self.T_G_inv @ qd)
        return u

    def __call__(
        self,
        tau: np.ndarray,
        qd: np.ndarray | None = None,
        qdd: np.ndarray | None = None,
    ) -> np.ndarray:
        """(n,) plant input for the joint torque tau (n,), seed 000 eq. (4.16).

        Without a drive this is tau (a copy). With a drive:
        U_s = K_M^-1 S_G^-1 tau [+ K_M^-1 J_A T_G^-1 qdd] [+ K_M^-1 M_R(T_G^-1 qd)],
        the bracketed motor terms added when qdd resp. qd is given.
        """
        if not self.has_drive:
            return np.array(tau, dtype=float)
        if qd is not None and qdd is not None:
            return self.apply(self._W, tau, qdd, qd)  # (4.16) as one product
        u = self.A_tau @ tau
        if qdd is not None:
            u += self.A_acc @ qdd
        if qd is not None:
            u += self.motor_friction(qd)
        return u
