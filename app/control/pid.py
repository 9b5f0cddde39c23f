"""Independent joint control: discrete PID (seed 001 §7.5-7.6) and PD / PD + gravity (§6.2).

`PID` is seed 001 §7.5's sampled regulator, one per joint, vectorised:

    u[k] = P[k] + I[k] + D[k] + u_ff[k]
    P[k]   = K (b q_d[k] - q[k])                       (b = 1: the seed's P = K e)
    I[k+1] = I[k] + K h / T_i e[k]                     (forward Euler, I[0] = 0)
    D[k]   = T_f/(T_f + h) D[k-1] + K T_d/(T_f + h) (e_D[k] - e_D[k-1]),  e_D = c q_d - q
    u_ff   = J qdd_d + B qd_d                          (feedforward F(s) ~ 1/G(s), §7.6)

The D line is the backward-Euler discretisation of the derivative filter
T_f dD/dt + D = K T_d de_D/dt with T_f = T_d / N. With T_f = T_d/N it reads
D[k] = T_d/(T_d + N h) (D[k-1] + K N (e_D[k] - e_D[k-1])), the seed's formula;
the seed prints "- K N (e[k] - e[k-1])", which is the sign for the derivative
of the measurement (c = 0: e_D = -q) — with e it must be "+" (derived here).
``derivative="measured"`` uses the measured velocity instead of a difference:
T_f dD/dt + D = K T_d (c qd_d - qd).

Setpoint weights b, c (Astrom & Hagglund, "Advanced PID Control", 2006, §3.4 —
outside the seeds) keep a setpoint step from kicking the D term (c = 0) and
soften the P kick (b < 1).

Output saturation u_min <= u <= u_max (§7.5: "the problem of input
saturation"), with an anti-windup scheme (the seed names the need, not the
scheme; both below are from Astrom & Hagglund §3.5):
- ``"back-calculation"``: I[k+1] += h / T_t (u_sat[k] - u[k]), tracking time T_t
  (default sqrt(T_i T_d), or T_i / 2 without D);
- ``"clamping"``: conditional integration, I frozen while the output saturates
  and e drives it further into saturation;
- ``"none"``: plain integration (windup).

`PDGravity` is seed 001 §6.2.2, u = K_p (q_d - q) + K_d (qd_d - qd) + g(q)
(the seed writes -K_p (q - q_d) - K_d qd for q_d = const; with qd_d = 0 it is the
same); ``gravity_at="q_d"`` is the PD+ variant g(q_d); `PD` is §6.2.1 without g.
Their torques go to the plant input through the controller's `InputMap`
(U_s = K_M^-1 S_G^-1 u with a drive, seed 000 eq. (4.16)).

Public API
----------
``PID(n, *, K, Ti=inf, Td=0.0, N=10.0, Tf=None, b=1.0, c=0.0, u_min=-inf, u_max=inf,
anti_windup="back-calculation", Tt=None, ff_J=0.0, ff_B=0.0, derivative="difference",
dt=1e-3)``; ``PID.parallel(n, *, Kp, Ki=0.0, Kd=0.0, **options)``.
    Gains are scalars (shared) or (n,) arrays; ``set_gains(K=..., Ti=..., Td=..., N=...,
    Tf=..., b=..., c=..., Tt=..., u_min=..., u_max=..., ff_J=..., ff_B=..., Kp=..., Ki=...,
    Kd=...)`` live. Signals: e, u_P, u_I, u_D, u_ff, u (saturated output), u_raw.
``PDGravity(model, *, Kp, Kd, gravity=True, gravity_at="q", dt=1e-3)``,
``PD(model, *, Kp, Kd, dt=1e-3)`` (model: `RobotModel`). Signals: e, tau, u.
"""

from __future__ import annotations

import numpy as np

from app.control.base import Controller, DiscreteController, Measurement, Setpoint
from app.control.model import RobotModel

__all__ = ["PID", "PDGravity", "PD"]

