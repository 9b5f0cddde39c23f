"""Four ways to give an orientation by three numbers, their inverse maps and angle rates.

Seed 000 §2.5 and seed 001 §2.1.4 (parametrizations), §3.1.4 (angular velocity, spin),
§3.2.5 (omega = B(alpha) alpha_dot). Conventions (``CONVENTIONS``):

- "abc": seed 000 Z-Y-X Euler angles, eq. (2.12): R = Rz(A) Ry(-B) Rx(C);
- "zyz": seed 001 ZYZ Euler angles: R = Rz(phi) Ry(theta) Rz(psi);
- "rpy": seed 001 roll-pitch-yaw: R = Rz(phi) Ry(theta) Rx(psi);
- "axis-angle": seed 001 §2.1.4, the axis k by its direction angles alpha, beta and the
  angle theta about it: R = Rbar Rz(theta) Rbar^-1 with Rbar = Rz(alpha) Ry(beta), the
  change of coordinates that makes k the z axis; k = (c_alpha s_beta, s_alpha s_beta,
  c_beta). Rodrigues' formula (`app.arm.rotations.angle_axis`) gives the same R.

Each convention is a product of basic rotations whose angles are +- one of the three
parameters (`factors`): `rotation` multiplies them, `rotation_rate` differentiates the
product factor by factor (seed 001 §3.1.3, dRz(a)/dt = S(z) Rz(a) a_dot), so
S = R_dot R^T is the spin matrix of §3.1.4 and vee(S) = omega. `rate_matrix` is the
closed form B(alpha) of §3.2.5; `rates` puts them together with the direction the angle
rates serve worst (at a singularity: cannot make at all).

Angles in rad, rates in rad/s, rotations (3, 3).

k = (1, 1, 1)/sqrt(3), theta = 120 deg turns x -> y -> z -> x (alpha = 45 deg,
beta = atan2(sqrt(2), 1)):

>>> aa = (np.pi / 4, np.arctan2(np.sqrt(2.0), 1.0), 2 * np.pi / 3)
>>> rotation("axis-angle", aa).round(12) + 0.0
array([[0., 0., 1.],
       [1., 0., 0.],
       [0., 1., 0.]])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.arm import rotations as rot
from app.arm.jacobian import angle_rate_matrix
from app.arm.rotations import SINGULAR_TOL, EulerFrames, rot_y, rot_z, skew

__all__ = ["CONVENTIONS", "Inverse", "Rates", "angles_from_matrix", "axis_of", "factors",
           "frames", "rate_matrix", "rates", "rotation", "rotation_rate"]

CONVENTIONS = ("abc", "zyz", "rpy", "axis-angle")

_BASIC = {"x": rot.rot_x, "y": rot_y, "z": rot_z}
_UNIT = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]),
         "z": np.array([0.0, 0.0, 1.0])}

#: (axis, parameter index, sign) of each basic rotation, in product order.
_FACTORS = {
    "abc": (("z", 0, 1), ("y", 1, -1), ("x", 2, 1)),         # seed 000: B about -y'
    "zyz": (("z", 0, 1), ("y", 1, 1), ("z", 2, 1)),
    "rpy": (("z", 0, 1), ("y", 1, 1), ("x", 2, 1)),
    "axis-angle": (("z", 0, 1), ("y", 1, 1), ("z", 2, 1), ("y", 1, -1), ("z", 0, -1)),
}

_INVERSE = {"abc": rot.abc_from_matrix, "zyz": rot.zyz_from_matrix, "rpy": rot.rpy_from_matrix}

_SINGULAR = {
    "abc": "B = ±90°: only A + C (B = +90°) or A − C (B = −90°) is defined (gimbal lock); "
           "det B = cos B = 0: no angle rates turn K_W about x′ (dashed arrow)",
    "zyz": "θ = 0° or 180°: only φ + ψ or φ − ψ is defined; det B = −sin θ = 0: no angle "
           "rates turn K_W about x′ (dashed arrow)",
    "rpy": "θ = ±90°: only φ − ψ or φ + ψ is defined (gimbal lock); det B = −cos θ = 0: no "
           "angle rates turn K_W about the dashed arrow",
}


def _check(convention: str) -> str:
    if convention not in _FACTORS:
        raise ValueError(f"convention must be one of {list(CONVENTIONS)}, got {convention!r}")
    return convention


def factors(convention: str, angles: Sequence[float]) -> list[tuple[str, float, int, int]]:
    """The basic rotations of ``convention`` at ``angles`` (3,) [rad], in product order:
    (axis, angle [rad], index of the parameter, sign), angle = sign * angles[index].

    >>> [(a, i, s) for a, _, i, s in factors("abc", (0.1, 0.2, 0.3))]
    [('z', 0, 1), ('y', 1, -1), ('x', 2, 1)]
    """
    a = [float(x) for x in angles]
    return [(axis, sign * a[i], i, sign) for axis, i, sign in _FACTORS[_check(convention)]]


def rotation(convention: str, angles: Sequence[float]) -> np.ndarray:
    """(3, 3) R of the three parameters ``angles`` [rad] (seed 000 (2.12), seed 001 §2.1.4).

    >>> bool(np.allclose(rotation("abc", (0.3, 0.2, 0.1)), rot.euler_abc(0.3, 0.2, 0.1)))
    True
    """
    R = np.eye(3)
    for axis, angle, _, _ in factors(convention, angles):
        R = R @ _BASIC[axis](angle)
    return R


def axis_of(alpha: float, beta: float) -> np.ndarray:
    """(3,) unit axis k from its direction angles (seed 001 §2.1.4): Rz(alpha) Ry(beta) z.

    >>> axis_of(0.0, np.pi / 2).round(12).tolist()
    [1.0, 0.0, 0.0]
    """
    return np.array([math.cos(alpha) * math.sin(beta), math.sin(alpha) * math.sin(beta),
                     math.cos(beta)])


def frames(convention: str, angles: Sequence[float]) -> EulerFrames:
    """The frames after the first and second turn and the result, each (3, 3) in K_R.

    Euler sets as `app.arm.rotations` (roll-pitch-yaw about the fixed axes); axis-angle:
    K' = Rz(alpha), K'' = Rbar = Rz(alpha) Ry(beta) (its z axis is k), K_W = R.

    >>> F = frames("axis-angle", (0.3, 0.5, 1.0))
    >>> bool(np.allclose(F.R_R_2[:, 2], axis_of(0.3, 0.5)))
    True
    """
    a = tuple(float(x) for x in angles)
    if convention == "axis-angle":
        R1 = rot_z(a[0])
        R2 = R1 @ rot_y(a[1])
        return EulerFrames(R1, R2, R2 @ rot_z(a[2]) @ R2.T)
    return {"abc": rot.abc_frames, "zyz": rot.zyz_frames, "rpy": rot.rpy_frames}[
        _check(convention)](*a)


@dataclass(frozen=True)
class Inverse:
    """The parameters recovered from R: ``angles`` (3,) [rad]; ``singular`` where they are
    not unique, and ``message`` says which of them is lost ("" when regular)."""

    angles: tuple[float, float, float]
    singular: bool
    message: str


def angles_from_matrix(convention: str, R: np.ndarray, *, branch: int = 1) -> Inverse:
    """The inverse map of ``convention`` (seed 000 (2.14), seed 001 §2.1.4); ``branch=-1``
    gives the second solution.

    Axis-angle (seed 001 §2.1.4): cos theta = (tr R - 1)/2, S(k) = (R - R^T)/(2 sin theta)
    (`app.arm.rotations.angle_axis_from_matrix`, theta in [0, pi]), then
    alpha = atan2(k_y, k_x), beta = atan2(sqrt(k_x^2 + k_y^2), k_z); the second solution
    is (-k, -theta): (alpha + pi, pi - beta, -theta). Singular at theta = 0 (no rotation:
    k is undefined), theta = pi (k and -k give the same R) and k = +-z (beta = 0 or pi:
    alpha is undefined, taken as 0).

    >>> inv = angles_from_matrix("axis-angle", np.eye(3))
    >>> inv.angles, inv.singular, inv.message[:9]
    ((0.0, 0.0, 0.0), True, 'θ = 0: no')
    """
    if _check(convention) != "axis-angle":
        out = _INVERSE[convention](R, branch=branch)
        return Inverse(tuple(out), out.singular, _SINGULAR[convention] if out.singular else "")
    aa = rot.angle_axis_from_matrix(R)
    k, theta = aa.k, aa.theta
    rho = math.hypot(k[0], k[1])
    alpha = math.atan2(k[1], k[0]) if rho >= SINGULAR_TOL else 0.0
    beta = math.atan2(rho, k[2])
    if aa.singular and theta < 1.0:
        message = ("θ = 0: no rotation — the axis k is undefined; det B = 0: α̇ and β̇ make "
                   "no ω")
    elif aa.singular:
        message = "θ = 180°: k and −k give the same R — the sign of the axis is undefined"
    elif rho < SINGULAR_TOL:
        message = ("k along ±z (β = 0° or 180°): α is undefined; det B = 0: α̇ makes no ω")
    else:
        message = ""
    if branch == -1:
        alpha = math.remainder(alpha + math.pi, 2 * math.pi)
        beta, theta = math.pi - beta, -theta
    elif branch != 1:
        raise ValueError(f"branch must be +1 or -1, got {branch!r}")
    return Inverse((alpha, beta, theta), bool(message), message)


def rate_matrix(convention: str, angles: Sequence[float]) -> np.ndarray:
    """(3, 3) B(alpha), omega = B(alpha) alpha_dot in K_R (seed 001 §3.2.5).

    Euler sets: `app.arm.jacobian.angle_rate_matrix` (zyz printed in the seed,
    det B = -sin(theta); abc derived, det B = cos(B); rpy, det B = -cos(theta)).
    Axis-angle, from seed 001 §3.1.4's omega = theta_dot k + sin(theta) k_dot +
    (1 - cos(theta)) k x k_dot with k_dot = sin(beta) e_alpha alpha_dot + e_beta beta_dot
    (e_alpha = (-s_alpha, c_alpha, 0), e_beta = dk/dbeta, k x e_beta = e_alpha,
    k x e_alpha = -e_beta): the columns are sin(beta) (sin(theta) e_alpha - (1 - cos(theta))
    e_beta), sin(theta) e_beta + (1 - cos(theta)) e_alpha and k, so
    det B = -2 sin(beta) (1 - cos(theta)) (derived): singular at theta = 0 and beta = 0, pi.

    >>> [round(float(np.linalg.det(rate_matrix(c, (0.3, 0.5, 0.7)))), 6)
    ...  for c in ("abc", "zyz", "axis-angle")]
    [0.877583, -0.479426, -0.225481]
    """
    if _check(convention) != "axis-angle":
        return angle_rate_matrix(angles, convention)
    alpha, beta, theta = (float(x) for x in angles)
    k = axis_of(alpha, beta)
    e_alpha = np.array([-math.sin(alpha), math.cos(alpha), 0.0])
    e_beta = np.array([math.cos(alpha) * math.cos(beta), math.sin(alpha) * math.cos(beta),
                       -math.sin(beta)])
    s, v = math.sin(theta), 1.0 - math.cos(theta)
    return np.column_stack([math.sin(beta) * (s * e_alpha - v * e_beta),
                            s * e_beta + v * e_alpha, k])


def rotation_rate(convention: str, angles: Sequence[float],
                  angle_rates: Sequence[float]) -> np.ndarray:
    """(3, 3) R_dot [1/s] when the parameters move at ``angle_rates`` (3,) [rad/s]: the
    product rule over the basic rotations, d/dt Rx(a) = S(x) Rx(a) a_dot (seed 001 §3.1.3).

    >>> Rd = rotation_rate("zyz", (0.0, 0.0, 0.0), (0.0, 0.0, 2.0))   # psi about z at 2 rad/s
    >>> rot.vee(Rd).tolist()
    [0.0, 0.0, 2.0]
    """
    fs = factors(convention, angles)
    rates_ = [float(x) for x in angle_rates]
    mats = [_BASIC[axis](angle) for axis, angle, _, _ in fs]
    out = np.zeros((3, 3))
    for j, (axis, _, i, sign) in enumerate(fs):
        term = np.eye(3)
        for m, F in enumerate(mats):
            term = term @ (skew(_UNIT[axis]) @ F * (sign * rates_[i]) if m == j else F)
        out += term
    return out


@dataclass(frozen=True, eq=False)
class Rates:
    """Result of `rates`.

    B:      (3, 3) rate matrix; omega (3,) = B alpha_dot [rad/s] in K_R.
    det_B:  det B(alpha): 0 where some omega cannot be made by any angle rates.
    terms:  (3, 3) row i = column i of B times alpha_dot_i: the turn i's share of omega.
    sigma:  (3,) singular values of B, largest first.
    lost:   (3,) unit omega direction the angle rates serve worst (left singular vector of
            sigma_min; at a singularity no rates make it), largest component positive.
    """

    B: np.ndarray
    omega: np.ndarray
    det_B: float
    terms: np.ndarray
    sigma: np.ndarray
    lost: np.ndarray


def rates(convention: str, angles: Sequence[float], angle_rates: Sequence[float]) -> Rates:
    """omega = B(alpha) alpha_dot and what B loses (seed 001 §3.2.5).

    Seed 000 gimbal lock, B = 90 deg: z_R and x'' coincide, no rates turn K_W about x'
    (here A = 0: x' = x_R):

    >>> r = rates("abc", (0.0, np.pi / 2, 0.0), (0.1, 0.2, 0.3))
    >>> round(r.det_B, 12) + 0.0, r.lost.round(12).tolist(), r.omega.round(12).tolist()
    (0.0, [1.0, 0.0, 0.0], [0.0, -0.2, 0.4])
    """
    B = rate_matrix(convention, angles)
    qd = np.array([float(x) for x in angle_rates])
    U, sigma, _ = np.linalg.svd(B)
    lost = U[:, -1] if U[np.argmax(np.abs(U[:, -1])), -1] > 0 else -U[:, -1]
    return Rates(B=B, omega=B @ qd, det_B=float(np.linalg.det(B)), terms=(B * qd).T,
                 sigma=sigma, lost=lost)
