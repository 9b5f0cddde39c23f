"""articulated-6r: anthropomorphic arm with spherical wrist and the Reis RV6 drive train.

Units: SI throughout (m, kg, kg m^2, rad, s; motor side: N m, V, N m/V).

Kinematics: seed 001 §2.3.2 (kinematic decoupling), anthropomorphic arm
a_1 = 0, alpha_1 = pi/2, d_1; link 2 a_2, alpha_2 = 0; link 3 theta offset
+pi/2, alpha_3 = pi/2; spherical wrist alpha_4 = -alpha_5 = -pi/2 and d_6 to
the flange. Correction: the seed lists "a = 0" for link 3 and also
"d_4 = 0" for the wrist, yet uses an elbow-to-wrist length a_3 in its elbow
law cos(theta_3) = (r^2 + s^2 - a_2^2 - a_3^2) / (2 a_2 a_3). With
alpha_3 = pi/2 the forearm lies along z_3, so a DH chain can only carry the
forearm as d_4 (along z_3 into the wrist centre K_4 = K_5); we use d_4 =
forearm length (the seed's a_3) and a_3 = 0. In this table q_3 is measured
from the stretched arm: q = 0 is upper arm and forearm in one horizontal
line (the elbow singularity).

    link  theta          d          a          alpha
    1     q1             d1 = 0.50  0          +pi/2
    2     q2             0          a2 = 0.45  0
    3     q3 + pi/2      0          0          +pi/2
    4     q4             d4 = 0.45  0          -pi/2
    5     q5             0          0          +pi/2
    6     q6             d6 = 0.10  0          0

RV6-like sizes (Reis RV6, seed 000 Fig. 3.7: roughly 0.5 m shoulder height,
0.45 m upper arm and forearm, 0.1 m wrist-to-flange).

Drive: seed 000 §4.2.2, the Reis RV6 gear matrices, exactly as printed:
S_G = diag(160, 160, 160, 33.25, [[15, -15], [0, 15]]), T_G = (S_G^T)^-1 with
T_G[5, 4] = T_G[5, 5] = 1/15 (the differential wrist gear of Fig. 4.12: motor
6 drives joints 5 and 6). Motors (chosen, the seed gives none): brushless AC
servos with a current-controlled amplifier taking +-10 V, seed 000 eq. (4.6)
M_A = K_M U_S: axes 1-3 ~1 kW class (K_M = 1.0 N m/V, i.e. 10 N m peak;
J_A = 3e-4 kg m^2 incl. the gear input), axes 4-6 ~200 W class
(K_M = 0.3 N m/V, J_A = 1e-4 kg m^2). Motor friction M_R = F_v Omega +
F_c sign(Omega) (eq. 4.7), F_v and F_c of the order of the Puma 560's
measured motor friction (Corke & Armstrong-Helouvry 1994), halved for these
newer motors. Joint friction is modelled on the motor side only (seed 000
§4.2.2: gear losses are attributed to M_R), so every ``Link.fd`` is 0.

Link masses and inertias: the Puma 560 data of Armstrong, Khatib & Burdick
(1986) as consolidated by Corke & Armstrong-Helouvry (1994, "A search for
consensus among model parameters reported for the PUMA 560 robot", the
values in Corke's Robotics Toolbox ``Puma560``), adapted to these frames:
- link 1: the Puma gives m_1 = 0 and I_1 = diag(0, 0.35, 0), which is not a
  body (0 + 0 < 0.35 violates the triangle inequality; MuJoCo rejects it). We
  keep I_yy = 0.35 kg m^2 about the joint-1 axis (y_1 = z_0 here as in the
  Puma) and make the waist a 12 kg body on the axis, 0.1 m below the
  shoulder, with I_xx = I_zz = 0.42 kg m^2 (a 0.24 m radius, 0.5 m tall
  cylinder). None of this changes the arm's dynamics: a body on the joint-1
  axis only contributes I_yy to M_11.
- link 2: m_2 = 17.4 kg, I_2 = diag(0.13, 0.524, 0.539) (same frame as the
  Puma's K_2); the centre of mass (-0.3638, 0.006, 0.2275) loses its
  y/z offsets (our arm has no shoulder offset) and x is scaled by
  a_2 / 0.4318: s_2 = (-0.3791, 0, 0).
- link 3: m_3 = 4.8 kg; the Puma's I_3 = diag(0.066, 0.086, 0.0125) violates
  the triangle inequality (0.066 + 0.0125 < 0.086). We raise I_zz (about the
  forearm axis) to 0.025 kg m^2 (a 0.1 m radius forearm; the smallest
  realisable value is 0.020). Axes map one to one (z_3 along the forearm,
  y_3 along the elbow axis in both); s_3 = (0, 0, 0.070 * d_4 / 0.4318).
- link 4: m_4 = 0.82 kg, I_4 = diag(1.8e-3, 1.3e-3, 1.8e-3); our
  alpha_4 = -pi/2 (Puma +pi/2) flips y_4, so s_4 = (0, -0.019, 0).
- link 5: m_5 = 0.34 kg, I_5 = diag(0.3e-3, 0.4e-3, 0.3e-3), s_5 = 0.
- link 6: m_6 = 0.09 kg, I_6 = diag(0.15e-3, 0.15e-3, 0.04e-3), its centre
  of mass 0.032 m beyond the wrist centre; K_6 is the flange d_6 further:
  s_6 = (0, 0, 0.032 - d_6).

>>> r = make()
>>> r.kinds, r.drive.S_G[4].tolist()
('RRRRRR', [0.0, 0.0, 0.0, 0.0, 15.0, -15.0])
>>> (r.drive.T_G[5, 4], r.drive.T_G[5, 5]) == (1 / 15, 1 / 15)
True
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Drive, Link, Robot

__all__ = ["D1", "A2", "D4", "D6", "S_G", "T_G_PRINTED", "make", "rv6_drive"]

D1 = 0.50   # floor mounting surface to shoulder axis [m]
A2 = 0.45   # upper arm [m]
D4 = 0.45   # forearm, elbow to wrist centre [m]
D6 = 0.10   # wrist centre to flange [m]

# Seed 000 §4.2.2, Reis RV6: tau = S_G M_L (4.9) ...
S_G = np.array([
    [160.0, 0, 0, 0, 0, 0],
    [0, 160.0, 0, 0, 0, 0],
    [0, 0, 160.0, 0, 0, 0],
    [0, 0, 0, 33.25, 0, 0],
    [0, 0, 0, 0, 15.0, -15.0],
    [0, 0, 0, 0, 0, 15.0],
])
# ... and qd = T_G Omega (4.8), as printed in the seed (T_G = (S_G^T)^-1, 4.11).
T_G_PRINTED = np.array([
    [1 / 160, 0, 0, 0, 0, 0],
    [0, 1 / 160, 0, 0, 0, 0],
    [0, 0, 1 / 160, 0, 0, 0],
    [0, 0, 0, 1 / 33.25, 0, 0],
    [0, 0, 0, 0, 1 / 15, 0],
    [0, 0, 0, 0, 1 / 15, 1 / 15],
])

_PUMA_A2 = 0.4318   # Puma 560 upper arm / forearm, for scaling centre-of-mass offsets [m]


def rv6_drive() -> Drive:
    """The Reis RV6 gear train of seed 000 §4.2.2 with the motors described above."""
    return Drive(
        K_M=[1.0, 1.0, 1.0, 0.3, 0.3, 0.3],              # N m / V (eq. 4.6)
        J_A=[3e-4, 3e-4, 3e-4, 1e-4, 1e-4, 1e-4],        # kg m^2 (eq. 4.7)
        S_G=S_G,
        F_v=[7e-4, 4e-4, 7e-4, 4e-5, 4e-5, 2e-5],        # N m s / rad at the motor
        F_c=[0.2, 0.05, 0.06, 6e-3, 5e-3, 3e-3],         # N m at the motor
        U_max=[10.0] * 6,                                # V
    )


def make() -> Robot:
    """The 6R arm of seed 001 §2.3.2 with Puma-560-derived inertia and the RV6 drive."""
    deg = np.pi / 180.0
    dh = (  # theta offset, d, a, alpha
        (0.0, D1, 0.0, np.pi / 2),
        (0.0, 0.0, A2, 0.0),
        (np.pi / 2, 0.0, 0.0, np.pi / 2),
        (0.0, D4, 0.0, -np.pi / 2),
        (0.0, 0.0, 0.0, np.pi / 2),
        (0.0, D6, 0.0, 0.0),
    )
    inertial = (  # m, s, diag(I)
        (12.0, (0.0, -0.1, 0.0), (0.42, 0.35, 0.42)),
        (17.4, (-0.3638 * A2 / _PUMA_A2, 0.0, 0.0), (0.13, 0.524, 0.539)),
        (4.8, (0.0, 0.0, 0.070 * D4 / _PUMA_A2), (0.066, 0.086, 0.025)),
        (0.82, (0.0, -0.019, 0.0), (1.8e-3, 1.3e-3, 1.8e-3)),
        (0.34, (0.0, 0.0, 0.0), (0.3e-3, 0.4e-3, 0.3e-3)),
        (0.09, (0.0, 0.0, 0.032 - D6), (0.15e-3, 0.15e-3, 0.04e-3)),
    )
    limits = ((-170, 170), (-45, 225), (-225, 45), (-180, 180), (-120, 120), (-270, 270))
    names = ("waist", "upper arm", "forearm", "wrist roll", "wrist pitch", "flange")
    links = tuple(
        Link(kind="R", theta=th, d=d, a=a, alpha=al, m=m, s=s, I=np.diag(inertia), fd=0.0,
             q_min=lo * deg, q_max=hi * deg, name=name)
        for (th, d, a, al), (m, s, inertia), (lo, hi), name
        in zip(dh, inertial, limits, names, strict=True)
    )
    poses = {
        # upper arm up, forearm forward, tool pointing down (q5 = -90 deg)
        "home": np.radians([0.0, 90.0, -90.0, 0.0, -90.0, 0.0]),
        # non-singular: elbow bent, wrist bent, wrist centre off the joint-1 axis
        "ready": np.radians([20.0, 60.0, -100.0, 30.0, -50.0, 10.0]),
        # arm straight up: elbow, shoulder and wrist singular at once
        "stretched": np.radians([0.0, 90.0, 0.0, 0.0, 0.0, 0.0]),
        # shoulder singularity only: wrist centre on z_0 (a2 cos q2 + d4 cos(q2 + q3) = 0
        # with a2 = d4), elbow and wrist bent (seed 001 §2.3.2 figure)
        "shoulder": np.radians([0.0, 120.0, -60.0, 0.0, -60.0, 0.0]),
    }
    return Robot(
        name="articulated-6r",
        links=links,
        drive=rv6_drive(),
        poses=poses,
        title="Articulated 6R arm with spherical wrist (RV6-like, Reis RV6 gears)",
        source=("seed 001 §2.3.2 DH (forearm carried as d4, see module doc); seed 000 "
                "§4.2.2 Reis RV6 S_G/T_G; link inertia: Puma 560 (Armstrong, Khatib & "
                "Burdick 1986; Corke & Armstrong-Helouvry 1994) adapted, links 1 and 3 "
                "made realisable; motor data chosen (1 kW / 200 W AC servos)."),
    )
