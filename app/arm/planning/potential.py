"""Artificial potential field in configuration space and gradient descent (seed 001 §4.2.1).

Seed 001 §4.2.1 asks for a potential U with its global minimum at q_f and
large values on QO, built as U(q) = U_att(q) + U_rep^(1)(q) + ... + U_rep^(N)(q),
but gives no terms. They follow Spong, Hutchinson & Vidyasagar, *Robot Modeling
and Control* (Wiley 2006), §5.2 (the seeds' stated source); LABS.md §6 lists
this gap:

- attractive, parabolic near the goal and conic beyond d* (§5.2.1), with
  d = |Delta|, Delta = the metric's difference from q_f to q (wrapped per joint
  on the torus):

      U_att = 1/2 zeta d^2                  for d <= d*
      U_att = d* zeta d - 1/2 zeta d*^2     for d >  d*
      grad U_att = zeta Delta  resp.  d* zeta Delta / d

- repulsive, one term per obstacle i with rho_i(q) the arm-obstacle distance
  (`PlanningScene.distances`) and its range of influence rho_0 (§5.2.2):

      U_rep,i = 1/2 eta (1/rho_i - 1/rho_0)^2   for rho_i <= rho_0, else 0
      grad U_rep,i = -eta (1/rho_i - 1/rho_0) grad rho_i / rho_i^2

  (+inf on QO, where rho_i = 0). Spong applies the repulsion at chosen points
  of the links; here rho_i is the distance of the whole arm, i.e. his
  "floating repulsive control point" at the closest point of the arm.

Units: q, d, d* in rad; zeta in 1/rad^2; eta in m^2; rho, rho_0 in m; U is
dimensionless and grad U in 1/rad. q has shape (..., 2).

`descend` is Spong's gradient descent (§5.2.3), q_{i+1} = q_i - alpha_i
grad U / |grad U|, with a step alpha_i <= alpha that is halved until U
decreases (our addition: it makes the iterates settle, so a local minimum shows
as |grad U| -> 0 instead of an endless zig-zag of fixed steps).

Without obstacles U is the attractive bowl; from 90 deg away the descent walks
the straight line to the goal:

>>> from app.arm.planning.arm2r import Arm2R
>>> from app.arm.planning.scene import PlanningScene
>>> field = PotentialField(PlanningScene(Arm2R(0.5, 0.4)), q_f=np.radians([120.0, -60.0]))
>>> r = descend(field, np.radians([30.0, -60.0]), alpha=np.radians(1.0))
>>> r.status, len(r.path), round(float(np.degrees(r.distance_to_goal)), 6)
('goal', 91, 0.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.arm.planning.metric import check_metric, difference, wrap
from app.arm.planning.scene import PlanningScene

__all__ = ["attractive", "attractive_gradient", "repulsive", "repulsive_gradient",
           "PotentialField", "DescentResult", "descend", "STATUSES"]

#: outcomes of `descend`
STATUSES = ("goal", "local_minimum", "stalled", "max_iterations")


def _positive(name: str, v: float, unit: str, *, zero_ok: bool = False) -> float:
    ok = np.isfinite(v) and (v >= 0.0 if zero_ok else v > 0.0)
    if not ok:
        raise ValueError(f"{name} must be {'>=' if zero_ok else '>'} 0 {unit}, got {v!r}")
    return float(v)


def attractive(q: np.ndarray, q_f: np.ndarray, zeta: float, d_star: float,
               metric: str = "torus") -> np.ndarray:
    """(...,) U_att(q) of seed 001 §4.2.1: parabolic up to d*, conic beyond (Spong et al.
    2006 §5.2.1, the seed's source; the seed prints no term).

    q (..., 2), q_f (2,), d_star [rad]; zeta [1/rad^2].

    >>> attractive(np.array([1.0, 0.0]), np.zeros(2), zeta=2.0, d_star=0.5).round(12).tolist()
    0.75
    """
    d = np.linalg.norm(difference(q_f, q, metric), axis=-1)
    return np.where(d <= d_star, 0.5 * zeta * d**2, d_star * zeta * d - 0.5 * zeta * d_star**2)


def attractive_gradient(q: np.ndarray, q_f: np.ndarray, zeta: float, d_star: float,
                        metric: str = "torus") -> np.ndarray:
    """(..., 2) grad U_att = zeta Delta (d <= d*) or d* zeta Delta / d (d > d*) [1/rad].

    >>> attractive_gradient(np.array([1.0, 0.0]), np.zeros(2), zeta=2.0, d_star=0.5).tolist()
    [1.0, 0.0]
    """
    delta = difference(q_f, q, metric)
    d = np.linalg.norm(delta, axis=-1, keepdims=True)
    return np.where(d <= d_star, zeta * delta, d_star * zeta * delta / np.where(d > 0, d, 1.0))


def repulsive(rho: np.ndarray, eta: float, rho0: float) -> np.ndarray:
    """U_rep,i = 1/2 eta (1/rho_i - 1/rho_0)^2 for rho_i <= rho_0, else 0; +inf at rho_i = 0.

    rho (...) [m] (any shape, e.g. (..., N) for all obstacles), eta [m^2], rho0 [m]
    (seed 001 §4.2.1's U_rep^(i); the term is Spong et al. 2006 §5.2.2's).

    >>> repulsive(np.array([0.05, 0.1, 0.2, 0.0]), eta=0.001, rho0=0.1).tolist()
    [0.05, 0.0, 0.0, inf]
    """
    rho = np.asarray(rho, dtype=float)
    with np.errstate(divide="ignore"):
        inv = 1.0 / rho
    return np.where(rho <= rho0, 0.5 * eta * (inv - 1.0 / rho0) ** 2, 0.0)


def repulsive_gradient(rho: np.ndarray, grad_rho: np.ndarray, eta: float,
                       rho0: float) -> np.ndarray:
    """(..., 2) grad U_rep,i = -eta (1/rho_i - 1/rho_0) grad rho_i / rho_i^2 (0 beyond rho_0).

    rho (...) [m], grad_rho (..., 2) [m/rad]. Undefined (nan) at rho = 0.

    >>> repulsive_gradient(np.array(0.05), np.array([0.1, 0.0]), eta=0.001, rho0=0.1).tolist()
    [-0.4, 0.0]
    """
    rho = np.asarray(rho, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(rho <= rho0, -eta * (1.0 / rho - 1.0 / rho0) / rho**2, 0.0)
    return k[..., None] * np.asarray(grad_rho, dtype=float)


@dataclass(frozen=True, eq=False)
class PotentialField:
    """U = U_att + sum_i U_rep,i of a planning scene and a goal (seed 001 §4.2.1).

    Defaults are the path-planning lab's: zeta = 1 /rad^2, d* = 60 deg,
    eta = 0.001 m^2, rho_0 = 0.1 m, the torus metric.
    """

    scene: PlanningScene
    q_f: np.ndarray
    zeta: float = 1.0
    d_star: float = float(np.radians(60.0))
    eta: float = 0.001
    rho0: float = 0.1
    metric: str = "torus"

    def __post_init__(self) -> None:
        q_f = np.asarray(self.q_f, dtype=float)
        if q_f.shape != (2,) or not np.all(np.isfinite(q_f)):
            raise ValueError("goal q_f must be a finite (theta_1, theta_2) in rad, "
                             f"got {self.q_f!r}")
        q_f = wrap(q_f)
        q_f.setflags(write=False)
        object.__setattr__(self, "q_f", q_f)
        _positive("zeta", self.zeta, "1/rad^2")
        _positive("d_star", self.d_star, "rad")
        _positive("eta", self.eta, "m^2", zero_ok=True)
        _positive("rho0", self.rho0, "m")
        check_metric(self.metric)

    def U(self, q: np.ndarray) -> np.ndarray:
        """(...,) U(q) for q (..., 2) [rad]; +inf on QO (including outside the joint ranges)."""
        q = np.asarray(q, dtype=float)
        u = attractive(q, self.q_f, self.zeta, self.d_star, self.metric)
        if self.scene.obstacles:
            u = u + repulsive(self.scene.distances(q), self.eta, self.rho0).sum(axis=-1)
        return np.where(self.scene.arm.in_limits(q), u, np.inf)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        """(..., 2) grad U(q) [1/rad] (analytic; nan on QO where it is undefined)."""
        q = np.asarray(q, dtype=float)
        g = attractive_gradient(q, self.q_f, self.zeta, self.d_star, self.metric)
        if self.scene.obstacles:
            rho, grad_rho = self.scene.distance_gradients(q)
            g = g + repulsive_gradient(rho, grad_rho, self.eta, self.rho0).sum(axis=-2)
        return g


@dataclass(frozen=True, eq=False)
class DescentResult:
    """The iterates of `descend` and why it stopped.

    path:      (m, 2) accepted iterates q_0 = q_s, ..., q_{m-1} [rad], wrapped to [-pi, pi).
    U, rho, grad_norm: (m,) U, the clearance rho [m] and |grad U| [1/rad] along the path.
    status:    one of `STATUSES`: "goal" (d(q, q_f) < goal_tol), "local_minimum"
               (|grad U| < grad_tol while d(q, q_f) >= goal_tol), "stalled" (no step
               down even at the smallest step while |grad U| is not small: a kink of U
               or a joint limit), "max_iterations".
    message:   one sentence for the student.
    """

    path: np.ndarray
    U: np.ndarray
    rho: np.ndarray
    grad_norm: np.ndarray
    status: str
    message: str
    distance_to_goal: float

    @property
    def success(self) -> bool:
        return self.status == "goal"


def descend(field: PotentialField, q_s: np.ndarray, *, alpha: float = float(np.radians(1.0)),
            goal_tol: float = float(np.radians(0.5)), grad_tol: float = 1e-4,
            min_step: float = 1e-10, max_iterations: int = 5000) -> DescentResult:
    """Gradient descent on U from q_s: the particle of seed 001 §4.2.1 moving under the
    field (Spong et al. 2006 §5.2.3).

    q_{i+1} = wrap(q_i - s_i grad U(q_i) / |grad U(q_i)|): the step length s_i
    starts at min(alpha, 2 s_{i-1}) and is halved until U(q_{i+1}) < U(q_i)
    (a step into QO has U = inf and is refused, so the path stays in
    Q_free). It stops at the goal (d(q, q_f) < goal_tol), at a local minimum
    (|grad U| < grad_tol elsewhere), when no step down longer than min_step
    exists ("stalled"), or after max_iterations steps.

    q_s (2,) [rad] must be collision-free (else `CollisionError` naming it);
    alpha, goal_tol, min_step [rad] > 0; grad_tol [1/rad] > 0.
    """
    scene = field.scene
    q = wrap(scene.require_free(np.asarray(q_s, dtype=float), "start q_s"))
    alpha = _positive("alpha", alpha, "rad")
    goal_tol = _positive("goal_tol", goal_tol, "rad")
    grad_tol = _positive("grad_tol", grad_tol, "1/rad")
    min_step = _positive("min_step", min_step, "rad")
    if not isinstance(max_iterations, int) or max_iterations < 1:
        raise ValueError(f"max_iterations must be an int >= 1, got {max_iterations!r}")
    u, g = float(field.U(q)), field.gradient(q)
    path, us, gn = [q], [u], [float(np.linalg.norm(g))]
    step = alpha
    status = "max_iterations"
    for _ in range(max_iterations):
        dist = float(np.linalg.norm(difference(field.q_f, q, field.metric)))
        if dist < goal_tol:
            status = "goal"
            break
        if gn[-1] < grad_tol:
            status = "local_minimum"
            break
        direction = -g / gn[-1]
        step = min(alpha, 2.0 * step)
        while step >= min_step:
            q_new = wrap(q + step * direction)
            u_new = float(field.U(q_new))
            if u_new < u:
                break
            step *= 0.5
        else:
            status = "stalled"
            break
        q, u, g = q_new, u_new, field.gradient(q_new)
        path.append(q)
        us.append(u)
        gn.append(float(np.linalg.norm(g)))
    P = np.array(path)
    dist = float(np.linalg.norm(difference(field.q_f, P[-1], field.metric)))
    deg = np.degrees(dist)
    message = {
        "goal": f"reached the goal (|q - q_f| = {deg:.3g} deg) in {len(P) - 1} steps",
        "local_minimum": (f"stopped in a local minimum of U, {deg:.3g} deg from the goal "
                          f"(|grad U| = {gn[-1]:.2g} /rad): the potential field is trapped"),
        "stalled": (f"stalled {deg:.3g} deg from the goal: no step lowers U although "
                    f"|grad U| = {gn[-1]:.2g} /rad (a kink of U or a joint limit)"),
        "max_iterations": f"gave up after {max_iterations} steps, {deg:.3g} deg from the goal",
    }[status]
    return DescentResult(P, np.array(us), scene.clearance(P), np.array(gn), status, message,
                         dist)
