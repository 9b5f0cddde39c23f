"""Inverse kinematics: closed forms and closed-loop numerical IK (seed 001 §1.4.2, §2.3, §3.3.2).

- `ik_planar_2r`: the planar elbow by the cosine theorem (seed 001 §1.4.2),
  both elbow solutions; `ik_planar_2r_robot` for a 2R `Robot` such as the
  catalogue's planar-2r.
- `ik_articulated`: kinematic decoupling (seed 001 §2.3.2) for an
  anthropomorphic arm with a spherical wrist, up to 8 solutions.
- `clik`: closed-loop inverse kinematics (seed 001 §3.3.2) with damped least
  squares near singularities, for any robot.

Angles in rad, lengths in m; returned revolute joint values of the closed
forms are wrapped to (-pi, pi].

Planar elbow a1 = 1 m, a2 = 0.5 m reaching (1, 0.5): elbow up and elbow down.

>>> sol = ik_planar_2r(1.0, 0.5, 1.0, 0.5)
>>> sol.branches, np.degrees(sol.q).round(2).tolist()
((('up',), ('down',)), [[53.13, -90.0], [0.0, 90.0]])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.dh import fkine, link_transform
from app.arm.jacobian import jacobian
from app.arm.robot import Robot
from app.arm.rotations import rot_x, zyz_from_matrix

__all__ = [
    "UnreachableError",
    "StructureError",
    "IKSolutions",
    "CLIKReport",
    "wrap_angle",
    "ik_planar_2r",
    "ik_planar_2r_robot",
    "ik_articulated",
    "clik",
]

_STRUCT_TOL = 1e-12  # DH parameters that must be exactly 0 or +-pi/2 for a closed form


class UnreachableError(ValueError):
    """The target lies outside the workspace of the arm."""


class StructureError(ValueError):
    """The robot does not have the kinematic structure a closed-form solution needs."""


def wrap_angle(x: float | np.ndarray) -> float | np.ndarray:
    """Angle(s) wrapped to (-pi, pi] [rad].

    >>> wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi / 2])).round(4).tolist()
    [3.1416, 3.1416, -1.5708]
    """
    return np.pi - np.mod(np.pi - x, 2.0 * np.pi)


@dataclass(frozen=True, eq=False)
class IKSolutions:
    """All closed-form IK solutions of one target, sorted by branch.

    q:        (k, n) joint vectors, revolute values wrapped to (-pi, pi].
    branches: per row, the branch names, e.g. ("front", "up", "noflip").
    singular: per row, the singularities the solution sits on ("shoulder",
              "elbow", "wrist", "base"); empty when regular. At a singularity
              a continuum of solutions exists; one representative is returned.
    within_limits: (k,) True where the row (shifted by multiples of 2 pi for
              revolute joints) lies inside the robot's joint range; all True
              for the pure-geometry `ik_planar_2r`.
    """

    q: np.ndarray
    branches: tuple[tuple[str, ...], ...]
    singular: tuple[tuple[str, ...], ...]
    within_limits: np.ndarray

    def __len__(self) -> int:
        return int(self.q.shape[0])


def _in_limits(robot: Robot, q: np.ndarray) -> bool:
    lo, hi = robot.q_limits
    for lk, qi, a, b in zip(robot.links, q, lo, hi, strict=True):
        if lk.kind == "R":
            # the 2 pi shift of qi closest to the bottom of the range
            qi = a + float(np.mod(qi - a, 2.0 * np.pi))
        if not a - 1e-9 <= qi <= b + 1e-9:
            return False
    return True


# -- planar elbow ----------------------------------------------------------------


def ik_planar_2r(
    x: float, y: float, a1: float, a2: float, *, tol: float = 1e-9,
    theta1_free: float = 0.0,
) -> IKSolutions:
    """Both solutions (theta1, theta2) of the planar elbow, seed 001 §1.4.2.

    cos(theta2) = D = (x^2 + y^2 - a1^2 - a2^2) / (2 a1 a2),
    sin(theta2) = +-sqrt(1 - D^2), theta2 = atan2(sin, D),
    theta1 = atan2(y, x) - atan2(a2 sin(theta2), a1 + a2 cos(theta2)).

    x, y [m] tip position in K_0; a1, a2 > 0 [m] link lengths. Branches:
    "up" (sin theta2 < 0: the elbow lies to the left of the ray from the base
    to the tip, i.e. above it for a tip on +x_0 with y_0 up) first, then
    "down" (sin theta2 > 0; seed 001 §1.4 pictures both).
    At the workspace boundary (|D| = 1 within ``tol``) the two coincide: one
    solution, branch "stretched" or "folded", flagged "elbow". With a1 = a2
    and the tip at the base, theta1 is free (``theta1_free`` is returned),
    flagged "base". Outside the annulus |a1 - a2| <= r <= a1 + a2 it raises
    `UnreachableError`.

    >>> s = ik_planar_2r(1.5, 0.0, 1.0, 0.5)          # stretched: a single solution
    >>> s.q.tolist(), s.singular
    ([[0.0, 0.0]], (('elbow',),))
    >>> ik_planar_2r(2.0, 0.0, 1.0, 0.5)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    app.arm.ik.UnreachableError: target (2, 0) at r = 2 m is outside the workspace 0.5 m <= r ...
    """
    if a1 <= 0 or a2 <= 0:
        raise ValueError(f"link lengths must be positive, got a1 = {a1:g}, a2 = {a2:g}")
    r2 = x * x + y * y
    D = (r2 - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    if abs(D) > 1.0 + tol:
        raise UnreachableError(
            f"target ({x:g}, {y:g}) at r = {math.sqrt(r2):g} m is outside the workspace "
            f"{abs(a1 - a2):g} m <= r <= {a1 + a2:g} m of the planar elbow "
            f"(a1 = {a1:g}, a2 = {a2:g})")
    if 1.0 - abs(D) <= tol:
        t2 = 0.0 if D > 0 else math.pi
        if math.sqrt(r2) <= tol and abs(a1 - a2) <= tol:
            t1, flags = theta1_free, ("elbow", "base")
        else:
            t1, flags = math.atan2(y, x) - math.atan2(a2 * math.sin(t2), a1 + a2 * math.cos(t2)), (
                "elbow",)
        q = wrap_angle(np.array([[t1, t2]]))
        return IKSolutions(q, (("stretched" if D > 0 else "folded",),), (flags,),
                           np.ones(1, bool))
    rows = []
    for s2 in (-math.sqrt(1.0 - D * D), math.sqrt(1.0 - D * D)):   # up, down
        t2 = math.atan2(s2, D)
        rows.append((math.atan2(y, x) - math.atan2(a2 * s2, a1 + a2 * D), t2))
    return IKSolutions(wrap_angle(np.array(rows)), (("up",), ("down",)), ((), ()),
                       np.ones(2, bool))


def ik_planar_2r_robot(
    robot: Robot, target: np.ndarray | Sequence[float], *, tol: float = 1e-9
) -> IKSolutions:
    """Closed-form IK of a 2R robot with parallel axes (seed 001 §1.4.2).

    robot: two revolute links with alpha_i = 0 (any a_i > 0, d_i, theta offsets),
    e.g. the catalogue planar-2r. target: the tip position p (3,) [m] in K_0,
    or a pose T_0_2 (4, 4); for a pose only the solution(s) whose tool
    orientation matches (within ``tol``) are returned. The plane height
    p_z must equal d_1 + d_2. Raises `StructureError` for another structure,
    `UnreachableError` for an unreachable target.

    >>> from app.arm.robot import Robot
    >>> elbow = Robot.from_dh([[0, 0, 0.5, 0], [0, 0, 0.4, 0]])
    >>> ik = ik_planar_2r_robot(elbow, [0.5, 0.4, 0.0])
    >>> np.degrees(ik.q).round(3).tolist()
    [[77.32, -90.0], [0.0, 90.0]]
    """
    if robot.n != 2 or robot.kinds != "RR" or any(
            abs(lk.alpha) > _STRUCT_TOL for lk in robot.links):
        raise StructureError(f"{robot.name}: ik_planar_2r_robot needs two revolute links with "
                             f"parallel axes (alpha = 0), got kinds {robot.kinds!r}, alpha = "
                             f"{[round(lk.alpha, 6) for lk in robot.links]}")
    l1, l2 = robot.links
    target = np.asarray(target, dtype=float)
    p = target[:3, 3] if target.shape == (4, 4) else target.reshape(3)
    if abs(p[2] - (l1.d + l2.d)) > tol:
        raise UnreachableError(f"{robot.name} moves in the plane z_0 = {l1.d + l2.d:g} m; "
                               f"target z = {p[2]:g} m")
    sol = ik_planar_2r(p[0], p[1], l1.a, l2.a, tol=tol)
    # DH angles theta_i = offset_i + q_i.
    q = wrap_angle(sol.q - np.array([l1.theta, l2.theta]))
    keep = np.ones(len(sol), bool)
    if target.shape == (4, 4):
        for i, qi in enumerate(q):
            R_err = fkine(robot, qi)[:3, :3].T @ target[:3, :3]
            keep[i] = np.abs(R_err - np.eye(3)).max() <= max(tol, 1e-9)
        if not keep.any():
            raise UnreachableError(f"{robot.name}: the position is reachable but not with this "
                                   "orientation (a planar arm's orientation follows from "
                                   "its position and elbow branch)")
    rows = np.flatnonzero(keep)
    return IKSolutions(q[rows], tuple(sol.branches[i] for i in rows),
                       tuple(sol.singular[i] for i in rows),
                       np.array([_in_limits(robot, q[i]) for i in rows]))


# -- articulated arm with spherical wrist -------------------------------------------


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
    check(abs(abs(lk[0].alpha) - half) < _STRUCT_TOL, "alpha_1 = +-pi/2")
    check(abs(lk[1].alpha) < _STRUCT_TOL, "alpha_2 = 0")
    check(abs(abs(lk[2].alpha) - half) < _STRUCT_TOL, "alpha_3 = +-pi/2")
    check(abs(abs(lk[3].alpha) - half) < _STRUCT_TOL
          and abs(lk[3].alpha + lk[4].alpha) < _STRUCT_TOL, "alpha_4 = -alpha_5 = +-pi/2")
    check(abs(lk[3].a) < _STRUCT_TOL and abs(lk[4].a) < _STRUCT_TOL and abs(lk[4].d) < _STRUCT_TOL,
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
                       np.array([_in_limits(robot, qi) for qi in q]))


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


# -- closed-loop inverse kinematics ------------------------------------------------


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
        T = fkine(robot, q)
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
