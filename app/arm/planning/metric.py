"""Distances in the configuration space of the 2R arm: torus or flat (seed 001 §4.1.1, §4.2.2).

Seed 001 §4.1.1: the configuration space of the planar 2R arm is the torus
Q = S^1 x S^1 = T^2; the square [-pi, pi)^2 with opposite edges glued
(§4.1.2). PRM needs "a continuous real-valued distance function d(.)"
(§4.2.2). Two are offered:

- ``"torus"``: per joint the shortest wrapped difference
  Delta_j = wrap(q_b,j - q_a,j) in [-pi, pi), d = |Delta|. The straight line
  from q_a goes along Delta and may cross the glued edges (through +-180 deg).
- ``"flat"``: the square as a subset of R^2, Delta = q_b - q_a, no crossing.

Configurations are stored wrapped to [-pi, pi) (the raster's range). Angles
in rad; q has shape (..., 2).

Claim 2 of the path-planning lab: from (170, 0) deg to (-170, 0) deg the
torus distance is 20 deg (through +-180), the flat one 340 deg.

>>> qa, qb = np.radians([170.0, 0.0]), np.radians([-170.0, 0.0])
>>> [round(float(np.degrees(distance(qa, qb, m))), 9) for m in METRICS]
[20.0, 340.0]
"""

from __future__ import annotations

import numpy as np

__all__ = ["METRICS", "wrap", "check_metric", "difference", "distance", "pairwise_distances",
           "path_length", "unwrap_path", "densify"]

METRICS = ("torus", "flat")


def wrap(x: np.ndarray | float) -> np.ndarray:
    """Angles wrapped to [-pi, pi) [rad] (the raster's half-open range).

    >>> wrap(np.array([np.pi, -np.pi, 3 * np.pi / 2])).round(4).tolist()
    [-3.1416, -3.1416, -1.5708]
    """
    return np.mod(np.asarray(x, dtype=float) + np.pi, 2.0 * np.pi) - np.pi


def check_metric(metric: str) -> str:
    """``metric`` if it is one of `METRICS`, else ValueError naming it."""
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {METRICS}, got {metric!r}")
    return metric


def difference(qa: np.ndarray, qb: np.ndarray, metric: str = "torus") -> np.ndarray:
    """(..., 2) the step Delta from qa to qb (both (..., 2) [rad]) along the metric's line.

    Torus: wrap(qb - qa) per joint, in [-pi, pi); flat: qb - qa.

    >>> np.degrees(difference(np.radians([170.0, 10.0]), np.radians([-170.0, -20.0]))).round(9)
    array([ 20., -30.])
    """
    d = np.asarray(qb, dtype=float) - np.asarray(qa, dtype=float)
    return wrap(d) if check_metric(metric) == "torus" else d


def distance(qa: np.ndarray, qb: np.ndarray, metric: str = "torus") -> np.ndarray:
    """(...,) d(qa, qb) = |Delta| [rad] (Euclidean norm of `difference`)."""
    return np.linalg.norm(difference(qa, qb, metric), axis=-1)


def pairwise_distances(Q: np.ndarray, metric: str = "torus") -> np.ndarray:
    """(N, N) d(Q_i, Q_j) [rad] for configurations Q (N, 2).

    >>> D = pairwise_distances(np.radians([[0.0, 0.0], [179.0, 0.0], [-179.0, 0.0]]))
    >>> np.degrees(D).round(6).tolist()
    [[0.0, 179.0, 179.0], [179.0, 0.0, 2.0], [179.0, 2.0, 0.0]]
    """
    Q = np.asarray(Q, dtype=float)
    return distance(Q[:, None, :], Q[None, :, :], metric)


def path_length(path: np.ndarray, metric: str = "torus") -> float:
    """Length [rad] of the polygonal path (m, 2): the sum of d between consecutive points."""
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2:
        raise ValueError(f"path must have shape (m, 2), got {path.shape}")
    return float(distance(path[:-1], path[1:], metric).sum())


def unwrap_path(path: np.ndarray, metric: str = "torus") -> np.ndarray:
    """(m, 2) the path as continuous joint angles [rad], starting at path[0].

    Seed 001 §4.3.1 turns a path into a trajectory through its snap-shots
    q_s, q_1, ..., q_f; these are they, ready for a time parametrisation.

    Consecutive points differ by the metric's `difference`, so a torus path
    through +-180 deg continues past it (e.g. 170 -> 190 deg) instead of
    jumping by 360 deg: what a time parametrisation (`trajectories.via_points`)
    and the joints need. Handing it to `trajectories.via_points` with zero via
    velocities (``vs=0``) keeps every segment the straight line that was
    collision-checked (both joints then share one time scaling per segment).

    >>> np.degrees(unwrap_path(np.radians([[170.0, 0.0], [-170.0, 0.0]]))).round(9).tolist()
    [[170.0, 0.0], [190.0, 0.0]]
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
        raise ValueError(f"path must have shape (m, 2) with m >= 1, got {path.shape}")
    steps = difference(path[:-1], path[1:], metric)
    return np.concatenate([path[:1], path[0] + np.cumsum(steps, axis=0)])


def densify(path: np.ndarray, step: float, metric: str = "torus") -> np.ndarray:
    """(M, 2) the path with points inserted so no joint moves more than ``step`` [rad] between
    neighbours; wrapped to [-pi, pi). Keeps every vertex of the path.

    >>> np.degrees(densify(np.radians([[0.0, 0.0], [3.0, -1.0]]), np.radians(1.0))).round(9)
    array([[ 0.        ,  0.        ],
           [ 1.        , -0.33333333],
           [ 2.        , -0.66666667],
           [ 3.        , -1.        ]])
    """
    if not (np.isfinite(step) and step > 0.0):
        raise ValueError(f"step must be > 0 rad, got {step!r}")
    path = np.asarray(path, dtype=float)
    cont = unwrap_path(path, metric)
    out = [cont[:1]]
    for a, b in zip(cont[:-1], cont[1:], strict=True):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step - 1e-9)))
        t = np.arange(1, n + 1)[:, None] / n
        out.append(a + t * (b - a))
    return wrap(np.concatenate(out))
