"""DH kinematics: a robot built from its Denavit-Hartenberg table, live.

Seed 000 §3 (DH convention eq. (3.1), T_0_n as the product (3.3), the Jacobian
(3.4)-(3.5) and its singularities) and seed 001 §2.2 (DH), §3.2 (geometric
Jacobian), §3.3.3 (manipulability ellipsoid). The student picks a catalogue robot,
moves its joints (deg for a revolute joint, cm for a prismatic one, within its
limits), edits any DH parameter (the model is rebuilt), and watches the frames
K_0..K_n, T_0_n, the TCP pose as seed 000's A, B, C, the Jacobian, the
manipulability and the singularity warning. A new robot brings its own table and
home pose (``implies``).

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.values()["T_0_n"].shape, rt.values()["J"].shape
((4, 4), (6, 6))
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm import dh, jacobian, rotations
from app.lab.arm_params import (
    dh_params,
    joint_params,
    joints_from_sliders,
    robot_from_sliders,
    robot_param,
)
from app.lab.runtime import KinematicRuntime
from app.lab.scene import ArmScene, semi_axes_pose
from app.lab.spec import LabSpec, MatrixPanel, Plot, Preset, SceneNode, Series, Shape, Signal
from app.robots import shared

TEXT = r"""
### Denavit-Hartenberg: one matrix per link

