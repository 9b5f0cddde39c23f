"""The reachable workspace, sampled over the joint ranges (seed 001 §1.3, §4.1.2).

Seed 001 §4.1.2: the workspace W is the set of points the robot reaches.
`sample_workspace` evaluates the TCP (origin of K_n) over a grid or random
joint vectors within the joint ranges (or, with ``limits=False``, over full
turns of the revolute joints), `radial_range` reads the distances of the
points from a centre, e.g. the annulus of the planar elbow.

Planar elbow of the catalogue (a1 = 0.5 m, a2 = 0.4 m, |q2| <= 160 deg): the
annulus 0.185 m <= r <= 0.9 m; without the limit of joint 2 the inner radius
is |a1 - a2| = 0.1 m:

>>> from app.robots import load
>>> arm = load("planar-2r")
>>> [round(r, 4) for r in radial_range(sample_workspace(arm, samples=81).points)]
[0.1847, 0.9]
>>> [round(r, 4) for r in radial_range(sample_workspace(arm, samples=81, limits=False).points)]
[0.1, 0.9]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.dh import fkine_fast
from app.arm.robot import Robot

__all__ = ["Workspace", "sample_workspace", "radial_range"]

#: Largest grid `sample_workspace` builds (samples ** n joint vectors).
MAX_GRID = 1_000_000


@dataclass(frozen=True, eq=False)
class Workspace:
    """Sampled workspace: points (N, 3) TCP positions in K_0 [m], q (N, n) the joint vectors."""

    points: np.ndarray
    q: np.ndarray


def _ranges(robot: Robot, limits: bool) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = robot.q_limits
    if limits:
        return lo, hi
    revolute = np.array([lk.kind == "R" for lk in robot.links])
    return np.where(revolute, -np.pi, lo), np.where(revolute, np.pi, hi)


def sample_workspace(
    robot: Robot,
    *,
    samples: int = 41,
    method: Literal["grid", "random"] = "grid",
    limits: bool = True,
    seed: int = 0,
) -> Workspace:
    """TCP positions over the joint ranges (seed 001 §4.1.2).

    method "grid": ``samples`` values per joint, evenly spaced from q_min to
    q_max inclusive (so the extreme joint values are in the set), samples ** n
    points (at most `MAX_GRID`); "random": ``samples`` joint vectors uniform
    in the ranges, from np.random.default_rng(seed). limits=False lets every
    revolute joint turn over [-pi, pi] (prismatic joints keep their travel).

    >>> from app.arm.robot import Robot
    >>> one = Robot.from_dh([[0, 0, 1.0, 0]])
    >>> sample_workspace(one, samples=5, limits=False).points[:, :2].round(12).tolist()
    [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]
    """
    if not (isinstance(samples, (int, np.integer)) and samples >= 2):
        raise ValueError(f"samples must be an integer >= 2, got {samples!r}")
    lo, hi = _ranges(robot, limits)
    if method == "grid":
        if samples ** robot.n > MAX_GRID:
            raise ValueError(f"a grid of {samples}^{robot.n} = {samples ** robot.n} points is "
                             f"more than {MAX_GRID}; use fewer samples or method='random'")
        axes = [np.linspace(a, b, samples) for a, b in zip(lo, hi, strict=True)]
        q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, robot.n)
    elif method == "random":
        q = np.random.default_rng(seed).uniform(lo, hi, size=(samples, robot.n))
    else:
        raise ValueError(f"method must be 'grid' or 'random', got {method!r}")
    points = np.array([fkine_fast(robot, qi)[:3, 3] for qi in q])  # = fkine, faster
    return Workspace(points=points, q=q)


def radial_range(
    points: np.ndarray, centre: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0)
) -> tuple[float, float]:
    """(r_min, r_max) [m]: the smallest and largest distance of the points (N, 3) from centre.

    >>> radial_range(np.array([[0.3, 0.4, 0.0], [1.0, 0.0, 0.0]]))
    (0.5, 1.0)
    """
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if P.shape[0] == 0:
        raise ValueError("radial_range needs at least one point")
    r = np.linalg.norm(P - np.asarray(centre, dtype=float).reshape(3), axis=1)
    return float(r.min()), float(r.max())
