"""Inverse kinematics: closed forms and closed-loop numerical IK (seed 001 §1.4.2, §2.3, §3.3.2).

- `ik_planar_2r`: the planar elbow by the cosine theorem (seed 001 §1.4.2),
  both elbow solutions; `ik_planar_2r_robot` for a 2R `Robot` such as the
  catalogue's planar-2r.
- `ik_articulated`: kinematic decoupling (seed 001 §2.3.2) for an
  anthropomorphic arm with a spherical wrist, up to 8 solutions.
- `clik`: closed-loop inverse kinematics (seed 001 §3.3.2) with damped least
  squares near singularities, for any robot.

One module each (`planar`, `articulated`, `closed_loop`), with the results and
errors they share in `solutions`; import them from here (``app.arm.ik``).

Angles in rad, lengths in m; returned revolute joint values of the closed
forms are wrapped to (-pi, pi].

Planar elbow a1 = 1 m, a2 = 0.5 m reaching (1, 0.5): elbow up and elbow down.

>>> import numpy as np
>>> sol = ik_planar_2r(1.0, 0.5, 1.0, 0.5)
>>> sol.branches, np.degrees(sol.q).round(2).tolist()
((('up',), ('down',)), [[53.13, -90.0], [0.0, 90.0]])
"""

from app.arm.ik.articulated import ik_articulated
from app.arm.ik.closed_loop import CLIKReport, clik
from app.arm.ik.planar import ik_planar_2r, ik_planar_2r_robot
from app.arm.ik.solutions import IKSolutions, StructureError, UnreachableError, wrap_angle

__all__ = [
    "UnreachableError",
    "StructureError",
    "IKSolutions",
    "CLIKReport",
    "wrap_angle",
    "ik_planar_2r",
    "ik_planar_2r_robot",
    "ik_articulated",
    "clik",
]
