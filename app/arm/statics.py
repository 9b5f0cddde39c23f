"""What the Jacobian's SVD tells: tool-frame wrenches, force ellipsoid, singular directions
(seed 000 §3.5.2-3.5.3, seed 001 §3.2.5-3.2.6, §3.3.3).

- `tool_jacobian`: J_W with J_W^T = J_0^T blockdiag(R_0_W, R_0_W), seed 000 eq. (3.7),
  so a wrench given in the tool frame K_W maps to joint torques tau = J_W^T F^(W).
- `force_ellipsoid`: the tool forces that joint torques ||tau|| <= 1 can balance,
  semi-axes 1/sigma_i beside the velocity ellipsoid's sigma_i (same directions u_i).
- `singular_directions`: the SVD read out: the tool direction u_min of sigma_min
  (the one lost at a singularity), the joint self-motions (null space of J).
- `singularity_kind`: kinematic (J loses rank) or representation (B(alpha) of the
  analytic Jacobian loses rank while J does not).

Planar elbow of seed 001 §1.4.3 stretched along x_0: the lost tool direction is
along the arm:

>>> from app.arm.robot import Robot
>>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
>>> d = singular_directions(elbow, [0.0, 0.0])
>>> d.singular, d.rank, np.abs(d.u_min).round(12).tolist()
(True, 1, [1.0, 0.0, 0.0])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal
from weakref import WeakKeyDictionary

import numpy as np

from app.arm.dh import fkine
from app.arm.jacobian import (
    _FROM_MATRIX,
    Convention,
    Part,
    _part,
    _unknown_convention,
    angle_rate_matrix,
    generic_rank,
    jacobian,
)
from app.arm.robot import Robot

__all__ = [
    "SingularDirections",
    "SingularityKind",
    "tool_jacobian",
    "twist_to_base",
    "force_ellipsoid",
    "singular_directions",
    "singularity_kind",
]


def _blockdiag(R: np.ndarray) -> np.ndarray:
    D = np.zeros((6, 6))
    D[:3, :3] = R
    D[3:, 3:] = R
    return D


def tool_jacobian(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(6, n) J_W, the geometric Jacobian with its rows in the tool frame K_W = K_n.

    Seed 000 eq. (3.7): tau_ex = J_W^T [f^(W); n^(W)] with
    J_W^T = J_0^T blockdiag(R_0_W, R_0_W), i.e. J_W = blockdiag(R_0_W, R_0_W)^T J_0:
    the same joint rates give the tool twist in K_W coordinates,
    [v^(W); omega^(W)] = J_W qd. Units as `jacobian`.

    Planar elbow (a1 = 1, a2 = 0.5) stretched along y_0, q = (90 deg, 0): x_W points
    along y_0, and joint 1 moves the tip at 1.5 m/s per rad/s along -x_0 = y_W:

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> tool_jacobian(elbow, [np.pi / 2, 0.0])[:3, 0].round(12).tolist()
    [0.0, 1.5, 0.0]
    """
    R_0_W = fkine(robot, q)[:3, :3]
    return _blockdiag(R_0_W).T @ jacobian(robot, q)


def twist_to_base(robot: Robot, q: Sequence[float] | np.ndarray,
                  xi_W: Sequence[float] | np.ndarray) -> np.ndarray:
    """(6,) a tool twist [v; omega] given in K_W, in K_0: blockdiag(R_0_W, R_0_W) xi^(W).

    The same map takes a wrench [f; n] from K_W to K_0 (seed 000 eq. (3.7)).

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> twist_to_base(elbow, [np.pi / 2, 0.0], [1, 0, 0, 0, 0, 0]).round(12).tolist()
    [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    """
    xi = np.asarray(xi_W, dtype=float).reshape(-1)
    if xi.size != 6:
        raise ValueError(f"xi_W must be a 6-vector [v; omega] in K_W, got {xi.size} entries")
    return _blockdiag(fkine(robot, q)[:3, :3]) @ xi