_AW_SCHEMES = ("back-calculation", "clamping", "none")
_PID_GAINS = ("K", "Ti", "Td", "N", "Tf", "b", "c", "Tt", "u_min", "u_max", "ff_J", "ff_B")


class PID(DiscreteController):
    """Sampled per-joint PID with filtered D, setpoint weights, saturation, anti-windup.

    Seed 001 §7.5 (discrete PID, ZOH) and §7.6 (feedforward J qdd_d + B qd_d).

    n:            number of joints.
    K:            proportional gain [plant input / rad], scalar or (n,).
    Ti:           integral time [s] (inf: no I).  Td: derivative time [s] (0: no D).
    N:            derivative filter ratio, T_f = Td / N (seed: 10 <= N <= 100).
    Tf:           derivative filter time constant [s]; overrides N when given.
    b, c:         setpoint weights of the P and D terms.
    u_min, u_max: output limits [plant input].
    anti_windup:  "back-calculation" | "clamping" | "none".
    Tt:           back-calculation tracking time [s] (default sqrt(Ti Td), or Ti/2).
    ff_J, ff_B:   feedforward J qdd_d + B qd_d (seed 001 §7.6).
    derivative:   "difference" (of the sampled error, the seed's D[k]) or "measured" (qd).
    dt:           sampling period h [s].
    """

    def __init__(
        self,
        n: int,
        *,
        K: float | np.ndarray,
        Ti: float | np.ndarray = np.inf,
        Td: float | np.ndarray = 0.0,
        N: float | np.ndarray = 10.0,
        Tf: float | np.ndarray | None = None,
        b: float | np.ndarray = 1.0,
        c: float | np.ndarray = 0.0,
        u_min: float | np.ndarray = -np.inf,
        u_max: float | np.ndarray = np.inf,
        anti_windup: str = "back-calculation",
        Tt: float | np.ndarray | None = None,
        ff_J: float | np.ndarray = 0.0,
        ff_B: float | np.ndarray = 0.0,
        derivative: str = "difference",
        dt: float = 1e-3,
    ) -> None:
        if anti_windup not in _AW_SCHEMES:
            raise ValueError(f"anti_windup must be one of {_AW_SCHEMES}, got {anti_windup!r}")
        if derivative not in ("difference", "measured"):
            raise ValueError(f"derivative must be 'difference' or 'measured', got {derivative!r}")
        self.n = int(n)
        self.dt = dt  # checked (DiscreteController); derived at the end
        self.anti_windup = anti_windup
        self.derivative = derivative
        self._Tf_given = Tf is not None
        self._Tt_given = Tt is not None
        vals = dict(K=K, Ti=Ti, Td=Td, N=N, Tf=0.0 if Tf is None else Tf, b=b, c=c,
                    Tt=1.0 if Tt is None else Tt, u_min=u_min, u_max=u_max, ff_J=ff_J, ff_B=ff_B)
        for name, v in vals.items():
            setattr(self, name, self._vec(name, v))
        self._start_at_rest()

    @classmethod
    def parallel(cls, n: int, *, Kp, Ki=0.0, Kd=0.0, **options) -> PID:
        """PID from parallel gains u = Kp e + Ki int e + Kd e' (K = Kp, Ti = Kp/Ki, Td = Kd/Kp)."""
        Kp, Ki, Kd = (np.broadcast_to(np.asarray(x, dtype=float), (n,)) for x in (Kp, Ki, Kd))
        if np.any(Kp <= 0):
            raise ValueError("PID.parallel needs Kp > 0")
        with np.errstate(divide="ignore"):
            Ti = np.where(Ki > 0, Kp / np.where(Ki > 0, Ki, 1.0), np.inf)
        return cls(n, K=Kp, Ti=Ti, Td=Kd / Kp, **options)

    # -- tuning ---------------------------------------------------------------
    def _vec(self, name: str, v) -> np.ndarray:
        a = np.array(np.broadcast_to(np.asarray(v, dtype=float), (self.n,)))
        if name in ("Ti", "Tt") and np.any(a <= 0):
            raise ValueError(f"{name} must be > 0, got {v}")
        if name in ("Td", "Tf") and np.any(a < 0):
            raise ValueError(f"{name} must be >= 0, got {v}")
        if name == "N" and np.any(a <= 0):
            raise ValueError(f"N must be > 0, got {v}")
        return a

    def _derive(self) -> None:
        """Discrete coefficients from (K, Ti, Td, N | Tf, Tt) and h (seed 001 §7.5)."""
        h = self.dt
        if np.any(self.u_min > self.u_max):
            raise ValueError("u_min must be <= u_max")
        self._Tf = self.Tf if self._Tf_given else self.Td / self.N
        self._ki = self.K * h / self.Ti  # forward Euler I[k+1] = I[k] + K h / Ti e[k]
        denom = self._Tf + h
        self._ad = self._Tf / denom
        self._bd = self.K * self.Td / denom  # times (e_D[k] - e_D[k-1]), or times h e_D' [k]
        if not self._Tt_given:
            self.Tt = np.where(self.Td > 0, np.sqrt(self.Ti * np.maximum(self.Td, 1e-300)),
                               0.5 * self.Ti)
        self._kt = np.where(np.isfinite(self.Ti), h / self.Tt, 0.0)

    @property
    def Kp(self) -> np.ndarray:
        """(n,) parallel proportional gain K."""
        return self.K.copy()

    @property
    def Ki(self) -> np.ndarray:
        """(n,) parallel integral gain K / Ti."""
        return self.K / self.Ti

    @property
    def Kd(self) -> np.ndarray:
        """(n,) parallel derivative gain K Td."""
        return self.K * self.Td

    def set_gains(self, **gains) -> None:
        """Change tuning live (no reset): any of the constructor gains, or Kp/Ki/Kd."""
        Kp = gains.pop("Kp", None)
        Ki = gains.pop("Ki", None)
        Kd = gains.pop("Kd", None)
        new = {}
        for name, v in gains.items():
            if name not in _PID_GAINS:
                raise KeyError(f"PID has no gain {name!r}")
            new[name] = self._vec(name, v)
        if Kp is not None or Ki is not None or Kd is not None:
            Kp_v = self._vec("K", self.K if Kp is None else Kp)
            if np.any(Kp_v <= 0):
                raise ValueError("Kp must be > 0")
            Ki_v = self.Ki if Ki is None else self._vec("Ki", Ki)
            Kd_v = self.Kd if Kd is None else self._vec("Kd", Kd)
            new["K"] = Kp_v
            new["Ti"] = np.where(Ki_v > 0, Kp_v / np.where(Ki_v > 0, Ki_v, 1.0), np.inf)
            new["Td"] = Kd_v / Kp_v
        if "Tf" in new:
            self._Tf_given = True
        if "N" in new:
            self._Tf_given = False if "Tf" not in new else self._Tf_given
        if "Tt" in new:
            self._Tt_given = True
        old = {name: getattr(self, name) for name in new}
        for name, v in new.items():
            setattr(self, name, v)
        try:
            self._derive()
        except ValueError:
            for name, v in old.items():
                setattr(self, name, v)
            self._derive()
            raise

    # -- the loop ---------------------------------------------------------------
    def reset(self, meas: Measurement) -> None:
        self._I = np.zeros(self.n)
        self._D = np.zeros(self.n)
        self._eD_prev: np.ndarray | None = None
        self._sig = {k: np.zeros(self.n) for k in ("e", "u_P", "u_I", "u_D", "u_ff", "u",
                                                   "u_raw")}

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        """(n,) saturated plant input u[k] (seed 001 §7.5), then advance I to I[k+1]."""
        q, q_d = meas.q, ref.q_d
        e = q_d - q
        P = self.K * (self.b * q_d - q)
        if self.derivative == "difference":
            eD = self.c * q_d - q
            if self._eD_prev is None:  # D[0] = 0: no difference before the first sample
                self._eD_prev = eD
            self._D = self._ad * self._D + self._bd * (eD - self._eD_prev)
            self._eD_prev = eD
        else:
            self._D = self._ad * self._D + self._bd * self.dt * (self.c * ref.qd_d - meas.qd)
        ff = self.ff_J * ref.qdd_d + self.ff_B * ref.qd_d
        u_raw = P + self._I + self._D + ff
        u = np.minimum(np.maximum(u_raw, self.u_min), self.u_max)
        self._sig.update(e=e, u_P=P, u_I=self._I.copy(), u_D=self._D.copy(), u_ff=ff, u=u,
                         u_raw=u_raw)
        dI = self._ki * e
        if self.anti_windup == "back-calculation":
            dI = dI + self._kt * (u - u_raw)
        elif self.anti_windup == "clamping":
            excess = u_raw - u
            dI = np.where(excess * e > 0.0, 0.0, dI)
        self._I = self._I + dI
        return u

    def signals(self) -> dict[str, np.ndarray | float]:
        return dict(self._sig)


