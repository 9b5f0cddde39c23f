"""The straight-line local planner and path smoothing (seed 001 §4.2.2).

Seed 001 §4.2.2 connects close samples "following a simple pattern, such as
connecting points along a straight line" without violating the requirements.
The line from q_a to q_b is q_a + t Delta, t in [0, 1], with Delta the
metric's `difference` (on the torus it may cross +-180 deg). It is checked at
a resolution ``res``: at n + 1 equally spaced points, n = ceil(max_j |Delta_j| / res),
so no joint moves more than res between two checked configurations.

Sampled points alone can miss a corner of QO between two of them. So each
interval [q_j, q_j+1] between checked points, a joint step delta = Delta / n,
is accepted only when the clearances at its ends satisfy

    rho(q_j) + rho(q_j+1) > a_1 |delta_1| + a_2 |delta_1 + delta_2|,

the farthest any point of the arm can travel along the interval (a point of
link 2 moves by at most a_1 |delta_1| + s |delta_1 + delta_2|, s <= a_2, since
|u(x) - u(y)| <= |x - y|). Every configuration of the interval then lies
within that travel of an end with more clearance than the travel: the whole
straight line is collision-free, not only its samples, and a coarser res is
more cautious (it refuses passages tighter than the travel), never less safe.
The tests re-check every accepted edge by plain sampling at res / 4.
(Joint limits are checked at the points; their forbidden gaps are far wider
than any res.)

Angles in rad; q arrays of shape (E, 2) for E edges.

Across the band of a disc near the base (|theta_1| < 9.6 deg), the line
through theta_1 = 0 is blocked, the one around through +-180 deg is free:

>>> from app.arm.planning.arm2r import Arm2R
>>> from app.arm.planning.geometry import Disc
>>> from app.arm.planning.scene import PlanningScene
>>> scene = PlanningScene(Arm2R(0.5, 0.4), (Disc((0.3, 0.0), 0.05),))
>>> qa, qb = np.radians([[-30.0, 0.0], [150.0, 0.0]]), np.radians([[30.0, 0.0], [-150.0, 0.0]])
>>> edges_free(scene, qa, qb, np.radians(1.0)).tolist()
[False, True]
"""

from __future__ import annotations

import numpy as np

from app.arm.planning.metric import check_metric, difference, wrap
from app.arm.planning.scene import PlanningScene

__all__ = ["edge_steps", "edges_free", "smooth_path"]

CHUNK = 100_000  # configurations checked per numpy call (bounds the memory)


def _check_res(res: float) -> float:
    if not (np.isfinite(res) and res > 0.0):
        raise ValueError(f"res (collision-check resolution) must be > 0 rad, got {res!r}")
    return float(res)


def edge_steps(qa: np.ndarray, qb: np.ndarray, res: float, metric: str = "torus") -> np.ndarray:
    """(E,) n = max(1, ceil(max_j |Delta_j| / res)): the intervals an edge is checked in.

    >>> edge_steps(np.zeros((1, 2)), np.radians([[45.0, -10.0]]), np.radians(1.0)).tolist()
    [45]
    """
    delta = difference(qa, qb, metric)
    n = np.ceil(np.max(np.abs(delta), axis=-1) / _check_res(res) - 1e-9)
    return np.maximum(n, 1).astype(int)


def edges_free(scene: PlanningScene, qa: np.ndarray, qb: np.ndarray, res: float,
               metric: str = "torus") -> np.ndarray:
    """(E,) True where the straight line from qa[e] to qb[e] (E, 2) stays in Q_free
    (seed 001 §4.2.2's "connecting points along a straight line").

    Both end points and every point at the resolution ``res`` [rad] are checked
    (see the module docstring); all edges at once, in chunks of `CHUNK` points.
    """
    check_metric(metric)
    qa = np.atleast_2d(np.asarray(qa, dtype=float))
    qb = np.atleast_2d(np.asarray(qb, dtype=float))
    if qa.shape != qb.shape or qa.shape[-1] != 2 or qa.ndim != 2:
        raise ValueError(f"qa and qb must both have shape (E, 2), got {qa.shape} and {qb.shape}")
    if len(qa) == 0:
        return np.zeros(0, dtype=bool)
    delta = difference(qa, qb, metric)
    n = edge_steps(qa, qb, res, metric)
    owner = np.repeat(np.arange(len(qa)), n + 1)                 # edge of each checked point
    first = np.concatenate([[0], np.cumsum(n + 1)[:-1]])
    t = (np.arange(owner.size) - first[owner]) / n[owner]
    points = wrap(qa[owner] + t[:, None] * delta[owner])
    rho = np.empty(owner.size)
    for lo in range(0, owner.size, CHUNK):
        rho[lo:lo + CHUNK] = scene.clearance(points[lo:lo + CHUNK])
    bad = (rho <= 0.0) | ~scene.arm.in_limits(points)
    step = delta / n[:, None]                                     # joint step per interval
    travel = (scene.arm.a1 * np.abs(step[:, 0])
              + scene.arm.a2 * np.abs(step[:, 0] + step[:, 1]))   # (E,) [m]
    inner = owner[:-1] == owner[1:]                               # (q_j, q_j+1) of one edge
    bad[:-1] |= inner & ~(rho[:-1] + rho[1:] > travel[owner[:-1]])
    return ~np.logical_or.reduceat(bad, first)


def smooth_path(scene: PlanningScene, path: np.ndarray, res: float,
                metric: str = "torus") -> np.ndarray:
    """(m', 2) a shortcut version of a collision-free path (m, 2) [rad]: same ends.

    Greedy shortcutting (Spong et al. 2006 §5.5, path smoothing): from the
    current vertex jump to the farthest later vertex that the straight line
    reaches without collision (checked at ``res``), repeat from there. The
    result is never longer than the input (triangle inequality of the metric)
    and its edges are collision-free at ``res``.

    >>> from app.arm.planning.arm2r import Arm2R
    >>> scene = PlanningScene(Arm2R(0.5, 0.4))
    >>> zigzag = np.radians([[0.0, 0.0], [10.0, 20.0], [20.0, -5.0], [30.0, 0.0]])
    >>> np.degrees(smooth_path(scene, zigzag, np.radians(1.0))).round(9).tolist()
    [[0.0, 0.0], [30.0, 0.0]]
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 1:
        raise ValueError(f"path must have shape (m, 2) with m >= 1, got {path.shape}")
    keep = [0]
    i = 0
    while i < len(path) - 1:
        later = np.arange(len(path) - 1, i, -1)                  # farthest first
        ok = edges_free(scene, np.repeat(path[i:i + 1], later.size, axis=0), path[later], res,
                        metric)
        # the next vertex is always reachable on a collision-free path; guard anyway
        j = int(later[np.argmax(ok)]) if ok.any() else i + 1
        keep.append(j)
        i = j
    return path[keep]
