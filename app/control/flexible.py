"""Single-link flexible joint: motor-PD, link-PD, feedback linearization (seed 001 §7.7, §8.3.3).

Plant (seed 001 §8.3.3, with §7.7's viscous friction B_l, B_m; q1 link, q2 motor
reflected through the gear, u the reflected motor torque):

    I q1'' + B_l q1' + Mgl sin(q1) + k (q1 - q2) = 0
    J q2'' + B_m q2' + k (q2 - q1)              = u

state x = (x1, x2, x3, x4) = (q1, q1', q2, q2'). Parameters are
`app.robots.flexible_link.FlexibleJointParams` (I, J, k, m, l, g, B_l, B_m; Mgl),
the values the CONTROLLER believes. A controller measures q = (q1, q2),
qd = (q1', q2') and returns the motor torque u as a (1,) array; the set point is
the link angle y_d = ref.q_d[0] (with y_d' = ref.qd_d[0], y_d'' = ref.qdd_d[0]).

Controllers
- `MotorPD`: PD on the motor angle (§7.7, U = -(K_P + K_D s) Theta_m), with the
  static offset that puts the equilibrium exactly at q1 = y_d: the motor set
  point q2_d = y_d + Mgl sin(y_d)/k (spring wound up against gravity) and the
  holding torque u_0 = Mgl sin(y_d):  u = u_0 + K_P (q2_d - q2) - K_D (q2' - q2_d').
  §7.7: stable for all positive gains.
- `LinkPD`: PD on the link angle, u = u_0 + K_P (y_d - q1) - K_D (q1' - y_d').
  §7.7: "the system becomes unstable when the proportional gain reaches the
  value of the coefficient of elasticity" — `link_pd_stability_limit`.
- `FeedbackLinearization` (§8.3.3): y = T(x), u = alpha(x) + beta(x) v with
      T1 = x1,  T2 = x2,  T3 = f2(x) = -(Mgl sin x1 + k (x1 - x3) + B_l x2)/I,
      T4 = L_f T3 = -(Mgl cos x1 + k)/I x2 - (B_l/I) T3 + (k/I) x4,
      beta = 1/(L_g T4) = I J / k,   alpha = -beta L_f T4,
  giving y'''' = v; then pole placement
      v = y_d'''' - c3 (T4 - y_d''') - c2 (T3 - y_d'') - c1 (T2 - y_d') - c0 (T1 - y_d),
      s^4 + c3 s^3 + c2 s^2 + c1 s + c0 = prod (s - p_i).
  With B_l = B_m = 0 this is the seed's result, except that the seed prints
  "(Mgl/I) cos(x1) x2^2" in alpha: d/dx1 of -(Mgl/I) cos(x1) x2 is
  +(Mgl/I) sin(x1) x2, so the term is (Mgl/I) sin(x1) x2^2 (as in Spong's
  derivation; a test pins it against a finite-difference Lie derivative).
  y_d''' and y_d'''' are 0 unless a ``trajectory(t) -> (y, y', y'', y''', y'''')``
  is given.

Analysis (the linearisation at the equilibrium q1 = q1_eq, where gravity adds
the stiffness Mgl cos q1_eq to the link, p_l = I s^2 + B_l s + k + Mgl cos q1_eq):
- motor-PD: p_l(s) (J s^2 + (B_m + K_D) s + k + K_P) - k^2;
- link-PD:  p_l(s) (J s^2 + B_m s + k) - k^2 + k (K_P + K_D s)   (§7.7's
  p_l p_m - k^2 plus the feedback);
- FL: the chosen poles.
The quartic a4 s^4 + ... + a0 is Hurwitz iff all a_i > 0, a3 a2 > a4 a1 and
a1 (a3 a2 - a4 a1) > a3^2 a0 (Routh-Hurwitz). For link-PD a0 = k (Mgl cos q1_eq + K_P),
so the threshold is K_P < a1 (a3 a2 - a4 a1)/(a3^2 k) - Mgl cos q1_eq. With B_l = 0
and K_D = 0 it is exactly K_P < k (the seed's statement), whatever Mgl and B_m > 0.

Public API
----------
``MotorPD(params, *, Kp, Kd, gravity_offset=True, dt=1e-3)``
``LinkPD(params, *, Kp, Kd, gravity_offset=True, dt=1e-3)``
``FeedbackLinearization(params, *, poles=None, p=-10.0, trajectory=None, dt=1e-3)``
    (poles: 4 values, complex in conjugate pairs; else a 4-fold real pole p < 0).
    All: ``update(meas, ref) -> (1,)`` motor torque [N m]; ``set_gains(...)`` live
    (Kp, Kd, gravity_offset | poles, p); ``params`` replaceable via ``set_params(params)``.
    Signals: u, y_d, e (= y_d - q1); FL also T (4,) and v.
``fl_coordinates(params, x) -> (4,)`` T1..T4; ``fl_alpha_beta(params, x) -> (alpha, beta)``;
``plant_rhs(params, x, u) -> (4,)`` x' (for analysis and tests);
``char_poly(kind, gains, params, q1_eq=0.0) -> (5,)`` coefficients a4..a0,
kind "motor_pd" | "link_pd" | "fl" (gains dict: Kp, Kd | poles or p);
``closed_loop_poles(kind, gains, params, q1_eq=0.0) -> (4,) complex``;
``link_pd_stability_limit(params, Kd=0.0, q1_eq=0.0) -> float`` (K_P threshold; -inf if
no K_P > 0 stabilises, e.g. without friction);
``poly_from_poles(poles) -> (5,)`` (1, c3, c2, c1, c0) of prod (s - p_i);
``root_locus(kind, Kp_values, Kd, params) -> (N, 4) complex`` the poles over a K_P range,
each column one continuous branch.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping
from math import cos, sin

import numpy as np

from app.control.base import Controller, Measurement, Setpoint
from app.robots.flexible_link import FlexibleJointParams

__all__ = [
    "MotorPD", "LinkPD", "FeedbackLinearization", "fl_coordinates", "fl_alpha_beta",
    "plant_rhs", "char_poly", "closed_loop_poles", "link_pd_stability_limit", "poly_from_poles",
    "root_locus",
]

KINDS = ("motor_pd", "link_pd", "fl")


def plant_rhs(p: FlexibleJointParams, x: np.ndarray, u: float) -> np.ndarray:
    """(4,) x' = f(x) + g(x) u of seed 001 §8.3.3 Step 1 (plus §7.7 friction B_l, B_m)."""
    x1, x2, x3, x4 = x
    return np.array([
        x2,
        -(p.Mgl * np.sin(x1) + p.k * (x1 - x3) + p.B_l * x2) / p.I,
        x4,
        (p.k * (x1 - x3) - p.B_m * x4 + u) / p.J,
    ])


