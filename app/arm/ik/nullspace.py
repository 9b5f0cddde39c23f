"""Secondary objectives w(q) for the null space of a redundant arm (seed 001 §3.3.1).

Seed 001 §3.3.1: qd = J^+ xi + (I - J^+ J) b "where b is taken arbitrary (or
optimized to achieve an additional goal)". The usual choice is the gradient
ascent b = k_0 grad w(q) of an objective to maximise (Liegeois 1977; Siciliano
et al., "Robotics: Modelling, Planning and Control", 2009, §3.5.1):

- `joint_limit_distance`: w = -1/(2n) sum_i ((q_i - qbar_i) / (q_max,i - q_min,i))^2,
  largest (0) with every joint at the middle qbar_i of its range.
- `manipulability_objective`: w = sqrt(det(J J^T)) (seed 001 §3.3.3), largest
  away from singularities.

Each returns an `Objective` (value, gradient (n,)); `OBJECTIVES` maps the page's
names to them.

>>> from app.robots import load
>>> arm = load("planar-2r")       # q2 in [-160, 160] deg: width 320 deg = 5.585 rad
>>> w = joint_limit_distance(arm, [0.0, np.radians(80)])   # a quarter of the width off
>>> round(w.value, 6), round(float(w.gradient[1]), 6), round(-0.25 / (2 * 5.585054), 6)
(-0.015625, -0.022381, -0.022381)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from app.arm.jacobian import Part, manipulability, manipulability_gradient
from app.arm.robot import Robot

__all__ = ["Objective", "joint_limit_distance", "manipulability_objective", "OBJECTIVES"]


@dataclass(frozen=True, eq=False)
class Objective:
    """An objective w(q) to maximise in the null space: value and gradient (n,) dw/dq."""

    value: float
    gradient: np.ndarray


def _q(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.size != robot.n:
        raise ValueError(f"{robot.name} has {robot.n} joints, got q of length {q.size}")
    return q


def joint_limit_distance(robot: Robot, q: Sequence[float] | np.ndarray) -> Objective:
    """Distance from the joint limits, w = -1/(2n) sum ((q_i - qbar_i)/(q_max,i - q_min,i))^2.

    Gradient dw/dq_i = -(q_i - qbar_i) / (n (q_max,i - q_min,i)^2) [1/rad or 1/m]:
    gradient ascent pulls every joint toward the middle of its range, the
    farthest from the limits relative to the range's width.
    """
    q = _q(robot, q)
    lo, hi = robot.q_limits
    mid, width = 0.5 * (lo + hi), hi - lo
    x = (q - mid) / width
    return Objective(value=float(-0.5 * np.sum(x * x) / robot.n),
                     gradient=-x / (width * robot.n))


def manipulability_objective(
    robot: Robot, q: Sequence[float] | np.ndarray, part: Part = "auto"
) -> Objective:
    """Yoshikawa's manipulability w = sqrt(det(J J^T)) and its gradient (seed 001 §3.3.3).

    ``part`` picks the rows of J as in `app.arm.jacobian.manipulability` (for a
    position-only task use "linear"); the gradient is
    `app.arm.jacobian.manipulability_gradient`.

    >>> from app.robots import load
    >>> w = manipulability_objective(load("planar-2r"), [0.0, np.pi / 2])
    >>> round(w.value, 12), w.gradient.round(12).tolist()
    (0.2, [0.0, 0.0])
    """
    q = _q(robot, q)
    return Objective(value=manipulability(robot, q, part),
                     gradient=manipulability_gradient(robot, q, part))


#: The page's objective names (LABS.md §4.3 `objective`) -> w(robot, q).
OBJECTIVES: dict[str, Callable[[Robot, np.ndarray], Objective]] = {
    "joint-limit distance": joint_limit_distance,
    "manipulability": manipulability_objective,
}
