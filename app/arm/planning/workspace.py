"""The reachable workspace of the planar 2R arm: an annulus (seed 001 §1.3, §1.4.2, §4.1.2).

Seed 001 §1.3 calls the region within which the manipulator can operate its
workspace (and §4.1.2 draws that of the elbow manipulator). For the planar
elbow the tip's distance from the base depends on q_2 only (cosine theorem,
seed 001 §1.4.2):

    r(q_2)^2 = a_1^2 + a_2^2 + 2 a_1 a_2 cos q_2,

and q_1 turns that circle about the base. With q_1 free to make a full turn
the reachable set is the annulus r_min <= r <= r_max, where r is largest at
the q_2 of the range closest to 0 and smallest at the one closest to +-180 deg:
|a_1 - a_2| <= r <= a_1 + a_2 without joint limits.

The catalogue's planar-2r (a_1 = 0.5 m, a_2 = 0.4 m, |q_2| <= 160 deg):

>>> [round(r, 4) for r in reach_annulus(0.5, 0.4, np.radians(-160.0), np.radians(160.0))]
[0.1847, 0.9]
>>> [round(r, 4) for r in reach_annulus(0.5, 0.4)]
[0.1, 0.9]
"""

from __future__ import annotations

import numpy as np

__all__ = ["tip_radius", "reach_annulus"]


def tip_radius(a1: float, a2: float, q2: np.ndarray | float) -> np.ndarray:
    """(...,) r = sqrt(a1^2 + a2^2 + 2 a1 a2 cos q2) [m] for q2 (...) [rad] (seed 001 §1.4.2).

    >>> round(float(tip_radius(0.5, 0.4, np.pi / 2)), 6)
    0.640312
    """
    return np.sqrt(a1**2 + a2**2 + 2.0 * a1 * a2 * np.cos(q2))


def reach_annulus(a1: float, a2: float, q2_min: float = -np.pi,
                  q2_max: float = np.pi) -> tuple[float, float]:
    """(r_min, r_max) [m] of the tip over q_1 in a full turn and q_2 in [q2_min, q2_max] [rad].

    cos q_2 is largest at the point of the range closest to 0 (mod 2 pi) and
    smallest at the one closest to pi; a range of 2 pi or more holds both.
    """
    for name, v in (("a1", a1), ("a2", a2)):
        if not (np.isfinite(v) and v > 0.0):
            raise ValueError(f"link length {name} must be > 0 m, got {v!r}")
    if not (np.isfinite(q2_min) and np.isfinite(q2_max) and q2_min <= q2_max):
        raise ValueError(f"need finite q2_min <= q2_max (rad), got {q2_min!r}, {q2_max!r}")

    def holds(x: float) -> bool:
        """Does [q2_min, q2_max] contain x + 2 pi k for some integer k?"""
        return q2_min + np.mod(x - q2_min, 2.0 * np.pi) <= q2_max

    ends = np.cos([q2_min, q2_max])
    c_max = 1.0 if holds(0.0) else float(ends.max())
    c_min = -1.0 if holds(np.pi) else float(ends.min())
    return float(tip_radius(a1, a2, np.arccos(c_min))), float(tip_radius(a1, a2, np.arccos(c_max)))
