"""Robot arm dynamics: recursive Newton-Euler (RNE) and the Walker-Orin M(q), b(q, qd).

Seed 000 §4.1.4 eq. (4.1) (kinematic forward pass, base to tool) and eq. (4.2)
(force backward pass, tool to base) give the inverse model tau(q, qd, qdd); App. C
(C4)-(C9) (Walker and Orin 1982) extract the closed-form pieces of

    tau = M(q) qdd + b(q, qd),   b = G(q) + C(q, qd) + F_D qd      (eq. 4.4a, C4)

numerically from RNE calls, and eq. (4.5) turns them into the equations of motion.

Conventions (seed 000 §4.1.3): every vector of link i is written in its own DH
frame K_i; ``^{i-1}_iA`` maps K_{i-1} coordinates to K_i coordinates, i.e. it is
R_i^T with R_i the rotation of the DH matrix A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha);
p_i = (a_i, d_i sin alpha_i, d_i cos alpha_i) is the vector from the origin of
K_{i-1} to the origin of K_i in K_i; z_{i-1} in K_i is (0, sin alpha_i, cos alpha_i).
Gravity enters through the base acceleration dv_0 = -g_vec ("the base accelerates
upward with 1 g"), g_vec = robot.gravity_0 (world gravity is -z_world).

`rne` is (4.1) and (4.2) line for line in numpy 3-vectors and 3x3 matrices, as a
student holds it beside the seed. Nothing hot calls it: the controllers and the plant
use Pinocchio (`app.control.model`, tested equal to this module in
tests/control/test_model.py and tests/robots/test_pinocchio_model.py). `mass_matrix`
(App. C, called n times more often by the tests' reference plants) runs the recursion
with the terms that vanish for qd = 0 dropped, on plain Python floats.

Units: SI (m, kg, s, rad); tau in N m (revolute) or N (prismatic).
"""

from __future__ import annotations

import weakref
from math import cos, sin

import numpy as np

from app.arm.dh import dh_matrix, frames
from app.arm.robot import Robot

__all__ = [
    "rne",
    "mass_matrix",
    "bias",
    "gravity",
    "coriolis",
    "friction",
    "forward_dynamics",
    "coriolis_matrix",
    "kinetic_energy",
    "potential_energy",
    "com_positions",
]

# Per-robot constants, computed once (Robot is frozen, its arrays read-only).
_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _Consts:
    """Link constants of one robot as plain floats for the recursions."""

    __slots__ = ("n", "rows", "up", "fd")

    def __init__(self, robot: Robot) -> None:
        self.n = robot.n
        rows = []
        for lk in robot.links:
            ca, sa = cos(lk.alpha), sin(lk.alpha)
            sx, sy, sz = (float(v) for v in lk.s)
            I = lk.I
            rows.append((lk.kind == "R", lk.theta, lk.d, lk.a, ca, sa, lk.m, sx, sy, sz,
                         float(I[0, 0]), float(I[0, 1]), float(I[0, 2]),
                         float(I[1, 1]), float(I[1, 2]), float(I[2, 2]), lk.fd))
        self.rows = tuple(rows)
        # Unit "up" vector of the world in K_0: gravity_0 = -g * up.
        self.up = tuple(float(v) for v in robot.T_w_0[2, :3])
        self.fd = np.array([lk.fd for lk in robot.links])


def _consts(robot: Robot) -> _Consts:
    c = _CACHE.get(robot)
    if c is None:
        c = _CACHE[robot] = _Consts(robot)
    return c


