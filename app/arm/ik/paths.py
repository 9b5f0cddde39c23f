"""Task-space reference paths X_d(t), Xd_dot(t) for closed-loop IK (seed 001 §3.3.2, §4.3.1).

Each path is a small frozen object; ``path(t)`` returns a `TaskSample`: the
desired tool position p_d [m] and velocity v_d [m/s] in K_0, and a held tool
orientation R_d (or None for a position-only task) with omega_d = 0.

- `Hold`: a fixed target (v_d = 0).
- `Circle`: radius rho [m], period P [s], in the plane normal to ``normal``,
  starting at the given point (so a loop started at the current tool pose has
  no initial error): p_d = c + rho (cos(w t) e_1 + sin(w t) e_2), w = 2 pi / P.
- `Line`: from ``start`` to ``end`` and back, smooth at the turns:
  p_d = start + s(t) (end - start), s = (1 - cos(2 pi t / P)) / 2.
- `through_singularity(robot, q0, period)`, `singular_line(robot, T, period)`: a `Line`
  from the tool pose at q0 (or T) that takes the arm onto a singularity.

>>> c = Circle(start=np.array([0.6, 0.0, 0.0]), radius=0.1, period=4.0)
>>> c(0.0).p.tolist(), c(1.0).p.round(12).tolist(), c(1.0).v.round(12).tolist()
([0.6, 0.0, 0.0], [0.5, 0.1, 0.0], [-0.15708, 0.0, 0.0])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from app.arm.dh import fkine
from app.arm.ik.articulated import _articulated_structure
from app.arm.ik.prismatic import is_tr
from app.arm.ik.solutions import StructureError
from app.arm.robot import Robot

__all__ = ["TaskSample", "Hold", "Circle", "Line", "singular_line", "through_singularity"]


@dataclass(frozen=True, eq=False)
class TaskSample:
    """The reference at one instant: p (3,) [m], v (3,) [m/s] in K_0; R (3, 3) or None; w (3,)."""

    t: float
    p: np.ndarray
    v: np.ndarray
    R: np.ndarray | None = None
    w: np.ndarray = field(default_factory=lambda: np.zeros(3))


def _point(v: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.size != 3 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite 3-vector [m] in K_0, got {a.tolist()}")
    return a


def _rotation(R: np.ndarray | None) -> np.ndarray | None:
    if R is None:
        return None
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
        raise ValueError("R must be a (3, 3) rotation matrix or None (position-only task)")
    return R


def _period(P: float) -> float:
    if not (isinstance(P, (int, float)) and P > 0 and math.isfinite(P)):
        raise ValueError(f"period must be > 0 s, got {P!r}")
    return float(P)


@dataclass(frozen=True, eq=False)
class Hold:
    """Hold a fixed target: p_d = p, v_d = 0 (the fixed-target CLIK of seed 001 §3.3.2).

    >>> Hold(np.array([0.1, 0.2, 0.3]))(5.0).v.tolist()
    [0.0, 0.0, 0.0]
    """

    p: np.ndarray
    R: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "p", _point(self.p, "p"))
        object.__setattr__(self, "R", _rotation(self.R))

    def __call__(self, t: float) -> TaskSample:
        return TaskSample(float(t), self.p.copy(), np.zeros(3), self.R)


@dataclass(frozen=True, eq=False)
class Circle:
    """A circle of ``radius`` [m] run once per ``period`` [s], through ``start`` at t = 0.

    The circle lies in the plane through ``start`` normal to ``normal`` (default
    z_0); its centre is start - radius e_1, with e_1 the unit vector of the first
    K_0 axis least aligned with ``normal``, projected into the plane, and
    e_2 = normal x e_1 (counter-clockwise about ``normal``). R is held.

    >>> Circle(np.zeros(3), 0.1, 2.0)(0.5).p.round(12).tolist()
    [-0.1, 0.1, 0.0]
    """

    start: np.ndarray
    radius: float
    period: float
    R: np.ndarray | None = None
    normal: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    _axes: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point(self.start, "start"))
        object.__setattr__(self, "R", _rotation(self.R))
        object.__setattr__(self, "period", _period(self.period))
        if not (self.radius >= 0 and math.isfinite(self.radius)):
            raise ValueError(f"radius must be >= 0 m, got {self.radius!r}")
        n = _point(self.normal, "normal")
        if np.linalg.norm(n) == 0.0:
            raise ValueError("normal must be a non-zero 3-vector")
        n = n / np.linalg.norm(n)
        a = np.eye(3)[int(np.argmin(np.abs(n)))]
        e1 = a - (a @ n) * n
        e1 /= np.linalg.norm(e1)
        object.__setattr__(self, "normal", n)
        object.__setattr__(self, "_axes", (e1, np.cross(n, e1)))

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """(e_1, e_2), the in-plane unit vectors of the parametrisation."""
        return self._axes

    @property
    def centre(self) -> np.ndarray:
        return self.start - self.radius * self._axes[0]

    def __call__(self, t: float) -> TaskSample:
        w = 2.0 * math.pi / self.period
        e1, e2 = self._axes
        c, s = math.cos(w * t), math.sin(w * t)
        p = self.centre + self.radius * (c * e1 + s * e2)
        v = self.radius * w * (-s * e1 + c * e2)
        return TaskSample(float(t), p, v, self.R)


@dataclass(frozen=True, eq=False)
class Line:
    """From ``start`` to ``end`` in period/2 and back in the other half, R held.

    s(t) = (1 - cos(2 pi t / P)) / 2, so the speed is zero at both ends.

    >>> ln = Line(np.zeros(3), np.array([0.2, 0.0, 0.0]), 2.0)
    >>> ln(1.0).p.round(12).tolist(), ln(0.5).v.round(6).tolist()
    ([0.2, 0.0, 0.0], [0.314159, 0.0, 0.0])
    """

    start: np.ndarray
    end: np.ndarray
    period: float
    R: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point(self.start, "start"))
        object.__setattr__(self, "end", _point(self.end, "end"))
        object.__setattr__(self, "R", _rotation(self.R))
        object.__setattr__(self, "period", _period(self.period))

    def __call__(self, t: float) -> TaskSample:
        w = 2.0 * math.pi / self.period
        d = self.end - self.start
        s, s_dot = 0.5 * (1.0 - math.cos(w * t)), 0.5 * w * math.sin(w * t)
        return TaskSample(float(t), self.start + s * d, s_dot * d, self.R)


def through_singularity(
    robot: Robot, q0: Sequence[float] | np.ndarray, period: float, *, orientation: bool = True
) -> Line:
    """A `Line` from the tool pose at q0 whose far end or middle puts the arm on a singularity.

    The tool pose T_0_n(q0) is the start of `singular_line` (which see). The
    orientation R(q0) is held unless ``orientation=False`` (position-only task).

    >>> from app.robots import load
    >>> arm = load("planar-2r")
    >>> ln = through_singularity(arm, arm.pose("home"), 4.0, orientation=False)
    >>> round(float(np.linalg.norm(ln.end)), 12)
    0.9
    """
    return singular_line(robot, fkine(robot, q0), period, orientation=orientation)


def singular_line(
    robot: Robot, T: np.ndarray, period: float, *, orientation: bool = True
) -> Line:
    """A `Line` from the tool pose T (4, 4) in K_0 that takes the arm onto a singularity.

    - Planar arm (revolute joints, all alpha_i = 0): radially outward to the
      full reach sum(a_i), the stretched arm (seed 001 §1.4.3: the singular
      configurations of the elbow are its workspace boundary, so a path
      reaching one must end there).
    - Anthropomorphic arm with spherical wrist (`ik_articulated`'s structure):
      the tool moves with its orientation held so that the wrist centre
      o_c = p - R r_6 goes through the axis of joint 1 to its mirror image,
      crossing the shoulder singularity x_c = y_c = 0 at t = P/4 (seed 001
      §2.3.2) and ending at the mirror point.
    - The TR robot (`app.arm.ik.prismatic.is_tr`, seed 000 App. A): across the slide
      (along x_0 for theta_1 = 0, z held) to |x| = a_2, where the rod stands
      perpendicular to the slide and the columns of J, z_0 and (a_2 sin q_2, 0,
      a_2 cos q_2), are parallel (the boundary of its reach, as for the planar elbow);
      towards -x_0 (the hanging rod) from x = 0.
    - Any other arm whose joint 1 turns about z_0 (rrt, cylindrical-3): the tool
      point goes through the z_0 axis to its mirror image (-x, -y, z), crossing it
      at t = P/4: there column 1 of J, z_0 x (p - o_0), vanishes (seed 001 §3.2.4).

    Any other arm whose joint 1 slides raises `StructureError`. R is held unless
    ``orientation=False`` (position-only task).

    >>> from app.robots import load
    >>> arm = load("rrt")
    >>> ln = singular_line(arm, fkine(arm, arm.pose("home")), 4.0, orientation=False)
    >>> ln.start.round(12).tolist(), ln(1.0).p.round(12).tolist()
    ([0.4, -0.0, -0.5], [0.0, 0.0, -0.5])
    """
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"T must be a (4, 4) tool pose in K_0, got shape {T.shape}")
    p, R = T[:3, 3], T[:3, :3]
    held = R if orientation else None
    if robot.kinds == "R" * robot.n and all(abs(lk.alpha) < 1e-12 for lk in robot.links):
        reach = sum(abs(lk.a) for lk in robot.links)
        radial = np.array([p[0], p[1], 0.0])
        if np.linalg.norm(radial) < 1e-9:
            raise ValueError(f"{robot.name}: the tool is on the base axis; no radial line")
        end = radial / np.linalg.norm(radial) * reach + np.array([0.0, 0.0, p[2]])
        return Line(p, end, period, held)
    if is_tr(robot):
        across = np.array([math.cos(robot.links[0].theta), math.sin(robot.links[0].theta), 0.0])
        x = float(across @ p)
        side = math.copysign(1.0, x) if abs(x) > 1e-12 else -1.0
        return Line(p, p + (side * robot.links[1].a - x) * across, period, held)
    try:
        k = _articulated_structure(robot)
    except StructureError as exc:
        if robot.links[0].kind != "R":
            raise StructureError(f"{robot.name}: singular_line knows planar arms, the "
                                 "anthropomorphic arm with spherical wrist and arms whose "
                                 f"joint 1 turns about z_0; {exc}") from None
        return Line(p, np.array([-p[0], -p[1], p[2]]), period, held)
    if not orientation:
        raise ValueError("through_singularity of a spatial arm holds the orientation: the "
                         "wrist centre moves only with R fixed")
    offset = R @ k.r6
    oc = p - offset
    mirrored = np.array([-oc[0], -oc[1], oc[2]])
    return Line(p, mirrored + offset, period, held)
