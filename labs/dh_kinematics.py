"""DH kinematics: a robot built from its Denavit-Hartenberg table, live.

Seed 000 §3 (DH convention eq. (3.1), T_0_n as the product (3.3), the
Jacobian (3.4)-(3.5) and its singularities) and seed 001 §2.2 (DH), §3.2
(geometric Jacobian), §3.3.3 (manipulability ellipsoid). The student picks a
catalogue robot, moves its joints, edits any DH parameter (the model is
rebuilt), and watches every frame K_0..K_n, the TCP pose with seed 000's
A, B, C, the Jacobian, the manipulability and the singularity warning.

Parameters: up to six joints. q_i is in degrees for a revolute joint and in
centimetres for a prismatic one; the DH offsets theta_i, d_i, a_i, alpha_i
follow the chosen robot's table when the robot changes. Joints beyond the
robot's n are ignored.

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
from app.lab.scene import ArmScene, ellipsoid_pose
from app.lab.spec import LabSpec, Param, Plot, SceneNode, Series, Signal
from app.robots import shared

TEXT = """\
### Denavit-Hartenberg: one matrix per link

Link i moves frame K_{i−1} to K_i by four elementary motions (seed 000 eq. (3.1)):

    A_i = Rot(z, θ_i) · Trans(z, d_i) · Trans(x, a_i) · Rot(x, α_i)

        ⎡ cθ  −sθ·cα   sθ·sα   a·cθ ⎤
      = ⎢ sθ   cθ·cα  −cθ·sα   a·sθ ⎥
        ⎢ 0     sα      cα      d   ⎥
        ⎣ 0     0       0       1   ⎦

with θ_i = θ_i,offset + q_i for a revolute joint and d_i = d_i,offset + q_i for a
prismatic one. The tool pose is the product (3.3):

    T_0_n = A_1 · A_2 ⋯ A_n

and its orientation read as seed 000's A, B, C (2.14). Velocities map through the
Jacobian (3.4), ẋ = J(q) · q̇, column i = [z_{i−1} × (o_n − o_{i−1}); z_{i−1}] for a
revolute joint (seed 001 §3.2). Where J loses rank (det J = 0 for six joints) the
inverse (3.5) does not exist: a **singularity**. The manipulability
w = √det(J·Jᵀ) (seed 001 §3.3.3) measures how far away it is; the ellipsoid at the
TCP (drawn at 1/4 scale) shows which tool velocities unit joint rates can make.

q_i: degrees for a revolute joint, centimetres for a prismatic one.
"""

ROBOTS = ("planar-2r", "tr-robot", "rrt", "cylindrical-3", "articulated-6r")
DEFAULT_ROBOT = "articulated-6r"
NMAX = 6
ELLIPSOID_SCALE = 0.25  # drawn semi-axis [m] per (m/s per unit joint rate)



def joint_unit(robot: Robot, i: int) -> float:
    """Slider units per SI unit of joint i (0-based): deg per rad or cm per m."""
    return math.degrees(1.0) if robot.links[i].kind == "R" else 100.0


def robot_defaults(name: str) -> dict[str, float]:
    """The q_i and DH slider values of a catalogue robot (joints beyond n: 0)."""
    robot = shared(name)
    home = robot.pose("home") if "home" in robot.poses else np.zeros(robot.n)
    out: dict[str, float] = {}
    for i in range(NMAX):
        if i < robot.n:
            lk = robot.links[i]
            vals = (home[i] * joint_unit(robot, i), math.degrees(lk.theta), lk.d, lk.a,
                    math.degrees(lk.alpha))
        else:
            vals = (0.0,) * 5
        for key, v in zip(("q", "theta", "d", "a", "alpha"), vals, strict=True):
            out[f"{key}{i + 1}"] = round(float(v), 9)
    return out


def _params() -> tuple[Param, ...]:
    d0 = robot_defaults(DEFAULT_ROBOT)
    out = [Param("robot", "Robot", "", 0, 0, 0, DEFAULT_ROBOT, kind="choice", options=ROBOTS,
                 route="rebuild", group="Robot",
                 doc="catalogue robot; its DH table and home pose load into the sliders")]
    for i in range(1, NMAX + 1):
        out.append(Param(f"q{i}", f"q{i}", "deg | cm", -180.0, 180.0, 1.0, d0[f"q{i}"],
                         group="Joints", doc=f"joint {i}: angle [deg] (revolute) or travel "
                                             f"[cm] (prismatic); ignored beyond n"))
    for i in range(1, NMAX + 1):
        g = f"DH link {i}"
        out += [
            Param(f"theta{i}", f"θ{i} offset", "deg", -180.0, 180.0, 1.0, d0[f"theta{i}"],
                  group=g, route="rebuild", doc=f"DH angle offset θ_{i} about z_{i - 1} (3.1)"),
            Param(f"d{i}", f"d{i}", "m", -1.5, 1.5, 0.01, d0[f"d{i}"], group=g, route="rebuild",
                  doc=f"DH offset d_{i} along z_{i - 1} (3.1)"),
            Param(f"a{i}", f"a{i}", "m", -1.5, 1.5, 0.01, d0[f"a{i}"], group=g, route="rebuild",
                  doc=f"DH length a_{i} along x_{i} (3.1)"),
            Param(f"alpha{i}", f"α{i}", "deg", -180.0, 180.0, 1.0, d0[f"alpha{i}"], group=g,
                  route="rebuild", doc=f"DH twist α_{i} about x_{i} (3.1)"),
        ]
    return tuple(out)


def robot_of(params: Mapping[str, Any]) -> Robot:
    """The catalogue robot with the DH sliders' theta, d, a, alpha (inertia unchanged)."""
    robot = shared(params["robot"])
    for i in range(robot.n):
        k = i + 1
        robot = robot.with_link(i, theta=math.radians(params[f"theta{k}"]), d=params[f"d{k}"],
                                a=params[f"a{k}"], alpha=math.radians(params[f"alpha{k}"]))
    return robot


