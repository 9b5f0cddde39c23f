"""cylindrical-3: the 3-link cylindrical manipulator (RPP) of seed 001 §2.2.3.

Units: SI throughout (m, kg, kg m^2, rad, s; N s/m for prismatic friction).

Source: seed 001 §2.2.3, DH table of the cylindrical manipulator

    link  theta     d     a   alpha
    1     theta_1   d_1   0   0          (revolute, d_1 constant)
    2     0         d_2   0   -pi/2      (prismatic: vertical lift)
    3     0         d_3   0   0          (prismatic: radial reach)

and A_1, A_2, A_3 printed there, T_3^0 = A_1 A_2 A_3. With K_0 on the floor
(z_0 up, gravity along -z_0) K_1 is d_1 = 0.2 m above the floor on the column
axis, the carriage K_2 rides d_2 higher, and the arm slides d_3 along the
horizontal z_2 (= y_1).

Masses and inertias are chosen (the seed gives none): a 10 kg steel column
(cylinder r = 60 mm, 1.1 m tall, from the floor), a 4 kg carriage (0.15 m
cube centred on K_2) and a 2 kg, 0.9 m arm (cylinder r = 30 mm) whose tip is
K_3, so s_3 = (0, 0, -0.45) in K_3.

>>> r = make()
>>> r.kinds, r.links[1].alpha == -np.pi / 2
('RPP', True)
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["D1", "COLUMN", "ARM", "make"]

D1 = 0.2       # d_1, floor to K_1 [m]
COLUMN = 1.1   # column height [m]
ARM = 0.9      # radial arm length, its tip is K_3 [m]


def _cylinder_z(m: float, r: float, h: float) -> np.ndarray:
    """(3, 3) inertia of a solid cylinder along z about its centre [kg m^2]."""
    t = m * (3.0 * r**2 + h**2) / 12.0
    return np.diag([t, t, 0.5 * m * r**2])


def make() -> Robot:
    """The cylindrical RPP arm of seed 001 §2.2.3."""
    m1, m2, m3 = 10.0, 4.0, 2.0
    box = m2 * (2 * 0.15**2) / 12.0
    links = (
        # Column centre at COLUMN/2 above the floor = COLUMN/2 - d_1 above K_1 (z_1 = z_0).
        Link(kind="R", theta=0.0, d=D1, a=0.0, alpha=0.0, m=m1,
             s=(0.0, 0.0, COLUMN / 2.0 - D1), I=_cylinder_z(m1, 0.06, COLUMN), fd=0.5,
             q_min=-np.pi, q_max=np.pi, name="column"),
        Link(kind="P", theta=0.0, d=0.0, a=0.0, alpha=-np.pi / 2, m=m2,
             s=(0.0, 0.0, 0.0), I=np.diag([box, box, box]), fd=20.0,
             q_min=0.1, q_max=0.8, name="carriage"),
        Link(kind="P", theta=0.0, d=0.0, a=0.0, alpha=0.0, m=m3,
             s=(0.0, 0.0, -ARM / 2.0), I=_cylinder_z(m3, 0.03, ARM), fd=10.0,
             q_min=0.3, q_max=0.8, name="arm"),
    )
    poses = {
        "home": np.array([0.0, 0.4, 0.5]),
        "low-reach": np.array([np.pi / 2, 0.1, 0.8]),
        "high-tucked": np.array([-np.pi / 2, 0.8, 0.3]),
    }
    return Robot(
        name="cylindrical-3",
        links=links,
        poses=poses,
        title="Cylindrical manipulator (RPP)",
        source=("seed 001 §2.2.3 DH table and A_1, A_2, A_3 (d1 = 0.2 m). Masses chosen: "
                "column 10 kg, carriage 4 kg, 0.9 m radial arm 2 kg."),
    )