class PDGravity(Controller):
    """PD with gravity compensation, seed 001 §6.2.2: u = K_p e + K_d e' + g(q).

    e = q_d - q, e' = qd_d - qd; with q_d = const, qd_d = 0 this is the seed's
    u = -K_p (q - q_d) - K_d qd + g(q) (GAS for K_p > 0, K_d + B > 0).
    ``gravity_at="q_d"`` gives the PD+ controller g(q_d) (§6.2.2, GAS if
    K_p - alpha I > 0 with alpha the Lipschitz constant of g). ``gravity=False``
    gives plain PD (§6.2.1). The joint torque goes to the plant input by
    seed 000 eq. (4.16) (U_s = K_M^-1 S_G^-1 u with a drive).

    model:     the controller's `RobotModel`.
    Kp, Kd:    gains [N m/rad], [N m s/rad] (joint side), scalar or (n,).
    gravity:   add g; gravity_at: "q" (measured) or "q_d" (PD+).
    """

    def __init__(self, model: RobotModel, *, Kp, Kd, gravity: bool = True,
                 gravity_at: str = "q", dt: float = 1e-3) -> None:
        if gravity_at not in ("q", "q_d"):
            raise ValueError(f"gravity_at must be 'q' or 'q_d', got {gravity_at!r}")
        self.model = model
        self.n = model.n
        self.dt = float(dt)
        self.gravity = bool(gravity)
        self.gravity_at = gravity_at
        self.Kp = self._vec(Kp)
        self.Kd = self._vec(Kd)
        self._sig: dict[str, np.ndarray] = {}

    def _vec(self, v) -> np.ndarray:
        return np.array(np.broadcast_to(np.asarray(v, dtype=float), (self.n,)))

    def set_gains(self, **gains) -> None:
        for k, v in gains.items():
            if k in ("Kp", "Kd"):
                setattr(self, k, self._vec(v))
            elif k == "gravity":
                self.gravity = bool(v)
            else:
                raise KeyError(f"{type(self).__name__} has no gain {k!r}")

    def reset(self, meas: Measurement) -> None:
        self._sig = {}

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        e = ref.q_d - meas.q
        tau = self.Kp * e + self.Kd * (ref.qd_d - meas.qd)
        if self.gravity:
            tau = tau + self.model.g(meas.q if self.gravity_at == "q" else ref.q_d)
        u = self.model.input_map(tau)
        self._sig = {"e": e, "tau": tau, "u": u}
        return u

    def signals(self) -> dict[str, np.ndarray | float]:
        return dict(self._sig)


class PD(PDGravity):
    """Plain PD, seed 001 §6.2.1: u = K_p (q_d - q) + K_d (qd_d - qd) (no gravity term)."""

    def __init__(self, model: RobotModel, *, Kp, Kd, dt: float = 1e-3) -> None:
        super().__init__(model, Kp=Kp, Kd=Kd, gravity=False, dt=dt)
