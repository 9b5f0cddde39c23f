"""The TR robot in closed form: a slide, then a pendulum (seed 000 App. A, eq. (A2)).

`ik_tr` for the bare geometry of seed 000 App. A (joint 1 slides along z_0, joint 2
turns about y_0, q_2 = 0 hanging along -x_0): with the rod length L in place of l_SP2,
(A2) puts the tool at

    x = -L cos q_2,    y = 0,    z = q_1 + L sin q_2,

so x alone fixes cos q_2 (two signs of sin q_2) and the slide takes the rest of z:

    cos q_2 = -x / L,   q_2 = atan2(+-sqrt(1 - (x/L)^2), -x/L),   q_1 = z - L sin q_2.

`ik_tr_robot` for a `Robot` of that structure (a prismatic link with a_1 = 0,
alpha_1 = +-pi/2, then a revolute link with d_2 = 0, alpha_2 = 0, any offsets), such as
the catalogue's tr-robot. Its two joints set the tool's position in the x_0-z_0 plane
only (seed 001 §2.3.1: with n = 2 < 6 not every pose is reachable; the tool's pitch
follows from q_2, the y_0 coordinate is 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from app.arm.ik.solutions import (
    STRUCT_TOL,
    IKSolutions,
    StructureError,
    UnreachableError,
    in_limits,
    wrap_angle,
)
from app.arm.robot import Robot

__all__ = ["ik_tr", "ik_tr_robot", "is_tr"]


def ik_tr(x: float, z: float, L: float, *, tol: float = 1e-9) -> IKSolutions:
    """Both solutions (q_1 [m], q_2 [rad]) placing the TR robot's tool at (x, 0, z) [m].

    Seed 000 App. A eq. (A2) for the tool (rod length L > 0 [m]): cos q_2 = -x / L,
    sin q_2 = +-sqrt(1 - (x/L)^2), q_1 = z - L sin q_2. Branches: "ahead" (sin q_2 > 0:
    the tool lies ahead of the carriage along +z_0, z > q_1) first, then "behind"
    (sin q_2 < 0). At |x| = L (within ``tol``) the rod stands perpendicular to the slide
    and the two coincide: one solution, "stretched", flagged singular "slide" (the
    columns of J, z_0 and (L sin q_2, 0, L cos q_2), are parallel there). |x| > L raises
    `UnreachableError`; the slide's stroke is not checked here (`ik_tr_robot` flags it).

    >>> s = ik_tr(-0.3, 0.2, 0.6)
    >>> s.branches, [round(float(s.q[0, 0]), 4), round(math.degrees(s.q[0, 1]), 2)]
    ((('ahead',), ('behind',)), [-0.3196, 60.0])
    >>> ik_tr(0.6, 0.1, 0.6).singular
    (('slide',),)
    >>> ik_tr(0.7, 0.0, 0.6)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    app.arm.ik.UnreachableError: target x = 0.7 m is beyond the rod: the TR robot ...
    """
    if L <= 0:
        raise ValueError(f"rod length L must be positive, got {L:g} m")
    c = -x / L
    if abs(c) > 1.0 + tol:
        raise UnreachableError(f"target x = {x:g} m is beyond the rod: the TR robot reaches "
                               f"|x| <= L = {L:g} m from its slide (seed 000 App. A, (A2))")
    if 1.0 - abs(c) <= tol:
        q2 = 0.0 if c > 0 else math.pi
        q = np.array([[z - L * math.sin(q2), q2]])
        return IKSolutions(q, (("stretched",),), (("slide",),), np.ones(1, bool))
    rows = []
    for s2 in (math.sqrt(1.0 - c * c), -math.sqrt(1.0 - c * c)):   # ahead, behind
        rows.append((z - L * s2, math.atan2(s2, c)))
    return IKSolutions(np.array(rows), (("ahead",), ("behind",)), ((), ()), np.ones(2, bool))


def is_tr(robot: Robot) -> bool:
    """True for the structure `ik_tr_robot` solves: "PR", a_1 = 0, |alpha_1| = pi/2,
    d_2 = 0, alpha_2 = 0, a_2 > 0 (the joint-2 axis perpendicular to the slide)."""
    if robot.n != 2 or robot.kinds != "PR":
        return False
    l1, l2 = robot.links
    return (abs(l1.a) <= STRUCT_TOL and abs(abs(l1.alpha) - math.pi / 2) <= STRUCT_TOL
            and abs(l2.d) <= STRUCT_TOL and abs(l2.alpha) <= STRUCT_TOL and l2.a > 0)


def ik_tr_robot(
    robot: Robot, target: np.ndarray | Sequence[float], *, tol: float = 1e-9
) -> IKSolutions:
    """Closed-form IK of a TR `Robot` (`is_tr`): the tool position p (3,) [m] in K_0 or a
    pose T_0_2 (4, 4) (only its position is used: the tool's pitch follows from q_2).

    In DH terms (seed 001 §2.2), Rz(theta_1)^T p = (a_2 cos phi, 0, d_1 + q_1 + s a_2
    sin phi) with phi = theta_2 + q_2 and s = sin alpha_1; for the catalogue robot
    (theta_1 = d_1 = 0, alpha_1 = -pi/2, theta_2 = pi, a_2 = L) this is (A2) and
    `ik_tr`. The target must lie in the plane of motion (its y' = 0 within ``tol``).
    Raises `StructureError` for another structure, `UnreachableError` off the plane or
    beyond the rod; rows outside the slide's stroke are flagged in ``within_limits``.

    >>> from app.robots import load
    >>> ik = ik_tr_robot(load("tr-robot"), [-0.3, 0.0, 0.2])
    >>> ik.q[:, 0].round(4).tolist(), np.degrees(ik.q[:, 1]).round(2).tolist()
    ([-0.3196, 0.7196], [60.0, -60.0])
    >>> ik.within_limits.tolist()   # the slide strokes -0.5..0.5 m
    [True, False]
    """
    if not is_tr(robot):
        raise StructureError(f"{robot.name}: ik_tr_robot needs a slide (P, a_1 = 0, alpha_1 = "
                             f"+-pi/2) then a revolute joint (d_2 = 0, alpha_2 = 0), got kinds "
                             f"{robot.kinds!r}")
    l1, l2 = robot.links
    target = np.asarray(target, dtype=float)
    p = target[:3, 3] if target.shape == (4, 4) else target.reshape(3)
    c1, s1 = math.cos(l1.theta), math.sin(l1.theta)
    xp, yp, zp = c1 * p[0] + s1 * p[1], -s1 * p[0] + c1 * p[1], p[2]
    if abs(yp) > tol:
        raise UnreachableError(f"{robot.name} moves in the plane y = 0 of its slide; target "
                               f"is {yp:g} m off it")
    # ik_tr's geometry in the seed's angle: x = -L cos q, z = q_1 + L sin q; here
    # x' = a_2 cos phi, z' - d_1 = q_1 + s a_2 sin phi, so q = phi - pi for s = -1 and
    # q = pi - phi for s = +1 (mirror), branch labels following sin of the seed angle
    s = math.copysign(1.0, math.sin(l1.alpha))
    sol = ik_tr(xp, zp - l1.d, l2.a, tol=tol)
    phi = np.pi + sol.q[:, 1] if s < 0 else np.pi - sol.q[:, 1]
    q = np.column_stack((sol.q[:, 0], wrap_angle(phi - l2.theta)))
    return IKSolutions(q, sol.branches, sol.singular,
                       np.array([in_limits(robot, qi) for qi in q]))