def fl_coordinates(p: FlexibleJointParams, x: np.ndarray) -> np.ndarray:
    """(4,) y = T(x) = (T1, T2, T3, T4), seed 001 §8.3.3 Step 4 (y, y', y'', y''' of y = q1).

    x: (4,) state (q1, q1', q2, q2') [rad, rad/s]. With B_l = 0:
    T3 = -(Mgl sin x1 + k (x1 - x3))/I, T4 = -(Mgl cos x1 + k)/I x2 + (k/I) x4.
    """
    x1, x2, x3, x4 = (float(v) for v in x)
    T3 = -(p.Mgl * sin(x1) + p.k * (x1 - x3) + p.B_l * x2) / p.I
    T4 = -(p.Mgl * cos(x1) + p.k) / p.I * x2 - p.B_l / p.I * T3 + p.k / p.I * x4
    return np.array([x1, x2, T3, T4])


def fl_alpha_beta(p: FlexibleJointParams, x: np.ndarray) -> tuple[float, float]:
    """(alpha, beta) of u = alpha(x) + beta(x) v, seed 001 §8.3.3 Step 5.

    beta = 1/(L_g T4) = I J/k; alpha = -beta L_f T4 with (derived; the seed's
    "cos(x1) x2^2" is sin(x1) x2^2)
    L_f T4 = dT4/dx1 x2 + dT4/dx2 f2 + dT4/dx3 x4 + dT4/dx4 f4,
    dT4/dx1 = (Mgl sin x1/I) x2 + (B_l/I)(Mgl cos x1 + k)/I,
    dT4/dx2 = -(Mgl cos x1 + k)/I + (B_l/I)^2,  dT4/dx3 = -(B_l/I)(k/I),  dT4/dx4 = k/I,
    f2 = T3, f4 = (k (x1 - x3) - B_m x4)/J.
    """
    x1, x2, x3, x4 = (float(v) for v in x)
    I, J, k, Bl, Mgl = p.I, p.J, p.k, p.B_l, p.Mgl
    s1, c1 = sin(x1), cos(x1)
    f2 = -(Mgl * s1 + k * (x1 - x3) + Bl * x2) / I
    f4 = (k * (x1 - x3) - p.B_m * x4) / J
    dT4 = (Mgl * s1 / I * x2 + Bl / I * (Mgl * c1 + k) / I,
           -(Mgl * c1 + k) / I + (Bl / I) ** 2,
           -(Bl / I) * (k / I),
           k / I)
    LfT4 = dT4[0] * x2 + dT4[1] * f2 + dT4[2] * x4 + dT4[3] * f4
    beta = I * J / k
    return -beta * LfT4, beta