def _cross(a, b) -> tuple:
    """a x b of two 3-vectors (tuples or arrays), as a tuple.

    Written out: np.cross handles stacks of vectors along any axis, and that generality
    costs it many times the six products of one cross product.
    """
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(3,) the cross product a x b of two (3,) vectors.

    >>> cross(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])).tolist()
    [0.0, 0.0, 1.0]
    """
    return np.array(_cross(a.tolist(), b.tolist()))


def rne(
    robot: Robot,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    g: float | None = None,
    f_ext: np.ndarray | None = None,
    n_ext: np.ndarray | None = None,
    *,
    friction: bool = True,
) -> np.ndarray:
    """Joint torques/forces tau (n,) of the inverse model, seed 000 eq. (4.1), (4.2).

    q, qd, qdd: (n,) joint positions [rad | m], velocities, accelerations.
    g:      gravity magnitude [m/s^2]; None uses robot.g, 0 switches gravity off.
            The direction is always -z of the world (robot.gravity_0).
    f_ext:  (3,) force [N] acting ON the tool at the origin of K_n, in K_0 coordinates.
    n_ext:  (3,) moment [N m] acting ON the tool, in K_0 coordinates. The recursion
            starts from f_{n+1} = -f_ext, n_{n+1} = -n_ext (the wrench the tool exerts
            on its surroundings), written in K_n; so at rest without gravity
            tau = J^T [-f_ext; -n_ext] with J the K_0-aligned Jacobian at the TCP.
    friction: include the viscous joint friction F_D,i qd_i of (4.2).

    Reading of (4.2) used here:

    * n_i = ^{i+1}_iA [n_{i+1} + (^i_{i+1}A p_i) x f_{i+1}] + (p_i + s_i) x F_i + N_i
      with ^{i+1}_iA = R_{i+1} (K_{i+1} -> K_i) and ^i_{i+1}A = R_{i+1}^T: the arm
      of f_{i+1} about the origin of K_{i-1} is p_i, re-expressed in K_{i+1} so that
      it can be crossed with f_{i+1} (Luh-Walker-Paul). This is how §4.1.4 prints
      it; App. B's copy reads ^{i+1}_iA p_i, a typo. The same term equals
      p_i x (R_{i+1} f_{i+1}); the Pinocchio cross-check confirms it.
    * F_D,i acts between links i-1 and i (the drive's bearing), so its reaction on
      link i-1 cancels it there: it adds F_D,i qd_i to tau_i only. Handing the
      friction terms of F_i, N_i down the chain through f_i, n_i, as a literal
      reading of (4.2) would, adds e.g. F_D,2 qd_2 to tau_1 of a planar 2R arm.
      That matches neither App. A (A9, A11) nor (C4), where F_D is diagonal.
    * v_i and v_s,i of (4.1) do not enter any force and are not computed.
    * Without an external wrench, f_{n+1} = n_{n+1} = 0 and ^{n+1}_nA = 1.

    One-link pendulum in a vertical plane (gravity along -y_0), link length
    l = 1 m, m = 2 kg at s = (-l/2, 0, 0), I_zz = m l^2 / 12 = 1/6 kg m^2:
    tau = (I_zz + m l^2/4) qdd + m g (l/2) cos q = (2/3) qdd + 9.81 cos q.

    >>> from app.arm.robot import Link, Robot
    >>> link = Link(a=1.0, m=2.0, s=(-0.5, 0, 0), I=np.diag([0, 0, 1 / 6]), fd=0.3)
    >>> up_y = [[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]]
    >>> pend = Robot("pendulum", (link,), T_w_0=up_y)
    >>> float(rne(pend, [0.0], [0.0], [3.0]).round(6)[0])      # 9.81 + (2/3) 3
    11.81
    >>> float(rne(pend, [np.pi / 3], [0.0], [0.0]).round(6)[0])  # 9.81 cos 60 deg
    4.905
    >>> float(rne(pend, [0.0], [2.0], [0.0], g=0).round(6)[0])   # F_D qd only
    0.6
    >>> float(rne(pend, [0.0], [0.0], [0.0], g=0, f_ext=[0, -10, 0]).round(6)[0])
    10.0
    """
    n = robot.n
    q, qd, qdd = (np.asarray(v, dtype=float).reshape(n) for v in (q, qd, qdd))
    g_mag = robot.g if g is None else float(g)
    z = np.array([0.0, 0.0, 1.0])   # the joint axis z of a frame, in that frame (§4.1.3)

    # (4.1), base to tool. Initial values: omega_0 = domega_0 = 0, dv_0 = -g_vec (the base
    # accelerates upward with 1 g; "up" = z_world in K_0)
    w, dw, dv = np.zeros(3), np.zeros(3), g_mag * robot.T_w_0[2, :3]
    R_0 = np.eye(3)                 # R_0_i, to carry an external wrench into K_n
    links = []
    for link, q_i, qd_i, qdd_i in zip(robot.links, q, qd, qdd, strict=True):
        h = 1.0 if link.kind == "R" else 0.0
        A_i = dh_matrix(*link.dh(q_i))
        A = A_i[:3, :3].T           # ^{i-1}_iA: K_{i-1} coordinates -> K_i (= (3.2)^T)
        p = A @ A_i[:3, 3]          # p_i: origin of K_{i-1} -> origin of K_i, in K_i
        z_i = A @ z                 # z_{i-1} in K_i: the axis of joint i
        dp, ddp = z_i * qd_i, z_i * qdd_i     # d/dt p_i, d2/dt2 p_i of a prismatic joint
        w_prev = w
        w = A @ (w_prev + h * z * qd_i)
        dw = A @ (dw + h * (z * qdd_i + cross(w_prev, z * qd_i)))
        dv = (A @ dv + cross(dw, p) + cross(w, cross(w, p))
              + (1.0 - h) * (ddp + 2.0 * cross(w, dp)))
        dv_s = dv + cross(dw, link.s) + cross(w, cross(w, link.s))
        links.append((A, p, z_i, w, dw, dv_s))
        R_0 = R_0 @ A.T
    # (v_i and v_s,i of (4.1) enter no force and are not computed.)

    # (4.2), tool to base. Initial values f_{n+1} = -f_ext, n_{n+1} = -n_ext (K_0 -> K_n)
    f_tip = np.zeros(3) if f_ext is None else -np.asarray(f_ext, dtype=float).reshape(3)
    n_tip = np.zeros(3) if n_ext is None else -np.asarray(n_ext, dtype=float).reshape(3)
    f, nn = R_0.T @ f_tip, R_0.T @ n_tip
    A_next = np.eye(3)              # ^i_{i+1}A of link i+1 (K_i -> K_{i+1}); ^{n+1}_nA = 1
    tau = np.empty(n)
    for i in range(n - 1, -1, -1):
        link, (A, p, z_i, w, dw, dv_s) = robot.links[i], links[i]
        h = 1.0 if link.kind == "R" else 0.0
        F = link.m * dv_s
        N = link.I @ dw + cross(w, link.I @ w)
        # ^{i+1}_iA = A_next^T, ^i_{i+1}A = A_next
        nn = A_next.T @ (nn + cross(A_next @ p, f)) + cross(p + link.s, F) + N
        f = A_next.T @ f + F
        tau[i] = (h * nn + (1.0 - h) * f) @ z_i          # [h n_i + (1 - h) f_i]^T z_{i-1}
        if friction:
            tau[i] += link.fd * qd[i]                   # + F_D,i qd_i (docstring)
        A_next = A
    return tau


def _rot_t(ct: float, st: float, ca: float, sa: float, v: tuple) -> tuple:
    """R^T v with R = Rz(theta) Rx(alpha) given by cos/sin (K_{i-1} -> K_i)."""
    t0, t1 = ct * v[0] + st * v[1], ct * v[1] - st * v[0]
    return (t0, ca * t1 + sa * v[2], ca * v[2] - sa * t1)


def _rot(ct: float, st: float, ca: float, sa: float, v: tuple) -> tuple:
    """R v with R = Rz(theta) Rx(alpha) given by cos/sin (K_i -> K_{i-1})."""
    u1, u2 = ca * v[1] - sa * v[2], sa * v[1] + ca * v[2]
    return (ct * v[0] - st * u1, st * v[0] + ct * u1, u2)


def mass_matrix(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Inertia matrix M(q) (n, n) by the Walker-Orin procedure, seed 000 App. C (C6)-(C8).

    Column j is the RNE torque for qd = 0, g = 0, qdd = e_j with friction off
    (C8): ``M[:, j] == rne(robot, q, 0, e_j, g=0, friction=False)``. This routine
    is that RNE with the terms that vanish for qd = 0 dropped: omega_i = 0, so
    (4.1) keeps domega_i, dv_i and dv_s,i, (4.2) keeps F_i = m_i dv_s,i and
    N_i = I_SP,i domega_i. Links before j do not move, so the forward pass starts
    at link j, and since M = M^T (it is the kinetic energy's quadratic form) only
    rows i >= j are recursed; the rest is mirrored. Cost for n = 6: ~2 RNE calls.

    Units: kg m^2 (revolute-revolute), kg m (mixed), kg (prismatic-prismatic).

    Pendulum of `rne` (M = I_zz + m l^2/4) and a PP Cartesian pair (seed 001 §5.7.1,
    M = diag(m1 + m2, m2)):

    >>> from app.arm.robot import Link, Robot
    >>> pend = Robot("pendulum", (Link(a=1.0, m=2.0, s=(-0.5, 0, 0), I=np.diag([0, 0, 1/6])),))
    >>> mass_matrix(pend, [0.3]).round(6).tolist()
    [[0.666667]]
    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> mass_matrix(pp, [0.1, 0.2]).round(9).tolist()
    [[5.0, 0.0], [0.0, 2.0]]
    """
    c = _consts(robot)
    n = c.n
    qs = np.asarray(q, dtype=float).reshape(n).tolist()
    geo = []
    for (rev, th0, d0, a, ca, sa, *_), qi in zip(c.rows, qs, strict=True):
        th, d = (th0 + qi, d0) if rev else (th0, d0 + qi)
        geo.append((cos(th), sin(th), ca, sa, (a, d * sa, d * ca)))
    M = np.empty((n, n))
    for j in range(n):
        dw = acc = (0.0, 0.0, 0.0)
        motion = []
        for i in range(j, n):  # (4.1) with omega = 0, qdd = e_j, dv_0 = 0
            rev, sx, sy, sz = c.rows[i][0], *c.rows[i][7:10]
            ct, st, ca, sa, p = geo[i]
            if i == j and rev:
                dw = (dw[0], dw[1], dw[2] + 1.0)
            dw = _rot_t(ct, st, ca, sa, dw)
            rv = _rot_t(ct, st, ca, sa, acc)
            dwp = _cross(dw, p)
            acc = (rv[0] + dwp[0], rv[1] + dwp[1], rv[2] + dwp[2])
            if i == j and not rev:  # d2/dt2 p_j = 1 * (0, sa, ca)
                acc = (acc[0], acc[1] + sa, acc[2] + ca)
            dws = _cross(dw, (sx, sy, sz))
            motion.append((dw, (acc[0] + dws[0], acc[1] + dws[1], acc[2] + dws[2])))
        f = nn = (0.0, 0.0, 0.0)
        for i in range(n - 1, j - 1, -1):  # (4.2) with omega = 0, f_{n+1} = n_{n+1} = 0
            rev, _t, _d, _a, _c, _s, m, sx, sy, sz, ixx, ixy, ixz, iyy, iyz, izz, _f = c.rows[i]
            ct, st, ca, sa, p = geo[i]
            dw, acc_s = motion[i - j]
            F = (m * acc_s[0], m * acc_s[1], m * acc_s[2])
            if i < n - 1:
                fr, nr = _rot(*geo[i + 1][:4], f), _rot(*geo[i + 1][:4], nn)
            else:
                fr, nr = f, nn
            pf = _cross(p, fr)  # = R_{i+1} [(R_{i+1}^T p_i) x f_{i+1}]
            psF = _cross((p[0] + sx, p[1] + sy, p[2] + sz), F)
            nn = (nr[0] + pf[0] + psF[0] + ixx * dw[0] + ixy * dw[1] + ixz * dw[2],
                  nr[1] + pf[1] + psF[1] + ixy * dw[0] + iyy * dw[1] + iyz * dw[2],
                  nr[2] + pf[2] + psF[2] + ixz * dw[0] + iyz * dw[1] + izz * dw[2])
            f = (fr[0] + F[0], fr[1] + F[1], fr[2] + F[2])
            v = nn if rev else f
            M[i, j] = M[j, i] = sa * v[1] + ca * v[2]
    return M


def bias(robot: Robot, q: np.ndarray, qd: np.ndarray, g: float | None = None) -> np.ndarray:
    """b(q, qd) = G(q) + C(q, qd) + F_D qd (n,), seed 000 App. C eq. (C9), (C4).

    RNE with qdd = 0, gravity on and friction on.

    Pendulum of `rne` at q = 0 spinning at qd = 2 rad/s: gravity 9.81 N m plus
    F_D qd = 0.3 * 2 (a single revolute link has no Coriolis torque):

    >>> from app.arm.robot import Link, Robot
    >>> up_y = [[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]]
    >>> link = Link(a=1.0, m=2.0, s=(-0.5, 0, 0), I=np.diag([0, 0, 1/6]), fd=0.3)
    >>> float(bias(Robot("pendulum", (link,), T_w_0=up_y), [0.0], [2.0])[0].round(6))
    10.41
    """
    return rne(robot, q, qd, np.zeros(robot.n), g=g)


def gravity(robot: Robot, q: np.ndarray, g: float | None = None) -> np.ndarray:
    """G(q) (n,), the gravity part of (C4): RNE with qd = qdd = 0 [N m | N].

    Seed 001 §5.7.1: the PP Cartesian robot (first axis vertical) needs
    G = (g (m1 + m2), 0).

    >>> from app.arm.robot import Robot
    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> gravity(pp, [0.1, 0.2]).round(6).tolist()
    [49.05, 0.0]
    """
    n = robot.n
    return rne(robot, q, np.zeros(n), np.zeros(n), g=g)


def coriolis(robot: Robot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C(q, qd) (n,), the centripetal and Coriolis torques of (C4), (C5).

    RNE with qdd = 0, g = 0, friction off. It equals C(q, qd) qd with the matrix
    of `coriolis_matrix` (seed 001 §5.6.2).

    Planar 2R with point masses m2 = 1 kg at the tip of link 2 (l1 = l2 = 1 m)
    at q2 = 90 deg spinning qd1 = 1 rad/s: tau2 = m2 l1 l2 sin(q2) qd1^2 = 1.

    >>> from app.arm.robot import Link, Robot
    >>> r = Robot("2r", (Link(a=1.0), Link(a=1.0, m=1.0)))
    >>> coriolis(r, [0.0, np.pi / 2], [1.0, 0.0]).round(9).tolist()
    [0.0, 1.0]
    """
    return rne(robot, q, qd, np.zeros(robot.n), g=0.0, friction=False)


def friction(robot: Robot, qd: np.ndarray) -> np.ndarray:
    """F_D qd (n,), viscous joint friction of seed 000 eq. (4.2), (C4) [N m | N].

    >>> from app.arm.robot import Link, Robot
    >>> friction(Robot("r", (Link(fd=0.5), Link(kind="P", fd=2.0))), [2.0, -1.0]).tolist()
    [1.0, -2.0]
    """
    return _consts(robot).fd * np.asarray(qd, dtype=float).reshape(robot.n)


def forward_dynamics(
    robot: Robot, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, g: float | None = None
) -> np.ndarray:
    """Joint accelerations qdd = M(q)^-1 [tau - b(q, qd)] (n,), seed 000 eq. (4.5).

    Solved as a linear system (no explicit inverse).

    Pendulum of `rne` released at q = 0: qdd = -9.81 / (2/3) = -14.715 rad/s^2.

    >>> from app.arm.robot import Link, Robot
    >>> up_y = [[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]]
    >>> link = Link(a=1.0, m=2.0, s=(-0.5, 0, 0), I=np.diag([0, 0, 1/6]))
    >>> pend = Robot("pendulum", (link,), T_w_0=up_y)
    >>> float(forward_dynamics(pend, [0.0], [0.0], [0.0])[0].round(6))
    -14.715
    """
    rhs = np.asarray(tau, dtype=float).reshape(robot.n) - bias(robot, q, qd, g=g)
    return np.linalg.solve(mass_matrix(robot, q), rhs)


def coriolis_matrix(robot: Robot, q: np.ndarray, qd: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """C(q, qd) (n, n) from Christoffel symbols of M, seed 001 §5.6.2.

    C_kj = sum_i c_ijk qd_i,  c_ijk = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k),
    with dM/dq_i by central differences of `mass_matrix` (step h). (The seed's
    boxed c_ijk prints the last derivative as d/dq_j; it must be d/dq_k.)
    With this C, Mdot - 2C is skew-symmetric (seed 001 §5.8.1) and C qd equals
    `coriolis`.

    Planar 2R of `coriolis` at q2 = 90 deg, qd = (1, 0): the seed 001 §5.8.3
    form with p3 = m2 l1 lc2 = 1 gives C = [[0, -1], [1, 0]].

    >>> from app.arm.robot import Link, Robot
    >>> r = Robot("2r", (Link(a=1.0), Link(a=1.0, m=1.0)))
    >>> coriolis_matrix(r, [0.0, np.pi / 2], [1.0, 0.0]).round(6).tolist()
    [[0.0, -1.0], [1.0, 0.0]]
    """
    n = robot.n
    q = np.asarray(q, dtype=float).reshape(n)
    qd = np.asarray(qd, dtype=float).reshape(n)
    dM = np.empty((n, n, n))  # dM[i] = dM/dq_i
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        dM[i] = (mass_matrix(robot, q + e) - mass_matrix(robot, q - e)) / (2.0 * h)
    t1 = np.einsum("ikj,i->kj", dM, qd)  # sum_i dM_kj/dq_i qd_i
    t2 = np.einsum("jki,i->kj", dM, qd)  # sum_i dM_ki/dq_j qd_i
    t3 = np.einsum("kij,i->kj", dM, qd)  # sum_i dM_ij/dq_k qd_i
    return 0.5 * (t1 + t2 - t3)


def kinetic_energy(robot: Robot, q: np.ndarray, qd: np.ndarray) -> float:
    """K = 1/2 qd^T M(q) qd [J], seed 001 §5.6.1, §5.8.2.

    >>> from app.arm.robot import Robot
    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> round(kinetic_energy(pp, [0, 0], [1.0, 2.0]), 9)   # (5 * 1 + 2 * 4) / 2
    6.5
    """
    qd = np.asarray(qd, dtype=float).reshape(robot.n)
    return float(0.5 * qd @ mass_matrix(robot, q) @ qd)


def com_positions(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(n, 3) centres of mass r_s,i = r_i + R_0_i s_i of the links in K_0 [m] (Fig. 4.7).

    >>> from app.arm.robot import Robot
    >>> com_positions(Robot.from_dh([[0, 0, 1.0, 0]]), [np.pi / 2]).round(6).tolist()
    [[0.0, 0.5, 0.0]]
    """
    T = frames(robot, np.asarray(q, dtype=float).reshape(robot.n))   # T_0_i, (3.3)
    return np.array([T_i[:3, 3] + T_i[:3, :3] @ lk.s for T_i, lk in zip(T[1:], robot.links,
                                                                        strict=True)])


def potential_energy(robot: Robot, q: np.ndarray, g: float | None = None) -> float:
    """P(q) = -sum_i m_i g_vec^T r_s,i [J], seed 001 §5.6.1, zero at the origin of K_0.

    g_vec = robot.gravity_0 (scaled to ``g`` if given); dP/dq = G(q) (`gravity`).

    Seed 001 §5.7.1: PP Cartesian robot, P = g (m1 + m2) q1.

    >>> from app.arm.robot import Robot
    >>> pp = Robot.from_dh([[0, 0, 0, -np.pi / 2], [0, 0, 0, 0]], kinds="PP", masses=[3, 2])
    >>> round(potential_energy(pp, [0.5, 0.3]), 9)
    24.525
    """
    c = _consts(robot)
    g_mag = robot.g if g is None else float(g)
    up = np.array(c.up)
    masses = np.array([lk.m for lk in robot.links])
    return float(g_mag * masses @ (com_positions(robot, q) @ up))
