"""The articulated arm with a spherical wrist by kinematic decoupling (seed 001 §2.3.2).

`ik_articulated` returns all (up to 8) solutions: shoulder front/back, elbow
up/down, wrist noflip/flip, each flagged where it sits on a singularity.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.arm.dh import link_transform
from app.arm.ik.solutions import (
    STRUCT_TOL,
    IKSolutions,
    StructureError,
    UnreachableError,
    in_limits,
    wrap_angle,
)
from app.arm.robot import Robot
from app.arm.rotations import rot_x, zyz_from_matrix

__all__ = ["ik_articulated"]


@dataclass(frozen=True)
class _Articulated:
    """The DH constants ik_articulated uses (see its docstring)."""

    d1: float
    a1: float
    s1: float     # sin(alpha_1) = +-1
    a2: float
    e: float      # d_2 + d_3: offset of the arm plane along z_1
    L: float      # elbow to wrist centre, sqrt(a3^2 + d4^2)
    gamma: float  # atan2(s3 d4, a3): angle of the forearm in the link-3 DH frame
    sigma: float  # -sin(alpha_4) = +-1: R_3_6 = Rz(phi4) Ry(sigma phi5) Rz(phi6) Rx(alpha6)
    offsets: np.ndarray  # (6,) theta offsets
    r6: np.ndarray       # (3,) wrist centre to o_6 in K_6: (a6, d6 sin alpha6, d6 cos alpha6)
    alpha6: float


def _articulated_structure(robot: Robot) -> _Articulated:
    problems = []
    if robot.n != 6 or robot.kinds != "RRRRRR":
        raise StructureError(f"{robot.name}: ik_articulated needs 6 revolute joints, "
                             f"got {robot.kinds!r}")
    lk = robot.links

    def check(cond: bool, text: str) -> None:
        if not cond:
            problems.append(text)

    half = math.pi / 2
    check(abs(abs(lk[0].alpha) - half) < STRUCT_TOL, "alpha_1 = +-pi/2")
    check(abs(lk[1].alpha) < STRUCT_TOL, "alpha_2 = 0")
    check(abs(abs(lk[2].alpha) - half) < STRUCT_TOL, "alpha_3 = +-pi/2")
    check(abs(abs(lk[3].alpha) - half) < STRUCT_TOL
          and abs(lk[3].alpha + lk[4].alpha) < STRUCT_TOL, "alpha_4 = -alpha_5 = +-pi/2")
    check(abs(lk[3].a) < STRUCT_TOL and abs(lk[4].a) < STRUCT_TOL and abs(lk[4].d) < STRUCT_TOL,
          "a_4 = a_5 = d_5 = 0 (axes 4, 5, 6 meet in the wrist centre)")
    check(lk[1].a > 0, "a_2 > 0")
    L = math.hypot(lk[2].a, lk[3].d)
    check(L > 0, "a forearm (a_3 or d_4 non-zero)")
    if problems:
        raise StructureError(f"{robot.name}: ik_articulated (seed 001 §2.3.2) needs an "
                             f"anthropomorphic arm with a spherical wrist; violated: "
                             f"{'; '.join(problems)}")
    s3 = math.sin(lk[2].alpha)
    a6, d6, al6 = lk[5].a, lk[5].d, lk[5].alpha
    return _Articulated(
        d1=lk[0].d, a1=lk[0].a, s1=math.sin(lk[0].alpha), a2=lk[1].a, e=lk[1].d + lk[2].d,
        L=L, gamma=math.atan2(s3 * lk[3].d, lk[2].a), sigma=-math.sin(lk[3].alpha),
        offsets=np.array([x.theta for x in lk]),
        r6=np.array([a6, d6 * math.sin(al6), d6 * math.cos(al6)]), alpha6=al6)


def ik_articulated(
    robot: Robot,
    T_0_6: np.ndarray,
    *,
    q_ref: Sequence[float] | np.ndarray | None = None,
    tol: float = 1e-9,
) -> IKSolutions:
    """All solutions of an anthropomorphic arm with spherical wrist (seed 001 §2.3.2).

    Kinematic decoupling. Wrist centre: o_c = o - R r_6 with r_6 = o_5 in K_6
    = (a6, d6 sin alpha6, d6 cos alpha6) (the seed's o - d6 R z for a6 = alpha6 = 0).

    Position, derived for the DH table alpha_1 = +-pi/2, alpha_2 = 0,
    alpha_3 = +-pi/2, forearm a_3 and/or d_4, shoulder offset a_1, arm-plane
    offset e = d_2 + d_3 (the seed's printed elbow law assumes a link 3 of
    length a_3 along x_3; here link 3 has alpha_3 = pi/2 and the forearm is
    d_4 along z_3, so it is derived anew). With phi_i = theta_offset_i + q_i:

        o_c = Rz(phi1) (u + a1, -s1 e, s1 v + d1),  s1 = sin(alpha_1),
        (u, v) = a2 (c phi2, s phi2) + L (c(phi2 + beta), s(phi2 + beta)),
        L = sqrt(a3^2 + d4^2), beta = phi3 - gamma, gamma = atan2(s3 d4, a3).

    So rho = +-sqrt(xc^2 + yc^2 - e^2) (shoulder "front" / "back"),
    phi1 = atan2(yc, xc) - atan2(-s1 e, rho) (for e = 0: atan2(yc, xc) and + pi),
    u = rho - a1, v = s1 (zc - d1), and the planar elbow of seed 001 §1.4.2
    with lengths a2, L gives beta = +-acos(D) ("up" / "down": the elbow above
    or below the line shoulder - wrist centre; "stretched" / "folded" at
    |D| = 1) and
    phi2 = atan2(v, u) - atan2(L sin(beta), a2 + L cos(beta)).

    Orientation: R_3_6 = R_0_3^T R (seed 001 §2.3.2) and, for
    alpha_4 = -alpha_5 = -sigma pi/2, R_3_6 Rx(-alpha6) =
    Rz(phi4) Ry(sigma phi5) Rz(phi6): the seed 001 §2.1.4 ZYZ angles, both
    branches ("noflip": sin(sigma phi5) > 0, "flip": < 0).

    Singularities (flagged per solution, one representative each): wrist
    (sin(phi5) = 0: only phi4 +- phi6 is defined; q4 = q_ref[3] or 0 is used),
    shoulder (rho = 0, the wrist centre on the axis of joint 1 when e = 0:
    q1 = q_ref[0] or 0; one shoulder branch), elbow (|D| = 1: stretched or
    folded, one elbow branch). Rows are sorted by branch: front < back,
    up < down, noflip < flip.

    Raises `StructureError` if the robot lacks this structure and
    `UnreachableError` if the wrist centre is out of reach.

    The catalogue arm (seed 001 §2.3.2 DH) at its "ready" pose: 8 solutions,
    and the pose itself among them:

    >>> from app.arm.dh import fkine
    >>> from app.robots import load
    >>> arm = load("articulated-6r")
    >>> sol = ik_articulated(arm, fkine(arm, arm.pose("ready")))
    >>> len(sol), sol.branches[0], sol.branches[-1]
    (8, ('front', 'up', 'noflip'), ('back', 'down', 'flip'))
    >>> bool(np.abs(sol.q - arm.pose("ready")).max(axis=1).min() < 1e-9)
    True
    """
    k = _articulated_structure(robot)
    T = np.asarray(T_0_6, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"T_0_6 must be a (4, 4) pose, got shape {T.shape}")
    R, o = T[:3, :3], T[:3, 3]
    qr = np.zeros(6) if q_ref is None else np.asarray(q_ref, dtype=float).reshape(6)
    xc, yc, zc = o - R @ k.r6

    # Shoulder: rho^2 = xc^2 + yc^2 - e^2.
    rho2 = xc * xc + yc * yc - k.e * k.e
    if rho2 < -tol:
        raise UnreachableError(f"{robot.name}: wrist centre ({xc:.4g}, {yc:.4g}, {zc:.4g}) is "
                               f"closer to the joint-1 axis than the offset e = {k.e:g} m")
    shoulders: list[tuple[str, float, float, tuple[str, ...]]] = []
    if rho2 <= tol * tol or math.sqrt(max(rho2, 0.0)) <= tol:
        if math.hypot(xc, yc) <= tol:
            phi1 = qr[0] + k.offsets[0]   # on the axis of joint 1: q1 is free
        else:
            phi1 = math.atan2(yc, xc) - math.atan2(-k.s1 * k.e, 0.0)
        shoulders.append(("front", phi1, 0.0, ("shoulder",)))
    else:
        rho = math.sqrt(rho2)
        for name, r in (("front", rho), ("back", -rho)):
            shoulders.append((name, math.atan2(yc, xc) - math.atan2(-k.s1 * k.e, r), r, ()))

    rows: list[tuple[np.ndarray, tuple[str, ...], tuple[str, ...]]] = []
    reach = []
    for s_name, phi1, rho, s_flags in shoulders:
        u, v = rho - k.a1, k.s1 * (zc - k.d1)
        D = (u * u + v * v - k.a2 * k.a2 - k.L * k.L) / (2.0 * k.a2 * k.L)
        reach.append(math.hypot(u, v))
        if abs(D) > 1.0 + tol:
            continue
        if 1.0 - abs(D) <= tol:
            elbows = [(0.0 if D > 0 else math.pi, ("elbow",))]
        else:
            b = math.acos(D)
            elbows = [(b, ()), (-b, ())]
        for beta, e_flags in elbows:
            phi2 = math.atan2(v, u) - math.atan2(k.L * math.sin(beta), k.a2 + k.L * math.cos(beta))
            phi3 = beta + k.gamma
            q123 = np.array([phi1, phi2, phi3]) - k.offsets[:3]
            T_0_3 = (link_transform(robot.links[0], q123[0]) @ link_transform(robot.links[1],
                     q123[1]) @ link_transform(robot.links[2], q123[2]))
            if e_flags:
                e_name = "stretched" if beta == 0.0 else "folded"
            else:
                e_name = _elbow_label(u, v, phi2, beta, k)
            M = T_0_3[:3, :3].T @ R @ rot_x(-k.alpha6)
            for w_name, (p4, t5, p6), w_flags in _zyz_both(M, qr[3] + k.offsets[3], tol):
                q = np.array([*q123, p4 - k.offsets[3], k.sigma * t5 - k.offsets[4],
                              p6 - k.offsets[5]])
                rows.append((wrap_angle(q), (s_name, e_name, w_name), s_flags + e_flags + w_flags))
    if not rows:
        raise UnreachableError(
            f"{robot.name}: wrist centre ({xc:.4g}, {yc:.4g}, {zc:.4g}) m is out of reach: "
            f"shoulder-to-wrist distance {min(reach):.4g} m, the arm reaches "
            f"{abs(k.a2 - k.L):.4g} m to {k.a2 + k.L:.4g} m")
    order = {"front": 0, "back": 1, "up": 0, "down": 1, "stretched": 0, "folded": 0,
             "noflip": 0, "flip": 1}
    rows.sort(key=lambda r: tuple(order[b] for b in r[1]))
    q = np.array([r[0] for r in rows])
    return IKSolutions(q, tuple(r[1] for r in rows), tuple(r[2] for r in rows),
                       np.array([in_limits(robot, qi) for qi in q]))


def _elbow_label(u: float, v: float, phi2: float, beta: float, k: _Articulated) -> str:
    """"up" if the elbow lies above (in z_0) the line from the shoulder to the wrist centre.

    In the arm plane (u, v) the elbow is E = a2 (cos phi2, sin phi2) and the
    wrist centre W = (u, v); z_0 grows with s1 v, so the elbow is above the
    line through 0 and W iff s1 (W x E) / u > 0.
    """
    cross = u * k.a2 * math.sin(phi2) - v * k.a2 * math.cos(phi2)
    if abs(u) > 1e-12 and abs(cross) > 1e-12:
        return "up" if k.s1 * cross / u > 0 else "down"
    return "up" if beta < 0 else "down"   # line vertical: name by the elbow angle


def _zyz_both(
    M: np.ndarray, phi_free: float, tol: float
) -> list[tuple[str, tuple[float, float, float], tuple[str, ...]]]:
    """ZYZ angles (phi, theta, psi) of M, both branches (seed 001 §2.1.4).

    "noflip" is `zyz_from_matrix`'s sin(theta) > 0 branch, "flip" its
    sin(theta) < 0 branch. At sin(theta) = 0 only phi + psi (theta = 0) or
    phi - psi (theta = pi) is defined: one solution with phi = phi_free.
    """
    up = zyz_from_matrix(M, tol=tol)
    if up.singular:   # zyz_from_matrix puts psi = 0, so up.phi is phi + psi or phi - psi
        psi = up.phi - phi_free if up.theta == 0.0 else phi_free - up.phi
        return [("noflip", (phi_free, up.theta, psi), ("wrist",))]
    return [("noflip", tuple(up), ()), ("flip", tuple(zyz_from_matrix(M, branch=-1, tol=tol)), ())]
