"""CLIK as a velocity law, one fixed time step at a time (seed 001 §3.3.1-3.3.2).

Seed 001 §3.3.2 integrates

    qd = J_a^-1(q) (Xd_dot + K e),   e = X_d - f(q)   =>   e_dot + K e = 0,

so the task error decays as e^(-K t); without the K e term (K = 0) the
integration errors accumulate ("the difference will grow"). `clik_rate`
evaluates the law at one instant for a `TaskSample` (X_d, Xd_dot) from
`app.arm.ik.paths`; `clik_step` integrates it over one step dt along a path
(explicit Euler or the midpoint rule), the form a time-stepped runtime calls
every dt. (`app.arm.ik.clik` is the
iterative solver for a fixed target; this is its continuous-time parent.)

Task rows and error, by ``orientation``:

- None: position only, X = p (3 rows, the only choice for n < 6 spatial tasks).
- "abc" / "zyz" / "rpy": the seed's analytic Jacobian, X = (p, alpha) with the
  orientation angles of `app.arm.rotations`, e_alpha wrapped to (-pi, pi],
  alpha_d_dot = B(alpha_d)^-1 omega_d, J_a = diag(I, B(alpha)^-1) J; raises
  `RepresentationSingularityError` where B(alpha) cannot be inverted.
- "axis-angle": the geometric Jacobian with e_o = theta k of R_d R^T (no
  representation singularity; e_o_dot = omega_d - omega to first order in e_o).

Near kinematic singularities J^-1 is replaced by damped least squares with
lambda^2 = lambda_max^2 (1 - (sigma_min / sigma_threshold)^2) for sigma_min <
sigma_threshold (Chiaverini, Siciliano & Egeland 1994; Nakamura & Hanafusa
1986), and for a redundant task (rows < n) the null-space term
(I - J^+ J) k_0 grad w(q) of seed 001 §3.3.1 is added (`app.arm.ik.nullspace`).

Planar elbow (a1 = 1, a2 = 0.5) held at a target 0.1 m away, K = 5 /s:
the tip heads for it at 0.5 m/s:

>>> from app.arm.dh import fkine
>>> from app.arm.ik.paths import Hold
>>> from app.arm.robot import Robot
>>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
>>> q = np.array([0.3, 1.2])
>>> goal = Hold(fkine(elbow, q)[:3, 3] + [0.1, 0.0, 0.0])
>>> r = clik_rate(elbow, q, goal(0.0), K=5.0, orientation=None)
>>> round(r.e_pos, 12), (jacobian(elbow, q)[:3] @ r.qd).round(12).tolist()
(0.1, [0.5, 0.0, 0.0])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.dh import fkine
from app.arm.ik.closed_loop import _orientation_error
from app.arm.ik.nullspace import Objective
from app.arm.ik.paths import TaskSample
from app.arm.ik.solutions import wrap_angle
from app.arm.jacobian import (
    _FROM_MATRIX,
    RepresentationSingularityError,
    angle_rate_matrix,
    jacobian,
)
from app.arm.robot import Robot
from app.arm.velocity import is_planar, resolved_rate

__all__ = ["CLIKRate", "clik_rate", "clik_step"]

Orientation = Literal["abc", "zyz", "rpy", "axis-angle"] | None


@dataclass(frozen=True, eq=False)
class CLIKRate:
    """The CLIK law at one instant (`clik_rate`).

    qd:        (n,) joint rates [rad/s or m/s].
    e:         (m,) task error X_d - f(q) of the task rows: position [m], then orientation
               [rad] (as chosen).
    e_pos:     ||p_d - p(q)|| [m].
    e_rot:     rotation angle of R_d R(q)^T [rad] (nan for a position-only task).
    sigma_min: smallest singular value of the task Jacobian.
    lam:       the damping lambda used (0: the exact inverse / pseudo-inverse).
    v_null:    (n,) the null-space part of qd (zeros without an objective).
    """

    qd: np.ndarray
    e: np.ndarray
    e_pos: float
    e_rot: float
    sigma_min: float
    lam: float
    v_null: np.ndarray


def _task(robot: Robot, q: np.ndarray, x: TaskSample, orientation: Orientation
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(J_task, e, Xd_dot, e_rot) for the chosen rows and error."""
    T = fkine(robot, q)
    J = jacobian(robot, q)
    e_p = np.asarray(x.p, dtype=float) - T[:3, 3]
    v = np.asarray(x.v, dtype=float)
    if orientation is None or x.R is None:
        e_rot = float(np.linalg.norm(_orientation_error(x.R, T[:3, :3]))) if x.R is not None \
            else float("nan")
        return J[:3], e_p, v, e_rot
    e_axis = _orientation_error(x.R, T[:3, :3])
    e_rot = float(np.linalg.norm(e_axis))
    w_d = np.asarray(x.w, dtype=float)
    if orientation == "axis-angle":
        return J, np.r_[e_p, e_axis], np.r_[v, w_d], e_rot
    extract = _FROM_MATRIX[orientation]
    alpha, alpha_d = np.array(tuple(extract(T[:3, :3]))), np.array(tuple(extract(x.R)))
    B, B_d = angle_rate_matrix(alpha, orientation), angle_rate_matrix(alpha_d, orientation)
    for name, M, a in (("alpha(q)", B, alpha), ("alpha_d", B_d, alpha_d)):
        if abs(np.linalg.det(M)) < 1e-6:
            raise RepresentationSingularityError(
                f"{orientation} angles {np.degrees(a).round(3).tolist()} deg of {name} are at "
                "their representation singularity: J_a does not exist; use "
                "orientation='axis-angle'")
    J_a = np.vstack([J[:3], np.linalg.solve(B, J[3:])])
    e = np.r_[e_p, wrap_angle(alpha_d - alpha)]
    return J_a, e, np.r_[v, np.linalg.solve(B_d, w_d)], e_rot


