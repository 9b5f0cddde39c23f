"""The manipulator Jacobian and what it tells (seed 000 §3.5.2-3.5.3, seed 001 §3.2-3.3).

Geometric Jacobian (seed 001 §3.2.2-3.2.4), linear rows first, all in K_0:

    [v_n; omega_0n] = J(q) qd,   column i = [z_{i-1} x (o_n - o_{i-1}); z_{i-1}]  revolute
                                           [z_{i-1}; 0]                           prismatic

Analytic Jacobian (seed 001 §3.2.5, seed 000 eq. (3.4)): the same rows with the
angular velocity replaced by the rates of three orientation angles alpha,
omega = B(alpha) alpha_dot, so J_a = diag(I, B(alpha)^-1) J. Three angle sets:

- "zyz": seed 001 ZYZ Euler angles (phi, theta, psi), R = Rz(phi) Ry(theta) Rz(psi).
- "abc": seed 000 Z-Y-X angles (A, B, C) of eq. (2.12), R = Rz(A) Ry(-B) Rx(C).
- "rpy": seed 001 roll-pitch-yaw (phi, theta, psi), R = Rz(phi) Ry(theta) Rx(psi).

Units: linear rows m/s per joint rate, angular rows rad/s per joint rate; a
joint rate is rad/s (revolute) or m/s (prismatic).

Planar elbow of seed 001 §1.4.3 (a1 = 1 m, a2 = 0.5 m): its Jacobian is
singular at theta2 = 0 (stretched arm):

>>> from app.arm.robot import Robot
>>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]], name="elbow")
>>> is_singular(elbow, [0.4, 0.0]), is_singular(elbow, [0.4, 1.0])
(True, False)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal
from weakref import WeakKeyDictionary

import numpy as np

from app.arm.dh import _walk
from app.arm.robot import Robot
from app.arm.rotations import abc_from_matrix, rpy_from_matrix, zyz_from_matrix

__all__ = [
    "RepresentationSingularityError",
    "jacobian",
    "analytic_jacobian",
    "angle_rate_matrix",
    "joint_torques_from_wrench",
    "manipulability",
    "manipulability_gradient",
    "jacobian_derivative",
    "generic_rank",
    "velocity_ellipsoid",
    "is_singular",
]

Convention = Literal["zyz", "abc", "rpy"]
Part = Literal["auto", "full", "linear", "angular"]


class RepresentationSingularityError(ValueError):
    """The orientation angles are singular here: B(alpha) cannot be inverted."""


def jacobian(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(6, n) geometric Jacobian J(q) in K_0, seed 001 §3.2.3-3.2.4.

    Rows: linear velocity of the origin o_n of K_n [m/s], then angular
    velocity of K_n [rad/s], both in K_0, per unit joint rate. Column i is
    [z_{i-1} x (o_n - o_{i-1}); z_{i-1}] for a revolute joint and
    [z_{i-1}; 0] for a prismatic one, with z_{i-1}, o_{i-1} from T_0_{i-1}.

    Planar elbow, seed 001 §1.4.3: the x, y rows are the printed closed form
    [[-a1 s1 - a2 s12, -a2 s12], [a1 c1 + a2 c12, a2 c12]]:

    >>> from app.arm.robot import Robot
    >>> a1, a2, t1, t2 = 1.0, 0.5, 0.3, 0.7
    >>> elbow = Robot.from_dh([[0, 0, a1, 0], [0, 0, a2, 0]])
    >>> s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)
    >>> printed = np.array([[-a1 * s1 - a2 * s12, -a2 * s12], [a1 * c1 + a2 * c12, a2 * c12]])
    >>> J = jacobian(elbow, [t1, t2])
    >>> bool(np.allclose(J[:2], printed, atol=1e-15)), J[5].tolist()
    (True, [1.0, 1.0])

    and its determinant is a1 a2 sin(theta2) (zero at the stretched arm):

    >>> bool(np.isclose(np.linalg.det(J[:2]), a1 * a2 * np.sin(t2)))
    True
    """
    fs = _walk(robot, q, keep=True)
    ox, oy, oz = fs[-1][9:12]
    cols = []
    for f, lk in zip(fs[:-1], robot.links, strict=True):
        zx, zy, zz = f[6:9]
        if lk.kind == "R":
            rx, ry, rz = ox - f[9], oy - f[10], oz - f[11]
            cols.append((zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx, zx, zy, zz))
        else:
            cols.append((zx, zy, zz, 0.0, 0.0, 0.0))
    return np.array(cols).T.copy()


