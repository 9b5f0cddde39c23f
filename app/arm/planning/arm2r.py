"""The planar 2R arm as two line segments: A(q) of seed 001 §4.1.2.

Forward kinematics of the planar elbow (seed 001 §1.4.1; the DH chain of
`app.arm.dh` with alpha = d = 0):

    elbow  p_1(q) = a_1 (cos q_1, sin q_1)
    tip    p_2(q) = p_1(q) + a_2 (cos(q_1 + q_2), sin(q_1 + q_2))

in the arm plane (x_0, y_0) of the base frame K_0. Link 1 is the segment
[0, p_1], link 2 the segment [p_1, p_2]; with a thickness w > 0 each link is
the capsule of radius w/2 around its segment. Here the closed form runs on
whole arrays of configurations at once (the C-space raster evaluates 10^5 of
them); a test checks it against `app.arm.dh.frames`.

Angles in rad, lengths in m. q has shape (..., 2).

The catalogue's planar-2r (a_1 = 0.5 m, a_2 = 0.4 m) stretched along x_0:

>>> arm = Arm2R(0.5, 0.4)
>>> arm.joints([0.0, 0.0]).tolist()
[[0.0, 0.0], [0.5, 0.0], [0.9, 0.0]]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.arm.robot import Robot

__all__ = ["Arm2R"]

STRUCT_TOL = 1e-12


@dataclass(frozen=True)
class Arm2R:
    """A planar two-link arm with revolute joints, seen as segments.

    a1, a2:     link lengths [m] (> 0).
    thickness:  link width w [m] (>= 0); a link occupies the points within w/2
                of its segment. Default 0: the links are segments.
    limits:     optional (2, 2) joint ranges [[q1_min, q1_max], [q2_min, q2_max]]
                [rad]. A joint whose range spans 2 pi or more is unlimited.
                Configurations outside the ranges count as occupied (part of
                QO), so a planner never leaves them. None: the full torus
                T^2 of seed 001 §4.1.1.
    """

    a1: float
    a2: float
    thickness: float = 0.0
    limits: tuple[tuple[float, float], tuple[float, float]] | None = None

    def __post_init__(self) -> None:
        for name, v in (("a1", self.a1), ("a2", self.a2)):
            if not (np.isfinite(v) and v > 0.0):
                raise ValueError(f"link length {name} must be > 0 m, got {v!r}")
        if not (np.isfinite(self.thickness) and self.thickness >= 0.0):
            raise ValueError(f"link thickness must be >= 0 m, got {self.thickness!r}")
        if self.limits is not None:
            lim = np.asarray(self.limits, dtype=float)
            if lim.shape != (2, 2) or not np.all(np.isfinite(lim)) or np.any(lim[:, 0] > lim[:, 1]):
                raise ValueError("limits must be [[q1_min, q1_max], [q2_min, q2_max]] in rad "
                                 f"with min <= max, got {self.limits!r}")
            object.__setattr__(self, "limits", tuple(map(tuple, lim.tolist())))
        object.__setattr__(self, "a1", float(self.a1))
        object.__setattr__(self, "a2", float(self.a2))
        object.__setattr__(self, "thickness", float(self.thickness))

    @classmethod
    def from_robot(cls, robot: Robot, *, thickness: float = 0.0,
                   limits: bool = False) -> Arm2R:
        """The segments of a planar 2R `Robot` (two revolute joints, alpha = d = 0).

        a_1, a_2 are the DH lengths; ``limits=True`` takes the joint ranges of
        the links (planar-2r: |q_2| <= 160 deg), else the arm is unlimited.
        The DH angle offsets must be 0 so that q_i is the angle of seed 001 §1.4.1.

        >>> from app.arm.robot import Robot
        >>> r = Robot.from_dh([[0, 0, 0.5, 0], [0, 0, 0.4, 0]])
        >>> Arm2R.from_robot(r, thickness=0.02)
        Arm2R(a1=0.5, a2=0.4, thickness=0.02, limits=None)
        """
        if robot.n != 2 or robot.kinds != "RR":
            raise ValueError(f"Arm2R needs a robot with two revolute joints, got {robot.kinds!r}")
        for i, lk in enumerate(robot.links, start=1):
            if max(abs(lk.alpha), abs(lk.d), abs(lk.theta)) > STRUCT_TOL:
                raise ValueError(f"Arm2R needs a planar chain: link {i} has alpha = {lk.alpha}, "
                                 f"d = {lk.d}, theta offset = {lk.theta} (all must be 0)")
        lim = None
        if limits:
            lo, hi = robot.q_limits
            lim = ((float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1])))
        return cls(robot.links[0].a, robot.links[1].a, thickness, lim)

    def joints(self, q: np.ndarray | list | tuple) -> np.ndarray:
        """(..., 3, 2) base, elbow and tip in the arm plane [m] for q (..., 2) [rad].

        >>> Arm2R(0.5, 0.4).joints([np.pi / 2, -np.pi / 2]).round(12).tolist()
        [[0.0, 0.0], [0.0, 0.5], [0.4, 0.5]]
        """
        q = _configs(q)
        q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
        elbow = self.a1 * np.stack([np.cos(q1), np.sin(q1)], axis=-1)
        tip = elbow + self.a2 * np.stack([np.cos(q12), np.sin(q12)], axis=-1)
        return np.stack([np.zeros_like(elbow), elbow, tip], axis=-2)

    def segments(self, q: np.ndarray | list | tuple) -> np.ndarray:
        """(..., 2, 2, 2) the links as segments: [..., link, (start, end), (x, y)] [m]."""
        p = self.joints(q)
        return np.stack([p[..., 0:2, :], p[..., 1:3, :]], axis=-3)

    def point_jacobian(self, q: np.ndarray | list | tuple, link: np.ndarray | int,
                       s: np.ndarray | float) -> np.ndarray:
        """(..., 2, 2) d p / d q of the point at distance s [m] along link 1 or 2 from its joint.

        Link 1: p = s u(q_1), J = [s u'(q_1), 0]; link 2:
        p = a_1 u(q_1) + s u(q_1 + q_2), J = [a_1 u'(q_1) + s u'(q_12), s u'(q_12)],
        with u(x) = (cos x, sin x) and u'(x) = (-sin x, cos x). This is the
        Jacobian that maps a workspace force at a point of the arm to joint
        torques, tau = J^T F (seed 001 §3.4), used for the repulsive field.

        >>> Arm2R(0.5, 0.4).point_jacobian([0.0, 0.0], 2, 0.4).tolist()
        [[-0.0, -0.0], [0.9, 0.4]]
        """
        q = _configs(q)
        link = np.asarray(link)
        s = np.asarray(s, dtype=float)
        q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
        du1 = np.stack([-np.sin(q1), np.cos(q1)], axis=-1)
        du12 = np.stack([-np.sin(q12), np.cos(q12)], axis=-1)
        second = (link == 2)[..., None]
        col1 = np.where(second, self.a1 * du1 + s[..., None] * du12, s[..., None] * du1)
        col2 = np.where(second, s[..., None] * du12, 0.0 * du12)
        return np.stack([col1, col2], axis=-1)

    def in_limits(self, q: np.ndarray | list | tuple) -> np.ndarray:
        """(...,) True where q (..., 2) lies in the joint ranges (always True without limits).

        A revolute value counts up to multiples of 2 pi (the shift closest above
        the range's lower end is compared).

        >>> arm = Arm2R(0.5, 0.4, limits=((-np.pi, np.pi), (-2.7925, 2.7925)))
        >>> arm.in_limits(np.radians([[170.0, 150.0], [0.0, 170.0]])).tolist()
        [True, False]
        """
        q = _configs(q)
        ok = np.ones(q.shape[:-1], dtype=bool)
        if self.limits is None:
            return ok
        for j, (lo, hi) in enumerate(self.limits):
            if hi - lo >= 2.0 * np.pi:
                continue
            shifted = lo + np.mod(q[..., j] - lo, 2.0 * np.pi)
            ok &= shifted <= hi + 1e-12
        return ok


def _configs(q: np.ndarray | list | tuple) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 2:
        raise ValueError(f"q must have shape (..., 2) (theta_1, theta_2) in rad, got {q.shape}")
    return q
