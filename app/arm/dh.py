"""Forward kinematics with Denavit-Hartenberg matrices (seed 000 §3.3, seed 001 §2.2).

One DH link moves frame K_{i-1} to frame K_i by (seed 000 eq. (3.1), seed 001 §2.2.2)

    A_i = Rot(z, theta_i) Trans(z, d_i) Trans(x, a_i) Rot(x, alpha_i)

and the chain gives the pose of the last frame in the base frame (eq. (3.3))

    T_0_n = A_1(q_1) A_2(q_2) ... A_n(q_n).

`dh_matrix` is the printed matrix (3.1) itself; `fkine` and `frames` are the
product (3.3), one matrix product per link, as a student computes it by hand.

`fkine_fast` and `frames_fast` are their accelerations, tested equal to them
(tests/arm/test_dh.py, to 1e-14: another order of summation): the recursion of seed
001 §2.2.1 (R_0_i = R_0_{i-1} R_{i-1}_i, o_i = o_{i-1} + R_0_{i-1} o_i^{i-1}) column
by column on Python floats, without building the n 4x4 matrices (for 3-vectors and
4x4 matrices numpy's per-call overhead, not the arithmetic, is the cost). They serve
the hot callers: `world_frames` (a ghost arm drawn at the display rate), the Jacobian
(`app.arm.jacobian`) and closed-loop inverse kinematics (`app.arm.ik.closed_loop`,
once per iteration).

Lengths in m, angles in rad; T_a_b is the (4, 4) pose of frame b in frame a.

Seed 000 Fig. 3.4 (two parallel revolute axes, a_1 = h1, a_2 = h2): at
q = (0, -90 deg) the tip is at (h1, -h2, 0):

>>> from app.arm.robot import Robot
>>> fig34 = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]], name="fig-3.4")
>>> fkine(fig34, [0.0, -np.pi / 2])[:3, 3].round(12).tolist()
[1.0, -0.5, 0.0]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from weakref import WeakKeyDictionary

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["dh_matrix", "link_transform", "fkine", "frames", "world_frames", "fkine_fast",
           "frames_fast"]


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """(4, 4) DH matrix T_{i-1}_i of seed 000 eq. (3.1) / seed 001 §2.2.2.

    theta, alpha in rad; d, a in m. The columns are x_i, y_i, z_i and the
    origin of K_i, all in K_{i-1} (eq. (3.1) left side).

    >>> dh_matrix(np.pi / 2, 0.3, 0.5, np.pi / 2).round(12)
    array([[ 0. , -0. ,  1. ,  0. ],
           [ 1. ,  0. , -0. ,  0.5],
           [ 0. ,  1. ,  0. ,  0.3],
           [ 0. ,  0. ,  0. ,  1. ]])
    """
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def link_transform(link: Link, q: float) -> np.ndarray:
    """(4, 4) A_i(q_i) = T_{i-1}_i of one link at joint value q [rad or m].

    q_i adds to theta_i for a revolute and to d_i for a prismatic joint
    (seed 000 §3.3.3): the second link of the seed 001 §2.2.3 cylindrical robot
    (prismatic, alpha = -pi/2) at d_2 = 0.4 m:

    >>> lk = Link(kind="P", alpha=-np.pi / 2)
    >>> link_transform(lk, 0.4).round(12)
    array([[ 1. , -0. , -0. ,  0. ],
           [ 0. ,  0. ,  1. ,  0. ],
           [ 0. , -1. ,  0. ,  0.4],
           [ 0. ,  0. ,  0. ,  1. ]])
    """
    return dh_matrix(*link.dh(q))


@dataclass(frozen=True)
class _Chain:
    """A robot's constant DH data as Python floats, cached per Robot object."""

    theta: tuple[float, ...]
    d: tuple[float, ...]
    a: tuple[float, ...]
    cos_alpha: tuple[float, ...]
    sin_alpha: tuple[float, ...]
    revolute: tuple[bool, ...]


