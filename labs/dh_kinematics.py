"""DH kinematics: a robot built from its Denavit-Hartenberg table, live.

Seed 000 §3 (frames §3.2, DH (3.1), T_0_n (3.3), J (3.4)-(3.5)), seed 001 §2.2 (DH procedure),
§3.2-3.3 (Jacobian, manipulability), §1.3/§4.1.2 (workspace): pick a robot, move it, edit its
table; or place K_i yourself and let the page check DH1/DH2 (app.lab.dh_exercise).

>>> SPEC.build(SPEC.defaults()).values()["J"].shape
(6, 6)
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm import dh, jacobian, rotations
from app.lab import arm_params, dh_exercise
from app.lab.dh_exercise import ASSIGN, MODE, FrameExercise
from app.lab.kinematics_scene import WORKSPACE, KinematicsScene
from app.lab.runtime import KinematicRuntime
from app.lab.spec import LabSpec, MatrixPanel, Plot, Preset, SceneNode, Series, Shape, Signal
from app.robots import shared

TEXT = r"""### Denavit-Hartenberg: one matrix per link

Link $i$ moves frame $K_{i-1}$ to $K_i$ by four elementary motions (seed 000):
$$A_i = \mathrm{Rot}(z, \theta_i)\,\mathrm{Trans}(z, d_i)\,\mathrm{Trans}(x, a_i)\,
\mathrm{Rot}(x, \alpha_i) = \begin{pmatrix} c\theta & -s\theta\,c\alpha & s\theta\,s\alpha
& a\,c\theta \\ s\theta & c\theta\,c\alpha & -c\theta\,s\alpha & a\,s\theta \\ 0 & s\alpha &
c\alpha & d \\ 0 & 0 & 0 & 1 \end{pmatrix} \tag{3.1}$$
with $\theta_i = \theta_{i,0} + q_i$ (revolute) or $d_i = d_{i,0} + q_i$ (prismatic); the tool
pose is $$T_{0n} = A_1 A_2 \cdots A_n \tag{3.3}$$ its orientation read as $A, B, C$ (2.14).
Velocities map through $\dot x = J(q)\,\dot q$ (3.4), column $i$ = $(z_{i-1} \times (o_n -
o_{i-1}),\; z_{i-1})$ for a revolute joint (seed 001 §3.2). Where $J$ loses rank (3.5) fails:
a **singularity** (elbow stretched, wrist axes in line, wrist centre on $z_0$). The
manipulability $w = \sqrt{\det(J J^T)}$ (seed 001 §3.3.3) and the ellipsoid at the TCP (1/4
scale) show what unit joint rates make; the dots: the workspace (seed 001 §4.1.2).