def poly_from_poles(poles) -> np.ndarray:
    """(5,) real coefficients (1, c3, c2, c1, c0) of prod (s - p_i) for 4 poles, Re p_i < 0.

    A scalar p gives the 4-fold pole (s - p)^4.
    """
    pl = np.atleast_1d(np.asarray(poles, dtype=complex))
    if pl.size == 1:
        pl = np.repeat(pl, 4)
    if pl.size != 4:
        raise ValueError(f"need 4 poles (or one repeated), got {pl.size}")
    if np.any(pl.real >= 0):
        raise ValueError(f"poles must have negative real parts, got {pl}")
    c = np.poly(pl)
    if np.max(np.abs(c.imag)) > 1e-9 * np.max(np.abs(c)):
        raise ValueError("complex poles must come in conjugate pairs")
    return c.real.copy()


def _gain(gains: Mapping[str, float], name: str, default: float | None = None) -> float:
    if name in gains:
        return float(gains[name])
    if default is None:
        raise KeyError(f"gains need {name!r}")
    return default


def char_poly(kind: str, gains: Mapping, p: FlexibleJointParams,
              q1_eq: float = 0.0) -> np.ndarray:
    """(5,) characteristic polynomial a4..a0 of the loop linearised at q1 = q1_eq.

    kind: "motor_pd" | "link_pd" (gains Kp [N m/rad], Kd [N m s/rad]) or "fl"
    (gains poles (4,) or p). Seed 001 §7.7 (p_l p_m - k^2) with gravity stiffness
    Mgl cos q1_eq on the link (§8.3.3).
    """
    if kind == "fl":
        return poly_from_poles(gains.get("poles", gains.get("p", -10.0)))
    Kp, Kd = _gain(gains, "Kp"), _gain(gains, "Kd", 0.0)
    pl = np.array([p.I, p.B_l, p.k + p.Mgl * np.cos(q1_eq)])
    if kind == "motor_pd":
        c = np.polymul(pl, [p.J, p.B_m + Kd, p.k + Kp])
        c[-1] -= p.k**2
        return c
    if kind == "link_pd":
        c = np.polymul(pl, [p.J, p.B_m, p.k])
        c[-1] += -p.k**2 + p.k * Kp
        c[-2] += p.k * Kd
        return c
    raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")


def closed_loop_poles(kind: str, gains: Mapping, p: FlexibleJointParams,
                      q1_eq: float = 0.0) -> np.ndarray:
    """(4,) closed-loop poles [1/s] of the linearised loop (roots of `char_poly`), sorted."""
    if kind == "fl":
        pl = np.atleast_1d(np.asarray(gains.get("poles", gains.get("p", -10.0)), dtype=complex))
        roots = np.repeat(pl, 4) if pl.size == 1 else pl
    else:
        roots = np.roots(char_poly(kind, gains, p, q1_eq))
    return np.sort_complex(roots.astype(complex))


