"""flexible-link: one revolute link driven through a torsional spring (flexible joint).

Units: SI throughout (m, kg, kg m^2, rad, s, N m/rad).

Source: seed 001 §8.3.3 (single-link flexible-joint robot, feedback
linearization) and §7.7 (flexible transmission):

    I qdd_1 + M g l sin(q_1) + k (q_1 - q_2) = 0
    J qdd_2 + k (q_2 - q_1)                  = u

q_1 is the LINK angle (it carries the gravity term) and q_2 the motor
(rotor) angle reflected through the gear, J = r^2 J_m (§7.7 renames
theta_m <- theta_m / r, J_m <- r^2 J_m). The seed's sentence naming "q_1 and
q_2 the angles of the motor rotor and the link respectively" contradicts its
equations; we follow the equations. I is the link inertia about the joint
axis, M the link mass, l the joint-to-centre-of-mass distance. §7.7 adds
viscous friction B_l (link) and B_m (motor); §8.3.3 has none, so both
default to 0 here.

Frames: the Robot is the rigid link alone (n = 1, DH: theta = q_1, d = 0,
a = L, alpha = 0; K_1 at the link tip, s_1 = (l - L, 0, 0)). M g l sin(q_1)
with q_1 = 0 the stable rest means the link HANGS at q_1 = 0: gravity acts
along +x_0, so T_w_0 = Ry(+90 deg) maps x_0 to world -z (and z_0, the joint
axis, to world +x, horizontal). The pivot is 1.0 m above the floor. The
plant helper adds the rotor J and the spring k from `FLEX`.

Numbers (chosen): a uniform 0.5 m, 2 kg rod (l = 0.25 m, radius 20 mm):
I = I_zz,COM + M l^2 = 0.16687 kg m^2, M g l = 4.905 N m; J = 0.1 kg m^2
(e.g. J_m = 1e-5 kg m^2 through r = 100), k = 20 N m/rad: the locked-rotor
link oscillation sqrt(k / I) ~ 11 rad/s (1.7 Hz) and the free mode
sqrt(k (1/I + 1/J)) ~ 17.9 rad/s (2.8 Hz) sit where a lecture demo can
see them.

>>> FLEX.Mgl, round(FLEX.I, 5)
(4.905, 0.16687)
>>> r = make()
>>> r.n, r.gravity_0.round(2).tolist()
(1, [9.81, 0.0, 0.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["FlexibleJointParams", "FLEX", "HOUSING_Z", "LENGTH", "MASS", "L_COM", "PIVOT_HEIGHT",
           "RADIUS", "ROTOR_Z", "SPRING_RADIUS", "SPRING_Z", "STAND_Z", "make"]

LENGTH = 0.5    # link length L, pivot to K_1 [m]
MASS = 2.0      # link mass M [kg]
L_COM = 0.25    # pivot to centre of mass l [m]
RADIUS = 0.02   # rod radius [m]
G = 9.81        # [m/s^2]
PIVOT_HEIGHT = 1.0  # [m]

# How the joint is drawn, along its axis z_0 from the link (z = 0) backwards [m]: the spring
# (link end, rotor end), the rotor disc, the motor housing and the stand behind it (the
# chain motor - gear - spring - link of seed 001 §7.7; only the drawing, not the model).
SPRING_Z = (-0.03, -0.12)
SPRING_RADIUS = 0.035
ROTOR_Z = -0.13
HOUSING_Z = (-0.29, -0.145)
STAND_Z = -0.315

_I_COM_ZZ = MASS * (3.0 * RADIUS**2 + LENGTH**2) / 12.0   # about the COM, joint-parallel


@dataclass(frozen=True)
class FlexibleJointParams:
    """Seed 001 §8.3.3 / §7.7 parameters of the single-link flexible joint.

    I:   link inertia about the joint axis [kg m^2]
    J:   rotor inertia reflected to the link side, r^2 J_m [kg m^2]
    k:   joint (torsional spring) stiffness [N m/rad]
    m:   link mass M [kg];  l: pivot to centre of mass [m];  g [m/s^2]
    B_l, B_m: viscous friction of link and (reflected) motor [N m s/rad] (§7.7)
    """

    I: float
    J: float
    k: float
    m: float
    l: float
    g: float = G
    B_l: float = 0.0
    B_m: float = 0.0

    @property
    def Mgl(self) -> float:
        """M g l of seed 001 §8.3.3 [N m]."""
        return self.m * self.g * self.l


FLEX = FlexibleJointParams(I=_I_COM_ZZ + MASS * L_COM**2, J=0.1, k=20.0, m=MASS, l=L_COM)


def make() -> Robot:
    """The rigid link of seed 001 §8.3.3, hanging at q_1 = 0 (rotor and spring in `FLEX`)."""
    inertia = np.diag([0.5 * MASS * RADIUS**2, _I_COM_ZZ, _I_COM_ZZ])  # cylinder along x_1
    link = Link(kind="R", theta=0.0, d=0.0, a=LENGTH, alpha=0.0, m=MASS,
                s=(L_COM - LENGTH, 0.0, 0.0), I=inertia, fd=FLEX.B_l,
                q_min=-np.pi, q_max=np.pi, name="link")
    # Ry(+90 deg): x_0 -> world -z, z_0 -> world +x; gravity_0 = (+g, 0, 0).
    T_w_0 = np.array([[0.0, 0.0, 1.0, 0.0],
                      [0.0, 1.0, 0.0, 0.0],
                      [-1.0, 0.0, 0.0, PIVOT_HEIGHT],
                      [0.0, 0.0, 0.0, 1.0]])
    poses = {
        "home": np.array([0.0]),               # hanging, stable
        "horizontal": np.array([np.pi / 2]),   # maximum gravity torque M g l
    }
    return Robot(
        name="flexible-link",
        links=(link,),
        poses=poses,
        T_w_0=T_w_0,
        g=G,
        title="Single link with a flexible joint (link side)",
        source=("seed 001 §8.3.3 and §7.7: I qdd1 + Mgl sin q1 + k (q1 - q2) = 0, "
                "J qdd2 + k (q2 - q1) = u; q1 = 0 hangs down. Numbers chosen: uniform "
                "0.5 m / 2 kg rod, J = 0.1 kg m^2, k = 20 N m/rad (see FLEX)."),
    )
