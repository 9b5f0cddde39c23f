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
from app.arm.robot import Robot
from app.lab.runtime import KinematicRuntime
from app.lab.scene import ArmScene, semi_axes_pose
from app.lab.spec import LabSpec, MatrixPanel, Param, Plot, Preset, SceneNode, Series, Shape, Signal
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
KEYS = ("q", "theta", "d", "a", "alpha")


def robot_defaults(name: str) -> dict[str, float]:
    """The q_i (slider units) and DH slider values of a catalogue robot (beyond n: 0)."""
    robot = shared(name)
    home, shape = robot.pose("home"), Shape.of(robot)
    out = {f"{key}{i + 1}": 0.0 for key in KEYS for i in range(NMAX)}
    for i, lk in enumerate(robot.links):
        vals = (home[i] * shape.joint_unit(i, "position")[1], math.degrees(lk.theta), lk.d,
                lk.a, math.degrees(lk.alpha))
        out.update({f"{key}{i + 1}": round(float(v), 9) for key, v in zip(KEYS, vals, strict=True)})
    return out


def _params() -> tuple[Param, ...]:
    d0 = robot_defaults("articulated-6r")
    out = [Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", kind="choice", options=ROBOTS,
                 route="rebuild", group="Robot", implies={r: robot_defaults(r) for r in ROBOTS},
                 doc="catalogue robot; its DH table and home pose load into the sliders")]
    out += [Param(f"q{i}", f"q{i}", "deg", -270.0, 270.0, 1.0, d0[f"q{i}"], group="Joints",
                  joint=i, per_joint="position", doc=f"joint {i}: angle or travel, within its "
                  "limits") for i in range(1, NMAX + 1)]
    for i in range(1, NMAX + 1):
        g, doc = f"DH link {i}", f" of link {i}, (3.1)"
        out += [Param(f"theta{i}", f"θ{i},0", "deg", -180.0, 180.0, 1.0, d0[f"theta{i}"], group=g,
                      route="rebuild", joint=i, doc=f"angle offset about z_{i - 1}" + doc),
                Param(f"d{i}", f"d{i}", "m", -1.5, 1.5, 0.01, d0[f"d{i}"], group=g,
                      route="rebuild", joint=i, doc=f"offset along z_{i - 1}" + doc),
                Param(f"a{i}", f"a{i}", "m", -1.5, 1.5, 0.01, d0[f"a{i}"], group=g,
                      route="rebuild", joint=i, doc=f"length along x_{i}" + doc),
                Param(f"alpha{i}", f"α{i}", "deg", -180.0, 180.0, 1.0, d0[f"alpha{i}"], group=g,
                      route="rebuild", joint=i, doc=f"twist about x_{i}" + doc)]
    return tuple(out)


def robot_of(params: Mapping[str, Any]) -> Robot:
    """The catalogue robot with the DH sliders' θ, d, a, α (inertia unchanged)."""
    robot = shared(params["robot"])
    for i in range(robot.n):
        k = i + 1
        robot = robot.with_link(i, theta=math.radians(params[f"theta{k}"]), d=params[f"d{k}"],
                                a=params[f"a{k}"], alpha=math.radians(params[f"alpha{k}"]))
    return robot


class DHRuntime(KinematicRuntime):
    """Forward kinematics, Jacobian and manipulability from the sliders (app.arm)."""

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        return Shape.of(shared(params["robot"]))

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        robot, shape = robot_of(params), self.shape_of(params)
        q = np.array([params[f"q{i + 1}"] / shape.joint_unit(i, "position")[1]
                      for i in range(robot.n)])
        F, J = dh.frames(robot, q), jacobian.jacobian(robot, q)
        return {"q": q, "qd": np.zeros(robot.n), "T_0_n": F[-1], "frames": F,
                "tcp": F[-1][:3, 3].copy(), "abc": np.degrees(list(rotations.abc_from_matrix(
                    F[-1][:3, :3]))), "J": J,
                "manipulability": jacobian.manipulability(robot, q),
                "singular": float(jacobian.is_singular(robot, q)), "dh": robot.dh_table(q)}

    def commit(self) -> None:
        robot, old = robot_of(self.params), getattr(self, "robot", None)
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
    text=TEXT, params=_params(), build=DHRuntime,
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
            MatrixPanel("T_0_n", "Tool pose T_0_n", "T_0_n", cols=("x_n", "y_n", "z_n", "o_n [m]")),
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