Link $i$ moves frame $K_{i-1}$ to $K_i$ by four elementary motions (seed 000):
$$A_i = \mathrm{Rot}(z, \theta_i)\,\mathrm{Trans}(z, d_i)\,\mathrm{Trans}(x, a_i)\,
\mathrm{Rot}(x, \alpha_i) = \begin{pmatrix} c\theta & -s\theta\,c\alpha & s\theta\,s\alpha
& a\,c\theta \\ s\theta & c\theta\,c\alpha & -c\theta\,s\alpha & a\,s\theta \\ 0 & s\alpha &
c\alpha & d \\ 0 & 0 & 0 & 1 \end{pmatrix} \tag{3.1}$$
with $\theta_i = \theta_{i,0} + q_i$ for a revolute joint and $d_i = d_{i,0} + q_i$ for a
prismatic one. The tool pose is the product $$T_{0n} = A_1 A_2 \cdots A_n \tag{3.3}$$
its orientation read as seed 000's $A, B, C$ (2.14). Velocities map through the
Jacobian, $\dot x = J(q)\,\dot q$ (3.4), column $i$ = $(z_{i-1} \times (o_n - o_{i-1}),\;
z_{i-1})$ for a revolute joint (seed 001 §3.2). Where $J$ loses rank the inverse (3.5)
does not exist: a **singularity**. The manipulability $w = \sqrt{\det(J J^T)}$ (seed 001
§3.3.3) measures how far away it is; the ellipsoid at the TCP (drawn at 1/4 scale)
shows which tool velocities unit joint rates can make.
"""

ROBOTS = ("planar-2r", "tr-robot", "rrt", "cylindrical-3", "articulated-6r")
NMAX, ELLIPSOID_SCALE = 6, 0.25  # drawn semi-axis [m] per (m/s per unit joint rate)


class DHRuntime(KinematicRuntime):
    """Forward kinematics, Jacobian and manipulability from the sliders (app.arm)."""

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        return Shape.of(shared(params["robot"]))

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        robot = robot_from_sliders(params)
        q = joints_from_sliders(robot, params)
        F, J = dh.frames(robot, q), jacobian.jacobian(robot, q)
        return {"q": q, "qd": np.zeros(robot.n), "T_0_n": F[-1], "frames": F,
                "tcp": F[-1][:3, 3].copy(), "abc": np.degrees(list(rotations.abc_from_matrix(
                    F[-1][:3, :3]))), "J": J,
                "manipulability": jacobian.manipulability(robot, q),
                "singular": float(jacobian.is_singular(robot, q)), "dh": robot.dh_table(q)}

    def commit(self) -> None:
        robot, old = robot_from_sliders(self.params), getattr(self, "robot", None)
        if old is None or old.name != robot.name or not np.array_equal(
                old.dh_table(), robot.dh_table()):
            self.robot, self.arm = robot, ArmScene(robot)
            self.scene_version += 1

    def singular_message(self) -> str:
        return (f"{self.robot.name}: the Jacobian loses rank at this q "
                "(det J = 0): no joint rates make some tool velocities (3.5)")

    def scene_nodes(self) -> list[SceneNode]:
        return [*self.arm.nodes(), SceneNode("ellipsoid", "ellipsoid", (1.0,), (240, 120, 60),
                                             0.35)]

    def scene_poses(self) -> dict[str, np.ndarray]:
        robot, q = self.robot, self._values["q"]
        Fw = robot.T_w_0 @ self._values["frames"]
        out = self.arm.poses(Fw)
        lengths, dirs = jacobian.velocity_ellipsoid(robot, q, "linear")
        out["ellipsoid"] = semi_axes_pose(Fw[-1][:3, 3], robot.T_w_0[:3, :3] @ dirs,
                                          lengths * ELLIPSOID_SCALE)
        return out


def _signal(name: str, unit: str, shape: tuple[int, ...], doc: str, **kw: Any) -> Signal:
    return Signal(name, unit, shape, doc, name, **kw)


SPEC = LabSpec(
    id="dh-kinematics", title="DH kinematics", section="Seed 000 §3; seed 001 §2.2, §3.2-3.3",
    summary="Build a robot from its DH table; move it; see frames, Jacobian and singularities.",
    text=TEXT, build=DHRuntime, params=(robot_param(ROBOTS, "articulated-6r"),
                                         *joint_params("articulated-6r"),
                                         *dh_params("articulated-6r")),
    signals=(_signal("T_0_n", "m", (4, 4), "tool pose in the base frame, (3.3)"),
             _signal("frames", "m", (NMAX + 1, 4, 4), "T_0_i, i = 0..n", per_joint=True),
             _signal("tcp", "m", (3,), "TCP position in K_0"),
             _signal("abc", "deg", (3,), "TCP orientation as seed 000's A, B, C (2.14)"),
             _signal("J", "", (6, NMAX), "geometric Jacobian in K_0, (3.4): rows v [m/s], "
                     "ω [rad/s] per unit joint rate", per_joint=True, joint_axis=1),
             _signal("manipulability", "", (), "w = √det(J Jᵀ), seed 001 §3.3.3"),
             _signal("singular", "", (), "1 where J loses rank"),
             _signal("dh", "", (NMAX, 4), "DH table (θ, d, a, α) at q", per_joint=True,
                     col_units=("rad", "m", "m", "rad"))),
    plots=(*(Plot(name, title, unit, tuple(Series(name, i, c) for i, c in enumerate(xs)))
             for name, title, unit, xs in (("tcp", "TCP position", "m", "xyz"),
                                           ("abc", "TCP orientation", "deg", "ABC"))),
           Plot("manipulability", "Manipulability", "", (
               Series("manipulability", None, "w"), Series("singular", None, "singular", True)))),
    panels=(MatrixPanel("dh", "DH table at q", "dh", tuple(f"link {i}" for i in range(1, 7)),
                        ("θ", "d", "a", "α"), ("deg", "m", "m", "deg"),
                        (math.degrees(1.0), 1.0, 1.0, math.degrees(1.0))),
            MatrixPanel("T_0_n", "Tool pose T_0_n", "T_0_n", cols=("x_n", "y_n", "z_n", "o_n"),
                        col_units=("", "", "", "m")),
            MatrixPanel("J", "Jacobian J (3.4)", "J", ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"),
                        tuple(f"q{i}" for i in range(1, 7)))),
    presets=(
        Preset("stretched arm (elbow singularity)", {"q2": 90.0, "q3": 0.0, "q5": -45.0},
               "Upper arm and forearm in one line: w = 0 and a singular event — no joint "
               "rates move the TCP along the arm."),
        Preset("wrist singularity (q5 = 0)", {"q5": 0.0}, "Axes 4 and 6 line up: J loses "
               "rank although the arm is far from stretched."),
        Preset("planar elbow, seed 000 Fig. 3.4", {"robot": "planar-2r", "q1": 0.0,
               "q2": -90.0}, "Two links, two frames: T_0_2 is the product of two A_i."),
        Preset("cylindrical robot, seed 001 §2.2.3", {"robot": "cylindrical-3"}, "Two "
               "prismatic joints (cm sliders) and one revolute: d_2, d_3 are the variables."),
    ),
    tasks=("Move q3 towards 0 on articulated-6r: watch w fall and the ellipsoid flatten.",
           "Edit a2 on planar-2r: T_0_n changes, the DH table shows the new a.",
           "On cylindrical-3, slide q2: which column of J stays constant?",
           "Find a pose with w = 0 other than the stretched arm."),
)
