"""Model-based control with a reference model, seed 000 §5.1 (eq. 5.2-5.14).

Per joint i a linear reference behaviour between q_d and q is chosen (5.2):

    qdd_i + a1_i qd_i + a0_i q_i = b2_i qdd_d,i + b1_i qd_d,i + b0_i q_d,i

- PT2 (time constant T_i, damping d_i), eq. (5.4)/(5.9):
  a0 = b0 = 1/T^2, a1 = 2 d/T, b1 = b2 = 0; Q/Q_d = 1/(1 + 2 d T s + T^2 s^2) (5.5).
- PT1 (time constant T_i), eq. (5.6)/(5.10):
  a0 = b0 = 1/T^2, a1 = 2/T, b1 = 1/T, b2 = 0; Q/Q_d = 1/(1 + T s) (5.7).
- general (5.2)/(5.3) ("general"): a0 = b0 = 1/T^2, a1 = 2 d/T as the PT2, with b1_i
  [1/s] and b2_i chosen: Q/Q_d = (b0 + b1 s + b2 s^2)/(a0 + a1 s + s^2). B2 = I, B1 = A1
  (B0 = A0 always) makes the numerator the denominator, Q/Q_d = 1: with e = q_d - q,
  (5.11) in (5.15) gives e'' + A1 e' + A0 e = 0 (the form (5.16) of §5.2, K_v = A1,
  K_p = A0): exact tracking of a smooth q_d; b1 = b2 = 0 is the PT2.

Solved for qdd this is the control vector (5.11)

    r0 = B2 qdd_d + B1 qd_d + B0 q_d - A0 q - A1 qd

and the control law (5.14), with the controller's own model M*~, b*~:

    U_s = M*~(q) r0 + b*~(q, qd)        (torque plant: tau = M~(q) r0 + b~(q, qd))

evaluated as seed 000 eq. (4.16) by `RobotModel.inverse` (one RNE pass).

PT1 and a step in q_d. (5.7) is (5.6) with the zero (1 + T s)/T^2 cancelling
one of the double pole at -1/T. The zero needs qd_d: for a step of height D in
q_d at t0, qd_d = D delta(t - t0), and the term B1 qd_d = (D/T) delta makes qd
jump by D/T at t0; from the state (q0, D/T) the critically damped loop
qdd + 2/T qd + q/T^2 = q_d/T^2 moves exactly along q0 + D (1 - exp(-(t - t0)/T)),
no overshoot. Without that impulse (qd_d = 0) the loop is the critically damped
PT2 1/(1 + T s)^2 instead. A sampled controller cannot emit an impulse; with
``pt1_qd="difference"`` (default) it uses the backward difference
(q_d[k] - q_d[k-1]) / h for qd_d, a pulse of area D over one sample, so qd
reaches D/T within one sample and the loop follows 1/(1 + T s) to O(h/T),
delayed by about h/2 (q_d[-1] is the measured q at reset: an initial offset
counts as a step at t = 0). ``pt1_qd="setpoint"`` takes qd_d from the setpoint
(a smooth trajectory that supplies its own derivative).

The reference model's OWN response q_ref (the ghost arm, e = q_ref - q) is
integrated exactly for a zero-order-held q_d (both B1 = B2 = 0 for PT2, and for
PT1 the transfer function is first order; the general model's numerator is applied to
the PT2 part, below):
- PT2: x = (q_ref, qd_ref), x' = [[0, 1], [-a0, -a1]] x + [0, a0]^T q_d,
  x[k+1] = Phi x[k] + Gamma q_d[k], Phi = e^{A h}, Gamma = int_0^h e^{A s} ds B
  (matrix exponential of the augmented matrix, per joint, on each gain change);
- PT1: q_ref[k+1] = q_d[k] + (q_ref[k] - q_d[k]) e^{-h/T}, qd_ref = (q_d - q_ref)/T;
- general: with z the PT2 response (z'' + A1 z' + A0 z = A0 q_d, the same exact ZOH),
  (b0 + b1 s + b2 s^2)/(a0 + a1 s + s^2) = b2 + ((b1 - a1 b2) s + a0 (1 - b2))/(...), so
  q_ref = B2 q_d + (B1 - A1 B2) A0^-1 z' + (I - B2) z (q_ref = q_d for B2 = I, B1 = A1),
  qd_ref = B2 qd_d + (B1 - A1 B2) A0^-1 z'' + (I - B2) z';
state initialised at the measured q (and qd for PT2 and general) on reset.

Public API
----------
``ReferenceModelController(model, *, kind="PT2", T=0.1, d=1.0, b1=0.0, b2=0.0,
pt1_qd="difference", dt=1e-3)`` (model: `RobotModel`; T [s], d, b1 [1/s], b2 scalar or
(n,); b1, b2 act in kind "general" only).
    ``set_gains(T=..., d=..., b1=..., b2=..., kind=...)`` live (kind "PT1" | "PT2" |
    "general"); ``coefficients()``
    -> dict A0, A1, B0, B1, B2 (each (n,), the diagonals of (5.9)/(5.10)).
    Signals: q_ref, qd_ref, e (= q_ref - q), r0, U_s (= u, the plant input).
``pt2_step(t, T, d) / pt1_step(t, T)``: the closed-form unit step responses of
(5.5) / (5.7) (for plots and tests). ``pt2_zoh(a0, a1, h) -> (Phi (n,2,2), Gamma (n,2))``:
the exact ZOH discretisation used for q_ref (also by `app.control.mrac`);
``zoh_step(Phi, Gamma, x, xd, u) -> (x, xd)`` one sample of it.
``diag_blocks(rows, cols, {(i, j): c})``: stacks per-joint coefficient vectors into one
matrix, so a per-joint linear law over several (n,) vectors is a single product.

The law is `ReferenceModelController.update`: (5.11), (5.14) and the q_ref step in
numpy, one line each. `bind` (the real-time loop's path, `Controller.bind`; hot: once per
sample at 1 kHz, where numpy's per-call overhead, not the flops, is what 6-vectors cost)
evaluates (5.11) and the q_ref step together as ONE product over the stacked vector
z = (q_d - q, qd, q_d, q, q_ref, qd_ref) (PT2) or (q_d - q, qd, q_d, q, qd_d, q_ref) (PT1),
see ``_derive``, in one compiled call (`app.control.kernels.diagonal_sample`, which uses
that the per-joint blocks are diagonal); the same call gives the signs of the motor
speeds Omega = T_G^-1 qd that the inverse model's Coulomb term needs. Its sums run in
the order `update` writes them, so the two agree bit for bit
(tests/control/test_bound_forms.py; tests/sim/test_loop.py for a whole closed-loop run),
but for the sign of an exact zero and for sign(Omega) of a motor speed within rounding
of zero (summed by numpy's dot in `update`, in index order when compiled). The general
model has no compiled form (it needs qd_d and qdd_d, which the fused product has no
room for): `bind` offers none and the loop calls `update`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np

from app.control.base import DiscreteController, Measurement, Setpoint
from app.control.kernels import diagonal_blocks, diagonal_sample
from app.control.model import RobotModel

__all__ = ["ReferenceModelController", "diag_blocks", "pt2_step", "pt1_step", "pt2_zoh",
           "zoh_step"]

_KINDS = ("PT1", "PT2", "general")


def pt2_step(t: np.ndarray | float, T: float, d: float) -> np.ndarray:
    """Unit step response of 1/(1 + 2 d T s + T^2 s^2), seed 000 eq. (5.5).

    t [s] (any shape), T > 0 [s], d > 0. Under-, critically and over-damped
    closed forms (omega_0 = 1/T).
    """
    t = np.asarray(t, dtype=float)
    w = 1.0 / T
    if abs(d - 1.0) < 1e-9:
        return 1.0 - (1.0 + w * t) * np.exp(-w * t)
    if d < 1.0:
        wd = w * np.sqrt(1.0 - d * d)
        return 1.0 - np.exp(-d * w * t) * (np.cos(wd * t) + d * w / wd * np.sin(wd * t))
    r = np.sqrt(d * d - 1.0)
    s1, s2 = -w * (d - r), -w * (d + r)
    return 1.0 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)


def pt2_zoh(a0: np.ndarray, a1: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretisation of x'' + a1 x' + a0 x = a0 u per joint (seed 000 eq. 5.4).

    a0, a1: (n,) [1/s^2], [1/s] (a0 > 0); h: sample period [s]. Returns Phi (n, 2, 2) and
    Gamma (n, 2) with (x, x')[k+1] = Phi (x, x')[k] + Gamma u[k] for u held over the
    sample: the blocks of expm([[A, B], [0, 0]] h), A = [[0, 1], [-a0, -a1]], B = (0, a0),
    in closed form (no scipy: its expm wakes BLAS threads that then spin for seconds).

    A 2 x 2 matrix with eigenvalues mu +- i w (mu = -a1/2, w^2 = a0 - a1^2/4) has
    e^{A h} = e^{mu h} [cos(w h) I + sin(w h)/w (A - mu I)] (Cayley-Hamilton); cosh/sinh
    when w^2 < 0 (overdamped), 1 and h when w = 0. For constant u the state settles at
    (u, 0), so x[k+1] - (u, 0) = Phi (x[k] - (u, 0)): Gamma = (I - Phi) (1, 0)^T.

    Critically damped, T = h = 0.1 s: Phi = e^{-1} [[1 + h/T, h], [-h/T^2, 1 - h/T]]:

    >>> Phi, Gam = pt2_zoh([100.0], [20.0], 0.1)
    >>> (Phi[0] * math.e).round(12).tolist(), (Gam[0] * math.e).round(12).tolist()
    ([[2.0, 0.1], [-10.0, 0.0]], [0.718281828459, 10.0])
    """
    a0 = np.atleast_1d(np.asarray(a0, dtype=float))
    a1 = np.atleast_1d(np.asarray(a1, dtype=float))
    n = a0.size
    Phi = np.empty((n, 2, 2))
    Gam = np.empty((n, 2))
    for i in range(n):
        A0, A1 = float(a0[i]), float(a1[i])
        mu = -0.5 * A1
        w2 = A0 - 0.25 * A1 * A1
        if w2 > 0.0:                       # underdamped: e^{mu h} (cos, sin/w)
            w, E = math.sqrt(w2), math.exp(mu * h)
            c, s = E * math.cos(w * h), E * math.sin(w * h) / w
        elif w2 < 0.0 and math.sqrt(-w2) * h > 1.0:
            # strongly overdamped: real poles s1 = mu + k (as -a0/(a1/2 + k), no cancellation)
            # and s2 = mu - k; e^{mu h} cosh(k h) = (e^{s1 h} + e^{s2 h})/2, likewise sinh
            k = math.sqrt(-w2)
            e1, e2 = math.exp(-A0 / (0.5 * A1 + k) * h), math.exp((mu - k) * h)
            c, s = 0.5 * (e1 + e2), 0.5 * (e1 - e2) / k
        elif w2 < 0.0:                     # overdamped, k h <= 1: e^{mu h} (cosh, sinh/k)
            k, E = math.sqrt(-w2), math.exp(mu * h)
            c, s = E * math.cosh(k * h), E * math.sinh(k * h) / k
        else:                              # critically damped: the limit w -> 0
            E = math.exp(mu * h)
            c, s = E, E * h
        # Phi = c I + s (A - mu I), A - mu I = [[-mu, 1], [-a0, -a1 - mu]]
        Phi[i, 0, 0], Phi[i, 0, 1] = c - mu * s, s
        Phi[i, 1, 0], Phi[i, 1, 1] = -A0 * s, c + mu * s
        Gam[i, 0], Gam[i, 1] = 1.0 - Phi[i, 0, 0], -Phi[i, 1, 0]
    return Phi, Gam


