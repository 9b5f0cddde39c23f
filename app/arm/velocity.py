"""Inverse velocity kinematics: resolved rates and a Cartesian jog (seed 000 §3.5.2, 001 §3.3.1).

- `resolved_rate(J, xi, W, b)`: the joint rates of seed 001 §3.3.1, the weighted
  pseudo-inverse W^-1 J^T (J W^-1 J^T)^-1 xi plus the null-space term
  (I - J^+ J) b; J^-1 xi for a square J (seed 000 eq. (3.5)).
- `jog_rates`, `jog_step`, `jog`: a tool twist commanded in the base frame K_0
  or the tool frame K_W, integrated at a fixed step; the jog refuses a step whose
  joint rates exceed qd_max and reports "singularity ahead" (seed 001 §3.2.6:
  near a singularity bounded tool velocities need unbounded joint rates).

Units: tool twists [m/s; rad/s], joint rates rad/s (revolute) or m/s (prismatic).

Planar elbow (a1 = 1, a2 = 0.5) at q = (0, 90 deg), tip velocity 0.1 m/s along y_0:

>>> from app.arm.robot import Robot
>>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
>>> jog_rates(elbow, [0.0, np.pi / 2], [0.0, 0.1]).round(12).tolist()
[0.1, -0.1]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.dh import fkine
from app.arm.jacobian import Part, _planar, jacobian
from app.arm.robot import Robot

__all__ = [
    "SingularJacobianError",
    "is_planar",
    "task_rows",
    "JogStep",
    "JogTrajectory",
    "resolved_rate",
    "jog_rates",
    "jog_step",
    "jog",
]


class SingularJacobianError(ValueError):
    """J (weighted) has not the rank the inverse velocity problem needs."""


def _weight_inverse(W: np.ndarray | Sequence[float] | None, n: int) -> np.ndarray:
    if W is None:
        return np.eye(n)
    W = np.asarray(W, dtype=float)
    if W.shape == (n,):
        W = np.diag(W)
    if W.shape != (n, n):
        raise ValueError(f"W must be (n, n) or its diagonal (n,) with n = {n}, got {W.shape}")
    if not np.allclose(W, W.T) or np.linalg.eigvalsh(W).min() <= 0.0:
        raise ValueError("W must be symmetric positive definite (a weighting of the joints)")
    return np.linalg.inv(W)


def resolved_rate(
    J: np.ndarray,
    xi: Sequence[float] | np.ndarray,
    W: np.ndarray | Sequence[float] | None = None,
    b: Sequence[float] | np.ndarray | None = None,
    *,
    tol: float = 1e-9,
) -> np.ndarray:
    """Joint rates qd (n,) for the task velocity xi (m,) through J (m, n), seed 001 §3.3.1.

    m <= n (as many joints as task rows, or more: redundant):

        qd = W^-1 J^T (J W^-1 J^T)^-1 xi + (I - W^-1 J^T (J W^-1 J^T)^-1 J) b

    with W (n, n) symmetric positive definite (or its diagonal (n,); default I,
    which gives J^+ = J^T (J J^T)^-1, and J^-1 for a square J) and b (n,) any
    joint-rate vector whose projection moves the joints without moving the
    task (default 0). J qd = xi exactly.

    m > n (fewer joints than rows, e.g. the planar elbow with the three linear
    rows): the least-squares rates (J^T J)^-1 J^T xi, exact when xi lies in the
    range of J (a velocity in the arm's plane); b has no room and is ignored.

    Raises `SingularJacobianError` where J has lost rank (sigma_min < tol sigma_max
    of J W^-1/2): the seed's inverse does not exist there.

    Redundant planar arm (3 joints, task: the tip velocity in the plane):

    >>> J = np.array([[-1.0, -0.5, -0.2], [1.0, 0.6, 0.3]])
    >>> qd = resolved_rate(J, [0.1, 0.0], b=[0.0, 0.0, 1.0])
    >>> (J @ qd).round(12).tolist()
    [0.1, 0.0]
    """
    J = np.asarray(J, dtype=float)
    if J.ndim != 2:
        raise ValueError(f"J must be a (m, n) matrix, got shape {J.shape}")
    m, n = J.shape
    xi = np.asarray(xi, dtype=float).reshape(-1)
    if xi.size != m:
        raise ValueError(f"xi must have {m} entries (one per row of J), got {xi.size}")
    Wi = _weight_inverse(W, n)
    sigma = np.linalg.svd(J if W is None else J @ np.linalg.cholesky(Wi), compute_uv=False)
    if sigma.size == 0 or sigma[0] == 0.0 or sigma[-1] < tol * sigma[0]:
        ratio = sigma[-1] / sigma[0] if sigma.size and sigma[0] > 0 else 0.0
        raise SingularJacobianError(
            f"J ({m} x {n}) has lost rank (sigma_min / sigma_max = {ratio:.2e} < {tol:g}): "
            "no joint rates produce every task velocity here (a singularity)")
    if m > n:
        return np.linalg.solve(J.T @ J, J.T @ xi)
    J_sharp = Wi @ J.T @ np.linalg.inv(J @ Wi @ J.T)
    qd = J_sharp @ xi
    if b is not None:
        b = np.asarray(b, dtype=float).reshape(-1)
        if b.size != n:
            raise ValueError(f"b must have {n} entries (one per joint), got {b.size}")
        qd = qd + (np.eye(n) - J_sharp @ J) @ b
    return qd


Frame = Literal["base", "tool"]


Rows = Part | Literal["planar"] | Sequence[int]

_NAMED_ROWS = {"full": (0, 1, 2, 3, 4, 5), "linear": (0, 1, 2), "angular": (3, 4, 5),
               "planar": (0, 1, 5)}


def is_planar(robot: Robot) -> bool:
    """True if every joint is revolute about an axis parallel to z_0 (all sin(alpha_i) = 0).

    Such an arm moves its tool in the x_0-y_0 plane and turns it about z_0 only:
    the rows v_z, omega_x, omega_y of J are zero at every q (seed 001 §1.4.3).

    >>> from app.arm.robot import Robot
    >>> is_planar(Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]]))
    True
    """
    return _planar(robot)


def task_rows(robot: Robot, part: Rows = "auto") -> tuple[int, ...]:
    """Indices of the rows of [v; omega] a task uses.

    "auto": (v_x, v_y) for a planar arm (`is_planar`), [v; omega] for n >= 6
    joints, else v; "full", "linear", "angular"; "planar" = (v_x, v_y, omega_z);
    or explicit indices (0-2: v, 3-5: omega).

    >>> from app.robots import load
    >>> task_rows(load("planar-2r")), task_rows(load("rrt")), task_rows(load("articulated-6r"))
    ((0, 1), (0, 1, 2), (0, 1, 2, 3, 4, 5))
    """
    if isinstance(part, str):
        if part == "auto":
            if is_planar(robot):
                return (0, 1)
            part = "full" if robot.n >= 6 else "linear"
        if part not in _NAMED_ROWS:
            raise ValueError(f"part must be 'auto', 'full', 'linear', 'angular', 'planar' or "
                             f"row indices, got {part!r}")
        return _NAMED_ROWS[part]
    rows = tuple(int(i) for i in part)
    if not rows or len(set(rows)) != len(rows) or not all(0 <= i < 6 for i in rows):
        raise ValueError(f"rows must be distinct indices 0..5 of [v; omega], got {part!r}")
    return rows


def _twist_in_base(robot: Robot, q: np.ndarray, xi: np.ndarray, frame: Frame,
                   rows: tuple[int, ...]) -> np.ndarray:
    xi = np.asarray(xi, dtype=float).reshape(-1)
    if xi.size != len(rows):
        names = ("v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
        raise ValueError(f"xi must have {len(rows)} entries for the task rows "
                         f"({', '.join(names[i] for i in rows)}), got {xi.size}")
    if frame == "base":
        return xi
    if frame != "tool":
        raise ValueError(f"frame must be 'base' (K_0) or 'tool' (K_W), got {frame!r}")
    full = np.zeros(6)          # rows not commanded are 0 in K_W
    full[list(rows)] = xi
    R = fkine(robot, q)[:3, :3]
    return np.concatenate([R @ full[:3], R @ full[3:]])[list(rows)]


def jog_rates(
    robot: Robot, q: Sequence[float] | np.ndarray, xi: Sequence[float] | np.ndarray, *,
    frame: Frame = "base", part: Rows = "auto",
) -> np.ndarray:
    """(n,) joint rates for a tool twist, qd = J^-1 xi or J^+ xi (seed 000 eq. (3.5)).

    ``xi`` holds the rows chosen by ``part`` (`task_rows`; "auto": (v_x, v_y) for
    a planar arm, [v; omega] (6,) for n >= 6 joints, else v (3,)), in K_0
    (``frame="base"``) or in the tool frame K_W (``frame="tool"``, turned into
    K_0 by blockdiag(R_0_W, R_0_W), seed 000 eq. (3.7)).
    Raises `SingularJacobianError` at a singularity.

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> jog_rates(elbow, [0.0, np.pi / 2], [0.1, 0.0], frame="tool").round(12).tolist()
    [0.1, -0.1]
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    rows = task_rows(robot, part)
    J = jacobian(robot, q)[list(rows)]
    return resolved_rate(J, _twist_in_base(robot, q, xi, frame, rows))


