"""tr-robot: prismatic joint then revolute joint, the pendulum on a slide of seed 000 App. A.

Units: SI throughout (m, kg, kg m^2, rad, s; N s/m for the prismatic friction).

Source: seed 000 Appendix A, Fig. A1, eqs. (A1)-(A13). Joint 1 slides along
z_0 (p_s1 = (0, 0, q_1), A1); joint 2 turns link 2 about y_0 (omega =
(0, qd_2, 0), A4); the centre of mass of link 2 lies at
p_s2 = (-l_SP2 cos q_2, 0, q_1 + l_SP2 sin q_2) (A2); gravity acts along -x_0
(A5: m_2 (-g, 0, 0)), so x_0 is "up". App. A calls the robot an inverse
pendulum: q_2 = 0 hangs down (b_2 = m_2 l_SP2 g sin q_2, A13), q_2 = pi is
upright.

A DH description that reproduces (A1)-(A4):

    link 1 "P": theta = 0, d = q_1,  a = 0, alpha = -pi/2   (z_1 = +y_0, x_1 = x_0)
    link 2 "R": theta = pi + q_2, d = 0, a = L, alpha = 0

so x_2 = (-cos q_2, 0, sin q_2) in K_0 and K_2 sits at the tip of link 2, a
length L from joint 2; the centre of mass is l_SP2 from the joint:
s_2 = (l_SP2 - L, 0, 0) in K_2. Link 1's centre of mass is on the first axis
(s_1 = 0). The seed's I_zz,2 is about the axis through the centre of mass
perpendicular to the x_0-z_0 plane, i.e. z_2 (= z_1 = y_0); the two other
principal moments (not in the seed: link 2 only turns about z_2) are those of
a solid cylinder of radius 30 mm, so the tensor is realisable.

The world mounting T_w_0 maps x_0 to world +z (up) and z_0 to world +x (the
slide is horizontal); y_0 = -y_world. The slide is 1.0 m above the floor.

Numbers (chosen, not from the seed, which gives none): a 5 kg carriage, a
uniform 0.6 m, 2 kg rod (l_SP2 = 0.3 m), viscous friction F_D1 = 10 N s/m
and F_D2 = 0.05 N m s/rad. `parameters()` returns them by the seed's names;
App. A's closed forms M(q), b(q, qd) (A13) use exactly these.

>>> r = make()
>>> r.kinds, r.gravity_0.round(2).tolist()
('PR', [-9.81, 0.0, 0.0])
>>> parameters()["l_SP2"]
0.3
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["M1", "M2", "L", "L_SP2", "R2", "I_ZZ2", "F_D1", "F_D2", "make", "parameters"]

M1 = 5.0        # carriage (link 1) [kg]
M2 = 2.0        # pendulum rod (link 2) [kg]
L = 0.6         # length of link 2, joint 2 to K_2 [m]
L_SP2 = 0.3     # joint 2 to the centre of mass of link 2 [m]
R2 = 0.03       # rod radius [m]
I_ZZ2 = M2 * (3.0 * R2**2 + L**2) / 12.0   # about the centre of mass, axis z_2 [kg m^2]
F_D1 = 10.0     # viscous friction of the slide [N s/m]
F_D2 = 0.05     # viscous friction of joint 2 [N m s/rad]
SLIDE_HEIGHT = 1.0  # K_0 above the floor [m]


def parameters() -> dict[str, float]:
    """The App. A symbols of this robot: m1, m2, l_SP2, L, I_zz2, F_D1, F_D2 [SI]."""
    return {"m1": M1, "m2": M2, "l_SP2": L_SP2, "L": L, "I_zz2": I_ZZ2,
            "F_D1": F_D1, "F_D2": F_D2}


def make() -> Robot:
    """The TR robot of seed 000 App. A with the numbers of `parameters()`."""
    # Carriage: a 0.2 x 0.2 x 0.1 m box (its inertia never enters, link 1 does not turn).
    carriage = M1 / 12.0 * np.diag([0.2**2 + 0.1**2, 0.2**2 + 0.1**2, 0.2**2 + 0.2**2])
    rod = np.diag([0.5 * M2 * R2**2, I_ZZ2, I_ZZ2])  # cylinder along x_2
    links = (
        Link(kind="P", theta=0.0, d=0.0, a=0.0, alpha=-np.pi / 2, m=M1, s=(0.0, 0.0, 0.0),
             I=carriage, fd=F_D1, q_min=-0.5, q_max=0.5, name="carriage"),
        Link(kind="R", theta=np.pi, d=0.0, a=L, alpha=0.0, m=M2, s=(L_SP2 - L, 0.0, 0.0),
             I=rod, fd=F_D2, q_min=-1.5 * np.pi, q_max=1.5 * np.pi, name="pendulum"),
    )
    # Columns: x_0 -> world +z, y_0 -> world -y, z_0 -> world +x.
    T_w_0 = np.array([[0.0, 0.0, 1.0, 0.0],
                      [0.0, -1.0, 0.0, 0.0],
                      [1.0, 0.0, 0.0, SLIDE_HEIGHT],
                      [0.0, 0.0, 0.0, 1.0]])
    poses = {
        "home": np.array([0.0, 0.0]),              # hanging down, at rest
        "horizontal": np.array([0.0, np.pi / 2]),  # link 2 along +z_0 (slide direction)
        "upright": np.array([0.0, np.pi]),         # inverted pendulum, unstable
    }
    return Robot(
        name="tr-robot",
        links=links,
        poses=poses,
        T_w_0=T_w_0,
        title="TR robot: pendulum on a linear slide (seed 000 App. A)",
        source=("seed 000 App. A, Fig. A1, eqs. (A1)-(A13): prismatic joint along z_0, "
                "revolute joint about y_0, gravity along -x_0. Numbers chosen: m1 = 5 kg, "
                "m2 = 2 kg uniform 0.6 m rod (l_SP2 = 0.3 m, radius 30 mm), "
                "F_D1 = 10 N s/m, F_D2 = 0.05 N m s/rad."),
    )
