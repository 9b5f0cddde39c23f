"""Obstacles in the arm plane and their distance to line segments (seed 001 §4.1.2).

Seed 001 §4.1.2 calls the obstacles O_i and the set occupied by the robot A(q);
q lies in the C-obstacle QO when A(q) meets some O_i. For the planar arm A(q)
is the union of its links, each a straight segment (a capsule when the link has
a thickness), so collision and clearance reduce to the distance between a
segment and an obstacle. Two obstacle shapes, both closed sets in the arm plane
(x_0, y_0) of the base frame K_0:

- `Disc`: centre c (2,) [m], radius r [m];
- `Box`: centre c (2,) [m], half-widths h (2,) [m] along its own axes, turned
  by ``angle`` [rad] about z_0 (0: axis-aligned).

All functions broadcast over leading axes: segment end points ``a``, ``b`` of
shape (..., 2) give distances of shape (...). Distances are Euclidean, in m,
and 0 when the segment touches or enters the obstacle (no signed penetration:
the repulsive potential only needs the distance outside).

A segment from (0, 0) to (0.5, 0) passes 0.1 m below a disc at (0.3, 0.15)
of radius 0.05:

>>> d = segment_distance([0.0, 0.0], [0.5, 0.0], Disc((0.3, 0.15), 0.05))
>>> round(float(d.distance), 12), d.on_segment.tolist(), d.on_obstacle.round(12).tolist()
(0.1, [0.3, 0.0], [0.3, 0.1])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "Disc",
    "Box",
    "Obstacle",
    "SegmentDistance",
    "closest_point_on_segment",
    "segment_disc_distance",
    "segment_box_distance",
    "segment_distance",
    "segment_gap",
    "point_in_obstacle",
]

ArrayLike = np.ndarray | list | tuple


def _point2(v: ArrayLike, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite point (x, y) in m, got {v!r}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Disc:
    """A closed disc in the arm plane: centre (2,) [m] and radius > 0 [m].

    >>> Disc((0.45, 0.35), 0.08)
    Disc(centre=(0.45, 0.35), radius=0.08)
    """

    centre: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        c = _point2(self.centre, "disc centre")
        if not (np.isfinite(self.radius) and self.radius > 0.0):
            raise ValueError(f"disc radius must be > 0 m, got {self.radius!r}")
        object.__setattr__(self, "centre", (float(c[0]), float(c[1])))
        object.__setattr__(self, "radius", float(self.radius))


@dataclass(frozen=True)
class Box:
    """A closed rectangle in the arm plane, possibly turned.

    centre: (2,) [m]; half: (2,) half-widths > 0 along the box's own x and y
    axes [m]; angle: turn of the box axes about z_0 [rad] (0: axis-aligned).

    >>> Box((0.0, -0.6), (0.08, 0.08)).corners().round(2).tolist()
    [[-0.08, -0.68], [0.08, -0.68], [0.08, -0.52], [-0.08, -0.52]]
    """

    centre: tuple[float, float]
    half: tuple[float, float]
    angle: float = 0.0

    def __post_init__(self) -> None:
        c = _point2(self.centre, "box centre")
        h = _point2(self.half, "box half-widths")
        if np.any(h <= 0.0):
            raise ValueError(f"box half-widths must be > 0 m, got {self.half!r}")
        if not np.isfinite(self.angle):
            raise ValueError(f"box angle must be finite (rad), got {self.angle!r}")
        object.__setattr__(self, "centre", (float(c[0]), float(c[1])))
        object.__setattr__(self, "half", (float(h[0]), float(h[1])))
        object.__setattr__(self, "angle", float(self.angle))

    def rotation(self) -> np.ndarray:
        """(2, 2) R whose columns are the box axes in the arm plane."""
        c, s = np.cos(self.angle), np.sin(self.angle)
        return np.array([[c, -s], [s, c]])

    def to_box(self, p: np.ndarray) -> np.ndarray:
        """(..., 2) points of the arm plane in box coordinates, R^T (p - c)."""
        return (np.asarray(p, dtype=float) - np.array(self.centre)) @ self.rotation()

    def from_box(self, p: np.ndarray) -> np.ndarray:
        """(..., 2) box coordinates back to the arm plane, c + R p."""
        return np.asarray(p, dtype=float) @ self.rotation().T + np.array(self.centre)

    def corners(self) -> np.ndarray:
        """(4, 2) corners in the arm plane, counter-clockwise from (-h_x, -h_y)."""
        hx, hy = self.half
        return self.from_box(np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]))


Obstacle = Disc | Box


class SegmentDistance(NamedTuple):
    """Distance [m] (...,) between segments and an obstacle, and where it is attained.

    on_segment, on_obstacle: (..., 2) a closest pair of points [m]; they coincide
    (a point of the segment inside the obstacle) when the distance is 0.
    """

    distance: np.ndarray
    on_segment: np.ndarray
    on_obstacle: np.ndarray


def closest_point_on_segment(a: ArrayLike, b: ArrayLike, p: ArrayLike) -> np.ndarray:
    """(..., 2) the point of segment [a, b] nearest to p; all (..., 2) [m].

    a + t (b - a) with t = clip((p - a).(b - a) / |b - a|^2, 0, 1); a
    zero-length segment returns a.

    >>> closest_point_on_segment([0, 0], [1, 0], [[0.3, 2.0], [-1.0, 1.0], [5.0, 0.0]]).tolist()
    [[0.3, 0.0], [0.0, 0.0], [1.0, 0.0]]
    """
    a, b, p = (np.asarray(x, dtype=float) for x in (a, b, p))
    d = b - a
    dd = np.sum(d * d, axis=-1)
    t = np.sum((p - a) * d, axis=-1) / np.where(dd > 0.0, dd, 1.0)
    t = np.clip(np.where(dd > 0.0, t, 0.0), 0.0, 1.0)
    return a + t[..., None] * d


def segment_disc_distance(a: ArrayLike, b: ArrayLike, disc: Disc) -> SegmentDistance:
    """Distance between segments [a, b] (..., 2) and a disc: |c_s - c| - r, at least 0.

    c_s is the point of the segment nearest to the centre c. The disc's
    closest point is c + r (c_s - c) / |c_s - c|.

    The arm's first link at theta_1 = 20 deg against the disc of claim 1
    ((0.3, 0), r = 0.05): 0.3 sin 20 deg - 0.05.

    >>> th = np.radians(20.0)
    >>> tip = [0.5 * np.cos(th), 0.5 * np.sin(th)]
    >>> d = segment_disc_distance([0, 0], tip, Disc((0.3, 0), 0.05))
    >>> bool(np.isclose(d.distance, 0.3 * np.sin(th) - 0.05))
    True
    """
    c = np.array(disc.centre)
    on_seg = closest_point_on_segment(a, b, c)
    v = on_seg - c
    gap = np.linalg.norm(v, axis=-1)
    dist = np.maximum(gap - disc.radius, 0.0)
    unit = v / np.where(gap > 0.0, gap, 1.0)[..., None]
    on_obs = np.where((dist > 0.0)[..., None], c + disc.radius * unit, on_seg)
    return SegmentDistance(dist, on_seg, on_obs)


def _slab_entry(a: np.ndarray, d: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Liang-Barsky clipping of a + t d, t in [0, 1], to |x_k| <= h_k: (t_in, t_out)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-h - a) / d
        t2 = (h - a) / d
    flat = d == 0.0
    inside = np.abs(a) <= h
    lo = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    return np.maximum(lo.max(axis=-1), 0.0), np.minimum(hi.min(axis=-1), 1.0)


def segment_box_distance(a: ArrayLike, b: ArrayLike, box: Box) -> SegmentDistance:
    """Distance between segments [a, b] (..., 2) and a (turned) box.

    In box coordinates the box is |x| <= h_x, |y| <= h_y. If the segment
    enters it (Liang-Barsky clipping) the distance is 0. Otherwise the two
    convex sets are disjoint and their distance is attained at a vertex of
    one of them: the smaller of the distances from the segment's two end
    points to the box (|max(|p| - h, 0)|) and from the box's four corners to
    the segment.

    A horizontal link 0.1 m above an axis-aligned box, and the same link
    against the box turned by 45 deg (its corner now points up, 0.1 sqrt(2)
    from the centre):

    >>> d = segment_box_distance([-1, 0.2], [1, 0.2], Box((0, 0), (0.1, 0.1)))
    >>> round(float(d.distance), 12)
    0.1
    >>> d = segment_box_distance([-1, 0.2], [1, 0.2], Box((0, 0), (0.1, 0.1), np.pi / 4))
    >>> round(float(d.distance), 12), d.on_obstacle.round(12).tolist()
    (0.058578643763, [0.0, 0.141421356237])
    """
    A, B = box.to_box(a), box.to_box(b)
    A, B = np.broadcast_arrays(A, B)
    h = np.array(box.half)
    D = B - A
    t_in, t_out = _slab_entry(A, D, h)
    hits = t_in <= t_out
    # end points against the box
    cand_seg = [A, B]
    cand_obs = [np.clip(A, -h, h), np.clip(B, -h, h)]
    # box corners against the segment
    for corner in ((-h[0], -h[1]), (h[0], -h[1]), (h[0], h[1]), (-h[0], h[1])):
        k = np.broadcast_to(np.array(corner), A.shape)
        cand_seg.append(closest_point_on_segment(A, B, k))
        cand_obs.append(k)
    seg = np.stack(cand_seg)                                     # (6, ..., 2)
    obs = np.stack(cand_obs)
    gaps = np.linalg.norm(seg - obs, axis=-1)                    # (6, ...)
    best = np.argmin(gaps, axis=0)[None, ..., None]
    on_seg = np.take_along_axis(seg, best, axis=0)[0]
    on_obs = np.take_along_axis(obs, best, axis=0)[0]
    dist = np.min(gaps, axis=0)
    entry = A + np.where(hits, t_in, 0.0)[..., None] * D
    on_seg = np.where(hits[..., None], entry, on_seg)
    on_obs = np.where(hits[..., None], entry, on_obs)
    dist = np.where(hits, 0.0, dist)
    return SegmentDistance(dist, box.from_box(on_seg), box.from_box(on_obs))


def segment_distance(a: ArrayLike, b: ArrayLike, obstacle: Obstacle) -> SegmentDistance:
    """Distance between segments [a, b] (..., 2) and a `Disc` or `Box` [m]."""
    if isinstance(obstacle, Disc):
        return segment_disc_distance(a, b, obstacle)
    if isinstance(obstacle, Box):
        return segment_box_distance(a, b, obstacle)
    raise TypeError(f"obstacle must be a Disc or a Box, got {type(obstacle).__name__}")


def point_in_obstacle(p: ArrayLike, obstacle: Obstacle) -> np.ndarray:
    """(...,) True where points p (..., 2) [m] lie in the closed obstacle.

    >>> point_in_obstacle([[0.3, 0.0], [0.3, 0.06]], Disc((0.3, 0.0), 0.05)).tolist()
    [True, False]
    >>> point_in_obstacle([[0.0, 0.13], [0.0, 0.15]], Box((0, 0), (0.1, 0.1), np.pi / 4)).tolist()
    [True, False]
    """
    p = np.asarray(p, dtype=float)
    if isinstance(obstacle, Disc):
        return np.linalg.norm(p - np.array(obstacle.centre), axis=-1) <= obstacle.radius
    if isinstance(obstacle, Box):
        return np.all(np.abs(obstacle.to_box(p)) <= np.array(obstacle.half), axis=-1)
    raise TypeError(f"obstacle must be a Disc or a Box, got {type(obstacle).__name__}")


# --------------------------------------------------------------------------
# distances only, component-wise: the fast path of the raster and the local planner
# --------------------------------------------------------------------------


def _point_segment_gap2(ax, ay, dx, dy, inv_dd, px, py):
    """Squared distance from (px, py) to the segments a + t d, t in [0, 1] (component arrays)."""
    t = np.clip(((px - ax) * dx + (py - ay) * dy) * inv_dd, 0.0, 1.0)
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return ex * ex + ey * ey


def _slab_interval(a, d, h):
    """The t with |a + t d| <= h on one axis (component arrays): (lo, hi), empty if lo > hi."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-h - a) / d, (h - a) / d
    flat = d == 0.0
    inside = np.abs(a) <= h
    lo = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    return lo, hi


