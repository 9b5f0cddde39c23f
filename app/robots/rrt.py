"""rrt: two revolute joints and one prismatic joint ("RRT", seed 000 Fig. 3.6).

Units: SI throughout (m, kg, kg m^2, rad, s; N s/m for the prismatic friction).

Source: seed 000 §3.4, Fig. 3.6 and its DH table

    joint  theta / deg   d      a   alpha / deg
    1      180           -h1    0   +90
    2      -90           0      0   +90
    3      0             d*     0   0        (prismatic: d_3 = q_3)

Choice: the table's theta column is the drawn pose, not a constant offset.
§3.3.3 defines the joint variable as q_i = theta_i, so the DH angle offsets
are 0 and the figure pose is the named pose ``"fig-3.6"`` =
(180 deg, -90 deg, d*), with d* = 0.5 m. In that pose the telescopic boom
(z_2) points along +x_0.

Mounting: d_1 = -h_1 puts the shoulder K_1 a height h_1 from K_0 against
z_0. We read Fig. 3.6 (not reproduced in the text) as K_0 on the floor with
z_0 pointing down (§3.3.1 notes that the sign of d_i follows z_{i-1}), so
T_w_0 = Rx(180 deg): gravity is +g along z_0 and the shoulder is h_1 = 0.5 m
above the floor. At q = 0 the boom points straight up.

Masses and inertias are chosen (the seed gives none): a steel column
(link 1, 8 kg, cylinder r = 80 mm from the floor to the shoulder), a
shoulder housing (link 2, 3 kg, 0.16 m cube centred on the shoulder) and a
0.8 m aluminium boom (link 3, 2 kg, cylinder r = 30 mm) whose tip is K_3, so
its centre of mass is s_3 = (0, 0, -0.4) in K_3.

>>> r = make()
>>> r.kinds, r.gravity_0.round(2).tolist()
('RRP', [0.0, 0.0, 9.81])
>>> r.pose("fig-3.6").round(4).tolist()
[3.1416, -1.5708, 0.5]
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["H1", "D_STAR", "BOOM", "make"]

H1 = 0.5       # shoulder height h_1 [m]
D_STAR = 0.5   # d* of the figure [m]
BOOM = 0.8     # boom length, its tip is K_3 [m]


def _cylinder(m: float, r: float, h: float, axis: int) -> np.ndarray:
    """(3, 3) inertia of a solid cylinder (mass m, radius r, height h) about its centre."""
    inertia = np.full(3, m * (3.0 * r**2 + h**2) / 12.0)
    inertia[axis] = 0.5 * m * r**2
    return np.diag(inertia)


def make() -> Robot:
    """The RRT robot of seed 000 Fig. 3.6 (offsets 0, figure pose as a named pose)."""
    m1, m2, m3 = 8.0, 3.0, 2.0
    box = m2 * (2 * 0.16**2) / 12.0
    links = (
        # Column from K_0 to K_1; in K_1 the column runs along y_1 (= z_0 at q_1 = 0),
        # its centre halfway back to K_0: s_1 = (0, h1/2, 0).
        Link(kind="R", theta=0.0, d=-H1, a=0.0, alpha=np.pi / 2, m=m1,
             s=(0.0, H1 / 2.0, 0.0), I=_cylinder(m1, 0.08, H1, axis=1), fd=0.5,
             q_min=np.radians(-200.0), q_max=np.radians(200.0), name="column"),
        Link(kind="R", theta=0.0, d=0.0, a=0.0, alpha=np.pi / 2, m=m2,
             s=(0.0, 0.0, 0.0), I=np.diag([box, box, box]), fd=0.5,
             q_min=np.radians(-180.0), q_max=np.radians(0.0), name="shoulder"),
        Link(kind="P", theta=0.0, d=0.0, a=0.0, alpha=0.0, m=m3,
             s=(0.0, 0.0, -BOOM / 2.0), I=_cylinder(m3, 0.03, BOOM, axis=2), fd=5.0,
             q_min=0.2, q_max=0.8, name="boom"),
    )
    T_w_0 = np.diag([1.0, -1.0, -1.0, 1.0])  # Rx(180 deg): z_0 points down, K_0 on the floor
    poses = {
        "home": np.array([np.pi, -np.pi / 2, 0.4]),
        "fig-3.6": np.array([np.pi, -np.pi / 2, D_STAR]),   # seed 000 Fig. 3.6 table
        "upright": np.array([np.pi, 0.0, 0.3]),             # boom vertical
    }
    return Robot(
        name="rrt",
        links=links,
        poses=poses,
        T_w_0=T_w_0,
        title="RRT robot: two revolute joints and a telescopic boom",
        source=("seed 000 §3.4 Fig. 3.6 DH table (theta column = pose fig-3.6, offsets 0); "
                "h1 = 0.5 m, d* = 0.5 m; z_0 read as pointing down (K_0 on the floor). "
                "Masses chosen: column 8 kg, shoulder 3 kg, 0.8 m boom 2 kg."),
    )
