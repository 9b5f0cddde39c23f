"""rr-sphere: two perpendicular revolute axes, the first two joints of an industrial arm
(seed 000 Fig. 3.5).

Units: SI throughout (m, kg, kg m^2, rad, s).

Source: seed 000 §3.4, Fig. 3.5 "Robot with two axes with perpendicular axes
(RR-sphere), q1 = theta1, q2 = theta2 joint variables, a1, a2, d1, d2, alpha1,
alpha2 constant". The seed prints no table (the figure is missing); we choose,
as LABS.md §5 asks, alpha1 = 90 deg:

    link  theta   d          a          alpha
    1     q1      d1 = 0.50  0          +90 deg
    2     q2      0          a2 = 0.50  0

K_0 sits on the floor with z_0 up (gravity along -z_0); the shoulder K_1 is
d1 above it, where the horizontal axis z_1 of joint 2 crosses z_0. So the TCP
lies on the sphere of radius a2 about the shoulder,
p = (0, 0, d1) + a2 (cos q2 cos q1, cos q2 sin q1, sin q2): q1 is the azimuth,
q2 the elevation. The sizes match the shoulder and upper arm of the
articulated-6r (d1 = 0.5 m); the joint ranges are its first two.

Masses and inertias are chosen (the seed gives none): a 6 kg steel column of
radius 70 mm from the floor to the shoulder (link 1; in K_1 the column runs
along y_1 = z_0, its centre d1/2 below the shoulder: s_1 = (0, -d1/2, 0)) and a
uniform 2 kg arm of radius 25 mm and length a2 along x_2 (s_2 = (-a2/2, 0, 0)).
No joint friction.

>>> r = make()
>>> r.kinds, [round(np.degrees(lk.alpha)) for lk in r.links]
('RR', [90, 0])
>>> from app.arm.dh import fkine
>>> fkine(r, np.radians([90.0, 0.0]))[:3, 3].round(12).tolist()   # q1 turns the arm to y_0
[0.0, 0.5, 0.5]
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["D1", "A2", "make"]

D1 = 0.50   # floor to the shoulder (the crossing of z_0 and z_1) [m]
A2 = 0.50   # shoulder to TCP, the radius of the sphere [m]


def _cylinder(m: float, r: float, h: float, axis: int) -> np.ndarray:
    """(3, 3) inertia of a solid cylinder (mass m, radius r, length h) about its centre."""
    inertia = np.full(3, m * (3.0 * r**2 + h**2) / 12.0)
    inertia[axis] = 0.5 * m * r**2
    return np.diag(inertia)


def make() -> Robot:
    """The RR-sphere of seed 000 Fig. 3.5 with alpha1 = 90 deg (numbers above)."""
    deg = np.pi / 180.0
    links = (
        Link(kind="R", theta=0.0, d=D1, a=0.0, alpha=np.pi / 2, m=6.0, s=(0.0, -D1 / 2.0, 0.0),
             I=_cylinder(6.0, 0.07, D1, axis=1), fd=0.0, q_min=-170 * deg, q_max=170 * deg,
             name="column"),
        Link(kind="R", theta=0.0, d=0.0, a=A2, alpha=0.0, m=2.0, s=(-A2 / 2.0, 0.0, 0.0),
             I=_cylinder(2.0, 0.025, A2, axis=0), fd=0.0, q_min=-45 * deg, q_max=225 * deg,
             name="arm"),
    )
    poses = {
        "home": np.radians([30.0, 45.0]),
        "horizontal": np.radians([0.0, 0.0]),   # arm along x_0, largest gravity torque
        "upright": np.radians([0.0, 90.0]),     # TCP on z_0: joint 1 cannot move it (singular)
    }
    return Robot(
        name="rr-sphere",
        links=links,
        poses=poses,
        title="RR-sphere: two perpendicular revolute axes",
        source=("seed 000 §3.4 Fig. 3.5 (no table printed; alpha1 = 90 deg chosen, d1 = 0.5 m, "
                "a2 = 0.5 m). Masses chosen: column 6 kg, 0.5 m arm 2 kg."),
    )