def _rows(robot: Robot, m: int, orientation: Orientation,
          rows: Sequence[int] | None) -> list[int]:
    if rows is None:
        if not is_planar(robot):
            return list(range(m))
        return [0, 1] if m == 3 else [0, 1, 5 if orientation == "axis-angle" else 3]
    keep = [int(i) for i in rows]
    if not keep or len(set(keep)) != len(keep) or not all(0 <= i < m for i in keep):
        raise ValueError(f"rows must be distinct task-row indices 0..{m - 1}, got {rows!r}")
    return keep


def clik_rate(
    robot: Robot,
    q: np.ndarray,
    x: TaskSample,
    *,
    K: float,
    orientation: Orientation = "abc",
    lambda_max: float = 0.05,
    sigma_threshold: float = 0.05,
    k0: float = 0.0,
    objective: Callable[[Robot, np.ndarray], Objective] | None = None,
    rows: Sequence[int] | None = None,
) -> CLIKRate:
    """qd = J_a^-1 (Xd_dot + K e) (+ null-space term), seed 001 §3.3.2; see the module doc.

    robot, q (n,) [rad or m]; x: the reference `TaskSample` at this instant
    (x.R None: position only); K [1/s] >= 0 (a scalar gain on every task row);
    lambda_max >= 0 and sigma_threshold > 0 set the damping (lambda_max = 0: the
    exact inverse, which raises `app.arm.velocity.SingularJacobianError` at a
    singularity); k0 [1/s] >= 0 scales the gradient of ``objective`` (e.g.
    `app.arm.ik.nullspace.joint_limit_distance`) in the null space of a
    redundant task. rows: the task rows to keep (0-2 position, 3-5 orientation
    coordinates); None: all of them, except for a planar arm
    (`app.arm.velocity.is_planar`), whose task is (x, y) and, with an orientation,
    the turn about z_0 (omega_z for "axis-angle", the first angle for "abc" / "rpy"):
    its other rows are zero at every q and would read as a singularity.
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.size != robot.n:
        raise ValueError(f"{robot.name} has {robot.n} joints, got q of length {q.size}")
    if not K >= 0:
        raise ValueError(f"K must be >= 0 (1/s), got {K!r}")
    if not (lambda_max >= 0 and sigma_threshold > 0):
        raise ValueError(f"need lambda_max >= 0 and sigma_threshold > 0, got {lambda_max!r}, "
                         f"{sigma_threshold!r}")
    if not k0 >= 0:
        raise ValueError(f"k0 must be >= 0 (1/s), got {k0!r}")
    if orientation not in (None, "axis-angle", *_FROM_MATRIX):
        raise ValueError(f"orientation must be None, 'abc', 'zyz', 'rpy' or 'axis-angle', "
                         f"got {orientation!r}")
    J, e, xd_dot, e_rot = _task(robot, q, x, orientation)
    e_pos = float(np.linalg.norm(e[:3]))
    keep = _rows(robot, J.shape[0], orientation, rows)
    J, e, xd_dot = J[keep], e[keep], xd_dot[keep]
    u = xd_dot + K * e
    m, n = J.shape
    sigma = np.linalg.svd(J, compute_uv=False)
    sigma_min = float(sigma[-1]) if sigma.size else 0.0
    ratio = sigma_min / sigma_threshold
    lam2 = lambda_max**2 * (1.0 - ratio * ratio) if ratio < 1.0 else 0.0
    b = None
    if objective is not None and k0 > 0 and m < n:
        b = k0 * objective(robot, q).gradient
    if lam2 == 0.0:
        qd_task = resolved_rate(J, u)
        qd = qd_task if b is None else resolved_rate(J, u, b=b)
    else:
        if m <= n:
            qd_task = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(m), u)
        else:
            qd_task = np.linalg.solve(J.T @ J + lam2 * np.eye(n), J.T @ u)
        qd = qd_task if b is None else qd_task + (np.eye(n) - np.linalg.pinv(J) @ J) @ b
    return CLIKRate(qd=qd, e=e, e_pos=e_pos, e_rot=e_rot,
                    sigma_min=sigma_min, lam=float(np.sqrt(lam2)), v_null=qd - qd_task)


def clik_step(
    robot: Robot, q: np.ndarray, path: Callable[[float], TaskSample], t: float, dt: float, *,
    K: float, method: Literal["euler", "midpoint"] = "euler", **options,
) -> tuple[np.ndarray, CLIKRate]:
    """One integration step of `clik_rate` from (q, t) to t + dt, dt [s] > 0.

    ``path(t)`` gives the reference (`app.arm.ik.paths`); ``options`` are those of
    `clik_rate`. method "euler": q + dt qd(q, t) (the law evaluated once per step,
    as a runtime sampling at dt would); "midpoint" (second order):
    q + dt qd(q + dt/2 qd(q, t), t + dt/2), whose local error is O(dt^3), so the
    task drift of the self-motion and of K = 0 path following is far smaller.
    Returns (q_next (n,), the `CLIKRate` at (q, t)).

    >>> from app.arm.dh import fkine
    >>> from app.arm.ik.paths import Hold
    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> goal = Hold(fkine(elbow, [0.3, 1.2])[:3, 3] + [0.1, 0.0, 0.0])
    >>> q = np.array([0.3, 1.2])
    >>> for k in range(200):   # 0.2 s at 1 ms with K = 5 /s: e falls to (1 - K dt)^200
    ...     q, r = clik_step(elbow, q, goal, k * 1e-3, 1e-3, K=5.0, orientation=None)
    >>> round(clik_rate(elbow, q, goal(0.2), K=5.0, orientation=None).e_pos / 0.1, 4)
    0.367
    """
    if not dt > 0:
        raise ValueError(f"dt must be > 0 s, got {dt!r}")
    if method not in ("euler", "midpoint"):
        raise ValueError(f"method must be 'euler' or 'midpoint', got {method!r}")
    q = np.asarray(q, dtype=float).reshape(-1)
    rate = clik_rate(robot, q, path(t), K=K, **options)
    if method == "euler":
        return q + dt * rate.qd, rate
    mid = clik_rate(robot, q + 0.5 * dt * rate.qd, path(t + 0.5 * dt), K=K, **options)
    return q + dt * mid.qd, rate
