"""planar-2r: two parallel revolute axes, moving in a vertical plane.

Units: SI throughout (m, kg, kg m^2, rad, s).

Sources
- Kinematics: seed 000 §3.4, Fig. 3.4 and its DH table (a_1 = h_1, a_2 = h_2,
  d = alpha = 0); the table's theta column (0, -90 deg) is the drawn pose, kept
  as the named pose ``"fig-3.4"`` (the joint variables are q_i = theta_i,
  §3.3.3, so the DH angle offsets are 0).
- Dynamics: the planar elbow manipulator of seed 001 §1.4.4 and §5.7.2
  (DH: theta = q_i, d = 0, a = l_i, alpha = 0), whose potential energy
  P_1 = m_1 g l_c1 sin q_1 puts gravity along -y_0. The base frame is
  therefore mounted with T_w_0 = Rx(+90 deg): y_0 points up (world +z), and
  the arm moves in the world x-z plane. K_0 sits 1.0 m above the floor so the
  hanging arm (0.9 m reach) clears it.
- Masses and inertias are chosen, not measured: a small lab arm of two
  uniform aluminium-tube-like rods, h_1 = 0.5 m, m_1 = 2.0 kg and
  h_2 = 0.4 m, m_2 = 1.5 kg, modelled as solid cylinders of radius 25 mm
  (the radius keeps the inertia tensor physically realisable; a thin rod
  would have zero inertia about its own axis). Centre of mass in the middle
  of each rod: in DH frame K_i (at the END of link i) s_i = (-a_i/2, 0, 0).
- No joint friction (fd = 0), so the robot is exactly seed 001's model; a lab
  adds friction with ``robot.with_link(i, fd=...)``.

The map to seed 001's minimal parameters p_1..p_5 is `elbow_parameters`.

>>> r = make()
>>> r.n, r.kinds, r.gravity_0.round(2).tolist()
(2, 'RR', [0.0, -9.81, 0.0])
>>> r.pose("fig-3.4").round(4).tolist()
[0.0, -1.5708]
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["H1", "H2", "M1", "M2", "RADIUS", "make", "elbow_parameters"]

H1 = 0.5  # a_1 = h_1 = l_1 [m]
H2 = 0.4  # a_2 = h_2 = l_2 [m]
M1 = 2.0  # [kg]
M2 = 1.5  # [kg]
RADIUS = 0.025  # rod (cylinder) radius [m]
BASE_HEIGHT = 1.0  # K_0 above the floor [m]


def _rod_along_x(m: float, length: float, radius: float) -> np.ndarray:
    """(3, 3) inertia of a solid cylinder along x about its centre [kg m^2]."""
    axial = 0.5 * m * radius**2
    transverse = m * (3.0 * radius**2 + length**2) / 12.0
    return np.diag([axial, transverse, transverse])


def make() -> Robot:
    """The planar elbow arm (seed 000 Fig. 3.4 / seed 001 §5.7.2), vertical plane."""
    links = tuple(
        Link(kind="R", theta=0.0, d=0.0, a=a, alpha=0.0, m=m, s=(-a / 2.0, 0.0, 0.0),
             I=_rod_along_x(m, a, RADIUS), fd=0.0, q_min=-lim, q_max=lim, name=name)
        for name, a, m, lim in (("upper arm", H1, M1, np.pi),
                                ("forearm", H2, M2, np.radians(160.0)))
    )
    # Rx(+90 deg): y_0 -> world +z, so gravity (0, 0, -g)_world = (0, -g, 0)_0.
    T_w_0 = np.array([[1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, -1.0, 0.0],
                      [0.0, 1.0, 0.0, BASE_HEIGHT],
                      [0.0, 0.0, 0.0, 1.0]])
    poses = {
        "home": np.radians([-45.0, 90.0]),      # elbow bent, away from singularities
        "fig-3.4": np.radians([0.0, -90.0]),    # seed 000 Fig. 3.4 table
        "hanging": np.radians([-90.0, 0.0]),    # stable rest under gravity (singular, q2 = 0)
        "stretched": np.radians([0.0, 0.0]),    # horizontal, singular (q2 = 0)
    }
    return Robot(
        name="planar-2r",
        links=links,
        poses=poses,
        T_w_0=T_w_0,
        title="Planar elbow arm (RR) in a vertical plane",
        source=("seed 000 §3.4 Fig. 3.4 (DH table, pose fig-3.4); seed 001 §1.4.4, "
                "§5.7.2, §5.8.3 (planar elbow dynamics, gravity along -y_0, p_1..p_5). "
                "Masses/inertias chosen: uniform cylinders h1 = 0.5 m / 2.0 kg, "
                "h2 = 0.4 m / 1.5 kg, radius 25 mm."),
    )


def elbow_parameters(robot: Robot, *, with_g: bool = False) -> np.ndarray:
    """(5,) seed 001's planar-elbow parameters p_1..p_5 from a 2R robot's links.

    Seed 001 §5.7.2 (kinetic energy d_11, d_12, d_22 and potential energy) and
    §1.4.4 (equations of motion) give, with l_1 = a_1, l_ci = distance from
    joint i's axis to the centre of mass of link i and I_i = inertia of link
    i about the axis through its centre of mass parallel to the joint axes
    (the zz entry of ``link.I``):

        p_1 = m_1 l_c1^2 + m_2 l_1^2 + I_1        [kg m^2]
        p_2 = m_2 l_c2^2 + I_2                    [kg m^2]
        p_3 = m_2 l_1 l_c2                        [kg m^2]
        p_4 = m_1 l_c1 + m_2 l_1                  [kg m]
        p_5 = m_2 l_c2                            [kg m]

    so that D(q) = [[p1 + p2 + 2 p3 cos q2, p2 + p3 cos q2], [p2 + p3 cos q2, p2]],
    C(q, qd) qd = p3 sin q2 [[-qd2, -qd2 - qd1], [qd1, 0]] qd and
    G(q) = g [p4 cos q1 + p5 cos(q1 + q2), p5 cos(q1 + q2)] (§1.4.4).

    Seed 001 §5.8.3 folds g into the last two: p_4 = (m_1 l_c1 + m_2 l_1) g,
    p_5 = m_2 l_c2 g, G = [p4 cos q1 + p5 cos(q1 + q2), p5 cos(q1 + q2)];
    ``with_g=True`` returns that variant (using ``robot.g``). Note §5.8.3
    prints D_22 = p_3: a typo for p_2 (d_22 = m_2 l_c2^2 + I_2 in §5.7.2).

    Requires: two revolute links with alpha = 0 and theta offset 0 (the seed's
    q), and centres of mass on the link lines (s_y = 0), else ValueError.
    Works on any such robot, e.g. with a payload (`Robot.with_payload`).

    Worked example, the catalogue arm: l_c1 = 0.25, l_c2 = 0.2, l_1 = 0.5,
    I_1 = 2 (3 0.025^2 + 0.5^2) / 12, I_2 = 1.5 (3 0.025^2 + 0.4^2) / 12:

    >>> elbow_parameters(make()).round(6).tolist()
    [0.541979, 0.080234, 0.15, 1.25, 0.3]
    >>> elbow_parameters(make(), with_g=True)[3:].round(4).tolist()
    [12.2625, 2.943]
    """
    if robot.n != 2 or robot.kinds != "RR":
        raise ValueError(f"elbow_parameters needs a 2R robot, got {robot.kinds!r}")
    for lk in robot.links:
        if abs(lk.alpha) > 1e-12 or abs(lk.theta) > 1e-12:
            raise ValueError("elbow_parameters needs alpha_i = 0 and theta offsets 0")
        if abs(lk.s[1]) > 1e-12:
            raise ValueError("elbow_parameters needs the centre of mass on x_i (s_y = 0)")
    l1 = robot.links[0].a
    # s_i points from K_i (end of link i) back to the COM; the COM lies at
    # a_i + s_x,i from joint i along the link line.
    lc1 = robot.links[0].a + robot.links[0].s[0]
    lc2 = robot.links[1].a + robot.links[1].s[0]
    m1, m2 = robot.links[0].m, robot.links[1].m
    I1, I2 = robot.links[0].I[2, 2], robot.links[1].I[2, 2]
    p = np.array([
        m1 * lc1**2 + m2 * l1**2 + I1,
        m2 * lc2**2 + I2,
        m2 * l1 * lc2,
        m1 * lc1 + m2 * l1,
        m2 * lc2,
    ])
    if with_g:
        p[3:] *= robot.g
    return p