@dataclass(frozen=True, eq=False)
class JogStep:
    """One jog step (`jog_step`).

    q:       (n,) joint vector after the step (the old one when stopped).
    qd:      (n,) joint rates demanded at the old q (zeros at an exact singularity).
    xi:      the twist J qd these rates give, in K_0 (rows as the command).
    stopped: the step was refused (rates beyond qd_max, or J singular).
    message: "" or why it stopped ("singularity ahead: ...").
    """

    q: np.ndarray
    qd: np.ndarray
    xi: np.ndarray
    stopped: bool
    message: str


def _qd_max(qd_max: float | Sequence[float] | np.ndarray, n: int) -> np.ndarray:
    lim = np.broadcast_to(np.asarray(qd_max, dtype=float), (n,)).copy()
    if not np.all(lim > 0):
        raise ValueError(f"qd_max must be > 0 (rad/s or m/s per joint), got {lim.tolist()}")
    return lim


def jog_step(
    robot: Robot, q: Sequence[float] | np.ndarray, xi: Sequence[float] | np.ndarray,
    dt: float, *, qd_max: float | Sequence[float] | np.ndarray, frame: Frame = "base",
    part: Rows = "auto",
) -> JogStep:
    """One explicit Euler step q + dt qd of the resolved-rate jog (see `jog_rates`).

    dt [s] > 0; qd_max [rad/s or m/s], a scalar or one per joint. If a demanded
    |qd_i| exceeds qd_max_i the step is not taken: ``stopped`` with the message
    "singularity ahead" (seed 001 §1.4.3: "near the singularity very large joint
    velocities are needed"), and likewise at an exact singularity.

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> s = jog_step(elbow, [0.0, 0.01], [0.05, 0.0], 0.001, qd_max=np.pi)
    >>> s.stopped, s.message[:18]
    (True, 'singularity ahead:')
    """
    if not dt > 0:
        raise ValueError(f"dt must be > 0 s, got {dt!r}")
    q = np.asarray(q, dtype=float).reshape(-1)
    lim = _qd_max(qd_max, robot.n)
    rows = task_rows(robot, part)
    J = jacobian(robot, q)[list(rows)]
    xi0 = _twist_in_base(robot, q, xi, frame, rows)
    try:
        qd = resolved_rate(J, xi0)
    except SingularJacobianError as exc:
        return JogStep(q.copy(), np.zeros(robot.n), np.zeros_like(xi0), True,
                       f"singularity ahead: {exc}")
    over = np.abs(qd) > lim
    if over.any():
        i = int(np.argmax(np.abs(qd) / lim))
        return JogStep(q.copy(), qd, J @ qd, True,
                       f"singularity ahead: |qd{i + 1}| = {abs(qd[i]):.4g} would exceed "
                       f"qd_max = {lim[i]:.4g}")
    return JogStep(q + dt * qd, qd, J @ qd, False, "")


