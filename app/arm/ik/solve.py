"""All closed-form solutions of a target, checked and labelled for a page (seed 001 §1.4.2, §2.3).

- `solve_ik(robot, target)`: picks the closed form for the robot's structure
  (planar elbow: `ik_planar_2r_robot`; the TR robot of seed 000 App. A:
  `ik_tr_robot`; anthropomorphic arm with spherical wrist: `ik_articulated`),
  returns every solution with its forward-kinematics residual and joint-range
  flag, the one nearest to a reference, and a status
  "ok" / "outside joint range" / "unreachable" with a sentence for the student.
- `decoupled_position(xc, yc, zc, d1, a2, a3)`: the inverse position kinematics
  of seed 001 §2.3.2 as printed there, with its atan2 argument order corrected.

The catalogue planar-2r (a1 = 0.5 m, a2 = 0.4 m, |q2| <= 160 deg) at the seed
001 §1.4.2 target (0.6, 0.3) m:

>>> from app.robots import load
>>> rep = solve_ik(load("planar-2r"), [0.6, 0.3, 0.0])
>>> rep.status, np.degrees(rep.solutions.q).round(2).tolist()
('ok', [[62.96, -84.26], [-9.83, 84.26]])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.dh import fkine
from app.arm.ik.articulated import ik_articulated
from app.arm.ik.planar import ik_planar_2r_robot
from app.arm.ik.prismatic import ik_tr_robot, is_tr
from app.arm.ik.solutions import (
    STRUCT_TOL,
    IKSolutions,
    StructureError,
    UnreachableError,
    wrap_angle,
)
from app.arm.robot import Robot

__all__ = ["IKReport", "solve_ik", "decoupled_position"]

Status = Literal["ok", "outside joint range", "unreachable"]


@dataclass(frozen=True, eq=False)
class IKReport:
    """Result of `solve_ik`.

    solutions: the closed-form `IKSolutions` (empty when unreachable).
    residual:  (k,) max |T_0_n(q_i) - T_d| entries (position only: |p(q_i) - p_d| [m]).
    nearest:   row of the solution within the joint range closest to q_ref
               (wrapped angle distance), None if no row is within range.
    status:    "ok", "outside joint range" (solutions exist, none inside the range)
               or "unreachable" (outside the workspace).
    message:   a sentence saying why, for the page.
    """

    solutions: IKSolutions
    residual: np.ndarray
    nearest: int | None
    status: Status
    message: str


def _structure(robot: Robot) -> str:
    if robot.n == 2 and robot.kinds == "RR" and all(abs(lk.alpha) <= STRUCT_TOL
                                                     for lk in robot.links):
        return "planar-2r"
    if is_tr(robot):
        return "tr"
    if robot.n == 6 and robot.kinds == "RRRRRR":
        return "articulated"
    raise StructureError(
        f"{robot.name}: no closed-form inverse kinematics for this structure (kinds "
        f"{robot.kinds!r}); closed forms exist for the planar elbow (seed 001 §1.4.2), the TR "
        "robot (seed 000 App. A) and the anthropomorphic arm with a spherical wrist (§2.3.2); "
        "use CLIK (app.arm.ik.clik)")


def _out_of_range(robot: Robot, q: np.ndarray) -> str:
    """The first joint of q outside its range, as "q2 = 165.6 deg (range -160..160 deg)"."""
    lo, hi = robot.q_limits
    for i, (lk, qi, a, b) in enumerate(zip(robot.links, q, lo, hi, strict=True)):
        if lk.kind == "R":
            qi = a + float(np.mod(qi - a, 2.0 * np.pi))
            if qi > b + 1e-9:
                return (f"q{i + 1} = {math.degrees(wrap_angle(qi)):.1f} deg (range "
                        f"{math.degrees(a):.0f}..{math.degrees(b):.0f} deg)")
        elif not a - 1e-9 <= qi <= b + 1e-9:
            return f"q{i + 1} = {qi:.3f} m (range {a:.3f}..{b:.3f} m)"
    return ""


def solve_ik(
    robot: Robot,
    target: np.ndarray | Sequence[float],
    *,
    q_ref: Sequence[float] | np.ndarray | None = None,
) -> IKReport:
    """Every closed-form solution of ``target`` with residuals, range flags and a status.

    target: T_0_n (4, 4), or for the planar elbow and the TR robot also the tip
    position p (3,) [m] (the TR robot uses only the position of a pose).
    q_ref (n,): the configuration to stay near ("nearest" branch; at a wrist or
    shoulder singularity it also fixes the free joint, see `ik_articulated`).
    A target outside the workspace is not an error here: the report says
    "unreachable" with the solver's reason. Raises `StructureError` for a robot
    without a closed form and ValueError for a target of the wrong shape.

    >>> from app.robots import load
    >>> rep = solve_ik(load("planar-2r"), [0.15, 0.0, 0.0])
    >>> rep.status
    'outside joint range'
    >>> print(rep.message)  # doctest: +NORMALIZE_WHITESPACE
    reachable, but no solution lies within the joint ranges: up needs q2 = -165.6 deg
    (range -160..160 deg); down needs q2 = 165.6 deg (range -160..160 deg)
    >>> solve_ik(load("planar-2r"), [0.95, 0.0, 0.0]).status
    'unreachable'
    """
    kind = _structure(robot)
    T = np.asarray(target, dtype=float)
    point = kind in ("planar-2r", "tr")
    if not (T.shape == (4, 4) or (point and T.shape == (3,))):
        need = "T_0_n (4, 4) or p (3,)" if point else "T_0_6 (4, 4)"
        raise ValueError(f"target must be {need}, got shape {T.shape}")
    qr = None if q_ref is None else np.asarray(q_ref, dtype=float).reshape(robot.n)
    try:
        sol = (ik_planar_2r_robot(robot, T) if kind == "planar-2r" else ik_tr_robot(robot, T)
               if kind == "tr" else ik_articulated(robot, T, q_ref=qr))
    except UnreachableError as exc:
        empty = IKSolutions(np.zeros((0, robot.n)), (), (), np.zeros(0, bool))
        return IKReport(empty, np.zeros(0), None, "unreachable", str(exc))
    if T.shape == (4, 4) and kind != "tr":
        residual = np.array([np.abs(fkine(robot, qi) - T).max() for qi in sol.q])
    else:
        p = T[:3, 3] if T.shape == (4, 4) else T
        residual = np.array([np.linalg.norm(fkine(robot, qi)[:3, 3] - p) for qi in sol.q])
    valid = np.flatnonzero(sol.within_limits)
    if valid.size == 0:
        reasons = "; ".join(f"{'/'.join(b)} needs {_out_of_range(robot, qi)}"
                            for qi, b in zip(sol.q, sol.branches, strict=True))
        message = f"reachable, but no solution lies within the joint ranges: {reasons}"
        return IKReport(sol, residual, None, "outside joint range", message)
    ref = np.zeros(robot.n) if qr is None else qr
    dist = np.abs(wrap_angle(sol.q[valid] - ref)).max(axis=1)
    nearest = int(valid[int(np.argmin(dist))])
    outside = len(sol) - valid.size
    message = (f"{len(sol)} solutions, {valid.size} within the joint ranges"
               + (f", {outside} outside" if outside else ""))
    return IKReport(sol, residual, nearest, "ok", message)


def decoupled_position(
    xc: float, yc: float, zc: float, d1: float, a2: float, a3: float
) -> np.ndarray:
    """(2, 3) (theta1, theta2, theta3) [rad] placing the wrist centre o_c = (xc, yc, zc) [m].

    Seed 001 §2.3.2, inverse position kinematics of the anthropomorphic arm
    (a_1 = d_2 = d_3 = 0, alpha_1 = pi/2, upper arm a2, elbow to wrist centre a3,
    shoulder height d1), the front shoulder, rows elbow theta3 > 0 and < 0:

        theta1 = atan2(yc, xc),
        cos theta3 = (xc^2 + yc^2 + (zc - d1)^2 - a2^2 - a3^2) / (2 a2 a3),
        theta2 = atan2(s, r) - atan2(a3 sin theta3, a2 + a3 cos theta3),
        r = sqrt(xc^2 + yc^2), s = zc - d1.

    Correction: the seed prints theta1 = atan2(xc, yc) and theta2 = atan2(r, s)
    - atan2(a2 + a3 c3, a3 s3), Spong's argument order (first argument ~ cos),
    while its §2.1.4 defines atan2 in the Matlab order atan2(y, x) used here
    (and by numpy): read literally the printed theta1 gives 36.87 deg for
    xc = 0.3, yc = 0.4 where the arm must turn to 53.13 deg. theta3 is measured
    from the stretched arm, as the catalogue's q3 (forearm d_4 = a3).
    Raises `UnreachableError` if |cos theta3| > 1.

    >>> np.degrees(decoupled_position(0.3, 0.4, 0.5, 0.5, 0.45, 0.45)[0, 0]).round(2)
    np.float64(53.13)
    """
    r, s = math.hypot(xc, yc), zc - d1
    D = (r * r + s * s - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
    if abs(D) > 1.0 + 1e-12:
        raise UnreachableError(f"wrist centre ({xc:g}, {yc:g}, {zc:g}) m is {math.hypot(r, s):.4g}"
                               f" m from the shoulder; the arm reaches {abs(a2 - a3):.4g} m to "
                               f"{a2 + a3:.4g} m")
    D = max(-1.0, min(1.0, D))
    theta1 = math.atan2(yc, xc)
    rows = []
    for s3 in (math.sqrt(1.0 - D * D), -math.sqrt(1.0 - D * D)):
        theta3 = math.atan2(s3, D)
        theta2 = math.atan2(s, r) - math.atan2(a3 * s3, a2 + a3 * D)
        rows.append((theta1, theta2, theta3))
    return np.array(rows)