def root_locus(kind: str, Kp_values: np.ndarray, Kd: float, p: FlexibleJointParams,
               q1_eq: float = 0.0) -> np.ndarray:
    """(N, 4) complex closed-loop poles of a PD (kind "motor_pd" | "link_pd") at each
    K_P of ``Kp_values`` (N,) [N m/rad] with K_D = Kd: the root locus of seed 001 §7.7.

    Column j is one branch: the poles at each gain are ordered to continue the
    branches of the previous gain (the permutation with the least total move), so a
    column drawn as a line is a branch of the locus.

    >>> from app.robots.flexible_link import FLEX
    >>> L = root_locus("link_pd", np.linspace(1.0, 40.0, 40), 0.0, FLEX)
    >>> L.shape, bool(np.all(np.abs(np.diff(L, axis=0)) < 2.0))
    ((40, 4), True)
    """
    orders = np.array(list(itertools.permutations(range(4))))
    out = np.empty((len(Kp_values), 4), dtype=complex)
    for j, Kp in enumerate(Kp_values):
        roots = closed_loop_poles(kind, {"Kp": float(Kp), "Kd": Kd}, p, q1_eq)
        if j:
            roots = roots[orders[np.argmin(np.abs(roots[orders] - out[j - 1]).sum(axis=1))]]
        out[j] = roots
    return out


def link_pd_stability_limit(p: FlexibleJointParams, Kd: float = 0.0,
                            q1_eq: float = 0.0) -> float:
    """K_P threshold [N m/rad] above which link-PD is unstable (Routh-Hurwitz, closed form).

    Seed 001 §7.7. For the quartic a4..a0 of `char_poly("link_pd")` (a0 = k (Mgl cos q1_eq
    + K_P), the others independent of K_P): K_P < a1 (a3 a2 - a4 a1)/(a3^2 k) - Mgl cos q1_eq.
    Returns -inf when no K_P makes it stable (a3 <= 0, i.e. no friction, or
    a3 a2 <= a4 a1). Also needed: K_P > -Mgl cos q1_eq (a0 > 0).
    With B_l = 0, K_D = 0, B_m > 0 the threshold is k.
    """
    a4, a3, a2, a1, _ = char_poly("link_pd", {"Kp": 0.0, "Kd": Kd}, p, q1_eq)
    det2 = a3 * a2 - a4 * a1
    if a3 <= 0 or det2 <= 0 or a1 <= 0:
        return -np.inf
    return float(a1 * det2 / (a3**2 * p.k) - p.Mgl * np.cos(q1_eq))


class _FlexController(Controller):
    """Shared plumbing: params, (1,) output, signals."""

    def __init__(self, params: FlexibleJointParams, dt: float) -> None:
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.params = params
        self.dt = float(dt)
        self._sig: dict[str, np.ndarray | float] = {"u": np.zeros(1), "y_d": 0.0, "e": 0.0}

    def set_params(self, params: FlexibleJointParams) -> None:
        """Replace the controller's model parameters (I, J, k, Mgl, B_l, B_m)."""
        self.params = params

    def reset(self, meas: Measurement) -> None:
        self._sig = {"u": np.zeros(1), "y_d": 0.0, "e": 0.0}

    def signals(self) -> dict[str, np.ndarray | float]:
        return dict(self._sig)


class _PDBase(_FlexController):
    def __init__(self, params: FlexibleJointParams, *, Kp: float, Kd: float,
                 gravity_offset: bool = True, dt: float = 1e-3) -> None:
        super().__init__(params, dt)
        self.Kp, self.Kd = self._check("Kp", Kp), self._check("Kd", Kd)
        self.gravity_offset = bool(gravity_offset)

    @staticmethod
    def _check(name: str, v: float) -> float:
        v = float(v)
        if not np.isfinite(v) or v < 0:
            raise ValueError(f"{name} must be finite and >= 0, got {v}")
        return v

    def set_gains(self, **gains) -> None:
        new = {}
        for k, v in gains.items():
            if k in ("Kp", "Kd"):
                new[k] = self._check(k, v)
            elif k == "gravity_offset":
                new[k] = bool(v)
            else:
                raise KeyError(f"{type(self).__name__} has no gain {k!r}")
        for k, v in new.items():
            setattr(self, k, v)

    def _offset(self, y_d: float) -> float:
        """Holding torque u_0 = Mgl sin(y_d): the motor torque at the equilibrium q1 = y_d."""
        return self.params.Mgl * np.sin(y_d) if self.gravity_offset else 0.0