@dataclass(frozen=True, eq=False)
class JogTrajectory:
    """Result of `jog`.

    t (k,) [s], q (k, n); qd (k, n) the rates demanded at q[i] (applied from t[i]; the
    last row: the refused rates when ``stopped``, else 0); the stop and its message.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    stopped: bool
    message: str


def jog(
    robot: Robot, q0: Sequence[float] | np.ndarray, xi: Sequence[float] | np.ndarray,
    dt: float, t_end: float, *, qd_max: float | Sequence[float] | np.ndarray,
    frame: Frame = "base", part: Rows = "auto",
) -> JogTrajectory:
    """The constant-twist jog `jog_step` by `jog_step` from q0 until t_end [s] or a stop.

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> tr = jog(elbow, [0.0, 0.5], [0.05, 0.0], 0.01, 10.0, qd_max=np.pi)
    >>> tr.stopped, bool(0 < tr.q[-1, 1] < 0.1)
    (True, True)
    """
    if not t_end >= 0:
        raise ValueError(f"t_end must be >= 0 s, got {t_end!r}")
    q = np.asarray(q0, dtype=float).reshape(-1).copy()
    ts, qs, qds = [0.0], [q], []
    steps = int(round(t_end / dt))
    stopped, message = False, ""
    for k in range(steps):
        s = jog_step(robot, q, xi, dt, qd_max=qd_max, frame=frame, part=part)
        qds.append(s.qd)
        if s.stopped:
            stopped, message = True, s.message
            break
        q = s.q
        ts.append((k + 1) * dt)
        qs.append(q)
    qds = (qds + [np.zeros(robot.n)])[:len(qs)]
    return JogTrajectory(np.array(ts), np.array(qs), np.array(qds), stopped, message)
