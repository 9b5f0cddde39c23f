"""The planar elbow in closed form: the cosine theorem of seed 001 §1.4.2.

`ik_planar_2r` for the bare geometry (lengths a1, a2), `ik_planar_2r_robot`
for a 2R `Robot` with parallel axes such as the catalogue's planar-2r.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from app.arm.dh import fkine
from app.arm.ik.solutions import (
    STRUCT_TOL,
    IKSolutions,
    StructureError,
    UnreachableError,
    in_limits,
    wrap_angle,
)
from app.arm.robot import Robot

__all__ = ["ik_planar_2r", "ik_planar_2r_robot"]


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
            abs(lk.alpha) > STRUCT_TOL for lk in robot.links):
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
                       np.array([in_limits(robot, q[i]) for i in rows]))
