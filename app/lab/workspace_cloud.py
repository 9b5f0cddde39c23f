"""A robot's reachable TCP positions as a bounded point cloud for the 3D view.

Seed 001 §1.3 and §4.1.2: the workspace W is the set of points the robot reaches.
`cloud` samples it with `app.arm.workspace.sample_workspace` over the joint ranges: on
a grid while an odd number of at least ``MIN_GRID`` values per joint keeps it within
``max_points`` (the grid holds the extreme joint values and, for a symmetric range, 0,
so the planar elbow's annulus has its exact radii), else at ``max_points`` random joint
vectors (seed 0). A page computes it when the robot changes, never per frame.

Planar elbow (a1 = 0.5 m, a2 = 0.4 m, |q2| <= 160 deg): r from
sqrt(a1^2 + a2^2 + 2 a1 a2 cos 160 deg) = 0.1847 m to a1 + a2 = 0.9 m:

>>> from app.robots import shared
>>> from app.arm.workspace import radial_range
>>> P = cloud(shared("planar-2r"))
>>> len(P), [round(r, 4) for r in radial_range(P)]
(1849, [0.1847, 0.9])
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Robot
from app.arm.workspace import sample_workspace

__all__ = ["MAX_POINTS", "MIN_GRID", "cloud"]

MAX_POINTS = 2000   # most points a page draws
MIN_GRID = 9        # fewest grid values per joint before random sampling takes over


def cloud(robot: Robot, max_points: int = MAX_POINTS) -> np.ndarray:
    """(M, 3) TCP positions in K_0 [m], M <= max_points (see the module docstring)."""
    per_joint = int(max_points ** (1.0 / robot.n) + 1e-9)
    per_joint -= 1 - per_joint % 2  # odd: the middle of a symmetric range is sampled
    if per_joint >= MIN_GRID:
        return sample_workspace(robot, samples=per_joint).points
    return sample_workspace(robot, samples=max_points, method="random").points