#: The seeds' angle extractions (app.arm.rotations), regular branch: B in [-pi/2, pi/2]
#: (abc), sin(theta) >= 0 (zyz), cos(theta) >= 0 (rpy).
_FROM_MATRIX = {"abc": abc_from_matrix, "zyz": zyz_from_matrix, "rpy": rpy_from_matrix}


def _rotation_0_n(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(3, 3) R_0_n, the orientation of K_n in K_0."""
    return np.array(_walk(robot, q, keep=False)[0][:9]).reshape(3, 3).T


def _unknown_convention(convention: str) -> ValueError:
    return ValueError(f"unknown orientation convention {convention!r}; use 'zyz', 'abc' or 'rpy'")


def angle_rate_matrix(angles: Sequence[float] | np.ndarray, convention: Convention) -> np.ndarray:
    """(3, 3) B(alpha) with omega = B(alpha) alpha_dot (seed 001 §3.2.5), omega in K_0.

    Each column is the axis of one elementary rotation, expressed in K_0 after
    the rotations before it:

    - "zyz" (seed 001 §3.2.5, printed there): [[0, -s_phi, c_phi s_theta],
      [0, c_phi, s_phi s_theta], [1, 0, c_theta]], det = -sin(theta).
    - "abc" (derived for seed 000 eq. (2.12), R = Rz(A) Ry(-B) Rx(C)): the axes
      z_0, Rz(A)(-y) and Rz(A) Ry(-B) x = l (first column of R):
      [[0, s_A, c_A c_B], [0, -c_A, s_A c_B], [1, 0, s_B]], det = cos(B).
    - "rpy" (R = Rz(phi) Ry(theta) Rx(psi)): [[0, -s_phi, c_phi c_theta],
      [0, c_phi, s_phi c_theta], [1, 0, -s_theta]], det = -cos(theta).

    >>> angle_rate_matrix([0.0, 0.0, 0.0], "abc").tolist()
    [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]
    """
    a1, a2, _ = (float(v) for v in angles)
    c1, s1, c2, s2 = math.cos(a1), math.sin(a1), math.cos(a2), math.sin(a2)
    if convention == "zyz":
        return np.array([[0.0, -s1, c1 * s2], [0.0, c1, s1 * s2], [1.0, 0.0, c2]])
    if convention == "abc":
        return np.array([[0.0, s1, c1 * c2], [0.0, -c1, s1 * c2], [1.0, 0.0, s2]])
    if convention == "rpy":
        return np.array([[0.0, -s1, c1 * c2], [0.0, c1, s1 * c2], [1.0, 0.0, -s2]])
    raise _unknown_convention(convention)


def analytic_jacobian(
    robot: Robot,
    q: Sequence[float] | np.ndarray,
    convention: Convention = "zyz",
    *,
    singular_tol: float = 1e-6,
) -> np.ndarray:
    """(6, n) analytic Jacobian J_a = diag(I, B(alpha)^-1) J, seed 001 §3.2.5.

    Rows: p_dot of o_n [m/s], then the rates of the orientation angles of
    R_0_n [rad/s] in ``convention`` (as `app.arm.rotations` extracts them:
    ``abc_from_matrix``, ``zyz_from_matrix``, ``rpy_from_matrix``); with "abc"
    this is the J_0 of seed 000 eq. (3.4), x_dot = (p_x, p_y, p_z, A, B, C)_dot.
    Raises `RepresentationSingularityError` where |det B(alpha)| < singular_tol
    (zyz: sin(theta) = 0; abc: B = +-90 deg; rpy: theta = +-90 deg).

    Planar elbow (z_0 = z_1 = z_2): only A moves, at the rate qd_1 + qd_2:

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> analytic_jacobian(elbow, [0.3, 0.7], "abc")[3:].round(12).tolist()
    [[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
    """
    J = jacobian(robot, q)
    if convention not in _FROM_MATRIX:
        raise _unknown_convention(convention)
    angles = np.array(tuple(_FROM_MATRIX[convention](_rotation_0_n(robot, q))))
    B = angle_rate_matrix(angles, convention)
    det = float(np.linalg.det(B))
    if abs(det) < singular_tol:
        raise RepresentationSingularityError(
            f"{convention} angles {np.degrees(angles).round(3).tolist()} deg are at their "
            f"representation singularity (det B = {det:.2e}); the angle rates are undefined "
            "here - use the geometric Jacobian or another angle set")
    J[3:] = np.linalg.solve(B, J[3:])
    return J


def joint_torques_from_wrench(
    robot: Robot,
    q: Sequence[float] | np.ndarray,
    f: Sequence[float] | np.ndarray,
    n: Sequence[float] | np.ndarray,
    frame: Literal["0", "tool"] = "0",
) -> np.ndarray:
    """(n,) joint torques tau_ex = J^T [f; n], seed 000 eq. (3.6) / (3.7).

    f [N] is the external force acting at the tool point o_n, n [N m] the
    external torque on the tool. frame "0": f and n in K_0 (eq. (3.6));
    frame "tool": in the tool frame K_n = K_W, mapped with
    blockdiag(R_0_W, R_0_W) (eq. (3.7), J_W^T = J_0^T blockdiag(R_0_W, R_0_W)).
    tau_ex is what the wrench does to the joints [N m or N]; holding the arm
    still against it takes motor torques -tau_ex.

    Planar elbow stretched along x_0 (a1 = 1, a2 = 0.5), 10 N along y_0 at the
    tip: joint 1 feels 10 N x 1.5 m, joint 2 10 N x 0.5 m:

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> joint_torques_from_wrench(elbow, [0.0, 0.0], [0, 10.0, 0], [0, 0, 0]).round(12).tolist()
    [15.0, 5.0]
    """
    wrench = np.concatenate([np.asarray(f, dtype=float).reshape(3),
                             np.asarray(n, dtype=float).reshape(3)])
    if frame == "tool":
        R_0_W = _rotation_0_n(robot, q)
        wrench = np.concatenate([R_0_W @ wrench[:3], R_0_W @ wrench[3:]])
    elif frame != "0":
        raise ValueError(f"frame must be '0' (base K_0) or 'tool' (K_W), got {frame!r}")
    return jacobian(robot, q).T @ wrench


def _planar(robot: Robot) -> bool:
    """Every joint revolute about an axis parallel to z_0 (sin alpha_i = 0)."""
    return all(lk.kind == "R" and abs(math.sin(lk.alpha)) < 1e-12 for lk in robot.links)


def _part(robot: Robot, J: np.ndarray, part: Part) -> np.ndarray:
    if part == "auto":
        if _planar(robot):
            return J[:2]          # v_x, v_y: a planar arm's other rows vanish at every q
        part = "full" if robot.n >= 6 else "linear"
    if part == "full":
        return J
    if part == "linear":
        return J[:3]
    if part == "angular":
        return J[3:]
    raise ValueError(f"part must be 'auto', 'full', 'linear' or 'angular', got {part!r}")


def manipulability(
    robot: Robot, q: Sequence[float] | np.ndarray, part: Part = "auto"
) -> float:
    """Yoshikawa's manipulability w = sqrt(det(J J^T)) (seed 001 §3.3.3).

    ``part`` picks the rows of J: "full" (6 x n), "linear" (J_v, 3 x n),
    "angular" (J_omega), or "auto" = "full" for n >= 6 joints and "linear"
    otherwise (for a planar arm: (v_x, v_y)). w is the product of the
    singular values of that matrix, i.e. the volume of the velocity ellipsoid
    up to a constant; for a square J it is |det J|, and for fewer joints than
    rows (J J^T is then rank deficient) it is sqrt(det(J^T J)), which vanishes
    exactly where J loses rank. For a planar arm (every joint axis parallel to
    z_0) "auto" takes the rows (v_x, v_y): its v_z row is zero at every q.

    Planar elbow: w = a1 a2 |sin theta2| (seed 001 §1.4.3, det J = a1 a2 s2):

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> round(manipulability(elbow, [0.3, np.pi / 2]), 12)
    0.5
    """
    sigma = np.linalg.svd(_part(robot, jacobian(robot, q), part), compute_uv=False)
    return float(np.prod(sigma))


def velocity_ellipsoid(
    robot: Robot, q: Sequence[float] | np.ndarray, part: Literal["linear", "angular"] = "linear"
) -> tuple[np.ndarray, np.ndarray]:
    """Principal semi-axes of the manipulability ellipsoid (seed 001 §3.3.3).

    The joint rates with ||qd|| <= 1 map to the ellipsoid
    xi^T (J J^T)^-1 xi <= 1 of tool velocities. With the SVD J_v = U S V^T
    its semi-axes have lengths sigma_i along the columns u_i of U.

    Returns (lengths (k,), directions (3, k)) with k = min(3, n), longest
    first; lengths in m/s per unit joint rate ("linear") or rad/s ("angular").

    Planar elbow (a1 = 1, a2 = 0.5) at theta2 = 0: one axis of length
    sqrt(a2^2 + (a1 + a2)^2) = 1.58 across the arm, the one along the arm is 0:

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> lengths, dirs = velocity_ellipsoid(elbow, [0.0, 0.0])
    >>> lengths.round(4).tolist(), np.abs(dirs[:, 0]).round(12).tolist()
    ([1.5811, 0.0], [0.0, 1.0, 0.0])
    """
    if part not in ("linear", "angular"):
        raise ValueError(f"part must be 'linear' or 'angular', got {part!r}")
    U, sigma, _ = np.linalg.svd(_part(robot, jacobian(robot, q), part))
    k = sigma.size
    return sigma, U[:, :k]


def is_singular(
    robot: Robot, q: Sequence[float] | np.ndarray, tol: float = 1e-6, part: Part = "auto"
) -> bool:
    """True where J (rows as in `manipulability`) loses rank (seed 001 §3.2.6).

    Seed 001 §3.2.6: q is singular where rank J(q) < max_q rank J(q)
    (`generic_rank` g). The test is sigma_g / sigma_max < tol on the singular
    values of the chosen part of J (a unit-free, scale-free rank test).

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> is_singular(elbow, [0.0, np.pi]), is_singular(elbow, [0.0, 0.1])
    (True, False)
    """
    sigma = np.linalg.svd(_part(robot, jacobian(robot, q), part), compute_uv=False)
    g = generic_rank(robot, part)
    return bool(sigma[g - 1] < tol * sigma[0]) if sigma[0] > 0 else True


# Robots are frozen and hash by identity: their generic ranks can be cached.
_GENERIC_RANK: WeakKeyDictionary[Robot, dict[str, int]] = WeakKeyDictionary()


def generic_rank(robot: Robot, part: Part = "auto") -> int:
    """max over q of rank J(q) for the rows ``part`` (seed 001 §3.2.6), cached per robot.

    Evaluated as the largest numerical rank (sigma_i > 1e-9 sigma_1) at 8
    configurations drawn uniformly in the joint ranges (np.random.default_rng(0)),
    which finds the generic rank unless the arm is singular on a set of positive
    measure. It is min(rows, n) for most arms; a planar arm with three joints
    has 2 for the linear rows (v_z = 0 at every q), the RPP arm 1 for the angular ones.

    >>> from app.robots import load
    >>> generic_rank(load("planar-3r"), "linear"), generic_rank(load("cylindrical-3"), "angular")
    (2, 1)
    """
    cache = _GENERIC_RANK.setdefault(robot, {})
    if part not in cache:
        lo, hi = robot.q_limits
        qs = np.random.default_rng(0).uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi),
                                              size=(8, robot.n))
        ranks = []
        for q in qs:
            sigma = np.linalg.svd(_part(robot, jacobian(robot, q), part), compute_uv=False)
            ranks.append(int(np.sum(sigma > 1e-9 * sigma[0])) if sigma[0] > 0 else 0)
        cache[part] = max(max(ranks), 1)
    return cache[part]


def jacobian_derivative(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(n, 6, n) the derivatives dJ/dq_k of the geometric Jacobian (seed 001 §3.2.3-3.2.4).

    Differentiating the columns [z_{i-1} x (o_n - o_{i-1}); z_{i-1}] (revolute) and
    [z_{i-1}; 0] (prismatic) with the rates of the frames: joint k moves frame
    j >= k by dz_j = z_{k-1} x z_j (revolute k; 0 for prismatic) and
    do_j = z_{k-1} x (o_j - o_{k-1}) (revolute) or z_{k-1} (prismatic), and
    leaves the frames j < k alone (seed 001 §3.1.5, v = omega x r).

    Planar elbow: dJ/dq2 of the column of joint 2 is the velocity turned by 90 deg,
    -a2 (c12, s12):

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> jacobian_derivative(elbow, [0.0, 0.0])[1][:2, 1].round(12).tolist()
    [-0.5, 0.0]
    """
    F = np.array(_walk(robot, q, keep=True))
    z, o = F[:, 6:9], F[:, 9:12]               # (n+1, 3) z_0 .. z_n, o_0 .. o_n in K_0
    n = robot.n
    revolute = np.array([lk.kind == "R" for lk in robot.links])
    later = np.arange(n + 1)[:, None]          # frame index j, as a column
    H = np.zeros((n, 6, n))
    for k in range(n):   # derivative with respect to q_{k+1}: axis z_k through o_k
        moved = later > k                      # frames j > k move with joint k+1
        if revolute[k]:
            dz = np.where(moved, np.cross(z[k], z), 0.0)
            do = np.where(moved, np.cross(z[k], o - o[k]), 0.0)
        else:
            dz = np.zeros_like(z)
            do = np.where(moved, z[k], 0.0)
        # revolute columns i: d[z_i x (o_n - o_i)]; prismatic columns: d z_i
        lin = np.cross(dz[:n], o[n] - o[:n]) + np.cross(z[:n], do[n] - do[:n])
        H[k, :3] = np.where(revolute[:, None], lin, dz[:n]).T
        H[k, 3:] = np.where(revolute[:, None], dz[:n], 0.0).T
    return H


def manipulability_gradient(
    robot: Robot, q: Sequence[float] | np.ndarray, part: Part = "auto"
) -> np.ndarray:
    """(n,) the gradient dw/dq of the manipulability w = sigma_1 ... sigma_k (seed 001 §3.3.3).

    With the SVD J = U S V^T of the chosen rows (as in `manipulability`),
    d sigma_i = u_i^T dJ v_i, so dw/dq_k = sum_i (prod_{j != i} sigma_j) u_i^T (dJ/dq_k) v_i
    (`jacobian_derivative`); the product form stays finite where one sigma_i = 0
    (there w has a kink and this is the one-sided derivative of sigma_i >= 0).
    The null-space objective of seed 001 §3.3.1 that steers away from singularities.

    Planar elbow: w = a1 a2 sin q2, so dw/dq = (0, a1 a2 cos q2):

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> manipulability_gradient(elbow, [0.3, 1.0]).round(12).tolist() == [0.0, round(
    ...     0.5 * np.cos(1.0), 12)]
    True
    """
    J = _part(robot, jacobian(robot, q), part)
    dJ = np.array([_part(robot, Hk, part) for Hk in jacobian_derivative(robot, q)])
    U, sigma, Vt = np.linalg.svd(J)
    k = sigma.size
    others = np.array([np.prod(np.delete(sigma, i)) for i in range(k)])
    # dsigma[k, i] = u_i^T dJ_k v_i
    dsigma = np.einsum("mi,kmn,in->ki", U[:, :k], dJ, Vt[:k])
    return dsigma @ others
