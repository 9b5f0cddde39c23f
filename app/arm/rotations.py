"""Rotations, frames and orientation parameters (seed 000 §2.4-2.5, seed 001 §2.1).

Conventions (they differ between the two seeds, and this module keeps both):

- Seed 000 Z-Y-X Euler angles A, B, C, eq. (2.12): ``R = Rz(A) Ry(-B) Rx(C)``.
  B is measured about the *negative* y' axis, so ``R[2, 0] = sin B``.
- Seed 001 ZYZ Euler angles (phi, theta, psi): ``R = Rz(phi) Ry(theta) Rz(psi)``.
- Seed 001 roll-pitch-yaw (phi, theta, psi): ``R = Rz(phi) Ry(theta) Rx(psi)``,
  i.e. roll psi about fixed x, then pitch theta about fixed y, then yaw phi
  about fixed z.  Hence seed 000 ABC = RPY with (phi, theta, psi) = (A, -B, C).

Every ``*_from_matrix`` function returns a small frozen record that unpacks to
its parameters only (``A, B, C = abc_from_matrix(R)``) and carries a flag
``.singular``: True where the parameters are not unique (gimbal lock, zero
rotation, half turn); then one valid solution is returned by the documented
rule, and rebuilding R from it gives R back.

All angles in radians, matrices as numpy arrays: rotations (3, 3), homogeneous
transforms (4, 4), vectors (3,).

>>> R = euler_abc(0.3, -0.2, 0.1)
>>> A, B, C = abc_from_matrix(R)
>>> round(A, 12), round(B, 12), round(C, 12)
(0.3, -0.2, 0.1)
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, fields
from typing import Literal, NamedTuple

import numpy as np

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "skew",
    "vee",
    "homogeneous",
    "inverse_homogeneous",
    "euler_abc",
    "abc_from_matrix",
    "euler_zyz",
    "zyz_from_matrix",
    "rpy",
    "rpy_from_matrix",
    "angle_axis",
    "angle_axis_from_matrix",
    "quaternion_from_matrix",
    "abc_frames",
    "zyz_frames",
    "rpy_frames",
    "abc_to_rpy",
    "rpy_to_abc",
    "ABCAngles",
    "ZYZAngles",
    "RPYAngles",
    "AngleAxis",
    "EulerFrames",
]

#: Default tolerance on cos(B), sin(theta), ... below which a configuration is
#: treated as singular.  Near a singularity the regular formulas lose about
#: eps / tol of accuracy, the singular rule about tol: 1e-9 keeps both small.
SINGULAR_TOL = 1e-9


# --------------------------------------------------------------------------
# Basic rotations, cross-product matrix, homogeneous transforms
# --------------------------------------------------------------------------


def rot_x(a: float) -> np.ndarray:
    """Basic rotation about x by angle ``a`` [rad] -> (3, 3) (seed 001 §2.1.2, R_{x,a}).

    >>> np.round(rot_x(np.pi / 2), 12) + 0.0
    array([[ 1.,  0.,  0.],
           [ 0.,  0., -1.],
           [ 0.,  1.,  0.]])
    """
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Basic rotation about y by angle ``a`` [rad] -> (3, 3) (seed 001 §2.1.2, R_{y,a}).

    >>> np.round(rot_y(np.pi / 2), 12) + 0.0
    array([[ 0.,  0.,  1.],
           [ 0.,  1.,  0.],
           [-1.,  0.,  0.]])
    """
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Basic rotation about z by angle ``a`` [rad] -> (3, 3) (seed 001 §2.1.2, R_{z,a}).

    >>> np.round(rot_z(np.pi / 2), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(w: np.ndarray) -> np.ndarray:
    """Cross-product matrix S(w), (3,) -> (3, 3), with ``skew(w) @ v == w x v``.

    Seed 001 §2.1.2 (the matrix S^0(k) in Rodrigues' formula).

    >>> skew([1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    >>> (skew([1.0, 0.0, 0.0]) @ np.array([0.0, 1.0, 0.0])).tolist()
    [0.0, 0.0, 1.0]
    """
    x, y, z = np.asarray(w, dtype=float).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def vee(S: np.ndarray) -> np.ndarray:
    """Inverse of `skew`: the vector w of the antisymmetric part of S, (3, 3) -> (3,).

    Seed 001 §2.1.4 reads k off (R - R^T) / (2 sin theta) this way.

    >>> vee(skew([1.0, 2.0, 3.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    S = np.asarray(S, dtype=float)
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


def homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Homogeneous matrix T = [[R, p], [0 0 0 1]], (3, 3), (3,) -> (4, 4).

    Seed 000 eq. (2.5): the columns of R are the base vectors of K_k in K_i and
    p [m] is the origin of K_k in K_i (seed 001 §2.1.5: H = [[R, d], [0, 1]]).

    >>> homogeneous(np.eye(3), [1.0, 2.0, 3.0])
    array([[1., 0., 0., 1.],
           [0., 1., 0., 2.],
           [0., 0., 1., 3.],
           [0., 0., 0., 1.]])
    """
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def inverse_homogeneous(T: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous matrix using the transpose, (4, 4) -> (4, 4).

    Seed 000 eq. (2.8): ``(T)^-1 = [[R^T, -R^T p], [0, 1]]``; no matrix inversion.

    >>> T = homogeneous(rot_z(np.pi / 2), [1.0, 0.0, 0.0])
    >>> np.round(inverse_homogeneous(T), 12) + 0.0
    array([[ 0.,  1.,  0.,  0.],
           [-1.,  0.,  0.,  1.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    """
    T = np.asarray(T, dtype=float)
    Rt = T[:3, :3].T
    Ti = np.eye(4)
    Ti[:3, :3] = Rt
    Ti[:3, 3] = -Rt @ T[:3, 3]
    return Ti


# --------------------------------------------------------------------------
# Results of the inverse maps
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Params:
    """Base of the inverse-map results: iterates over the parameters, not the flag."""

    def __iter__(self) -> Iterator:
        return iter(getattr(self, f.name) for f in fields(self) if f.name != "singular")


@dataclass(frozen=True)
class ABCAngles(_Params):
    """Seed 000 Z-Y-X Euler angles A, B, C [rad]; unpacks to (A, B, C)."""

    A: float
    B: float
    C: float
    singular: bool = False


@dataclass(frozen=True)
class ZYZAngles(_Params):
    """Seed 001 ZYZ Euler angles phi, theta, psi [rad]; unpacks to (phi, theta, psi)."""

    phi: float
    theta: float
    psi: float
    singular: bool = False


@dataclass(frozen=True)
class RPYAngles(_Params):
    """Seed 001 roll-pitch-yaw: yaw phi (z), pitch theta (y), roll psi (x) [rad]."""

    phi: float
    theta: float
    psi: float
    singular: bool = False


@dataclass(frozen=True)
class AngleAxis(_Params):
    """Unit axis k (3,) and angle theta in [0, pi] [rad]; unpacks to (k, theta)."""

    k: np.ndarray
    theta: float
    singular: bool = False


class EulerFrames(NamedTuple):
    """Orientations of the intermediate frames K_1 (K'), K_2 (K'') and the target K_W in K_R."""

    R_R_1: np.ndarray
    R_R_2: np.ndarray
    R_R_W: np.ndarray


def _check_branch(branch: int) -> int:
    if branch not in (1, -1):
        raise ValueError(f"branch must be +1 or -1, got {branch!r}")
    return branch


# --------------------------------------------------------------------------
# Seed 000: Z-Y-X Euler angles A, B, C
# --------------------------------------------------------------------------


def euler_abc(A: float, B: float, C: float) -> np.ndarray:
    """Rotation from seed 000 Z-Y-X Euler angles A, B, C [rad] -> (3, 3).

    Seed 000 eq. (2.12): ``R = Rz(A) Ry(-B) Rx(C)`` ("B has the negative
    direction of the y' axis"), so the first column is
    l = (cA cB, sA cB, sB) and ``R[2, 0] = sin B`` (eq. 2.13).  The three
    factor matrices printed just above (2.12) in the seed are garbled (two
    copies of a B rotation and a 0_0 A label); the product (2.12) is right and
    is what this function returns.

    >>> np.round(euler_abc(0.0, np.pi / 2, 0.0), 12) + 0.0
    array([[ 0.,  0., -1.],
           [ 0.,  1.,  0.],
           [ 1.,  0.,  0.]])
    """
    return rot_z(A) @ rot_y(-B) @ rot_x(C)


def abc_from_matrix(
    R: np.ndarray, *, branch: int = 1, tol: float = SINGULAR_TOL
) -> ABCAngles:
    """Seed 000 Z-Y-X Euler angles from a rotation matrix, (3, 3) -> `ABCAngles`.

    Seed 000 eq. (2.14) with l, m, n the columns of R:
    ``A = atan2(l_y, l_x), B = asin(l_z), C = atan2(m_z, n_z)``.
    B is evaluated as ``atan2(l_z, hypot(l_x, l_y))``: the same angle for an
    orthonormal R (cos B >= 0), but accurate near B = +-90 deg where asin is
    not.  ``branch=-1`` returns the other solution, with cos B < 0:
    (A + pi, pi - B, C + pi) wrapped to (-pi, pi].

    Singular when cos B < tol (B = +-90 deg): then only A + C (B = +90) or
    A - C (B = -90) is defined.  Rule: C = 0 and A = atan2(-m_x, m_y), i.e.
    y_W = Rz(A) y_R; ``singular`` is True.

    >>> abc_from_matrix(euler_abc(0.5, 0.2, -0.1))
    ABCAngles(A=0.5, B=0.2, C=-0.1, singular=False)
    >>> abc_from_matrix(euler_abc(0.5, np.pi / 2, -0.1))  # only A + C = 0.4 is defined
    ABCAngles(A=0.4, B=1.5707963267948966, C=0.0, singular=True)
    """
    branch = _check_branch(branch)
    R = np.asarray(R, dtype=float)
    lx, ly, lz = R[0, 0], R[1, 0], R[2, 0]
    cB = np.hypot(lx, ly)
    if cB < tol:
        B = float(np.copysign(np.pi / 2, lz))
        A = float(np.arctan2(-R[0, 1], R[1, 1]))
        return ABCAngles(A, B, 0.0, True)
    sgn = float(branch)
    A = float(np.arctan2(sgn * ly, sgn * lx))
    B = float(np.arctan2(lz, sgn * cB))
    C = float(np.arctan2(sgn * R[2, 1], sgn * R[2, 2]))
    return ABCAngles(A, B, C, False)


def abc_frames(A: float, B: float, C: float) -> EulerFrames:
    """Frames K', K'' and K_W of seed 000 §2.5's three steps, each (3, 3) in K_R.

    Seed 000 §2.5: rotate K_R about z_R by A (-> K'), then about y' by B in
    the negative y' direction (-> K'', with x'' = x_W), then about x'' by C
    (-> K_W).  Rotations about the current axes multiply from the right:
    ``R_R_1 = Rz(A)``, ``R_R_2 = Rz(A) Ry(-B)``, ``R_R_W = Rz(A) Ry(-B) Rx(C)``
    (eq. 2.12).  The seed asks that x' "should be perpendicular if possible to
    the z_W-axis"; with (2.12) it is y' that is perpendicular to x_W (x' lies in
    the plane of z_R and x_W, A = atan2(l_y, l_x)), and x' . z_W = -sin B cos C.

    >>> F = abc_frames(0.3, 0.2, 0.1)
    >>> bool(np.allclose(F.R_R_W, euler_abc(0.3, 0.2, 0.1)))
    True
    >>> bool(np.allclose(F.R_R_2[:, 0], F.R_R_W[:, 0]))  # x'' = x_W
    True
    """
    R1 = rot_z(A)
    R2 = R1 @ rot_y(-B)
    return EulerFrames(R1, R2, R2 @ rot_x(C))


# --------------------------------------------------------------------------
# Seed 001: ZYZ Euler angles
# --------------------------------------------------------------------------


def euler_zyz(phi: float, theta: float, psi: float) -> np.ndarray:
    """Rotation from seed 001 ZYZ Euler angles [rad] -> (3, 3).

    Seed 001 §2.1.4: ``R_ZYZ = Rz(phi) Ry(theta) Rz(psi)`` (about the current
    axes z_0, y_a, z_b); ``R[2, 2] = cos theta``, ``R[0, 2] = c_phi s_theta``.

    >>> np.round(euler_zyz(np.pi / 2, np.pi / 2, 0.0), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 0.,  0.,  1.],
           [-1.,  0.,  0.]])
    """
    return rot_z(phi) @ rot_y(theta) @ rot_z(psi)


def zyz_from_matrix(
    R: np.ndarray, *, branch: int = 1, tol: float = SINGULAR_TOL
) -> ZYZAngles:
    """Seed 001 ZYZ Euler angles from a rotation matrix, (3, 3) -> `ZYZAngles`.

    Seed 001 §2.1.4, case 2 (r33^2 < 1): ``theta = atan2(+-sqrt(1 - r33^2), r33)``.
    ``branch=1`` (default) takes sin theta > 0, theta in (0, pi):
    ``phi = atan2(r23, r13), psi = atan2(r32, -r31)``.  ``branch=-1`` takes
    sin theta < 0, theta in (-pi, 0): ``phi = atan2(-r23, -r13),
    psi = atan2(-r32, r31)``.  (The seed prints phi of the second branch with
    psi of the first; the pair above is the consistent one.)

    Case 1 (sin theta < tol, r33 = +-1), ``singular`` True, both branches:
    r33 = +1: theta = 0 and only phi + psi = atan2(r21, r11) is defined (seed);
    r33 = -1: theta = pi and only phi - psi = atan2(-r21, r22) is defined
    (derived: Rz(phi) Ry(pi) Rz(psi) has r21 = -sin(phi - psi), r22 = cos(phi - psi)).
    Rule: psi = 0.

    >>> zyz_from_matrix(euler_zyz(0.4, 0.3, -0.2))
    ZYZAngles(phi=0.4, theta=0.3, psi=-0.2, singular=False)
    >>> zyz_from_matrix(euler_zyz(0.4, 0.0, -0.2))  # only phi + psi = 0.2 is defined
    ZYZAngles(phi=0.2, theta=0.0, psi=0.0, singular=True)
    """
    branch = _check_branch(branch)
    R = np.asarray(R, dtype=float)
    s_theta = np.hypot(R[0, 2], R[1, 2])
    if s_theta < tol:
        if R[2, 2] > 0.0:
            return ZYZAngles(float(np.arctan2(R[1, 0], R[0, 0])), 0.0, 0.0, True)
        return ZYZAngles(float(np.arctan2(-R[1, 0], R[1, 1])), float(np.pi), 0.0, True)
    sgn = float(branch)
    theta = float(np.arctan2(sgn * s_theta, R[2, 2]))
    phi = float(np.arctan2(sgn * R[1, 2], sgn * R[0, 2]))
    psi = float(np.arctan2(sgn * R[2, 1], -sgn * R[2, 0]))
    return ZYZAngles(phi, theta, psi, False)


def zyz_frames(phi: float, theta: float, psi: float) -> EulerFrames:
    """Frames of the ZYZ steps, each (3, 3) in K_R (seed 001 §2.1.4).

    Current axes, so right multiplication: ``R_R_1 = Rz(phi)`` (frame a),
    ``R_R_2 = Rz(phi) Ry(theta)`` (frame b), ``R_R_W = R_ZYZ``.

    >>> F = zyz_frames(0.4, 0.3, -0.2)
    >>> bool(np.allclose(F.R_R_2[:, 2], F.R_R_W[:, 2]))  # the last turn is about z_b
    True
    """
    R1 = rot_z(phi)
    R2 = R1 @ rot_y(theta)
    return EulerFrames(R1, R2, R2 @ rot_z(psi))


# --------------------------------------------------------------------------
# Seed 001: roll, pitch, yaw
# --------------------------------------------------------------------------


def rpy(phi: float, theta: float, psi: float) -> np.ndarray:
    """Rotation from seed 001 roll-pitch-yaw angles [rad] -> (3, 3).

    Seed 001 §2.1.4: ``R_xyz = Rz(phi) Ry(theta) Rx(psi)``: roll psi about the
    fixed x axis, then pitch theta about fixed y, then yaw phi about fixed z
    (fixed axes multiply from the left); ``R[2, 0] = -sin theta``.

    >>> np.round(rpy(0.0, np.pi / 2, 0.0), 12) + 0.0
    array([[ 0.,  0.,  1.],
           [ 0.,  1.,  0.],
           [-1.,  0.,  0.]])
    """
    return rot_z(phi) @ rot_y(theta) @ rot_x(psi)


def rpy_from_matrix(
    R: np.ndarray, *, branch: int = 1, tol: float = SINGULAR_TOL
) -> RPYAngles:
    """Roll-pitch-yaw angles from a rotation matrix, (3, 3) -> `RPYAngles`.

    Seed 001 §2.1.4 ("similarly to the Euler angles, concentrating on the
    first row and column"; the formulas are derived from R_xyz):
    ``phi = atan2(r21, r11), theta = atan2(-r31, sqrt(r11^2 + r21^2)),
    psi = atan2(r32, r33)`` for cos theta > 0 (``branch=1``);
    ``branch=-1`` returns the cos theta < 0 solution.

    Singular when cos theta < tol (theta = +-90 deg): only phi - psi
    (theta = +90) or phi + psi (theta = -90) is defined.  Rule: psi = 0 and
    phi = atan2(-r12, r22), i.e. y_W = Rz(phi) y_R.

    >>> rpy_from_matrix(rpy(0.4, 0.3, -0.2))
    RPYAngles(phi=0.4, theta=0.3, psi=-0.2, singular=False)
    >>> rpy_from_matrix(rpy(0.4, -np.pi / 2, -0.2)).singular
    True
    """
    branch = _check_branch(branch)
    R = np.asarray(R, dtype=float)
    c_theta = np.hypot(R[0, 0], R[1, 0])
    if c_theta < tol:
        theta = float(np.copysign(np.pi / 2, -R[2, 0]))
        return RPYAngles(float(np.arctan2(-R[0, 1], R[1, 1])), theta, 0.0, True)
    sgn = float(branch)
    phi = float(np.arctan2(sgn * R[1, 0], sgn * R[0, 0]))
    theta = float(np.arctan2(-R[2, 0], sgn * c_theta))
    psi = float(np.arctan2(sgn * R[2, 1], sgn * R[2, 2]))
    return RPYAngles(phi, theta, psi, False)


def rpy_frames(
    phi: float, theta: float, psi: float, *, axes: Literal["fixed", "current"] = "fixed"
) -> EulerFrames:
    """Frames of the roll-pitch-yaw steps, each (3, 3) in K_R (seed 001 §2.1.4).

    ``axes="fixed"`` (the seed's reading): roll first about fixed x, then
    pitch about fixed y, then yaw about fixed z, each multiplying from the
    left: ``R_R_1 = Rx(psi)``, ``R_R_2 = Ry(theta) Rx(psi)``, ``R_R_W = R_xyz``.
    ``axes="current"``: the same product read as z, y', x'' turns about the
    moving axes (yaw first): ``R_R_1 = Rz(phi)``, ``R_R_2 = Rz(phi) Ry(theta)``.
    Both readings end in the same K_W; only the intermediate frames differ.

    >>> F = rpy_frames(0.4, 0.3, -0.2)
    >>> G = rpy_frames(0.4, 0.3, -0.2, axes="current")
    >>> bool(np.allclose(F.R_R_W, G.R_R_W)), bool(np.allclose(F.R_R_1, G.R_R_1))
    (True, False)
    """
    if axes == "fixed":
        R1 = rot_x(psi)
        R2 = rot_y(theta) @ R1
        return EulerFrames(R1, R2, rot_z(phi) @ R2)
    if axes == "current":
        R1 = rot_z(phi)
        R2 = R1 @ rot_y(theta)
        return EulerFrames(R1, R2, R2 @ rot_x(psi))
    raise ValueError(f"axes must be 'fixed' or 'current', got {axes!r}")


def abc_to_rpy(A: float, B: float, C: float) -> tuple[float, float, float]:
    """Seed 000 A, B, C -> seed 001 roll-pitch-yaw (phi, theta, psi) [rad].

    Seed 000 eq. (2.12) ``Rz(A) Ry(-B) Rx(C)`` equals seed 001
    ``Rz(phi) Ry(theta) Rx(psi)`` with (phi, theta, psi) = (A, -B, C):
    the conventions differ only in the sign of the pitch angle.

    >>> abc_to_rpy(0.1, 0.2, 0.3)
    (0.1, -0.2, 0.3)
    """
    return float(A), float(-B), float(C)


def rpy_to_abc(phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """Seed 001 roll-pitch-yaw (phi, theta, psi) -> seed 000 A, B, C [rad] (inverse of
    `abc_to_rpy`).

    >>> rpy_to_abc(0.1, -0.2, 0.3)
    (0.1, 0.2, 0.3)
    """
    return float(phi), float(-theta), float(psi)


# --------------------------------------------------------------------------
# Seed 001: angle-axis (Rodrigues)
# --------------------------------------------------------------------------


def angle_axis(k: np.ndarray, theta: float) -> np.ndarray:
    """Rotation by theta [rad] about the axis k (3,) -> (3, 3) (Rodrigues).

    Seed 001 §2.1.2/§2.1.4: ``R = k k^T + cos(theta) (I - k k^T) + sin(theta) S(k)``.
    k is normalised here; a zero axis raises ValueError.

    >>> np.round(angle_axis([0.0, 0.0, 2.0], np.pi / 2), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    k = np.asarray(k, dtype=float).reshape(3)
    norm = np.linalg.norm(k)
    if norm == 0.0:
        raise ValueError("angle_axis: the axis k must be non-zero")
    k = k / norm
    kkT = np.outer(k, k)
    return kkT + np.cos(theta) * (np.eye(3) - kkT) + np.sin(theta) * skew(k)


def angle_axis_from_matrix(R: np.ndarray, *, tol: float = 1e-12) -> AngleAxis:
    """Axis k (3,) and angle theta in [0, pi] of a rotation matrix (3, 3) -> `AngleAxis`.

    Seed 001 §2.1.4: ``cos(theta) = (trace R - 1) / 2`` and
    ``S(k) = (R - R^T) / (2 sin theta)``.  theta is evaluated as
    ``atan2(|w|, (trace R - 1) / 2)`` with ``w = vee(R) = sin(theta) k``, which is
    accurate at both ends where acos is not.  For cos theta < 0, R - R^T
    carries too little of k (it vanishes at theta = pi), so k is read from the
    symmetric part ``(R + R^T)/2 - cos(theta) I = (1 - cos theta) k k^T`` (its
    largest column), with the sign of w.

    Singular (``singular`` True) when sin theta = |w| < tol: at theta = 0 the
    axis is arbitrary: k = z, theta = 0; at theta = pi, k and -k are both
    valid: theta = pi and the largest component of k is made positive.  The
    default tol is small (1e-12) because both formulas stay accurate for tiny
    sin theta: R rebuilt from the result is within about tol of R.

    >>> aa = angle_axis_from_matrix(rot_y(0.5))
    >>> aa.k.tolist(), round(aa.theta, 12), aa.singular
    ([0.0, 1.0, 0.0], 0.5, False)
    >>> k, theta = angle_axis_from_matrix(rot_x(np.pi))
    >>> k.tolist(), round(theta, 12)
    ([1.0, 0.0, 0.0], 3.141592653590)
    """
    R = np.asarray(R, dtype=float)
    w = vee(R)
    s = float(np.linalg.norm(w))
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = float(np.arctan2(s, c))
    if c >= 0.0:
        if s < tol:
            return AngleAxis(np.array([0.0, 0.0, 1.0]), 0.0, True)
        return AngleAxis(w / s, theta, False)
    B = 0.5 * (R + R.T) - c * np.eye(3)
    j = int(np.argmax(np.diag(B)))
    k = B[:, j] / np.sqrt(B[j, j] * (1.0 - c))
    k = k / np.linalg.norm(k)
    if s < tol:
        i = int(np.argmax(np.abs(k)))
        return AngleAxis(k if k[i] > 0.0 else -k, float(np.pi), True)
    if float(k @ w) < 0.0:
        k = -k
    return AngleAxis(k, theta, False)


def quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (3, 3) -> (4,).

    The unit quaternion of the rotation by theta about k (`angle_axis`, seed 001
    §2.1.4) is (cos(theta/2), sin(theta/2) k). From R by Shepperd's method: the four
    squares 4w^2 = 1 + r00 + r11 + r22, 4x^2 = 1 + r00 - r11 - r22, 4y^2 = 1 - r00 + r11
    - r22, 4z^2 = 1 - r00 - r11 + r22 and the six products 4wx = r21 - r12, 4wy = r02 -
    r20, 4wz = r10 - r01, 4xy = r10 + r01, 4xz = r02 + r20, 4yz = r12 + r21. The largest
    square (the first on a tie; it is >= 1) is the pivot q_k, and its row of 4 q_k (w, x,
    y, z) divided by 4 |q_k| = 2 sqrt(4 q_k^2) is the quaternion, so no division is by a
    small number (exact at half turns too); the sign makes w >= 0 (and the pivot > 0
    when w = 0). `app.web.posepack.wxyz` is the compiled form for stacks of poses (hot:
    every 3D frame), equal to this bit for bit.

    Rot(z, 90 deg), and a half turn about (1, 1, 0)/sqrt(2):

    >>> quaternion_from_matrix(rot_z(np.pi / 2)).round(6).tolist()
    [0.707107, 0.0, 0.0, 0.707107]
    >>> quaternion_from_matrix(angle_axis([1.0, 1.0, 0.0], np.pi)).round(6).tolist()
    [0.0, 0.707107, 0.707107, 0.0]
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(
        R, dtype=float).reshape(3, 3).tolist()
    squares = (1.0 + r00 + r11 + r22, 1.0 + r00 - r11 - r22,    # 4w^2, 4x^2,
               1.0 - r00 + r11 - r22, 1.0 - r00 - r11 + r22)    # 4y^2, 4z^2
    rows = ((squares[0], r21 - r12, r02 - r20, r10 - r01),      # 4w (w, x, y, z)
            (r21 - r12, squares[1], r10 + r01, r02 + r20),      # 4x (w, x, y, z)
            (r02 - r20, r10 + r01, squares[2], r12 + r21),      # 4y (w, x, y, z)
            (r10 - r01, r02 + r20, r12 + r21, squares[3]))      # 4z (w, x, y, z)
    k = squares.index(max(squares))
    s = 2.0 * math.sqrt(max(squares[k], 1e-300))               # 4 |q_k|
    if rows[k][0] < 0.0:
        s = -s                                                  # w >= 0
    return np.array(rows[k]) / s
