"""The arm's distance to disc obstacles and its gradient, for a few configurations at once
(seed 001 §4.1.2; the repulsive field's rho_i and grad rho_i, Spong et al. 2006 §5.2.2).

`PlanningScene.distance_gradients` handles discs and boxes one obstacle at a time, which
for one configuration costs a few hundred microseconds of numpy calls; a live page
evaluates the field at the plant's q fifty times a second. For discs the same quantities
take a dozen array operations for all discs and both links together:

- link l is the segment from p_{l-1} to p_l (`Arm2R.joints`); the point of link l closest
  to the centre c is p_{l-1} + t (p_l - p_{l-1}), t = clip(((c - p_{l-1}) . d) / |d|^2, 0, 1);
- rho_i = max(0, min_l |closest_l - c| - r - w/2) (w the link thickness);
- grad rho_i = J_c(q)^T n, n the unit vector from c to the closest point and J_c the
  Jacobian of that point at the distance s = t |d| along its link (`Arm2R.point_jacobian`),
  0 where rho_i = 0, as in `PlanningScene.distance_gradients` (tests compare the two).

q (..., 2) [rad]; centres (N, 2) and radii (N,) [m].

>>> from app.arm.planning.arm2r import Arm2R
>>> rho, g = disc_distance_gradients(Arm2R(0.5, 0.4), np.radians([30.0, 0.0]),
...                                  np.array([[0.3, 0.0]]), np.array([0.05]))
>>> round(float(rho[0]), 12), g[0].round(6).tolist()  # 0.3 sin 30 - 0.05; (0.3 cos 30, 0)
(0.1, [0.259808, 0.0])
"""

from __future__ import annotations

import numpy as np

from app.arm.planning.arm2r import Arm2R

__all__ = ["disc_distance_gradients"]


def disc_distance_gradients(arm: Arm2R, q: np.ndarray, centres: np.ndarray,
                            radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """rho_i(q) (..., N) [m] and grad rho_i (..., N, 2) [m/rad] for N discs (see the module)."""
    q = np.asarray(q, dtype=float)
    p = arm.joints(q)[..., None, :, :]                       # (..., 1, 3, 2)
    a, b = p[..., :2, :], p[..., 1:, :]                      # link starts, ends (..., 1, 2, 2)
    d = b - a
    c = np.asarray(centres, dtype=float)[:, None, :]         # (N, 1, 2)
    t = np.clip(np.sum((c - a) * d, axis=-1) / np.sum(d * d, axis=-1), 0.0, 1.0)  # (..., N, 2)
    v = a + t[..., None] * d - c                             # closest point - centre
    dist = np.linalg.norm(v, axis=-1)                        # (..., N, 2) per link
    link = np.argmin(dist, axis=-1)                          # 0: link 1, 1: link 2
    pick = link[..., None]
    gap = np.take_along_axis(dist, pick, axis=-1)[..., 0]
    n = np.take_along_axis(v, pick[..., None], axis=-2)[..., 0, :] / np.where(
        gap > 0.0, gap, 1.0)[..., None]
    s = np.take_along_axis(t, pick, axis=-1)[..., 0] * np.where(link == 0, arm.a1, arm.a2)
    J = arm.point_jacobian(q[..., None, :], link + 1, s)     # (..., N, 2, 2)
    rho = np.maximum(gap - np.asarray(radii, dtype=float) - 0.5 * arm.thickness, 0.0)
    grad = np.einsum("...ij,...i->...j", J, n)
    return rho, np.where((rho > 0.0)[..., None], grad, 0.0)