**Place the frames yourself** (*assign frames*; seed 000 §3.2, seed 001 §2.2.2): $z_{i-1}$,
$z_i$ lie along the joint axes (step 1); put $o_i$ on $z_i$, turn $x_i$ about $z_i$ (step 2;
$y_i = z_i \times x_i$, step 3) until **DH1** $x_i \perp z_{i-1}$ and **DH2** $x_i$ meets
$z_{i-1}$ hold: then $K_{i-1} \to K_i$ is (3.1) with the $\theta_i, d_i, a_i, \alpha_i$ shown.
Skew axes: $x_i$ on the common normal; parallel: any common normal; intersecting: $o_i$ at the
crossing, $x_i = \pm z_{i-1} \times z_i$. $J_W$ (seed 000 (3.7)), the analytic Jacobian and
statics $\tau = J^T F$: the next lab, [jacobian-statics](/labs/jacobian-statics/).
"""

ROBOTS, NMAX = ("planar-2r", "rr-sphere", "tr-robot", "rrt", "cylindrical-3", "articulated-6r",
                 "planar-3r"), 6


class DHRuntime(KinematicRuntime):
    """Forward kinematics, Jacobian, manipulability and the exercise from the sliders."""

    view, _said = None, None

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        return Shape.of(shared(params["robot"]))

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        robot = arm_params.robot_from_sliders(params)
        q = arm_params.joints_from_sliders(robot, params)
        F, J = dh.frames(robot, q), jacobian.jacobian(robot, q)
        abc = rotations.abc_from_matrix(F[-1][:3, :3])
        return {"q": q, "qd": np.zeros(robot.n), "T_0_n": F[-1], "frames": F,
                "tcp": F[-1][:3, 3].copy(), "abc": np.degrees(list(abc)), "J": J,
                "manipulability": jacobian.manipulability(robot, q),
                "singular": float(jacobian.is_singular(robot, q)), "dh": robot.dh_table(q),
                **FrameExercise.of(robot, F, params).signals()}

    def commit(self) -> None:
        p, robot = self.params, arm_params.robot_from_sliders(self.params)
        self.view = KinematicsScene.reuse(self.view, robot)
        self.robot = robot = self.view.robot
        self.ex = FrameExercise.of(robot, self._values["frames"], p) if p["mode"] == ASSIGN \
            else None
        layout = (self.view, p["mode"], self.ex and self.ex.i, p["hint"], p["workspace"])
        if layout != getattr(self, "_layout", None):
            self._layout, self.scene_version = layout, self.scene_version + 1
        said = self.ex and (self.ex.i, self.ex.check.ok)
        if said and said != self._said:
            self.log.emit(self.t, "info", self.ex.message())
        self._said = said

    def singular_message(self) -> str:
        return f"{self.robot.name}: J loses rank: no joint rates make some tool velocities (3.5)"

    def scene_nodes(self) -> list[SceneNode]:
        return self.view.nodes(self.ex, self.params["hint"], self.params["workspace"])

    def scene_poses(self) -> dict[str, np.ndarray]:
        return self.view.poses(self._values["frames"], self._values["q"], self.ex)

    def scene_data(self) -> dict[str, np.ndarray | str]:
        return self.view.data(self.ex, self.params["workspace"])


SHOULDER = arm_params.robot_sliders("articulated-6r", dh=False, pose="shoulder")
SPEC = LabSpec(
    id="dh-kinematics", title="DH kinematics", section="Seed 000 §3; seed 001 §2.2, §3.2-3.3",
    summary="Build a robot from its DH table; move it; see frames, Jacobian and singularities.",
    text=TEXT, build=DHRuntime, params=(
        arm_params.robot_param(ROBOTS, "articulated-6r", also={"link": 1}), MODE, WORKSPACE,
        *dh_exercise.PARAMS, *arm_params.joint_params("articulated-6r"),
        *arm_params.dh_params("articulated-6r")),
    signals=(Signal("T_0_n", "m", (4, 4), "tool pose in the base frame, (3.3)"),
             Signal("frames", "m", (NMAX + 1, 4, 4), "T_0_i, i = 0..n", per_joint=True),
             Signal("tcp", "m", (3,), "TCP position in K_0"),
             Signal("abc", "deg", (3,), "TCP orientation as seed 000's A, B, C (2.14)"),
             Signal("J", "", (6, NMAX), "geometric Jacobian in K_0, (3.4): rows v [m/s], "
                    "ω [rad/s] per unit joint rate", per_joint=True, joint_axis=1),
             Signal("manipulability", "", (), "w = √det(J Jᵀ), seed 001 §3.3.3"),
             Signal("singular", "", (), "1 where J loses rank"),
             Signal("dh", "", (NMAX, 4), "DH table (θ, d, a, α) at q", per_joint=True,
                    col_units=("rad", "m", "m", "rad")), *dh_exercise.SIGNALS),
    plots=(*(Plot(name, title, unit, tuple(Series(name, i, c) for i, c in enumerate(xs)))
             for name, title, unit, xs in (("tcp", "TCP position", "m", "xyz"),
                                           ("abc", "TCP orientation", "deg", "ABC"))),
           Plot("manipulability", "Manipulability", "", (
               Series("manipulability", None, "w"), Series("singular", None, "singular", True)))),
    panels=(MatrixPanel("dh", "DH table at q", "dh", tuple(f"link {i}" for i in range(1, 7)),
                        ("θ", "d", "a", "α"), ("deg", "m", "m", "deg"),
                        (np.degrees(1.0), 1.0, 1.0, np.degrees(1.0))),
            MatrixPanel("T_0_n", "Tool pose T_0_n", "T_0_n", cols=("x_n", "y_n", "z_n", "o_n"),
                        col_units=("", "", "", "m")),
            MatrixPanel("J", "Jacobian J (3.4)", "J", ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"),
                        tuple(f"q{i}" for i in range(1, 7))), *dh_exercise.PANELS),
    presets=(
        Preset("stretched arm (elbow singularity)", {"q2": 90.0, "q3": 0.0, "q5": -45.0}, "Upper "
               "arm and forearm in line: w = 0 — no joint rates move the TCP along the arm."),
        Preset("wrist singularity (q5 = 0)", {"q5": 0.0}, "Axes 4 and 6 line up: J loses "
               "rank although the arm is far from stretched."),
        Preset("shoulder singularity (wrist centre on z_0)", SHOULDER, "x_c = y_c = 0: joint 1 "
               "turns the wrist centre in place, J loses rank with elbow and wrist bent."),
        Preset("planar elbow, seed 000 Fig. 3.4", {"robot": "planar-2r", "q1": 0.0,
               "q2": -90.0}, "Two links, two frames: T_0_2 is the product of two A_i."),
        Preset("RR-sphere, seed 000 Fig. 3.5", {"robot": "rr-sphere"}, "α_1 = 90°: z_1 ⊥ z_0; "
               "the TCP moves on a sphere of radius a_2 about the shoulder (the dots)."),
        Preset("cylindrical robot, seed 001 §2.2.3", {"robot": "cylindrical-3"}, "Two "
               "prismatic joints (cm sliders) and one revolute: d_2, d_3 are the variables."),
        Preset("assign K_1 of the RR-sphere", {"robot": "rr-sphere", "mode": ASSIGN}, "z_0 and z_1 "
               "intersect: move o_1 to the crossing (s) and turn x_1 to ±z_0 × z_1 (φ)."),
    ),
    tasks=("Move q3 towards 0 on articulated-6r: watch w fall and the ellipsoid flatten.",
           "Assign frames: place K_1 of rr-sphere so that DH1 and DH2 hold.",
           "On planar-2r, find every x_2 direction that passes DH2. Why only two?",
           "Which robot's workspace dots fill a sphere shell, which an annulus?"),
)