def force_ellipsoid(
    robot: Robot, q: Sequence[float] | np.ndarray, part: Literal["linear", "angular"] = "linear"
) -> tuple[np.ndarray, np.ndarray]:
    """Principal semi-axes of the force ellipsoid, the dual of the velocity ellipsoid.

    Seed 001 §3.3.3 (velocity ellipsoid xi^T (J J^T)^-1 xi <= 1) with statics
    tau = J^T F (seed 000 eq. (3.6)): the tool forces balanced by joint torques
    ||tau|| <= 1 satisfy F^T (J J^T) F <= 1, whose semi-axes have lengths
    1/sigma_i along the same directions u_i (SVD J = U S V^T). Where the arm
    moves fast it pushes weakly, and along a lost direction (sigma_i = 0) it
    holds any force: the length is inf there.

    Returns (lengths (k,), directions (3, k)), k = min(3, n), in the order of
    `velocity_ellipsoid` (sigma descending, so lengths ascending); N per N m
    of joint torque (or per N for prismatic joints).

    Planar elbow (a1 = 1, a2 = 0.5) at q = (0, 90 deg): J_v J_v^T = [[0.5, -0.5],
    [-0.5, 1]] has eigenvalues (1.5 +- sqrt(1.25)) / 2, sigma = (1.1441, 0.4370), so
    1/sigma = (0.8740, 2.2882):

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> lengths, _ = force_ellipsoid(elbow, [0.0, np.pi / 2])
    >>> lengths.round(4).tolist()
    [0.874, 2.2882]
    """
    if part not in ("linear", "angular"):
        raise ValueError(f"part must be 'linear' or 'angular', got {part!r}")
    U, sigma, _ = np.linalg.svd(_part(robot, jacobian(robot, q), part))
    tiny = np.finfo(float).eps * max(float(sigma[0]), 1.0) * 16
    with np.errstate(divide="ignore"):
        lengths = np.where(sigma > tiny, 1.0 / np.maximum(sigma, tiny), np.inf)
    return lengths, U[:, :sigma.size]


# Robots are frozen and hash by identity: their reachable directions can be cached.
_REACHABLE: WeakKeyDictionary[Robot, dict[str, tuple[np.ndarray, np.ndarray]]] = (
    WeakKeyDictionary())


