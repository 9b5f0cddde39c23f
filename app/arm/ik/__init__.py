"""Inverse kinematics: closed forms and closed-loop numerical IK (seed 001 §1.4.2, §2.3, §3.3.2).

- `ik_planar_2r`: the planar elbow by the cosine theorem (seed 001 §1.4.2),
  both elbow solutions; `ik_planar_2r_robot` for a 2R `Robot` such as the
  catalogue's planar-2r.
- `ik_tr`: the TR robot of seed 000 App. A (a slide, then a pendulum) from its
  tool position (A2), both solutions; `ik_tr_robot` for a `Robot` of that structure.
- `ik_articulated`: kinematic decoupling (seed 001 §2.3.2) for an
  anthropomorphic arm with a spherical wrist, up to 8 solutions.
- `clik`: closed-loop inverse kinematics (seed 001 §3.3.2) with damped least
  squares near singularities, for any robot.
- `solve_ik`: every closed-form solution of a target with residuals, joint-range
  flags and a status for a page; `decoupled_position`: the seed's printed
  position sub-problem of §2.3.2 (atan2 order corrected).
- `clik_rate`, `clik_step`: CLIK as the velocity law qd = J_a^-1 (Xd_dot + K e)
  of seed 001 §3.3.2 at a fixed time step, with damping and a null-space term;
  the reference paths `Hold`, `Circle`, `Line`, `through_singularity`
  (`singular_line` from a pose) give
  X_d(t), Xd_dot(t); the null-space objectives `joint_limit_distance` and
  `manipulability_objective` (seed 001 §3.3.1).

One module each (`planar`, `prismatic`, `articulated`, `closed_loop`, `solve`, `tracking`,
`paths`, `nullspace`), with the results and errors they share in `solutions`;
import them from here (``app.arm.ik``).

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
from app.arm.ik.nullspace import (
    OBJECTIVES,
    Objective,
    joint_limit_distance,
    manipulability_objective,
)
from app.arm.ik.paths import Circle, Hold, Line, TaskSample, singular_line, through_singularity
from app.arm.ik.planar import ik_planar_2r, ik_planar_2r_robot
from app.arm.ik.prismatic import ik_tr, ik_tr_robot
from app.arm.ik.solutions import IKSolutions, StructureError, UnreachableError, wrap_angle
from app.arm.ik.solve import IKReport, decoupled_position, solve_ik
from app.arm.ik.tracking import CLIKRate, clik_rate, clik_step

__all__ = [
    "UnreachableError",
    "StructureError",
    "IKSolutions",
    "CLIKReport",
    "wrap_angle",
    "ik_planar_2r",
    "ik_planar_2r_robot",
    "ik_tr",
    "ik_tr_robot",
    "ik_articulated",
    "clik",
    "IKReport",
    "solve_ik",
    "decoupled_position",
    "TaskSample",
    "Hold",
    "Circle",
    "Line",
    "through_singularity",
    "singular_line",
    "CLIKRate",
    "clik_rate",
    "clik_step",
    "Objective",
    "joint_limit_distance",
    "manipulability_objective",
    "OBJECTIVES",
]
