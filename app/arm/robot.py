"""The robot as data: DH links with inertial parameters, and the drive train.

A `Robot` is an open kinematic chain of `Link`s in standard DH convention
(seed 000 §3.3, eq. (3.1); seed 001 §2.2.2):

    A_i = Rot(z, theta_i) Trans(z, d_i) Trans(x, a_i) Rot(x, alpha_i)

with ``theta_i = link.theta + q_i`` for a revolute joint (h_i = 1) and
``d_i = link.d + q_i`` for a prismatic joint (h_i = 0) (seed 000 §3.3.3).

Inertial parameters follow seed 000 §4.1.3: the mass ``m`` of link i, the
vector ``s`` from the origin of K_i to the centre of mass of link i written in
K_i, and the inertia tensor ``I`` about the centre of mass with the axes of K_i
(eq. 4.3). ``fd`` is the viscous joint friction F_D,i of eq. (4.2).

The base frame K_0 may be mounted with any orientation in the world
(``T_w_0``); gravity always acts along -z of the world. This lets seed 000
App. A's TR robot keep its DH frames (gravity along -x_0) and the planar
elbow of seed 001 move in a vertical plane (gravity along -y_0).

Units: SI throughout (m, kg, kg m^2, rad, s).

>>> r = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]], name="two links")
>>> r.n, r.h.tolist()
(2, [1.0, 1.0])
>>> r.gravity_0.tolist()
[0.0, 0.0, -9.81]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

__all__ = ["Link", "Drive", "Robot"]


def _vec3(v: Sequence[float] | np.ndarray) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(3)
    a.setflags(write=False)
    return a


def _mat(v: Sequence | np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    a = np.array(v, dtype=float).reshape(shape)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Link:
    """One DH link with its joint (seed 000 §3.3, §4.1.3).

    kind:   "R" revolute (q = theta) or "P" prismatic (q = d).
    theta:  DH angle offset theta_i [rad] (the joint angle adds to it for "R").
    d:      DH offset d_i along z_{i-1} [m] (the joint travel adds to it for "P").
    a:      DH length a_i along x_i [m].
    alpha:  DH twist alpha_i about x_i [rad].
    m:      mass of link i [kg].
    s:      (3,) centre of mass of link i in K_i [m].
    I:      (3, 3) inertia tensor about the centre of mass, K_i axes [kg m^2].
    fd:     viscous joint friction F_D,i [N m s/rad] or [N s/m].
    q_min, q_max: joint range [rad] or [m].
    """

    kind: Literal["R", "P"] = "R"
    theta: float = 0.0
    d: float = 0.0
    a: float = 0.0
    alpha: float = 0.0
    m: float = 0.0
    s: np.ndarray = field(default_factory=lambda: _vec3((0.0, 0.0, 0.0)))
    I: np.ndarray = field(default_factory=lambda: _mat(np.zeros((3, 3)), (3, 3)))
    fd: float = 0.0
    q_min: float = -np.pi
    q_max: float = np.pi
    name: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("R", "P"):
            raise ValueError(f"Link.kind must be 'R' or 'P', got {self.kind!r}")
        for attr in ("theta", "d", "a", "alpha", "m", "fd", "q_min", "q_max"):
            object.__setattr__(self, attr, float(getattr(self, attr)))
        object.__setattr__(self, "s", _vec3(self.s))
        inertia = _mat(self.I, (3, 3))
        if not np.allclose(inertia, inertia.T, atol=1e-12):
            raise ValueError("Link.I must be symmetric")
        object.__setattr__(self, "I", inertia)
        if self.m < 0:
            raise ValueError("Link.m must be >= 0")

    @property
    def h(self) -> float:
        """h_i of seed 000 eq. (4.1): 1 for revolute, 0 for prismatic."""
        return 1.0 if self.kind == "R" else 0.0

    def dh(self, q: float) -> tuple[float, float, float, float]:
        """The DH parameters (theta_i, d_i, a_i, alpha_i) at joint value q (§3.3.3)."""
        if self.kind == "R":
            return self.theta + q, self.d, self.a, self.alpha
        return self.theta, self.d + q, self.a, self.alpha


@dataclass(frozen=True, eq=False)
class Drive:
    """Motors and gear train of seed 000 §4.2 (eq. 4.6-4.11), one motor per joint.

    K_M:  (n,) motor constants, M_A = K_M U_s [N m / V] (eq. 4.6).
    J_A:  (n,) motor-shaft inertias incl. gear wheels [kg m^2] (eq. 4.7).
    S_G:  (n, n) torque gear matrix, tau = S_G M_L (eq. 4.9).
    F_v:  (n,) viscous motor friction, M_R = F_v Omega + F_c sign(Omega) [N m s/rad].
    F_c:  (n,) Coulomb motor friction [N m].
    U_max: (n,) command voltage limit [V].

    The speed matrix T_G (Omega -> qd, eq. 4.8) follows from the power balance
    (4.10) as T_G = (S_G^T)^-1 (eq. 4.11) and is computed, never stored apart.
    """

    K_M: np.ndarray
    J_A: np.ndarray
    S_G: np.ndarray
    F_v: np.ndarray | None = None
    F_c: np.ndarray | None = None
    U_max: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = np.asarray(self.K_M).size
        object.__setattr__(self, "K_M", _mat(self.K_M, (n,)))
        object.__setattr__(self, "J_A", _mat(self.J_A, (n,)))
        object.__setattr__(self, "S_G", _mat(self.S_G, (n, n)))
        for attr, default in (("F_v", 0.0), ("F_c", 0.0), ("U_max", 10.0)):
            v = getattr(self, attr)
            object.__setattr__(self, attr, _mat(np.full(n, default) if v is None else v, (n,)))
        if np.any(self.K_M <= 0) or np.any(self.J_A < 0):
            raise ValueError("Drive needs K_M > 0 and J_A >= 0")
        if abs(np.linalg.det(self.S_G)) < 1e-12:
            raise ValueError("Drive.S_G must be invertible")

    @property
    def n(self) -> int:
        return int(self.K_M.size)

    @property
    def T_G(self) -> np.ndarray:
        """(n, n) speed gear matrix qd = T_G Omega, T_G = (S_G^T)^-1 (eq. 4.11)."""
        return np.linalg.inv(self.S_G.T)


@dataclass(frozen=True, eq=False)
class Robot:
    """An open-chain arm: DH links, optional drive, named poses, base mounting.

    name:    catalogue id (e.g. "planar-2r").
    links:   the n links, K_0 -> K_n.
    drive:   motors and gears (seed 000 §4.2) or None for torque-driven arms.
    poses:   named joint vectors (n,), e.g. {"home": ..., "fig-3.4": ...}.
    T_w_0:   (4, 4) pose of the base frame K_0 in the world; gravity is -z_world.
    g:       gravitational acceleration [m/s^2].
    title, source: what it is and where its numbers come from.
    """

    name: str
    links: tuple[Link, ...]
    drive: Drive | None = None
    poses: Mapping[str, np.ndarray] = field(default_factory=dict)
    T_w_0: np.ndarray = field(default_factory=lambda: _mat(np.eye(4), (4, 4)))
    g: float = 9.81
    title: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "links", tuple(self.links))
        object.__setattr__(self, "T_w_0", _mat(self.T_w_0, (4, 4)))
        poses = {k: _mat(v, (self.n,)) for k, v in dict(self.poses).items()}
        object.__setattr__(self, "poses", poses)
        if self.drive is not None and self.drive.n != self.n:
            raise ValueError(f"drive has {self.drive.n} motors for {self.n} joints")

    # -- structure ---------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def h(self) -> np.ndarray:
        """(n,) h_i: 1 revolute, 0 prismatic (seed 000 eq. 4.1)."""
        return np.array([lk.h for lk in self.links])

    @property
    def kinds(self) -> str:
        """Joint kinds as a string, e.g. "RRP"."""
        return "".join(lk.kind for lk in self.links)

    @property
    def gravity_0(self) -> np.ndarray:
        """(3,) gravity vector in K_0 [m/s^2] (world gravity is (0, 0, -g))."""
        return self.T_w_0[:3, :3].T @ np.array([0.0, 0.0, -self.g])

    @property
    def q_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(n,), (n,) lower and upper joint limits."""
        return (np.array([lk.q_min for lk in self.links]),
                np.array([lk.q_max for lk in self.links]))

    def dh_table(self, q: np.ndarray | None = None) -> np.ndarray:
        """(n, 4) rows (theta_i, d_i, a_i, alpha_i) at q (zeros if None)."""
        q = np.zeros(self.n) if q is None else np.asarray(q, dtype=float)
        return np.array([lk.dh(qi) for lk, qi in zip(self.links, q, strict=True)])

    def pose(self, name: str) -> np.ndarray:
        """(n,) a named joint vector; "zero" is always defined."""
        if name == "zero":
            return np.zeros(self.n)
        try:
            return self.poses[name].copy()
        except KeyError:
            raise KeyError(f"{self.name} has no pose {name!r}; poses: "
                           f"{['zero', *self.poses]}") from None

    # -- derived robots ------------------------------------------------------
    def with_link(self, i: int, **changes: float) -> Robot:
        """A copy with link i (0-based) changed, e.g. ``r.with_link(1, a=0.4)``."""
        links = list(self.links)
        links[i] = replace(links[i], **changes)
        return replace(self, links=tuple(links))

    def with_payload(self, mass: float, r_n: Sequence[float] = (0.0, 0.0, 0.0)) -> Robot:
        """A copy whose last link carries a point mass [kg] at r_n (in K_n) [m].

        The combined centre of mass and inertia follow from the parallel-axis
        (Steiner) theorem, so the result is an exact rigid-body model of link n
        plus payload.

        Link mass 2 kg with its centre at s = (-0.5, 0, 0) (mid-link) plus 1 kg
        at (0.4, 0, 0): combined centre (2 * -0.5 + 1 * 0.4) / 3 = -0.2.

        >>> r = Robot.from_dh([[0, 0, 1.0, 0]], masses=[2.0], name="one")
        >>> p = r.with_payload(1.0, (0.4, 0, 0))
        >>> round(p.links[-1].m, 3), p.links[-1].s.round(3).tolist()
        (3.0, [-0.2, 0.0, 0.0])
        """
        if mass == 0.0:
            return self
        last = self.links[-1]
        r = np.asarray(r_n, dtype=float)
        m_tot = last.m + mass
        c = (last.m * last.s + mass * r) / m_tot

        def steiner(m: float, d: np.ndarray) -> np.ndarray:
            return m * (float(d @ d) * np.eye(3) - np.outer(d, d))

        inertia = last.I + steiner(last.m, last.s - c) + steiner(mass, r - c)
        return self.with_link(self.n - 1, m=m_tot, s=c, I=inertia)

    def scaled_inertia(self, factor: float) -> Robot:
        """A copy with every mass and inertia scaled by ``factor`` (a model error)."""
        links = tuple(replace(lk, m=lk.m * factor, I=lk.I * factor) for lk in self.links)
        return replace(self, links=links)

    @classmethod
    def from_dh(
        cls,
        table: Sequence[Sequence[float]],
        *,
        kinds: str | None = None,
        masses: Sequence[float] | None = None,
        name: str = "custom",
        **kwargs,
    ) -> Robot:
        """Build a robot from a user's own DH table rows (theta, d, a, alpha).

        Each link gets a point-like default inertial model unless masses are
        given: mass m at the middle of the link (s = (-a/2, -d sin(alpha)/2,
        -d cos(alpha)/2), i.e. halfway back to K_{i-1}), inertia of a thin rod.
        """
        rows = np.asarray(table, dtype=float).reshape(-1, 4)
        kinds = kinds or "R" * len(rows)
        masses = masses if masses is not None else [1.0] * len(rows)
        links = []
        for (theta, d, a, alpha), kind, m in zip(rows, kinds, masses, strict=True):
            p = np.array([a, d * np.sin(alpha), d * np.cos(alpha)])  # p_i in K_i
            s = -0.5 * p
            length = float(np.linalg.norm(p))
            rod = m * length**2 / 12.0 + 1e-4 * m
            inertia = rod * np.eye(3) - (rod - 1e-4 * m) * np.outer(p, p) / max(length**2, 1e-12)
            qlim = (-np.pi, np.pi) if kind == "R" else (-0.5, 0.5)
            links.append(Link(kind=kind, theta=theta, d=d, a=a, alpha=alpha, m=m, s=s,
                              I=inertia, q_min=qlim[0], q_max=qlim[1]))
        return cls(name=name, links=tuple(links), **kwargs)
