"""The arm among its obstacles: clearance rho(q) and the C-obstacle QO (seed 001 §4.1.2).

Seed 001 §4.1.2: QO = {q in Q : A(q) meets some O_i}, Q_free = Q \\ QO. With
the arm's links as segments (`Arm2R`) and the obstacles as discs and boxes
(`geometry`), the distance of obstacle i to the arm is

    rho_i(q) = max(0, min over links l of dist(link_l(q), O_i) - w/2)   [m]

(w the link thickness) and the clearance is rho(q) = min_i rho_i(q); q is in
QO when rho(q) = 0 (the closed sets touch) or q leaves the arm's joint
ranges. rho_i is the arm-obstacle distance of the repulsive potential
(Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, 2006, §5.2.2).

Its gradient is analytic: with c the closest point of the arm (on link l at
distance s from joint l), o the closest point of O_i and n = (c - o)/|c - o|,
moving q moves c by J_c(q) dq (the point's Jacobian) while o stays a closest
point to first order, so grad rho_i = J_c(q)^T n. It holds wherever the
closest pair is unique (the tests compare it with finite differences).

q has shape (..., 2) [rad]; distances are in m.

The disc of claim 1 ((0.3, 0) m, r = 0.05 m) against link 1 at theta_1 = 30 deg:
rho = 0.3 sin 30 deg - 0.05 = 0.1 m.

>>> from app.arm.planning.geometry import Disc
>>> scene = PlanningScene(Arm2R(0.5, 0.4), (Disc((0.3, 0.0), 0.05),))
>>> round(float(scene.clearance(np.radians([30.0, 0.0]))), 12)
0.1
>>> scene.in_collision(np.radians([[5.0, 90.0], [30.0, 0.0]])).tolist()
[True, False]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.geometry import Box, Disc, Obstacle, segment_distance, segment_gap

__all__ = ["PlanningScene", "CollisionError", "describe"]


class CollisionError(ValueError):
    """A configuration that must be collision-free (a start or a goal) is not."""

    __module__ = "app.arm.planning"


def describe(obstacle: Obstacle) -> str:
    """A short human description of an obstacle, for messages.

    >>> describe(Disc((0.45, 0.35), 0.08))
    'disc at (0.45, 0.35) m, r = 0.08 m'
    """
    x, y = obstacle.centre
    if isinstance(obstacle, Disc):
        return f"disc at ({x:g}, {y:g}) m, r = {obstacle.radius:g} m"
    hx, hy = obstacle.half
    turn = f", turned {np.degrees(obstacle.angle):g} deg" if obstacle.angle else ""
    return f"box at ({x:g}, {y:g}) m, half-widths ({hx:g}, {hy:g}) m{turn}"


@dataclass(frozen=True)
class PlanningScene:
    """A 2R arm and the obstacles O_1..O_N in its plane (N may be 0)."""

    arm: Arm2R
    obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.arm, Arm2R):
            raise TypeError(f"arm must be an Arm2R, got {type(self.arm).__name__}")
        obstacles = tuple(self.obstacles)
        for i, o in enumerate(obstacles, start=1):
            if not isinstance(o, Disc | Box):
                raise TypeError(f"obstacle {i} must be a Disc or a Box, got {type(o).__name__}")
        object.__setattr__(self, "obstacles", obstacles)

    # -- distances -----------------------------------------------------------

    def _nearest(self, q: np.ndarray, obstacle: Obstacle):
        """Per config the nearest link: distance (...,), link (...,), s (...,), c, o (..., 2)."""
        seg = self.arm.segments(q)                                  # (..., 2, 2, 2)
        d = segment_distance(seg[..., 0, :], seg[..., 1, :], obstacle)
        link = np.argmin(d.distance, axis=-1)                       # (...,) 0 or 1
        pick = link[..., None]
        dist = np.take_along_axis(d.distance, pick, axis=-1)[..., 0]
        on_seg = np.take_along_axis(d.on_segment, pick[..., None], axis=-2)[..., 0, :]
        on_obs = np.take_along_axis(d.on_obstacle, pick[..., None], axis=-2)[..., 0, :]
        start = np.take_along_axis(seg[..., 0, :], pick[..., None], axis=-2)[..., 0, :]
        s = np.linalg.norm(on_seg - start, axis=-1)
        return dist, link + 1, s, on_seg, on_obs

    def distances(self, q: np.ndarray | Sequence) -> np.ndarray:
        """(..., N) rho_i(q) [m]: the distance of each obstacle to the arm, >= 0."""
        p = self.arm.joints(q)                                      # (..., 3, 2)
        half = 0.5 * self.arm.thickness
        out = [np.maximum(np.minimum(segment_gap(p[..., 0, :], p[..., 1, :], o),
                                     segment_gap(p[..., 1, :], p[..., 2, :], o)) - half, 0.0)
               for o in self.obstacles]
        return np.stack(out, axis=-1) if out else np.zeros(p.shape[:-2] + (0,))

    def clearance(self, q: np.ndarray | Sequence) -> np.ndarray:
        """(...,) rho(q) = min_i rho_i(q) [m]; +inf without obstacles."""
        rho = self.distances(q)
        return rho.min(axis=-1) if rho.shape[-1] else np.full(rho.shape[:-1], np.inf)

    def distance_gradients(self, q: np.ndarray | Sequence) -> tuple[np.ndarray, np.ndarray]:
        """rho_i(q) (..., N) [m] and grad rho_i (..., N, 2) [m/rad], analytic (J_c^T n).

        The gradient is 0 where rho_i = 0 (inside, where the distance is flat).
        """
        q = np.asarray(q, dtype=float)
        half = 0.5 * self.arm.thickness
        rhos, grads = [], []
        for o in self.obstacles:
            dist, link, s, c, p = self._nearest(q, o)
            v = c - p
            n = v / np.where(dist > 0.0, dist, 1.0)[..., None]
            J = self.arm.point_jacobian(q, link, s)                 # (..., 2, 2)
            g = np.einsum("...ij,...i->...j", J, n)
            rho = np.maximum(dist - half, 0.0)
            rhos.append(rho)
            grads.append(np.where((rho > 0.0)[..., None], g, 0.0))
        shape = self.arm.joints(q).shape[:-2]
        if not rhos:
            return np.zeros(shape + (0,)), np.zeros(shape + (0, 2))
        return np.stack(rhos, axis=-1), np.stack(grads, axis=-2)

    # -- collision -----------------------------------------------------------

    def in_collision(self, q: np.ndarray | Sequence) -> np.ndarray:
        """(...,) True where q (..., 2) lies in QO: an obstacle touches the arm, or q
        leaves the joint ranges."""
        q = np.asarray(q, dtype=float)
        hit = ~self.arm.in_limits(q)
        if self.obstacles:
            hit |= np.any(self.distances(q) <= 0.0, axis=-1)
        return hit

    def collisions(self, q: np.ndarray | Sequence) -> list[str]:
        """What makes one configuration q (2,) collide: obstacle descriptions, joint limits."""
        q = np.asarray(q, dtype=float).reshape(2)
        rho = self.distances(q)
        found = [f"obstacle {i} ({describe(o)})" for i, o in enumerate(self.obstacles, start=1)
                 if rho[i - 1] <= 0.0]
        if not self.arm.in_limits(q):
            found.append("the joint limits")
        return found

    def require_free(self, q: np.ndarray | Sequence, name: str) -> np.ndarray:
        """q (2,) [rad] as an array if collision-free, else `CollisionError` naming it.

        >>> scene = PlanningScene(Arm2R(0.5, 0.4), (Disc((0.3, 0.0), 0.05),))
        >>> scene.require_free(np.radians([0.0, 45.0]), "start q_s")
        Traceback (most recent call last):
        ...
        app.arm.planning.CollisionError: start q_s = (0, 45) deg is in collision with \
obstacle 1 (disc at (0.3, 0) m, r = 0.05 m)
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (2,) or not np.all(np.isfinite(q)):
            raise ValueError(f"{name} must be a finite configuration (theta_1, theta_2) in rad, "
                             f"got {q!r}")
        found = self.collisions(q)
        if found:
            deg = ", ".join(f"{v:.4g}" for v in np.degrees(q))
            raise CollisionError(f"{name} = ({deg}) deg is in collision with "
                                 + " and ".join(found))
        return q