# Robots are frozen and hash by identity, so their DH data can be cached.
_CHAINS: WeakKeyDictionary[Robot, _Chain] = WeakKeyDictionary()


def _chain(robot: Robot) -> _Chain:
    chain = _CHAINS.get(robot)
    if chain is None:
        links = robot.links
        chain = _Chain(
            theta=tuple(lk.theta for lk in links),
            d=tuple(lk.d for lk in links),
            a=tuple(lk.a for lk in links),
            cos_alpha=tuple(math.cos(lk.alpha) for lk in links),
            sin_alpha=tuple(math.sin(lk.alpha) for lk in links),
            revolute=tuple(lk.kind == "R" for lk in links),
        )
        _CHAINS[robot] = chain
    return chain


def _joint_values(robot: Robot, q: Sequence[float] | np.ndarray) -> list[float]:
    values = np.asarray(q, dtype=float).reshape(-1).tolist()
    if len(values) != robot.n:
        raise ValueError(f"{robot.name} has {robot.n} joints, got q of length {len(values)}")
    return values


def _walk(robot: Robot, q: Sequence[float] | np.ndarray, keep: bool) -> list[tuple[float, ...]]:
    """The recursion of seed 001 §2.2.1 on floats.

    Returns 12-tuples (x, y, z, o), each 3 floats in K_0, for K_0..K_n when
    ``keep`` is true, else only for K_n.
    """
    c = _chain(robot)
    qs = _joint_values(robot, q)
    xx, xy, xz, yx, yy, yz, zx, zy, zz = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px = py = pz = 0.0
    out = [(xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz)] if keep else []
    for i, qi in enumerate(qs):
        if c.revolute[i]:
            theta, d = c.theta[i] + qi, c.d[i]
        else:
            theta, d = c.theta[i], c.d[i] + qi
        ct, st, ca, sa, a = math.cos(theta), math.sin(theta), c.cos_alpha[i], c.sin_alpha[i], c.a[i]
        # Trans(z, d_i) along the old z_{i-1}.
        px += d * zx
        py += d * zy
        pz += d * zz
        # Rot(z, theta_i): x' = ct x + st y, y' = ct y - st x.
        ux, uy, uz = ct * yx - st * xx, ct * yy - st * xy, ct * yz - st * xz
        xx, xy, xz = ct * xx + st * yx, ct * xy + st * yy, ct * xz + st * yz
        # Rot(x, alpha_i): y_i = ca y' + sa z, z_i = ca z - sa y'.
        yx, yy, yz = ca * ux + sa * zx, ca * uy + sa * zy, ca * uz + sa * zz
        zx, zy, zz = ca * zx - sa * ux, ca * zy - sa * uy, ca * zz - sa * uz
        # Trans(x, a_i) along the new x_i.
        px += a * xx
        py += a * xy
        pz += a * xz
        if keep:
            out.append((xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz))
    if not keep:
        out.append((xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz))
    return out


def _homogeneous(f: tuple[float, ...]) -> list[list[float]]:
    xx, xy, xz, yx, yy, yz, zx, zy, zz, px, py, pz = f
    return [[xx, yx, zx, px], [xy, yy, zy, py], [xz, yz, zz, pz], [0.0, 0.0, 0.0, 1.0]]