class MotorPD(_PDBase):
    """PD on the motor angle q2 (seed 001 §7.7), equilibrium placed at q1 = y_d.

    u = u_0 + K_P (q2_d - q2) - K_D (q2' - q2_d'), q2_d = y_d + Mgl sin(y_d)/k,
    u_0 = Mgl sin(y_d) (gravity_offset=True; else q2_d = y_d, u_0 = 0).
    params: `FlexibleJointParams`; Kp [N m/rad], Kd [N m s/rad].
    """

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        p = self.params
        y_d, yd_d = float(ref.q_d[0]), float(ref.qd_d[0])
        if self.gravity_offset:
            q2_d = y_d + p.Mgl * np.sin(y_d) / p.k
            q2d_d = yd_d * (1.0 + p.Mgl * np.cos(y_d) / p.k)
        else:
            q2_d, q2d_d = y_d, yd_d
        u = self._offset(y_d) + self.Kp * (q2_d - meas.q[1]) - self.Kd * (meas.qd[1] - q2d_d)
        out = np.array([u])
        self._sig = {"u": out, "y_d": y_d, "e": y_d - float(meas.q[0]), "q2_d": q2_d}
        return out


class LinkPD(_PDBase):
    """PD on the link angle q1 (seed 001 §7.7): u = u_0 + K_P (y_d - q1) - K_D (q1' - y_d').

    Unstable for K_P above `link_pd_stability_limit` (= k for B_l = 0, K_D = 0).
    """

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        y_d, yd_d = float(ref.q_d[0]), float(ref.qd_d[0])
        e = y_d - float(meas.q[0])
        u = self._offset(y_d) + self.Kp * e - self.Kd * (float(meas.qd[0]) - yd_d)
        out = np.array([u])
        self._sig = {"u": out, "y_d": y_d, "e": e}
        return out


class FeedbackLinearization(_FlexController):
    """u = alpha(x) + beta(x) v with pole placement on y'''' = v (seed 001 §8.3.3).

    params:     `FlexibleJointParams` the controller believes.
    poles:      4 closed-loop poles [1/s] (complex in conjugate pairs); else
    p:          one 4-fold real pole [1/s] (< 0).
    trajectory: optional t -> (y_d, y_d', y_d'', y_d''', y_d''''); else the setpoint
                (q_d[0], qd_d[0], qdd_d[0]) with y_d''' = y_d'''' = 0.
    """

    def __init__(self, params: FlexibleJointParams, *, poles=None, p: float = -10.0,
                 trajectory: Callable[[float], np.ndarray] | None = None,
                 dt: float = 1e-3) -> None:
        super().__init__(params, dt)
        self.trajectory = trajectory
        self._set_poles(p if poles is None else poles)

    def _set_poles(self, poles) -> None:
        c = poly_from_poles(poles)
        pl = np.atleast_1d(np.asarray(poles, dtype=complex))
        self.poles = np.repeat(pl, 4) if pl.size == 1 else pl
        self.c = c[1:][::-1].copy()  # (c0, c1, c2, c3)

    def set_gains(self, **gains) -> None:
        for k in gains:
            if k not in ("poles", "p"):
                raise KeyError(f"FeedbackLinearization has no gain {k!r}")
        if "poles" in gains:
            self._set_poles(gains["poles"])
        elif "p" in gains:
            self._set_poles(gains["p"])

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        x = np.array([meas.q[0], meas.qd[0], meas.q[1], meas.qd[1]], dtype=float)
        if self.trajectory is not None:
            yd = np.asarray(self.trajectory(meas.t), dtype=float)
        else:
            yd = np.array([ref.q_d[0], ref.qd_d[0], ref.qdd_d[0], 0.0, 0.0], dtype=float)
        T = fl_coordinates(self.params, x)
        err = T - yd[:4]
        v = yd[4] - float(self.c @ err)
        alpha, beta = fl_alpha_beta(self.params, x)
        out = np.array([alpha + beta * v])
        self._sig = {"u": out, "y_d": float(yd[0]), "e": float(yd[0] - x[0]), "T": T, "v": v}
        return out
