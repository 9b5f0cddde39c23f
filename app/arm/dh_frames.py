"""Placing DH frames: check a student's x_i, propose one by the procedure (seed 000 §3.2,
seed 001 §2.2.2).

Seed 001 §2.2.2: with the z axes along the joint axes, a frame K_i can be
reached from K_{i-1} by A_i = Rot(z, theta_i) Trans(z, d_i) Trans(x, a_i)
Rot(x, alpha_i) exactly when

    DH1: the axis x_i is perpendicular to the axis z_{i-1},
    DH2: the axis x_i intersects the axis z_{i-1}.

`check_dh_frame` tests both for a placed frame and, when both hold, reads off
(theta_i, d_i, a_i, alpha_i). `propose_dh_frame` places o_i and x_i for the
next joint axis by the procedure's cases: skew axes (common perpendicular),
parallel (a perpendicular through o_{i-1}, d_i = 0), intersecting (o_i at the
intersection, x_i = z_{i-1} x z_i), collinear (x_i = x_{i-1}, seed 000 §3.2 d).
`frame_from_axes` builds T from an origin, z_i and x_i (y_i = z_i x x_i, Step 3).

Lengths in m, angles in rad, frames (4, 4) in K_0.

The planar elbow's own frames pass and give its DH row back:

>>> from app.arm.dh import frames
>>> from app.robots import load
>>> arm = load("planar-2r")
>>> F = frames(arm, [0.3, 0.5])
>>> c = check_dh_frame(F[1], F[2])
>>> c.ok, np.round(c.params, 12).tolist()
(True, [0.5, 0.0, 0.4, 0.0])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.arm.rotations import inverse_homogeneous

__all__ = ["DHCheck", "check_dh_frame", "frame_from_axes", "propose_dh_frame"]


@dataclass(frozen=True)
class DHCheck:
    """Result of `check_dh_frame`.

    dh1, dh2:  the two conditions (within tol).
    ok:        both hold: K_i follows from K_{i-1} by a DH matrix.
    params:    (theta_i, d_i, a_i, alpha_i) [rad, m, m, rad] when ok, else None.
    cos_angle: |x_i . z_{i-1}|, 0 when DH1 holds.
    distance:  shortest distance between the lines x_i and z_{i-1} [m], 0 when DH2 holds.
    message:   what to fix, for the page ("" when ok).
    """

    dh1: bool
    dh2: bool
    ok: bool
    params: tuple[float, float, float, float] | None
    cos_angle: float
    distance: float
    message: str


def _frame(T: np.ndarray, name: str) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"{name} must be a (4, 4) homogeneous frame, got shape {T.shape}")
    R = T[:3, :3]
    if not (np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0):
        raise ValueError(f"{name} must have a right-handed orthonormal rotation part")
    return T


def _line_distance(p1: np.ndarray, d1: np.ndarray, p2: np.ndarray, d2: np.ndarray) -> float:
    """Shortest distance between the lines p1 + s d1 and p2 + t d2 (unit directions)."""
    n = np.cross(d1, d2)
    norm = float(np.linalg.norm(n))
    w = p2 - p1
    if norm < 1e-12:                        # parallel lines
        return float(np.linalg.norm(np.cross(w, d1)))
    return abs(float(w @ n)) / norm


def check_dh_frame(T_prev: np.ndarray, T_i: np.ndarray, *, tol: float = 1e-9) -> DHCheck:
    """Check DH1 and DH2 for a placed frame K_i against K_{i-1} (seed 001 §2.2.2).

    T_prev = T_0_{i-1}, T_i = T_0_i (4, 4). When both conditions hold,
    A = (T_0_{i-1})^-1 T_0_i is a DH matrix (seed 000 eq. (3.1)) and
    theta_i = atan2(A_21, A_11), alpha_i = atan2(A_32, A_33), d_i = A_34,
    a_i = A_14 cos theta_i + A_24 sin theta_i (the displacement along x_i;
    seed 000 §3.3.1 takes a_i >= 0 by the choice of x_i's direction), and then
    ``app.arm.dh.dh_matrix(*params)`` equals A.

    >>> from app.arm.rotations import homogeneous, rot_z
    >>> off = check_dh_frame(np.eye(4), homogeneous(rot_z(0.3), [0.0, 0.2, 0.0]))
    >>> off.dh1, off.dh2, round(off.distance, 6), off.message[:14]
    (True, False, 0.191067, 'DH2 violated: ')
    """
    Tp, Ti = _frame(T_prev, "T_prev"), _frame(T_i, "T_i")
    z_prev, o_prev = Tp[:3, 2], Tp[:3, 3]
    x_i, o_i = Ti[:3, 0], Ti[:3, 3]
    cos_angle = abs(float(x_i @ z_prev))
    distance = _line_distance(o_i, x_i, o_prev, z_prev)
    dh1, dh2 = cos_angle <= tol, distance <= tol
    problems = []
    if not dh1:
        angle = math.degrees(math.acos(min(1.0, cos_angle)))
        problems.append(f"DH1 violated: x_i makes {angle:.2f} deg with z_{{i-1}} (must be 90 deg)")
    if not dh2:
        problems.append(f"DH2 violated: the x_i axis passes {distance:.4g} m from the z_{{i-1}} "
                        "axis (must intersect it)")
    if problems:
        return DHCheck(dh1, dh2, False, None, cos_angle, distance, "; ".join(problems))
    A = inverse_homogeneous(Tp) @ Ti
    theta = math.atan2(A[1, 0], A[0, 0])
    alpha = math.atan2(A[2, 1], A[2, 2])
    a = A[0, 3] * math.cos(theta) + A[1, 3] * math.sin(theta)
    params = (theta, float(A[2, 3]), a, alpha)
    return DHCheck(True, True, True, params, cos_angle, distance, "")


def frame_from_axes(
    origin: Sequence[float] | np.ndarray, z: Sequence[float] | np.ndarray,
    x: Sequence[float] | np.ndarray, *, tol: float = 1e-9,
) -> np.ndarray:
    """(4, 4) T_0_i from the origin o_i, the axis z_i and a perpendicular x_i (all in K_0).

    z and x are normalised; y_i = z_i x x_i makes the frame right-handed (seed 001
    §2.2.2 Step 3). Raises ValueError if x is not perpendicular to z.

    >>> frame_from_axes([1, 0, 0], [0, 0, 2], [0, 1, 0])[:3, :3].tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    z = np.asarray(z, dtype=float).reshape(3)
    x = np.asarray(x, dtype=float).reshape(3)
    if np.linalg.norm(z) == 0 or np.linalg.norm(x) == 0:
        raise ValueError("z and x must be non-zero 3-vectors")
    z, x = z / np.linalg.norm(z), x / np.linalg.norm(x)
    if abs(float(x @ z)) > tol:
        raise ValueError(f"x must be perpendicular to z (x . z = {float(x @ z):.3g}); a frame's "
                         "axes are orthogonal")
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
    T[:3, 3] = np.asarray(origin, dtype=float).reshape(3)
    return T


def propose_dh_frame(
    T_prev: np.ndarray, axis_point: Sequence[float] | np.ndarray,
    axis_dir: Sequence[float] | np.ndarray, *, tol: float = 1e-9,
) -> np.ndarray:
    """(4, 4) T_0_i placed by the DH procedure for the joint axis z_i (seed 001 §2.2.2 Step 2).

    The axis z_i is the line through ``axis_point`` along ``axis_dir`` (K_0);
    K_{i-1} is ``T_prev``. Cases (seed 001 (a)-(c), seed 000 §3.2 c):

    - skew: x_i along the common perpendicular, directed from z_{i-1} to z_i,
      o_i where it meets z_i;
    - parallel: the perpendicular through o_{i-1} (so d_i = 0), o_i its foot on z_i;
    - intersecting: o_i at the intersection, x_i = z_{i-1} x z_i;
    - collinear: o_i = o_{i-1}, x_i = x_{i-1}.

    The result always satisfies DH1 and DH2 (`check_dh_frame`).

    >>> T = propose_dh_frame(np.eye(4), [0.0, 0.0, 0.3], [0.0, 1.0, 0.0])   # z_1 meets z_0
    >>> T[:3, 3].tolist(), T[:3, 0].tolist()
    ([0.0, 0.0, 0.3], [-1.0, 0.0, 0.0])
    """
    Tp = _frame(T_prev, "T_prev")
    z0, o0, x0 = Tp[:3, 2], Tp[:3, 3], Tp[:3, 0]
    c = np.asarray(axis_point, dtype=float).reshape(3)
    z1 = np.asarray(axis_dir, dtype=float).reshape(3)
    if np.linalg.norm(z1) == 0:
        raise ValueError("axis_dir must be a non-zero 3-vector")
    z1 = z1 / np.linalg.norm(z1)
    n = np.cross(z0, z1)
    if np.linalg.norm(n) < tol:                          # parallel or collinear
        foot = c + ((o0 - c) @ z1) * z1                  # o_{i-1} projected onto z_i
        gap = foot - o0
        if np.linalg.norm(gap) < tol:                    # collinear
            x = x0 - (x0 @ z1) * z1
            return frame_from_axes(o0, z1, x)
        return frame_from_axes(foot, z1, gap)
    # closest points o0 + s z0 and c + t z1 of the two lines
    w = o0 - c
    b = z0 @ z1
    s = (b * (z1 @ w) - (z0 @ w)) / (1.0 - b * b)
    t = ((z1 @ w) - b * (z0 @ w)) / (1.0 - b * b)
    p0, p1 = o0 + s * z0, c + t * z1
    gap = p1 - p0
    if np.linalg.norm(gap) < tol:                        # intersecting
        return frame_from_axes(p1, z1, n)
    return frame_from_axes(p1, z1, gap)