def fkine(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(4, 4) T_0_n(q) = A_1 A_2 ... A_n, seed 000 eq. (3.3) / seed 001 §2.2.1.

    q: (n,) joint values [rad for "R", m for "P"]. Returns the pose of the last
    DH frame K_n in the base frame K_0.

    Seed 000 Fig. 3.4 with h1 = 1 m, h2 = 0.5 m: the printed product T_0_2
    with C_i = cos q_i, S_i = sin q_i (its first column is (C_12, S_12, 0)):

    >>> from app.arm.robot import Robot
    >>> h1, h2, q1, q2 = 1.0, 0.5, 0.3, -np.pi / 2
    >>> C1, S1, C2, S2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    >>> printed = np.array([
    ...     [C1 * C2 - S1 * S2, -(C1 * S2 + S1 * C2), 0, h2 * (C1 * C2 - S1 * S2) + h1 * C1],
    ...     [S1 * C2 + C1 * S2, -S1 * S2 + C1 * C2, 0, h2 * (S1 * C2 + C1 * S2) + h1 * S1],
    ...     [0, 0, 1, 0],
    ...     [0, 0, 0, 1]])
    >>> fig34 = Robot.from_dh([[0, 0, h1, 0], [0, 0, h2, 0]], name="fig-3.4")
    >>> bool(np.allclose(fkine(fig34, [q1, q2]), printed, atol=1e-15))
    True
    """
    T = np.eye(4)
    for link, q_i in zip(robot.links, _joint_values(robot, q), strict=True):
        T = T @ link_transform(link, q_i)          # (3.3): T_0_n = A_1 A_2 ... A_n, A_i (3.1)
    return T


def frames(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(n+1, 4, 4) the DH frames T_0_0 = I, T_0_1, ..., T_0_n at q (seed 000 eq. (2.10b)).

    T_0_i = A_1 ... A_i; the last entry equals `fkine`. Column 2 of T_0_{i-1}
    is the joint axis z_{i-1} and column 3 its origin o_{i-1}, the data of the
    geometric Jacobian (seed 001 §3.2.4).

    >>> from app.arm.robot import Robot
    >>> r = Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]])
    >>> F = frames(r, [np.pi / 2, 0.0])
    >>> F.shape, F[1, :3, 3].round(12).tolist(), F[2, :3, 3].round(12).tolist()
    ((3, 4, 4), [0.0, 1.0, 0.0], [0.0, 1.5, 0.0])
    """
    T = [np.eye(4)]                                # T_0_0
    for link, q_i in zip(robot.links, _joint_values(robot, q), strict=True):
        T.append(T[-1] @ link_transform(link, q_i))  # T_0_i = T_0_{i-1} A_i
    return np.array(T)


def world_frames(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(n+1, 4, 4) T_w_i = T_w_0 T_0_i: the DH frames in the world (for drawing).

    ``robot.T_w_0`` mounts the base frame in the world (gravity is -z_world). Hot (a
    ghost arm at the display rate): the fast form `frames_fast`.

    >>> from app.arm.robot import Robot
    >>> up = np.eye(4); up[2, 3] = 0.8
    >>> r = Robot.from_dh([[0, 0, 1.0, 0]], T_w_0=up)
    >>> world_frames(r, [0.0])[:, :3, 3].tolist()
    [[0.0, 0.0, 0.8], [1.0, 0.0, 0.8]]
    """
    return robot.T_w_0 @ frames_fast(robot, q)


def fkine_fast(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(4, 4) `fkine` by the float recursion of seed 001 §2.2.1 (module docstring).

    >>> from app.arm.robot import Robot
    >>> r = Robot.from_dh([[0, 0.3, 1.0, np.pi / 2], [0, 0, 0.5, 0]])
    >>> bool(np.allclose(fkine_fast(r, [0.4, -0.9]), fkine(r, [0.4, -0.9]), atol=1e-15))
    True
    """
    return np.array(_homogeneous(_walk(robot, q, keep=False)[0]))


def frames_fast(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(n+1, 4, 4) `frames` by the float recursion of seed 001 §2.2.1 (module docstring).

    >>> from app.arm.robot import Robot
    >>> r = Robot.from_dh([[0, 0.3, 1.0, np.pi / 2], [0, 0, 0.5, 0]])
    >>> bool(np.allclose(frames_fast(r, [0.4, -0.9]), frames(r, [0.4, -0.9]), atol=1e-15))
    True
    """
    return np.array([_homogeneous(f) for f in _walk(robot, q, keep=True)])
