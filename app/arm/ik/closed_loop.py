"""Closed-loop inverse kinematics with damped least squares (seed 001 §3.3.2), any robot."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.dh import fkine_fast
from app.arm.jacobian import jacobian
from app.arm.robot import Robot

__all__ = ["CLIKReport", "clik"]


@dataclass(frozen=True, eq=False)
class CLIKReport:
    """Result of `clik`.

    q:                 (n,) final joint vector (not wrapped: CLIK stays near q0).
    converged:         the task error fell below the tolerances.
    iterations:        updates made.
    position_error:    ||p_d - p(q)|| [m] at q.
    orientation_error: rotation angle of R_d R(q)^T [rad] at q (nan without a target R).
    history:           (iterations + 1, 2) position and orientation error per iterate.
    message:           why it stopped.
    within_limits:     q inside the robot's joint ranges.
    """

    q: np.ndarray
    converged: bool
    iterations: int
    position_error: float
    orientation_error: float
    history: np.ndarray
    message: str
    within_limits: bool


def _orientation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(3,) angle-axis vector theta k of R_d R^T in K_0 [rad] (seed 001 §2.1.4).

    cos(theta) = (trace - 1) / 2, S(k) sin(theta) = (R_e - R_e^T) / 2; near
    theta = pi the axis is read from the symmetric part (1 - cos) k k^T.
    """
    Re = R_d @ R.T
    w = 0.5 * np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])
    s = float(np.linalg.norm(w))
    c = 0.5 * (Re[0, 0] + Re[1, 1] + Re[2, 2] - 1.0)
    theta = math.atan2(s, c)
    if theta < 1e-9:
        return w
    if c > -0.9:
        return w * (theta / s)
    B = 0.5 * (Re + Re.T) - c * np.eye(3)
    j = int(np.argmax(np.diag(B)))
    axis = B[:, j] / math.sqrt(B[j, j] * (1.0 - c))
    axis /= np.linalg.norm(axis)
    if float(axis @ w) < 0:
        axis = -axis
    return theta * axis


def _dls_step(J: np.ndarray, ew: np.ndarray, lam2: float, q: np.ndarray, gain: float,
              max_step: float, lo: np.ndarray, hi: np.ndarray, clip: bool) -> np.ndarray:
    """q + gain J^T (J J^T + lambda^2 I)^-1 e (J^+ e for lambda = 0), at most max_step long."""
    m, n = J.shape
    if lam2 == 0.0:
        dq = np.linalg.lstsq(J, ew, rcond=None)[0]   # J^+ e, also at a singularity
    elif m <= n:
        dq = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(m), ew)
    else:
        # fewer joints than task rows: the equivalent n x n normal equations
        dq = np.linalg.solve(J.T @ J + lam2 * np.eye(n), J.T @ ew)
    dq *= gain
    norm = float(np.linalg.norm(dq))
    if norm > max_step:
        dq *= max_step / norm
    q = q + dq
    return np.clip(q, lo, hi) if clip else q