def zoh_step(Phi: np.ndarray, Gam: np.ndarray, x: np.ndarray, xd: np.ndarray,
             u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, x')[k+1] = Phi (x, x')[k] + Gamma u[k] per joint: one sample of `pt2_zoh`.

    Phi (n, 2, 2), Gamma (n, 2) from `pt2_zoh`; x, xd, u (n,) (u held over the sample).
    Summed as Gamma u + Phi x, the order of the compiled samples (`app.control.kernels`).

    >>> Phi, Gam = pt2_zoh([100.0], [20.0], 0.1)          # T = h = 0.1 s, d = 1
    >>> [v.round(6).tolist() for v in zoh_step(Phi, Gam, np.zeros(1), np.zeros(1), np.ones(1))]
    [[0.264241], [3.678794]]
    """
    return (Gam[:, 0] * u + Phi[:, 0, 0] * x + Phi[:, 0, 1] * xd,
            Gam[:, 1] * u + Phi[:, 1, 0] * x + Phi[:, 1, 1] * xd)


def pt1_step(t: np.ndarray | float, T: float) -> np.ndarray:
    """Unit step response 1 - exp(-t/T) of 1/(1 + T s), seed 000 eq. (5.7)."""
    return 1.0 - np.exp(-np.asarray(t, dtype=float) / T)


def diag_blocks(rows: int, cols: int, blocks: dict[tuple[int, int], np.ndarray]) -> np.ndarray:
    """(rows n, cols n) matrix of diagonal (n, n) blocks: block (i, j) = diag(blocks[i, j]).

    Per-joint linear laws y_i = sum_j c_ij x_j (each c_ij an (n,) vector of per-joint
    coefficients) as one matrix-vector product y = F x over stacked vectors.

    >>> diag_blocks(1, 2, {(0, 0): np.array([1.0, 2.0]), (0, 1): np.array([3.0, 4.0])})
    array([[1., 0., 3., 0.],
           [0., 2., 0., 4.]])
    """
    n = len(next(iter(blocks.values())))
    F = np.zeros((rows * n, cols * n))
    idx = np.arange(n)
    for (i, j), c in blocks.items():
        F[i * n + idx, j * n + idx] = c
    return F


class ReferenceModelController(DiscreteController):
    """U_s = M*~(q) r0 + b*~(q, qd) with a PT2 / PT1 reference model, seed 000 §5.1.

    model:   the controller's `RobotModel`.
    kind:    "PT2" (eq. 5.4, 5.9), "PT1" (eq. 5.6, 5.10) or "general" (5.2, 5.3).
    T:       time constant(s) T_i [s], scalar or (n,).
    d:       damping d_i (PT2, general), scalar or (n,).
    b1, b2:  the general model's b_1,i [1/s] and b_2,i (>= 0), scalar or (n,).
    pt1_qd:  "difference" | "setpoint": where PT1 takes qd_d from (module docstring).
    dt:      sampling period h [s].
    """

    def __init__(self, model: RobotModel, *, kind: str = "PT2", T=0.1, d=1.0, b1=0.0,
                 b2=0.0, pt1_qd: str = "difference", dt: float = 1e-3) -> None:
        if pt1_qd not in ("difference", "setpoint"):
            raise ValueError(f"pt1_qd must be 'difference' or 'setpoint', got {pt1_qd!r}")
        self.model = model
        self.n = model.n
        self.dt = dt  # checked (DiscreteController); derived at the end
        self.pt1_qd = pt1_qd
        self.kind = self._kind(kind)
        self.T = self._vec("T", T)
        self.d = self._vec("d", d)
        self.b1 = self._vec("b1", b1, zero=True)
        self.b2 = self._vec("b2", b2, zero=True)
        self._start_at_rest()

    # -- tuning ---------------------------------------------------------------
    @staticmethod
    def _kind(kind: str) -> str:
        k = "general" if str(kind).lower() == "general" else str(kind).upper()
        if k not in _KINDS:
            raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")
        return k

    def _vec(self, name: str, v, zero: bool = False) -> np.ndarray:
        try:
            a = np.array(np.broadcast_to(np.asarray(v, dtype=float), (self.n,)))
        except ValueError:
            raise ValueError(f"{name} must be a scalar or ({self.n},), got {v}") from None
        if not np.all(np.isfinite(a)) or np.any(a < 0 if zero else a <= 0):
            raise ValueError(f"{name} must be finite and {'>= 0' if zero else '> 0'}, got {v}")
        return a

    def _derive(self) -> None:
        """A0, A1, B0, B1, B2 of (5.9) / (5.10), the exact ZOH q_ref step, and for `bind`
        the sample's linear part as one matrix.

        y = F z (block rows and columns are (n,) vectors; each block a diagonal of
        per-joint coefficients), each row summed in the order `update` writes it:
        PT2, z = (q_d - q, qd, q_d, q, q_ref, qd_ref), y = (r0, e, q_ref+, qd_ref+, Omega):
            r0      = B0 (q_d - q) - A1 qd                        (5.11) with (5.9)
            e       = q_ref - q
            q_ref+  = Gamma_0 q_d + Phi_00 q_ref + Phi_01 qd_ref   exact ZOH of (5.4)
            qd_ref+ = Gamma_1 q_d + Phi_10 q_ref + Phi_11 qd_ref
        PT1, z = (q_d - q, qd, q_d, q, qd_d, q_ref), y = (r0, e, q_ref+, Omega):
            r0      = B0 (q_d - q) - A1 qd + B1 qd_d              (5.11) with (5.10)
            e       = q_ref - q
            q_ref+  = (1 - e^{-h/T}) q_d + e^{-h/T} q_ref          exact ZOH of 1/(1 + T s)
        both: Omega = T_G^-1 qd (motor speeds, eq. 4.8), for the inverse model's sign(Omega)
        (only with Coulomb friction in the model's drive).
        """
        n, one = self.n, np.ones(self.n)
        T, h = self.T, self.dt
        self.A0 = 1.0 / T**2
        self.B0 = self.A0.copy()
        general = self.kind == "general"  # (5.2) with b1, b2; its PT2 part is the PT2's F
        self.B2 = self.b2.copy() if general else np.zeros(n)
        if self.kind in ("PT2", "general"):
            self.A1 = 2.0 * self.d / T
            self.B1 = self.b1.copy() if general else np.zeros(n)
            self._Phi, self._Gam = pt2_zoh(self.A0, self.A1, h)
            P, G = self._Phi, self._Gam
            # z blocks: 0 q_d - q, 1 qd, 2 q_d, 3 q, 4 q_ref, 5 qd_ref
            rows, F = 4, diag_blocks(5, 6, {
                (0, 0): self.B0, (0, 1): -self.A1,
                (1, 4): one, (1, 3): -one,
                (2, 2): G[:, 0], (2, 4): P[:, 0, 0], (2, 5): P[:, 0, 1],
                (3, 2): G[:, 1], (3, 4): P[:, 1, 0], (3, 5): P[:, 1, 1]})
        else:
            self.A1 = 2.0 / T
            self.B1 = 1.0 / T
            self._decay = np.exp(-h / T)
            # z blocks: 0 q_d - q, 1 qd, 2 q_d, 3 q, 4 qd_d, 5 q_ref
            rows, F = 3, diag_blocks(4, 6, {
                (0, 0): self.B0, (0, 1): -self.A1, (0, 4): self.B1,
                (1, 5): one, (1, 3): -one,
                (2, 2): 1.0 - self._decay, (2, 5): self._decay})
        imap = getattr(self.model, "input_map", None)
        self._ns = n if bool(getattr(imap, "has_coulomb", False)) else 0  # sign rows of y
        if self._ns:
            F[rows * n:, n:2 * n] = imap.T_G_inv  # Omega = T_G^-1 qd
        self._F = F[:rows * n + self._ns]
        # what the compiled sample evaluates: the diagonals of the per-joint block rows,
        # and the dense Omega block whose signs make the last rows
        self._C = diagonal_blocks(self._F, rows, n)
        self._S = np.ascontiguousarray(self._F[rows * n:, n:2 * n])

    def coefficients(self) -> dict[str, np.ndarray]:
        """The diagonals of A0, A1, B0, B1, B2 (eq. 5.8-5.10), each (n,)."""
        return {k: getattr(self, k).copy() for k in ("A0", "A1", "B0", "B1", "B2")}

    def set_gains(self, **gains) -> None:
        """Change T, d, b1, b2 (scalar shared or (n,)) and/or kind live, without a reset."""
        new = {}
        for k, v in gains.items():
            if k in ("T", "d"):
                new[k] = self._vec(k, v)
            elif k in ("b1", "b2"):
                new[k] = self._vec(k, v, zero=True)
            elif k == "kind":
                new[k] = self._kind(v)
            else:
                raise KeyError(f"ReferenceModelController has no gain {k!r}")
        shown, old_kind = self.signals(), self.kind
        for k, v in new.items():
            setattr(self, k, v)
        self._derive()
        if old_kind == "PT1" and self.kind != "PT1":
            # the ghost arm keeps its place and the PT1 velocity it last showed
            self._x = np.concatenate((self._x, shown["qd_ref"]))
        elif self.kind == "PT1" and old_kind != "PT1":
            self._x = self._x[:self.n]  # PT1 goes on from the PT2's q_ref
        # PT2 <-> general: the PT2 part (z, z') goes on as it is

    # -- the loop ---------------------------------------------------------------
    def reset(self, meas: Measurement) -> None:
        # the reference model's state starts at the measurement: x = (q_ref, qd_ref) for
        # PT2, x = (z, z') for general, x = q_ref for PT1 (its qd_ref follows from q_d)
        q, qd = np.array(meas.q, dtype=float), np.array(meas.qd, dtype=float)
        self._x = np.concatenate((q, qd)) if self.kind != "PT1" else q.copy()
        self._q_d_prev = q  # q_d[-1]: an initial offset counts as a step at t = 0
        zero = np.zeros(self.n)
        # what the signals show (`signals`): the last sample's kind, (q_ref, qd_ref), r0,
        # e, U_s; at rest q_ref = q, qd_ref = qd, r0 = e = 0
        self._shown = ("PT2", np.concatenate((q, qd)), zero, zero, zero)

    def update(self, meas: Measurement, ref: Setpoint) -> np.ndarray:
        """(n,) U_s = M*~(q) r0 + b*~(q, qd) (eq. 5.14); advances q_ref by one sample.

        The law of seed 000 §5.1 for one sample, one line each (module docstring).
        """
        n, h = self.n, self.dt
        q, qd = np.asarray(meas.q, dtype=float), np.asarray(meas.qd, dtype=float)
        q_d, qd_d, qdd_d = (np.asarray(v, dtype=float) for v in ref)
        if self.kind == "PT1" and self.pt1_qd == "difference":
            qd_d = (q_d - self._q_d_prev) / h    # the step's impulse over one sample
        # (5.11) r0 = B2 qdd_d + B1 qd_d + B0 q_d - A0 q - A1 qd; A0 = B0 (5.9), (5.10), so
        # B0 q_d - A0 q = B0 (q_d - q), the difference that keeps a small error's digits
        r0 = self.B0 * (q_d - q) - self.A1 * qd + self.B1 * qd_d + self.B2 * qdd_d
        U_s = self.model.inverse(q, qd, r0)      # (5.14) U_s = M*~(q) r0 + b*~(q, qd)
        # the reference model's own response (the ghost arm), exact for q_d held
        shown = self._x
        if self.kind == "PT2":
            q_ref, qd_ref = self._x[:n], self._x[n:]
            x_next = np.concatenate(zoh_step(self._Phi, self._Gam, q_ref, qd_ref, q_d))
        elif self.kind == "general":
            # the PT2 part z (z'' + A1 z' + A0 z = A0 q_d), the numerator on top (docstring)
            z, zd = self._x[:n], self._x[n:]
            zdd = self.A0 * (q_d - z) - self.A1 * zd
            c = (self.B1 - self.A1 * self.B2) / self.A0
            q_ref = self.B2 * q_d + c * zd + (1.0 - self.B2) * z
            qd_ref = self.B2 * qd_d + c * zdd + (1.0 - self.B2) * zd
            shown = np.concatenate((q_ref, qd_ref))
            x_next = np.concatenate(zoh_step(self._Phi, self._Gam, z, zd, q_d))
        else:
            q_ref = self._x
            x_next = (1.0 - self._decay) * q_d + self._decay * q_ref
        e = q_ref - q
        self._shown = (self.kind, shown, r0, e, U_s)
        self._x, self._q_d_prev = x_next, q_d.copy()
        return U_s

    def bind(self, q: np.ndarray, qd: np.ndarray,
             u: np.ndarray) -> Callable[[float, Setpoint], None] | None:
        """`update` compiled, reading q, qd and writing U_s into u in place
        (`Controller.bind`): the same numbers, bit for bit.

        (5.11) and the q_ref step are one `diagonal_sample` (see ``_derive``), (5.14) the
        model's bound inverse model (`RobotModel.bind_inverse`, the same arithmetic as
        `RobotModel.inverse`).
        """
        n, ns = self.n, self._ns
        if q.shape != (n,) or qd.shape != (n,) or u.shape != (n,) or self.kind == "general":
            return None
        # the product y alternates between two buffers (the next sample reads its state x
        # from the one the last sample wrote), each with its views
        C, S, m, kind = self._C, self._S, self._F.shape[0], self.kind
        rows = 4 if kind == "PT2" else 3
        views = []
        for y in (np.empty(m), np.empty(m)):
            views.append((y, y[:n], y[n:2 * n], y[2 * n:rows * n], y[rows * n:] if ns else None))
        buffers = itertools.cycle(views)
        inverse = self.model.bind_inverse(q, qd, u)
        h, difference = self.dt, self.pt1_qd == "difference"

        def pt2(t: float, ref: Setpoint) -> None:
            y, r0, e, x_next, sigma = next(buffers)
            x, q_d = self._x, ref.q_d
            diagonal_sample(C, S, q, qd, q_d, x, y)   # y = F (q_d - q, qd, q_d, q, x)
            inverse(r0, sigma)                        # U_s = M*~ r0 + b*~ (5.14)
            self._shown = ("PT2", x, r0, e, u)
            self._x, self._q_d_prev = x_next, q_d.copy()

        def pt1(t: float, ref: Setpoint) -> None:
            y, r0, e, x_next, sigma = next(buffers)
            x, q_d = self._x, ref.q_d
            qd_d = (q_d - self._q_d_prev) / h if difference else ref.qd_d
            diagonal_sample(C, S, q, qd, q_d, np.concatenate((qd_d, x)), y)
            inverse(r0, sigma)
            self._shown = ("PT1", x, r0, e, u)
            self._x, self._q_d_prev = x_next, q_d.copy()
        return pt2 if kind == "PT2" else pt1

    def signals(self) -> dict[str, np.ndarray | float]:
        # views, valid until the next sample (`Controller.signals`): bound to a loop the
        # controller writes its two product buffers in turn, and U_s is the plant's input
        kind, x, r0, e, U_s = self._shown
        n = self.n
        if kind != "PT1":
            q_ref, qd_ref = x[:n], x[n:]
        else:  # the PT1's rate at the sample, from the q_d it was given
            q_ref, qd_ref = x, (self._q_d_prev - x) / self.T
        return {"q_ref": q_ref, "qd_ref": qd_ref, "e": e, "r0": r0, "U_s": U_s, "u": U_s}
