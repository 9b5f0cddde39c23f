"""What the closed-form IK solvers share: their result `IKSolutions`, their errors,
`wrap_angle` and the joint-range test (seed 001 §1.4.2, §2.3).

The public names are imported from `app.arm.ik`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.arm.robot import Robot

__all__ = ["UnreachableError", "StructureError", "IKSolutions", "wrap_angle"]

STRUCT_TOL = 1e-12  # DH parameters that must be exactly 0 or +-pi/2 for a closed form


# The errors are documented and caught as app.arm.ik.<name>: tracebacks print that name.


class UnreachableError(ValueError):
    """The target lies outside the workspace of the arm."""

    __module__ = "app.arm.ik"


class StructureError(ValueError):
    """The robot does not have the kinematic structure a closed-form solution needs."""

    __module__ = "app.arm.ik"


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


def in_limits(robot: Robot, q: np.ndarray) -> bool:
    """True if q (n,) lies in the robot's joint ranges (revolute values up to 2 pi shifts)."""
    lo, hi = robot.q_limits
    for lk, qi, a, b in zip(robot.links, q, lo, hi, strict=True):
        if lk.kind == "R":
            # the 2 pi shift of qi closest to the bottom of the range
            qi = a + float(np.mod(qi - a, 2.0 * np.pi))
        if not a - 1e-9 <= qi <= b + 1e-9:
            return False
    return True