def clik(
    robot: Robot,
    target: np.ndarray | Sequence[float],
    q0: np.ndarray | Sequence[float],
    *,
    gain: float = 1.0,
    damping: float | Literal["adaptive"] = "adaptive",
    lambda_max: float = 0.05,
    sigma_threshold: float = 0.05,
    damping_fade: float = 1e-2,
    max_iter: int = 200,
    tol: float = 1e-10,
    orientation: bool = True,
    weights: np.ndarray | Sequence[float] | None = None,
    max_step: float = 0.5,
    respect_limits: bool = False,
) -> CLIKReport:
    """Closed-loop inverse kinematics with damped least squares (seed 001 §3.3.2).

    The seed integrates qd = J^-1 (Xd_dot + K e), e = X_d - f(q), so that
    e_dot + K e = 0. For a fixed target (Xd_dot = 0) one Euler step of length
    dt is dq = gain J^-1 e with gain = K dt (gain = 1: Newton's method). Here
    the geometric Jacobian (`jacobian`) is used with the orientation error as
    the angle-axis vector of R_d R^T, instead of the analytic Jacobian with
    Euler-angle differences: the same closed loop without representation
    singularities. Near kinematic singularities J^-1 is replaced by damped
    least squares (Nakamura & Hanafusa 1986; Wampler 1986),

        dq = gain J_w^T (J_w J_w^T + lambda^2 I)^-1 W e,   J_w = W J,

    with ``damping`` a fixed lambda or "adaptive":
    lambda^2 = lambda_max^2 (1 - (sigma_min / sigma_threshold)^2) while the
    smallest singular value sigma_min of J_w (the shortest axis of the
    manipulability ellipsoid, seed 001 §3.3.3) is below ``sigma_threshold``,
    else 0, and scaled by min(1, ||W e|| / damping_fade)^2: near the target the
    Newton step is small anyway, and lambda^2 ~ ||e||^2 keeps the convergence
    fast where a fixed lambda would make it linear and slow (the
    Levenberg-Marquardt rule lambda^2 ~ ||e||^delta, delta in [1, 2], of Fan &
    Yuan 2005). The step is scaled down to norm ``max_step`` if longer.

    target:  T_0_n (4, 4) or a position p (3,) [m] in K_0 (position only).
    q0:      (n,) start. orientation: include the orientation rows (if T given).
    weights: task row weights (3 or 6,), e.g. to trade orientation against
             position for n < 6. tol: on position [m] and orientation [rad].
    respect_limits: clip every iterate into the joint ranges.
    Stops when converged, after ``max_iter`` updates, or when the weighted
    error stops decreasing (an unreachable target: the arm ends at the
    closest pose it finds, and ``converged`` is False).

    Planar elbow (a1 = 1 m, a2 = 0.5 m) to the tip position (1, 0.5) m:

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> rep = clik(elbow, [1.0, 0.5, 0.0], [0.3, 0.6])
    >>> rep.converged, rep.position_error < 1e-10, np.degrees(rep.q).round(2).tolist()
    (True, True, [0.0, 90.0])
    >>> far = clik(elbow, [3.0, 0.0, 0.0], [0.3, 0.6])
    >>> far.converged, round(far.position_error, 6)
    (False, 1.5)
    """
    q = np.array(q0, dtype=float).reshape(-1)
    if q.size != robot.n:
        raise ValueError(f"{robot.name} has {robot.n} joints, got q0 of length {q.size}")
    target = np.asarray(target, dtype=float)
    if target.shape == (4, 4):
        p_d, R_d = target[:3, 3], target[:3, :3]
    elif target.shape == (3,):
        p_d, R_d = target, None
    else:
        raise ValueError(f"target must be T_0_n (4, 4) or p (3,), got shape {target.shape}")
    use_rot = orientation and R_d is not None
    m = 6 if use_rot else 3
    W = np.ones(m) if weights is None else np.asarray(weights, dtype=float).reshape(-1)
    if W.size != m:
        raise ValueError(f"weights must have {m} entries (one per task row), got {W.size}")
    if damping != "adaptive" and not (isinstance(damping, (int, float)) and damping >= 0):
        raise ValueError(f"damping must be 'adaptive' or a lambda >= 0, got {damping!r}")
    lo, hi = robot.q_limits

    def errors(q: np.ndarray) -> tuple[np.ndarray, float, float]:
        T = fkine_fast(robot, q)  # hot: once per iteration
        e_p = p_d - T[:3, 3]
        e_o = _orientation_error(R_d, T[:3, :3]) if R_d is not None else np.full(3, np.nan)
        e = np.concatenate([e_p, e_o]) if use_rot else e_p
        return e, float(np.linalg.norm(e_p)), float(np.linalg.norm(e_o))

    e, ep, eo = errors(q)
    history = [(ep, eo)]
    best, since_best, message, it = float(np.linalg.norm(W * e)), 0, "", 0
    done = ep <= tol and (not use_rot or eo <= tol)
    while not done and it < max_iter:
        J = jacobian(robot, q)[:m] * W[:, None]
        ew = W * e
        if damping == "adaptive":
            sigma_min = np.linalg.svd(J, compute_uv=False)[-1] if min(J.shape) else 0.0
            ratio = sigma_min / sigma_threshold
            lam2 = lambda_max**2 * (1.0 - ratio * ratio) if ratio < 1.0 else 0.0
            # Fade out close to the target: lambda^2 ~ ||e||^2 restores fast convergence
            # to targets near a singularity (Levenberg-Marquardt rule of Fan & Yuan).
            lam2 *= min(1.0, float(np.linalg.norm(ew)) / damping_fade) ** 2
        else:
            lam2 = float(damping) ** 2
        q_new = _dls_step(J, ew, lam2, q, gain, max_step, lo, hi, respect_limits)
        e, ep, eo = errors(q_new)
        q = q_new
        it += 1
        history.append((ep, eo))
        done = ep <= tol and (not use_rot or eo <= tol)
        err = float(np.linalg.norm(W * e))
        if err < best * (1.0 - 1e-6):
            best, since_best = err, 0
        else:
            since_best += 1
            if since_best >= 20:
                message = (f"stalled: error {err:.3g} did not decrease in 20 iterations "
                           "(target out of reach, or stuck at a singularity)")
                break
    if done:
        message = f"converged in {it} iterations"
    elif not message:
        message = f"max_iter = {max_iter} reached"
    return CLIKReport(q=q, converged=done, iterations=it, position_error=ep,
                      orientation_error=eo if R_d is not None else float("nan"),
                      history=np.array(history), message=message,
                      within_limits=bool(np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)))