def segment_gap(a: ArrayLike, b: ArrayLike, obstacle: Obstacle) -> np.ndarray:
    """(...,) the distance of `segment_distance` [m] without the closest points.

    The same geometry written on x and y component arrays, which is several
    times faster on 10^5 segments (the C-space raster, the PRM edge checks);
    a test checks it equals `segment_distance`.

    >>> round(float(segment_gap([-1, 0.2], [1, 0.2], Box((0, 0), (0.1, 0.1)))), 12)
    0.1
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    if isinstance(obstacle, Disc):
        cx, cy = obstacle.centre
        ax, ay = a[..., 0] - cx, a[..., 1] - cy
        dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    elif isinstance(obstacle, Box):
        A, B = obstacle.to_box(a), obstacle.to_box(b)
        ax, ay = A[..., 0], A[..., 1]
        dx, dy = B[..., 0] - ax, B[..., 1] - ay
    else:
        raise TypeError(f"obstacle must be a Disc or a Box, got {type(obstacle).__name__}")
    dd = dx * dx + dy * dy
    inv_dd = np.where(dd > 0.0, 1.0 / np.where(dd > 0.0, dd, 1.0), 0.0)
    if isinstance(obstacle, Disc):
        gap2 = _point_segment_gap2(ax, ay, dx, dy, inv_dd, 0.0, 0.0)
        return np.maximum(np.sqrt(gap2) - obstacle.radius, 0.0)
    hx, hy = obstacle.half
    bx, by = ax + dx, ay + dy
    # end points against the box
    gap2 = np.minimum(
        np.maximum(np.abs(ax) - hx, 0.0) ** 2 + np.maximum(np.abs(ay) - hy, 0.0) ** 2,
        np.maximum(np.abs(bx) - hx, 0.0) ** 2 + np.maximum(np.abs(by) - hy, 0.0) ** 2)
    # box corners against the segment
    for kx, ky in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)):
        gap2 = np.minimum(gap2, _point_segment_gap2(ax, ay, dx, dy, inv_dd, kx, ky))
    lox, hix = _slab_interval(ax, dx, hx)
    loy, hiy = _slab_interval(ay, dy, hy)
    enters = np.maximum(np.maximum(lox, loy), 0.0) <= np.minimum(np.minimum(hix, hiy), 1.0)
    return np.where(enters, 0.0, np.sqrt(gap2))
