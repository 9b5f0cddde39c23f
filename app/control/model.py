"""The controller's OWN model of the robot: M, b, g, inverse model; M*, b* with a drive.

A controller computes with the robot it believes in (the ``robot`` given
here), which may differ from the plant (payload, model errors): that is the
"~" of seed 000 eq. (5.14). Pinocchio (``app.robots.pinocchio_model``) is the
engine; viscous joint friction F_D qd, which Pinocchio does not model, is
added here.

Equations:
- rigid arm, seed 000 eq. (4.4a): tau = M(q) qdd + b(q, qd), b = G + C + F_D qd;
- whole electromechanical plant, seed 000 eq. (4.15a/b):
  U_s = M*(q) qdd + b*(q, qd),
  M* = K_M^-1 [S_G^-1 M(q) + J_A T_G^-1],
  b* = K_M^-1 [S_G^-1 b(q, qd) + M_R(T_G^-1 qd)];
  (`M_star`, `b_star` via app.arm.actuators.M_star / b_star);
- the same inverse model evaluated as eq. (4.16), U_s = K_M^-1 S_G^-1 tau +
  K_M^-1 [J_A T_G^-1 qdd + M_R], with tau from one RNE pass and the constant
  matrices of `InputMap` formed once: `inverse`, what every model-based control law
  (5.13), (5.14) calls for M*~ v + b*~. The law is written in numpy in app.arm.actuators
  (`inverse_model` (4.15a), `inverse_model_from_tau` (4.16), a solve per call);
  `inverse` is its fast form (hot: once per controller sample at 1 kHz), tested equal
  to it (tests/control/test_model.py, to 1e-10: another order of summation), and
  `bind_inverse` the same arithmetic on a loop's live arrays, bit for bit
  (tests/control/test_bound_forms.py).

Public API
----------
``RobotModel(robot)``
    ``.robot``, ``.n``, ``.model`` (pin.Model), ``.data`` (pin.Data, reused),
    ``.fd`` (n,) viscous joint friction, ``.has_drive``, ``.input_map`` (`InputMap`);
    ``M(q) -> (n, n)``, ``b(q, qd) -> (n,)``, ``g(q) -> (n,)``, ``tau(q, qd, qdd) -> (n,)``;
    with a drive: ``M_star(q) -> (n, n)``, ``b_star(q, qd) -> (n,)`` (ValueError without);
    plant-input forms (U_s with a drive, tau without):
    ``inertia(q)`` (M* or M), ``bias(q, qd)`` (b* or b), ``gravity_input(q)``
    (K_M^-1 S_G^-1 g or g), ``inverse(q, qd, qdd, sigma=None)`` (M* qdd + b* or
    M qdd + b; sigma = sign(T_G^-1 qd) if the caller computed it already),
    ``bind_inverse(q, qd, out) -> f(qdd, sigma)`` (the same on fixed live arrays),
    ``friction_diag`` (n,) diagonal viscous friction in plant-input units
    (F_D* of seed 000 eq. (5.25): K_M^-1 (S_G^-1 F_D + F_v T_G^-1) diagonal, or F_D).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from app.arm import actuators
from app.arm.robot import Robot
from app.control.kernels import stacked_apply
from app.control.output import InputMap
from app.robots.pinocchio_model import build_model

__all__ = ["RobotModel"]


class RobotModel:
    """The controller's model of ``robot`` (Pinocchio + friction + drive).

    robot: the robot as the controller believes it (may differ from the plant).
    All methods take (n,) float arrays; results are fresh arrays.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.n = robot.n
        self.model = build_model(robot)
        self.data = self.model.createData()
        self.fd = np.array([lk.fd for lk in robot.links], dtype=float)
        self.input_map = InputMap(robot)
        self.has_drive = self.input_map.has_drive
        lower = np.tril_indices(self.n, -1)
        # flat indices of the strict lower triangle and of its mirror image (symmetrise M)
        self._lower_flat = np.ravel_multi_index(lower, (self.n, self.n))
        self._upper_flat = np.ravel_multi_index(lower[::-1], (self.n, self.n))
        # F_D* (eq. 5.25): viscous friction seen at the plant input, diagonal part.
        self.friction_diag = np.diag(self.input_map.A_tau * self.fd[None, :]).copy() \
            + self.input_map.friction_diag
        # (4.16) with tau = RNE + F_D qd as one product: U_s = W (tau_RNE, qdd, qd, sigma)
        self._W_inverse = self.input_map.stacked(self.fd)

    # -- the rigid arm, seed 000 eq. (4.4a) ----------------------------------
    def M(self, q: np.ndarray) -> np.ndarray:
        """(n, n) joint-space inertia matrix M(q) [kg m^2 | kg] (pin.crba, symmetrised)."""
        M = np.ascontiguousarray(pin.crba(self.model, self.data, q))  # fresh, C order
        flat = M.reshape(-1)                             # a view of M
        flat[self._lower_flat] = flat[self._upper_flat]  # M_ik = M_ki below the diagonal
        return M

    def b(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """(n,) b(q, qd) = C(q, qd) + G(q) + F_D qd [N m | N], seed 000 eq. (4.4a/b)."""
        return pin.nonLinearEffects(self.model, self.data, q, qd) + self.fd * qd

    def g(self, q: np.ndarray) -> np.ndarray:
        """(n,) gravity torques G(q) [N m | N], seed 000 eq. (4.4b)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def tau(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """(n,) tau = M(q) qdd + b(q, qd) by RNE, seed 000 eq. (4.1), (4.2), (4.4a)."""
        return pin.rnea(self.model, self.data, q, qd, qdd) + self.fd * qd

    # -- the whole electromechanical plant, seed 000 eq. (4.15b) -----------
    def _need_drive(self) -> None:
        if not self.has_drive:
            raise ValueError(f"robot {self.robot.name!r} has no drive: M*, b* undefined")

    def M_star(self, q: np.ndarray) -> np.ndarray:
        """(n, n) M*(q) = K_M^-1 [S_G^-1 M(q) + J_A T_G^-1] [V s^2/rad], seed 000 eq. (4.15b)."""
        self._need_drive()
        return actuators.M_star(self.robot.drive, self.M(q))

    def b_star(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """(n,) b*(q, qd) = K_M^-1 [S_G^-1 b(q, qd) + M_R(T_G^-1 qd)] [V], seed 000 eq. (4.15b)."""
        self._need_drive()
        return actuators.b_star(self.robot.drive, self.b(q, qd), qd)

    # -- plant-input forms (U_s with a drive, tau without) -----------------
    def inertia(self, q: np.ndarray) -> np.ndarray:
        """(n, n) M*(q) with a drive, else M(q): the plant's input-side inertia."""
        if not self.has_drive:
            return self.M(q)
        return np.dot(self.input_map.A_tau, self.M(q)) + self.input_map.A_acc  # (4.15b)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """(n,) b*(q, qd) with a drive, else b(q, qd)."""
        if not self.has_drive:
            return self.b(q, qd)
        return self.input_map(self.b(q, qd), qd)  # (4.15b), fast form

    def gravity_input(self, q: np.ndarray) -> np.ndarray:
        """(n,) the plant input that holds gravity: K_M^-1 S_G^-1 G(q) (drive) or G(q)."""
        g = pin.computeGeneralizedGravity(self.model, self.data, q)
        return self.input_map.A_tau @ g if self.has_drive else g.copy()

    def inverse(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                sigma: np.ndarray | None = None) -> np.ndarray:
        """(n,) plant input causing qdd at (q, qd): M* qdd + b* or M qdd + b.

        Seed 000 eq. (4.15a) evaluated as (4.16): one RNE pass for
        tau = M qdd + b (eq. 4.4a), then U_s = K_M^-1 S_G^-1 tau +
        K_M^-1 [J_A T_G^-1 qdd + M_R(T_G^-1 qd)] (`actuators.inverse_model_from_tau`).
        Without a drive: tau. The drive form is one product, the viscous joint friction
        F_D qd of tau folded into it (`InputMap.stacked`): U_s = W (tau_RNE, qdd, qd,
        sigma), sigma = sign(T_G^-1 qd) the motors' Coulomb direction (given, or computed
        here).
        """
        tau = pin.rnea(self.model, self.data, q, qd, qdd)   # M qdd + C + G (eq. 4.4a)
        if not self.has_drive:
            return self.fd * qd + tau                        # + F_D qd (eq. 4.2)
        return self.input_map.apply(self._W_inverse, tau, qdd, qd, sigma)  # (4.16)

    def bind_inverse(self, q: np.ndarray, qd: np.ndarray,
                     out: np.ndarray) -> Callable[[np.ndarray, np.ndarray | None], None]:
        """`inverse` with q, qd (n,) and out (n,) fixed: ``f(qdd, sigma)`` writes the
        plant input for (q, qd, qdd) as they are at the call into out (which must not
        share memory with them), with the arithmetic of `inverse`. For a controller
        bound to a loop's live arrays (`Controller.bind`); the model's constants are
        taken once here."""
        rnea, model, data = pin.rnea, self.model, self.data
        if not self.has_drive:
            fd = self.fd

            def torque(qdd: np.ndarray, sigma: np.ndarray | None = None) -> None:
                tau = rnea(model, data, q, qd, qdd)          # eq. (4.4a)
                np.multiply(fd, qd, out=out)                 # + F_D qd (eq. 4.2)
                np.add(out, tau, out=out)
            return torque
        W, coulomb, T_G_inv = self._W_inverse, self.input_map.has_coulomb, self.input_map.T_G_inv
        no_sigma = np.zeros(0)

        def voltage(qdd: np.ndarray, sigma: np.ndarray | None = None) -> None:
            tau = rnea(model, data, q, qd, qdd)              # eq. (4.4a)
            if not coulomb:
                sigma = no_sigma
            elif sigma is None:
                sigma = np.sign(np.dot(T_G_inv, qd))        # sign(Omega), Omega = T_G^-1 qd
            stacked_apply(W, tau, qdd, qd, sigma, out)       # eq. (4.16)
        return voltage
