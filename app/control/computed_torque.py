"""Computed torque / feedback linearization, seed 001 §6.3.1 (and seed 000 §5.2 eq. 5.15-5.16).

With the controller's own model (M~, b~ = C~ qd + B~ qd + g~):

    u = M~(q) v + C~(q, qd) qd + B~ qd + g~(q) = M~(q) v + b~(q, qd)
    v = qdd_d - K_d (qd - qd_d) - K_p (q - q_d)

so that, if the model is exact, qdd = v and the error e = q - q_d obeys

    e'' + K_d e' + K_p e = 0          (seed 001 §6.3.1)

per joint: poles s^2 + K_d s + K_p = (s - p1)(s - p2). For a drive plant the
same law is written at the plant input with M*, b* (seed 000 eq. (4.15a)):
U_s = M*~(q) v + b*~(q, qd), evaluated as eq. (4.16) by `RobotModel.inverse`.

Public API
----------
``ComputedTorque(model, *, Kp, Kd, dt=1e-3)`` (model: `RobotModel`; Kp, Kd scalar or (n,)).
``ComputedTorque.from_poles(model, poles, dt=1e-3)``: poles = (p1, p2) shared by all
joints, or a scalar p (a double pole), real parts < 0: K_p = p1 p2, K_d = -(p1 + p2).
``gains_from_poles(p1, p2) -> (Kp, Kd)``.
Signals: e (= q_d - q, the lab's error sign), v, u.
"""

from __future__ import annotations

import numpy as np

from app.control.base import Controller, Measurement, Setpoint
from app.control.model import RobotModel

__all__ = ["ComputedTorque", "gains_from_poles"]


def gains_from_poles(p1: complex, p2: complex | None = None) -> tuple[float, float]:
    """(K_p, K_d) with s^2 + K_d s + K_p = (s - p1)(s - p2), seed 001 §6.3.1.

    p1, p2: closed-loop error poles [1/s], real or a complex-conjugate pair,
    Re < 0; p2 = None means a double pole at p1.
    """
    p2 = p1 if p2 is None else p2
    p1c, p2c = complex(p1), complex(p2)
    if abs((p1c + p2c).imag) > 1e-9 * (1 + abs(p1c)) or abs((p1c * p2c).imag) > 1e-9 * (
            1 + abs(p1c) ** 2):
        raise ValueError("complex poles must come as a conjugate pair")
    if p1c.real >= 0 or p2c.real >= 0:
        raise ValueError(f"poles must have negative real parts, got {p1}, {p2}")
    return float((p1c * p2c).real), float(-(p1c + p2c).real)


class ComputedTorque(Controller):
    """u = M~(q) [qdd_d + K_d (qd_d - qd) + K_p (q_d - q)] + b~(q, qd), seed 001 §6.3.1.

    model:  the controller's `RobotModel` (torque plant: M, b; drive: M*, b*).
    Kp, Kd: error-dynamics gains [1/s^2], [1/s], scalar or (n,).
    """

    def __init__(self, model: RobotModel, *, Kp, Kd, dt: float = 1e-3) -> None:
        self.model = model
        self.n = model.n
        self.dt = float(dt)
        self.Kp = self._vec("Kp", Kp)
        self.Kd = self._vec("Kd", Kd)
        self._sig: dict[str, np.ndarray] = {}

    @classmethod
    def from_poles(cls, model: RobotModel, poles, dt: float = 1e-3) -> ComputedTorque:
        """Gains placing both error poles of every joint (seed 001 §6.3.1)."""
        p = np.atleast_1d(np.asarray(poles))
        Kp, Kd = gains_from_poles(p[0], p[1] if p.size > 1 else None)
        return cls(model, Kp=Kp, Kd=Kd, dt=dt)

    def _vec(self, name: str, v) -> np.ndarray:
        a = np.array(np.broadcast_to(np.asarray(v, dtype=float), (self.n,)))
        if np.any(a < 0):
            raise ValueError(f"{name} must be >= 0, got {v}")
        return a

    def set_gains(self, **gains) -> None:
        new = {}
        for k, v in gains.items():
            if k not in ("Kp", "Kd"):
                raise KeyError(f"ComputedTorque has no gain {k!r}")
            new[k] = self._vec(k, v)
        for k, v in new.items():
            setattr(self, k, v)

    def reset(self, meas: Measurement) -> None:
        self._sig = {}

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        e = ref.q_d - meas.q
        v = ref.qdd_d + self.Kd * (ref.qd_d - meas.qd) + self.Kp * e
        u = self.model.inverse(meas.q, meas.qd, v)
        self._sig = {"e": e, "v": v, "u": u}
        return u

    def signals(self) -> dict[str, np.ndarray | float]:
        return dict(self._sig)
