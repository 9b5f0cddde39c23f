"""Model-reference adaptive single-axis control (MRAC), seed 000 §5.3 (eq. 5.23-5.25).

Each axis is controlled on its own (Fig. 5.7): the plant seen by axis i is

    M*_ii(t) q'' + F_D q' = u - (coupling b*_i, M*_ik q_k'' as a disturbance)

with the pose dependence of M*_ii(q) read as a time dependence. The control
law of Fig. 5.8 is

    u = K_P(t) (q_d - q) - K_V(t) q'

so the loop obeys (5.24): M*/K_P q'' + (K_V + F_D)/K_P q' + q = q_d. The
reference model (5.23) is a PT2

    a q_R'' + b q_R' + q_R = q_d,     a = T^2, b = 2 d T,

and K_P, K_V are adapted from eps = q_R - q so that (5.25) holds,
M*/K_P -> a and (K_V + F_D)/K_P -> b.

Adaptation rule. The seed points to optimisation methods (Dubowsky & DesForges
1979: gradient/MIT rule). Two rules are implemented, the default being the
one with a stability proof:

- ``rule="lyapunov"`` (Parks 1966 / Landau 1979 design). With
  phi_P = K_P/M - 1/a, phi_V = (K_V + F_D)/M - b/a, w1 = q_d - q, w2 = q' the
  error e = (eps, eps') obeys (derived here from (5.23), (5.24))

      eps'' = -(1/a) eps - (b/a) eps' - phi_P w1 + phi_V w2.

  With V = e^T P e + phi_P^2/gamma_P' + phi_V^2/gamma_V', A_m^T P + P A_m = -Q
  (A_m = [[0, 1], [-1/a, -b/a]]) the rule

      dK_P/dt =  gamma_P eps_f (q_d - q),   dK_V/dt = -gamma_V eps_f q',
      eps_f = (0 1) P e = p12 eps + p22 eps'

  gives dV/dt = -e^T Q e <= 0 for constant M (M folded into gamma). The
  Lyapunov equation in closed form (a0 = 1/a, a1 = b/a) gives
  p12 = q11/(2 a0), p22 = (2 p12 + q22)/(2 a1); we take the unit-consistent
  Q = c diag(1, a), so p12 = c a/2, p22 = c a^2/b and (p22 folded into gamma)
  eps_f = lam eps + eps' with lam = p12/p22 = b/(2a) = d/T [1/s]. Any
  0 < lam < b/a keeps (lam + s)/(s^2 + (b/a) s + 1/a)
  strictly positive real (Kalman-Yakubovich), so ``lam`` may be set.
- ``rule="mit"`` (gradient of eps^2/2, Whitaker's MIT rule as used by Dubowsky &
  DesForges). Sensitivities from (5.24): d q/d K_P ~ G_R[q_d - q]/K_P and
  d q/d K_V ~ -G_R[q']/K_P with G_R = 1/(a s^2 + b s + 1) (the reference model as
  sensitivity filter), so

      dK_P/dt = gamma_P eps z_P,  dK_V/dt = -gamma_V eps z_V,
      z_P = G_R[q_d - q],         z_V = G_R[q']

  (1/K_P folded into gamma). No stability guarantee: large gamma or fast
  changes of M make it oscillate or diverge, as the seed warns.

The gammas are relative to the nominal start gain K_P0 = M*_ii/a of each
axis (the rates above are multiplied by K_P0), so one gamma suits axes and
robots whose inertias differ by orders of magnitude (U_s in V or tau in N m):
units 1/rad^2 (Lyapunov rule, eps_f in rad/s) or 1/(rad^2 s) (MIT rule); gamma_P
~ 100, gamma_V ~ 10 suit errors of ~0.01 rad at T = 0.1 s.

Both rules take the optional normalisation 1/(1 + mu (w1^2 + w2^2)) (w the
regressor signals), keep K_P_min <= K_P <= K_P_max (K_P > 0) and K_V_min <= K_V
<= K_V_max, and a freeze switch ``adapt=False`` (gains held) for comparison.
Adaptation is forward Euler at the sampling period. Nothing damps the
adaptation loop beyond this: after a load drop (M* halves) the gains are
wrong for the lighter arm, eps is excited and the coupled plant/adaptation
loop rings down ("weakly damped oscillations", seed 000 §5.3).

Initial gains (reset): from the controller model's nominal M*_ii at the
measured pose (or ``M_nominal`` if given), K_P0 = M*_ii/a, K_V0 = b K_P0 - F_D*,
unless ``K_P0`` / ``K_V0`` are given. With ``gravity=True`` the model's gravity
input g*(q) is added to u (not in the seed's scheme, which treats it as part of
the disturbance; off by default).

Public API
----------
``MRAC(model, *, T=0.1, d=1.0, gamma_P=100.0, gamma_V=10.0, rule="lyapunov", lam=None, mu=0.0,
K_P0=None, K_V0=None, M_nominal=None, K_P_min=None, K_P_max=None, K_V_min=0.0, K_V_max=inf,
adapt=True, gravity=False, dt=1e-3)`` (model: `RobotModel`; vectors (n,) or scalars).
    ``set_gains(T=, d=, gamma_P=, gamma_V=, mu=, lam=, adapt=, gravity=)`` live.
    ``K_P``, ``K_V`` (n,) current gains. Signals: q_R, qd_R, eps, eps_f, K_P, K_V, u,
    alpha (= M*_nom/K_P), beta (= (K_V + F_D*)/K_P).
``SingleAxisModel(M, F_D=0.0)``: a stand-in `RobotModel`-like for a 1-DOF (or n
decoupled) plant M q'' + F_D q' = u, for labs/tests without a robot.

The law is `MRAC.update`: the lines above in numpy, one per equation, as a student
reads them beside the seed. `bind` (the real-time loop's path, `Controller.bind`) runs
the same lines compiled (`app.control.kernels.mrac_sample`, hot: once per sample at
1 kHz) on the loop's live arrays; tests/control/test_bound_forms.py holds the two
equal bit for bit, and tests/sim/test_loop.py a whole closed-loop run of each.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from app.control.base import DiscreteController, Measurement, Setpoint
from app.control.kernels import mrac_sample
from app.control.model import RobotModel
from app.control.reference_model import pt2_zoh, zoh_step

__all__ = ["MRAC", "SingleAxisModel"]

_RULES = ("lyapunov", "mit")


class SingleAxisModel:
    """n decoupled axes M_i q_i'' + F_D,i q_i' = u_i as the controller believes them.

    Provides what `MRAC` reads from a `RobotModel`: ``n``, ``inertia(q)``,
    ``friction_diag``, ``gravity_input(q)`` (zeros).
    """

    def __init__(self, M, F_D=0.0) -> None:
        self.M_diag = np.atleast_1d(np.asarray(M, dtype=float)).copy()
        self.n = self.M_diag.size
        self.friction_diag = np.array(np.broadcast_to(np.asarray(F_D, dtype=float), (self.n,)))

    def inertia(self, q: np.ndarray) -> np.ndarray:
        return np.diag(self.M_diag)

    def gravity_input(self, q: np.ndarray) -> np.ndarray:
        return np.zeros(self.n)


class MRAC(DiscreteController):
    """Single-axis loops u = K_P (q_d - q) - K_V q' with K_P, K_V adapted (seed 000 §5.3).

    model:    `RobotModel` (or `SingleAxisModel`): nominal M*_ii, F_D* for the start gains.
    T, d:     reference model (5.23) as a = T^2, b = 2 d T [s], scalar or (n,).
    gamma_P:  adaptation gain of K_P; gamma_V: of K_V, both relative to K_P0 = M*_ii/a.
    rule:     "lyapunov" (default) or "mit".
    lam:      eps_f = lam eps + eps' (Lyapunov rule) [1/s], default d/T; 0 < lam < 2 d/T.
    mu:       normalisation weight (0: none).
    K_P0, K_V0, M_nominal: start gains / nominal inertia (defaults: from the model at reset).
    K_P_min, K_P_max, K_V_min, K_V_max: gain bounds (K_P_min > 0; defaults 1e-3 K_P0, 1e3 K_P0).
    adapt:    False freezes the gains (comparison).
    gravity:  add the model's gravity input (default off, as in the seed).
    """

    def __init__(
        self,
        model: RobotModel | SingleAxisModel,
        *,
        T=0.1,
        d=1.0,
        gamma_P=100.0,
        gamma_V=10.0,
        rule: str = "lyapunov",
        lam=None,
        mu: float = 0.0,
        K_P0=None,
        K_V0=None,
        M_nominal=None,
        K_P_min=None,
        K_P_max=None,
        K_V_min=0.0,
        K_V_max=np.inf,
        adapt: bool = True,
        gravity: bool = False,
        dt: float = 1e-3,
    ) -> None:
        if rule not in _RULES:
            raise ValueError(f"rule must be one of {_RULES}, got {rule!r}")
        self.model = model
        self.n = model.n
        self.dt = dt  # checked (DiscreteController); derived at the end
        self.rule = rule
        self.T = self._vec("T", T, positive=True)
        self.d = self._vec("d", d, positive=True)
        self.gamma_P = self._vec("gamma_P", gamma_P)
        self.gamma_V = self._vec("gamma_V", gamma_V)
        self._lam_given = lam is not None
        self.lam = self._vec("lam", 1.0 if lam is None else lam, positive=True)
        self.mu = float(mu)
        self._K_P0 = None if K_P0 is None else self._vec("K_P0", K_P0, positive=True)
        self._K_V0 = None if K_V0 is None else self._vec("K_V0", K_V0, nonneg=False)
        self._M_nom = None if M_nominal is None else self._vec("M_nominal", M_nominal, True)
        self._bounds = (K_P_min, K_P_max, K_V_min, K_V_max)
        self.adapt = bool(adapt)
        self.gravity = bool(gravity)
        self._start_at_rest()

    # -- tuning ---------------------------------------------------------------
    def _vec(self, name: str, v, positive: bool = False, nonneg: bool = True) -> np.ndarray:
        a = np.array(np.broadcast_to(np.asarray(v, dtype=float), (self.n,)))
        if np.any(np.isnan(a)) or (positive and np.any(a <= 0)) or (nonneg and np.any(a < 0)):
            raise ValueError(f"{name} must be {'> 0' if positive else '>= 0'}, got {v}")
        return a

    def _derive(self) -> None:
        """a, b of (5.23), lam, and the exact ZOH step of the reference model G_R."""
        self.a = self.T**2              # (5.23): a = T^2
        self.b = 2.0 * self.d * self.T  # b = 2 d T
        a0, a1 = 1.0 / self.a, self.b / self.a
        # q_R'' + a1 q_R' + a0 q_R = a0 q_d, i.e. (5.23) divided by a, held over a sample
        self._Phi, self._Gam = pt2_zoh(a0, a1, self.dt)
        if not self._lam_given:
            self.lam = self.d / self.T  # = b/(2a), from Q = c diag(1, a) (module docstring)
        if np.any(self.lam >= a1):
            raise ValueError(f"lam must be < b/a = 2 d/T = {a1} (strict positive realness)")
        # the same coefficients as rows for the compiled sample (`mrac_sample`'s Z)
        Phi, Gam = self._Phi, self._Gam
        self._Z = np.ascontiguousarray(np.stack((Phi[:, 0, 0], Phi[:, 0, 1], Phi[:, 1, 0],
                                                 Phi[:, 1, 1], Gam[:, 0], Gam[:, 1])))
        if hasattr(self, "K_scale"):
            self._rates()

    def _rates(self) -> None:
        """The per-joint constants of a sample (P of `mrac_sample`): lam, the forward-Euler
        step h K_P0 of the adaptation (times gamma_P, gamma_V), the gain bounds, M_nom, F_D."""
        self._P = np.ascontiguousarray(np.stack((
            self.lam, self.dt * self.K_scale, self.gamma_P, self.gamma_V,
            self.K_P_min, self.K_V_min, self.K_P_max, self.K_V_max,
            self.M_nominal_used, self.model.friction_diag)))

    def set_gains(self, **gains) -> None:
        """Change T, d, gamma_P, gamma_V, mu, lam, adapt, gravity live (no reset)."""
        old = {k: getattr(self, k) for k in ("T", "d", "gamma_P", "gamma_V", "mu", "lam",
                                            "adapt", "gravity", "_lam_given")}
        try:
            for k, v in gains.items():
                if k in ("T", "d"):
                    setattr(self, k, self._vec(k, v, positive=True))
                elif k in ("gamma_P", "gamma_V"):
                    setattr(self, k, self._vec(k, v))
                elif k == "lam":
                    self.lam = self._vec(k, v, positive=True)
                    self._lam_given = True
                elif k == "mu":
                    if not float(v) >= 0:
                        raise ValueError(f"mu must be >= 0, got {v}")
                    self.mu = float(v)
                elif k in ("adapt", "gravity"):
                    setattr(self, k, bool(v))
                else:
                    raise KeyError(f"MRAC has no gain {k!r}")
            self._derive()
        except (KeyError, ValueError):
            for k, v in old.items():
                setattr(self, k, v)
            self._derive()
            raise

    # -- the loop ---------------------------------------------------------------
    @property
    def K_P(self) -> np.ndarray:
        """(n,) current position gains K_P (a copy)."""
        return self._K[:self.n].copy()

    @K_P.setter
    def K_P(self, value) -> None:
        self._K = np.concatenate((np.asarray(value, dtype=float).reshape(self.n),
                                  self._K[self.n:]))

    @property
    def K_V(self) -> np.ndarray:
        """(n,) current velocity gains K_V (a copy)."""
        return self._K[self.n:].copy()

    @K_V.setter
    def K_V(self, value) -> None:
        self._K = np.concatenate((self._K[:self.n],
                                  np.asarray(value, dtype=float).reshape(self.n)))

    def reset(self, meas: Measurement) -> None:
        M_nom = self._M_nom
        if M_nom is None:
            M_nom = np.diag(self.model.inertia(np.asarray(meas.q, dtype=float))).copy()
        self.M_nominal_used = M_nom
        F = self.model.friction_diag
        K_P = M_nom / self.a if self._K_P0 is None else self._K_P0.copy()
        K_V = self.b * K_P - F if self._K_V0 is None else self._K_V0.copy()
        self.K_scale = M_nom / self.a  # the nominal K_P0: gammas are relative to it
        K_P_min, K_P_max, K_V_min, K_V_max = self._bounds
        self.K_P_min = 1e-3 * K_P if K_P_min is None else self._vec("K_P_min", K_P_min, True)
        self.K_P_max = 1e3 * K_P if K_P_max is None else self._vec("K_P_max", K_P_max, True)
        self.K_V_min = self._vec("K_V_min", K_V_min, nonneg=False)
        self.K_V_max = self._vec("K_V_max", K_V_max, nonneg=False)
        K_V = np.clip(K_V, self.K_V_min, self.K_V_max)
        self._K = np.concatenate((K_P, K_V))  # K = (K_P, K_V)
        self._rates()
        # x = (q_R, q_R') [+ MIT filter states (z_P, z_P', z_V, z_V') = 0]
        zero = np.zeros(self.n)
        parts = [np.asarray(meas.q, dtype=float), np.asarray(meas.qd, dtype=float)]
        self._x = np.concatenate(parts + ([zero] * 4 if self.rule == "mit" else []))
        # what the signals show (the last sample's, `signals`): x and K at the sample, u,
        # and (eps, eps_f, alpha, beta); at rest eps = 0
        self._shown = (self._x, self._K, zero, np.concatenate(
            (zero, zero, M_nom / K_P, (K_V + F) / K_P)))

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        """(n,) u = K_P (q_d - q) - K_V q' (Fig. 5.8); then adapt K_P, K_V and advance q_R.

        The law of seed 000 §5.3 (module docstring) for one sample, one line each.
        """
        n = self.n
        q, qd, q_d = (np.asarray(v, dtype=float) for v in (meas.q, meas.qd, ref.q_d))
        x, K = self._x, self._K
        q_R, qd_R = x[:n], x[n:2 * n]            # reference model (5.23), at this sample
        K_P, K_V = K[:n], K[n:]
        w1 = q_d - q                             # position error
        u = K_P * w1 - K_V * qd                  # Fig. 5.8
        if self.gravity:
            u = u + self.model.gravity_input(q)  # + g*(q) (not in the seed's scheme)
        eps = q_R - q                            # model-following error
        eps_d = qd_R - qd
        eps_f = self.lam * eps + eps_d           # eps_f = lam eps + eps'
        # dK_P/dt = gamma_P e phi_P, dK_V/dt = -gamma_V e phi_V with, by the rule,
        if self.rule == "lyapunov":              # e = eps_f, (phi_P, phi_V) = (w1, q')
            e, phi_P, phi_V = eps_f, w1, qd
        else:                                    # MIT: e = eps, (phi_P, phi_V) = (z_P, z_V)
            z_P, z_Pd, z_V, z_Vd = x[2 * n:3 * n], x[3 * n:4 * n], x[4 * n:5 * n], x[5 * n:]
            e, phi_P, phi_V = eps, z_P, z_V
        alpha = self.M_nominal_used / K_P                # M*/K_P         -> a  (5.25)
        beta = (K_V + self.model.friction_diag) / K_P    # (K_V + F_D)/K_P -> b
        if self.adapt:  # forward Euler, rates times K_P0, normalised by 1 + mu |phi|^2
            step = self.dt * self.K_scale / (1.0 + self.mu * (phi_P**2 + phi_V**2))
            K_P = np.clip(K_P + step * self.gamma_P * e * phi_P, self.K_P_min, self.K_P_max)
            K_V = np.clip(K_V - step * self.gamma_V * e * phi_V, self.K_V_min, self.K_V_max)
        Phi, Gam = self._Phi, self._Gam          # exact ZOH steps, q_d and q held
        state = [*zoh_step(Phi, Gam, q_R, qd_R, q_d)]           # (q_R, q_R') by (5.23)
        if self.rule == "mit":                   # the sensitivity filters G_R[w1], G_R[q']
            state += [*zoh_step(Phi, Gam, z_P, z_Pd, w1), *zoh_step(Phi, Gam, z_V, z_Vd, qd)]
        self._shown = (x, K, u, np.concatenate((eps, eps_f, alpha, beta)))
        self._x = np.concatenate(state)
        self._K = np.concatenate((K_P, K_V))
        return u

    def bind(self, q: np.ndarray, qd: np.ndarray,
             u: np.ndarray) -> Callable[[float, Setpoint], None] | None:
        """`update` compiled (`mrac_sample`), reading q, qd and writing u in place
        (`Controller.bind`): the same numbers, bit for bit."""
        n = self.n
        if q.shape != (n,) or qd.shape != (n,) or u.shape != (n,):
            return None
        flags = (self.rule == "lyapunov") | (bool(self.adapt) << 1)
        gravity = self.model.gravity_input if self.gravity else None
        # (x, K, sig) alternate between two sets of buffers: a sample reads x and K from
        # the set the last one wrote
        m = self._x.size
        buffers = itertools.cycle([(np.empty(m), np.empty(2 * n), np.empty(4 * n))
                                   for _ in range(2)])

        def bound(t: float, ref: Setpoint) -> None:
            x_next, K_next, sig = next(buffers)
            x, K = self._x, self._K
            mrac_sample(self._P, self._Z, q, qd, ref.q_d, x, K, self.mu, flags,
                        x_next, K_next, sig, u)
            if gravity is not None:
                np.add(u, gravity(q), out=u)
            self._shown = (x, K, u, sig)
            self._x, self._K = x_next, K_next
        return bound

    def signals(self) -> dict[str, np.ndarray | float]:
        # views, valid until the next sample (`Controller.signals`)
        x, K, u, sig = self._shown
        n = self.n
        return {"q_R": x[:n], "qd_R": x[n:2 * n], "eps": sig[:n], "eps_f": sig[n:2 * n],
                "K_P": K[:n], "K_V": K[n:], "u": u, "alpha": sig[2 * n:3 * n],
                "beta": sig[3 * n:]}