def _reachable(robot: Robot, part: Part) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases (rows, r), (rows, rows - r) of the span of range J(q) over q and of
    its complement, sampled at the configurations of `generic_rank`."""
    cache = _REACHABLE.setdefault(robot, {})
    if part not in cache:
        lo, hi = robot.q_limits
        qs = np.random.default_rng(0).uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi),
                                              size=(8, robot.n))
        stacked = np.hstack([_part(robot, jacobian(robot, q), part) for q in qs])
        U, sigma, _ = np.linalg.svd(stacked)
        r = int(np.sum(sigma > 1e-9 * sigma[0])) if sigma[0] > 0 else 0
        cache[part] = (U[:, :r], U[:, r:])
    return cache[part]


def _drawable(robot: Robot, part: Part) -> Part:
    """"auto" as full rows for n >= 6 joints, else the linear rows (3-vectors in K_0)."""
    if part == "auto":
        return "full" if robot.n >= 6 else "linear"
    return part


@dataclass(frozen=True, eq=False)
class SingularDirections:
    """The SVD J = U S V^T of the chosen rows of J at q (seed 001 §3.2.6, §3.3.3).

    sigma:       singular values, descending (those of J inside the tool directions the
                 arm moves along at some q; J has only zeros besides).
    U, V:        (rows, rows), (n, n) left (tool-velocity) and right (joint-rate) vectors.
    rank:        number of sigma_i > tol * sigma_1.
    singular:    rank < k, k = `app.arm.jacobian.generic_rank` (min(rows, n) unless a row
                 is zero at every q): a tool direction the arm moves along elsewhere is
                 lost here (seed 001 §3.2.6).
    u_min:       (rows,) U[:, k-1], the tool direction of sigma_k: the slowest one the arm
                 can move along, the lost one at a singularity (sign arbitrary).
    v_min:       (n,) V[:, k-1], the joint rates that produce u_min (at speed sigma_k).
    lost:        (rows, rows - rank) tool directions no joint rate produces here
                 (with n < rows this includes the rows - n never reachable).
    self_motion: (n, n - rank) joint rates that do not move the tool (null space of J).
    """

    sigma: np.ndarray
    U: np.ndarray
    V: np.ndarray
    rank: int
    singular: bool
    u_min: np.ndarray
    v_min: np.ndarray
    lost: np.ndarray
    self_motion: np.ndarray


def singular_directions(
    robot: Robot, q: Sequence[float] | np.ndarray, part: Part = "auto", tol: float = 1e-6
) -> SingularDirections:
    """SVD of J(q) (rows by ``part`` as in `app.arm.jacobian.manipulability`), read out.

    ``part`` "auto" means [v; omega] for n >= 6 joints, else v (directions in K_0 to
    draw, also for a planar arm, whose v_z is then never reachable).

    Seed 001 §3.2.6: at a singular configuration "certain direction of motion of
    the end-effector may be unattainable": that direction is u_min, the left
    singular vector of sigma_min; bounded tool velocities along it need
    unbounded joint rates (qd = v_min / sigma_min per unit speed). The rank test
    is sigma_i > tol * sigma_1, as `is_singular`.

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> d = singular_directions(elbow, [0.0, np.pi / 2])
    >>> d.singular, d.rank, d.lost.shape, d.self_motion.shape
    (False, 2, (3, 1), (2, 0))
    """
    part = _drawable(robot, part)
    J = _part(robot, jacobian(robot, q), part)
    # SVD inside the tool directions the arm moves along at some q (P), so that a
    # direction it never reaches (v_z of a planar arm) is not taken for u_min
    P, P_perp = _reachable(robot, part)
    Up, sigma, Vt = np.linalg.svd(P.T @ J)
    U = np.hstack([P @ Up, P_perp])
    k = generic_rank(robot, part)
    rank = int(np.sum(sigma > tol * sigma[0])) if sigma.size and sigma[0] > 0 else 0
    return SingularDirections(sigma=sigma, U=U, V=Vt.T, rank=rank, singular=rank < k,
                              u_min=U[:, k - 1].copy(), v_min=Vt[k - 1].copy(),
                              lost=U[:, rank:].copy(), self_motion=Vt[rank:].T.copy())


@dataclass(frozen=True)
class SingularityKind:
    """Result of `singularity_kind`.

    kinematic:      J itself loses rank (`singular_directions(...).singular`).
    representation: det B(alpha) = 0: the angle rates of ``convention`` are undefined
                    (no analytic Jacobian J_a), though J may have full rank.
    sigma_min:      sigma_k of J (rows as ``part``, k its generic rank).
    det_B:          det B(alpha) of the orientation of K_n.
    message:        what the page says.
    """

    kinematic: bool
    representation: bool
    sigma_min: float
    det_B: float
    message: str


def singularity_kind(
    robot: Robot, q: Sequence[float] | np.ndarray, convention: Convention = "zyz", *,
    part: Part = "auto", tol: float = 1e-6,
) -> SingularityKind:
    """Kinematic or representation singularity at q (seed 001 §3.2.5-3.2.6).

    J = diag(I, B(alpha)) J_a: J_a needs B(alpha) invertible, det B = -sin(theta)
    for ZYZ, cos(B) for seed 000's A, B, C, -cos(theta) for RPY
    (`app.arm.jacobian.angle_rate_matrix`). A representation singularity
    (|det B| < tol) is a property of the chosen angles, not of the arm: J keeps
    its rank and the tool can still turn every way.

    Planar elbow (z_W = z_0 always): ZYZ theta = 0, the angles are singular but J_v is not:

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> s = singularity_kind(elbow, [0.3, 1.0], "zyz")
    >>> s.kinematic, s.representation, s.det_B
    (False, True, 0.0)
    """
    if convention not in _FROM_MATRIX:
        raise _unknown_convention(convention)
    part = _drawable(robot, part)
    d = singular_directions(robot, q, part, tol)
    angles = tuple(_FROM_MATRIX[convention](fkine(robot, q)[:3, :3]))
    det_B = float(np.linalg.det(angle_rate_matrix(angles, convention))) + 0.0
    rep = abs(det_B) < tol
    if d.singular:
        msg = (f"kinematic singularity: rank J = {d.rank} < {generic_rank(robot, part)} "
               f"(sigma_min = {d.sigma[generic_rank(robot, part) - 1]:.2e}); the tool cannot "
               "move along u_min")
    elif rep:
        msg = (f"representation singularity of the {convention} angles (det B = {det_B:.2e}): "
               "J has full rank, only the angle rates are undefined")
    else:
        msg = "regular"
    k = generic_rank(robot, part)
    return SingularityKind(kinematic=d.singular, representation=rep,
                           sigma_min=float(d.sigma[k - 1]), det_B=det_B, message=msg)
