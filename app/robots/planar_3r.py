"""planar-3r: three parallel revolute axes, a redundant arm for a planar position task.

Units: SI throughout (m, kg, kg m^2, rad, s).

Source: the planar elbow of seed 000 Fig. 3.4 / seed 001 §1.4 with a third
link, the redundant case n > m of seed 001 §2.3.1 and §3.3.1: for a tip
position (x, y) in the plane (m = 2) the three joints leave a one-dimensional
self-motion qd = (I - J^+ J) b. DH (chosen): theta = q_i, d = 0, alpha = 0,

    a1 = 0.40 m, a2 = 0.30 m, a3 = 0.20 m   (reach 0.9 m, as planar-2r)

mounted like planar-2r: T_w_0 = Rx(+90 deg), so y_0 points up, gravity acts
along -y_0 and the arm moves in the world x-z plane, K_0 1.0 m above the floor.

Masses and inertias are chosen: uniform solid cylinders of radius 25 mm,
m = 1.6, 1.2, 0.6 kg (about 1.6 kg per 0.4 m, as planar-2r's rods), centre of
mass mid-link, s_i = (-a_i/2, 0, 0) in K_i. No joint friction. Joint ranges
|q1| <= 180 deg, |q2|, |q3| <= 160 deg.

>>> r = make()
>>> r.n, r.kinds, round(sum(lk.a for lk in r.links), 12), r.gravity_0.round(2).tolist()
(3, 'RRR', 0.9, [0.0, -9.81, 0.0])
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Link, Robot

__all__ = ["LENGTHS", "MASSES", "RADIUS", "make"]

LENGTHS = (0.40, 0.30, 0.20)   # a_1, a_2, a_3 [m]
MASSES = (1.6, 1.2, 0.6)       # [kg]
RADIUS = 0.025                 # rod radius [m]
BASE_HEIGHT = 1.0              # K_0 above the floor [m]


def _rod_along_x(m: float, length: float, radius: float) -> np.ndarray:
    """(3, 3) inertia of a solid cylinder along x about its centre [kg m^2]."""
    transverse = m * (3.0 * radius**2 + length**2) / 12.0
    return np.diag([0.5 * m * radius**2, transverse, transverse])


def make() -> Robot:
    """The redundant planar 3R arm in a vertical plane (numbers above)."""
    limits = (np.pi, np.radians(160.0), np.radians(160.0))
    names = ("upper arm", "forearm", "hand")
    links = tuple(
        Link(kind="R", theta=0.0, d=0.0, a=a, alpha=0.0, m=m, s=(-a / 2.0, 0.0, 0.0),
             I=_rod_along_x(m, a, RADIUS), fd=0.0, q_min=-lim, q_max=lim, name=name)
        for a, m, lim, name in zip(LENGTHS, MASSES, limits, names, strict=True)
    )
    T_w_0 = np.array([[1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, -1.0, 0.0],
                      [0.0, 1.0, 0.0, BASE_HEIGHT],
                      [0.0, 0.0, 0.0, 1.0]])
    poses = {
        "home": np.radians([-45.0, 90.0, 45.0]),    # all joints bent, no singularity
        "hanging": np.radians([-90.0, 0.0, 0.0]),   # stable rest under gravity (singular)
        "stretched": np.radians([0.0, 0.0, 0.0]),   # horizontal, singular
    }
    return Robot(
        name="planar-3r",
        links=links,
        poses=poses,
        T_w_0=T_w_0,
        title="Planar 3R arm (redundant for a planar position task)",
        source=("seed 001 §2.3.1, §3.3.1 (n > m, null space); geometry and mounting as "
                "planar-2r (seed 000 Fig. 3.4, seed 001 §1.4). Chosen: a = 0.4, 0.3, 0.2 m; "
                "cylinders 1.6, 1.2, 0.6 kg, radius 25 mm."),
    )