def joints_of(robot: Robot, params: Mapping[str, Any]) -> np.ndarray:
    """(n,) joint values in SI (rad, m) from the q_i sliders."""
    return np.array([params[f"q{i + 1}"] / joint_unit(robot, i) for i in range(robot.n)])


class DHRuntime(KinematicRuntime):
    """Forward kinematics, Jacobian and manipulability from the sliders (app.arm)."""

    def normalise(self, params: dict[str, Any], changed: set[str]) -> dict[str, Any]:
        if "robot" in changed:
            for name, value in robot_defaults(params["robot"]).items():
                if name not in changed:
                    params[name] = SPEC.param(name).validate(value)
        return params

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        robot = robot_of(params)
        q = joints_of(robot, params)
        F = dh.frames(robot, q)
        T = F[-1]
        abc = rotations.abc_from_matrix(T[:3, :3])
        J = jacobian.jacobian(robot, q)
        return {
            "q": q, "qd": np.zeros(robot.n),
            "T_0_n": T,
            "frames": F,
            "tcp": T[:3, 3].copy(),
            "abc": np.degrees(list(abc)),
            "J": J,
            "manipulability": jacobian.manipulability(robot, q),
            "singular": float(jacobian.is_singular(robot, q)),
            "dh": robot.dh_table(q),
        }

    def commit(self) -> None:
        robot = robot_of(self.params)
        old = getattr(self, "robot", None)
        if old is None or old.name != robot.name or not np.array_equal(
                old.dh_table(), robot.dh_table()) or old.kinds != robot.kinds:
            self.robot = robot
            self.arm = ArmScene(robot)
            self.scene_version += 1

    def singular_message(self) -> str:
        return (f"{self.robot.name}: the Jacobian loses rank at this q "
                "(det J = 0): no joint rates make some tool velocities (3.5)")

    def scene_nodes(self) -> list[SceneNode]:
        return [*self.arm.nodes(),
                SceneNode("ellipsoid", "ellipsoid", (1.0,), (240, 120, 60), 0.35,
                          label="manipulability")]

    def scene_poses(self) -> dict[str, np.ndarray]:
        robot = self.robot
        q = self._values["q"]
        Fw = robot.T_w_0 @ self._values["frames"]
        out = self.arm.poses(Fw)
        lengths, dirs = jacobian.velocity_ellipsoid(robot, q, "linear")
        axes = np.zeros((3, 3))
        semi = np.full(3, 1e-3)
        axes[:, :dirs.shape[1]] = robot.T_w_0[:3, :3] @ dirs
        semi[:lengths.size] = np.maximum(lengths * ELLIPSOID_SCALE, 1e-3)
        if dirs.shape[1] < 3:  # fewer than 3 joints: complete a right-handed basis
            a, b = axes[:, 0], axes[:, 1] if dirs.shape[1] > 1 else np.array([0.0, 0.0, 1.0])
            axes[:, 2] = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                          a[0] * b[1] - a[1] * b[0])
            if dirs.shape[1] == 1:
                axes[:, 1] = b
        out["ellipsoid"] = ellipsoid_pose(Fw[-1][:3, 3], axes, semi)
        return out


PARAMS = _params()

SIGNALS = (
    Signal("T_0_n", "m", (4, 4), "tool pose in the base frame, (3.3)", "T_0_n"),
    Signal("frames", "m", (NMAX + 1, 4, 4), "T_0_i for i = 0..n (shape (n+1, 4, 4))", "T_0_i"),
    Signal("tcp", "m", (3,), "TCP position in K_0", "p_TCP"),
    Signal("abc", "deg", (3,), "TCP orientation as seed 000's A, B, C (2.14)", "A, B, C"),
    Signal("J", "m | 1", (6, NMAX), "geometric Jacobian (6, n) in K_0, (3.4)", "J"),
    Signal("manipulability", "", (), "w = √det(J Jᵀ), seed 001 §3.3.3", "w"),
    Signal("singular", "", (), "1 where J loses rank", "singular"),
    Signal("dh", "rad | m", (NMAX, 4), "DH table (θ, d, a, α) at q", "DH"),
)

PLOTS = (
    Plot("tcp", "TCP position", "m", tuple(Series("tcp", i, lab)
                                          for i, lab in enumerate(("x", "y", "z")))),
    Plot("abc", "TCP orientation", "deg", tuple(Series("abc", i, lab)
                                               for i, lab in enumerate(("A", "B", "C")))),
    Plot("manipulability", "Manipulability", "", (Series("manipulability", None, "w"),
                                                  Series("singular", None, "singular", True))),
)

SPEC = LabSpec(
    id="dh-kinematics",
    title="DH kinematics",
    section="Seed 000 §3; seed 001 §2.2, §3.2-3.3",
    summary="Build a robot from its DH table; move it; see frames, Jacobian and singularities.",
    text=TEXT,
    params=PARAMS,
    signals=SIGNALS,
    plots=PLOTS,
    build=DHRuntime,
    presets={
        "stretched arm (elbow singularity)": {"robot": "articulated-6r", "q1": 0.0, "q2": 90.0,
                                              "q3": 0.0, "q4": 0.0, "q5": -45.0, "q6": 0.0},
        "wrist singularity (q5 = 0)": {"robot": "articulated-6r", "q5": 0.0},
        "planar elbow, seed 000 Fig. 3.4": {"robot": "planar-2r", "q1": 0.0, "q2": -90.0},
        "cylindrical robot, seed 001 §2.2.3": {"robot": "cylindrical-3"},
    },
)
