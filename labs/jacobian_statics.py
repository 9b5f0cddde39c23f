"""Jacobian and statics: tool velocities from joint rates, a Cartesian jog into a singularity,
joint torques from a wrench, and the analytic Jacobian's representation singularity.

Seed 000 §3.5.2-3.5.3, eqs. (3.4)-(3.7); seed 001 §1.4.3 (planar elbow Jacobian, singular iff
sin θ2 = 0), §3.1.5, §3.2.2-3.2.6 (geometric and analytic Jacobian, singularities), §3.3.1
(inverse velocity, pseudo-inverse), §3.3.3 (manipulability ellipsoid). The runtime is
`app.lab.velocity_runtime.VelocityRuntime`.

>>> rt = SPEC.build(SPEC.defaults())
>>> round(float(rt.values()["detJ"]), 12)  # planar-2r at home, θ2 = 90°: a1 a2 sin θ2
0.2
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from app.lab.arm_params import joint_params, robot_param
from app.lab.charts import joints_plot
from app.lab.spec import (
    DEG,
    Action,
    LabSpec,
    MatrixPanel,
    Param,
    Pick,
    Plot,
    Preset,
    Series,
    XYPlot,
    XYSeries,
)
from app.lab.velocity_runtime import (
    SIGNALS,
    VelocityRuntime,
    mode_param,
    rate_params,
    twist_params,
    wrench_params,
)

TEXT = r"""### Velocities, forces and singularities

**Velocities** (seed 000 §3.5.2): joint rates map to the tool twist through the Jacobian, and
back where it is invertible,
$$\dot x = J_0(q)\,\dot q \tag{3.4}$$
$$\dot q = J_0^{-1}(q)\,\dot x \tag{3.5}$$
For the planar elbow (seed 001 §1.4.3) $\det J = a_1 a_2 \sin\theta_2$: at the stretched arm
the inverse does not exist and near it "very large joint velocities are needed". Jogging the
TCP radially outward at $\dot r$ needs $\dot\theta_2 = -r\dot r/(a_1 a_2 \sin\theta_2)$; the jog
stops when a joint rate would pass $\dot q_{max}$ — *singularity ahead*. The dashed arrow is the
direction $u_{min}$ of the smallest singular value $\sigma_{min}$, the one being lost. A
redundant arm takes the least-norm rates $\dot q = J^+\xi$, $J^+ = J^T (J J^T)^{-1}$ (§3.3.1).

**Statics** (seed 000 §3.5.3): a wrench at the tool loads the joints with
$$\tau_{ex} = J_0^T(q) \begin{pmatrix} f_{ex}^{(0)} \\ n_{ex}^{(0)} \end{pmatrix} \tag{3.6}$$
and, given in the tool frame, through $J_W^T = J_0^T \operatorname{diag}(A, A)$ (3.7). Power
balances: $\xi^T F = \dot q^T \tau$. The force ellipsoid has the semi-axes $1/\sigma_i$ of the
velocity ellipsoid's $\sigma_i$ (seed 001 §3.3.3), with $w = \sqrt{\det(J J^T)}$.

**Analytic Jacobian** (seed 001 §3.2.5): with orientation angles $\alpha$, $\omega = B(\alpha)
\dot\alpha$ and $J = \operatorname{diag}(I, B(\alpha))\,J_a$; $\det B = -\sin\theta$ for ZYZ
and $\cos B$ for seed 000's $A, B, C$. Where $\det B = 0$ only $J_a$ fails: a *representation*
singularity, while $J$ keeps its rank.
"""

ROBOTS = ("planar-2r", "articulated-6r", "rrt", "cylindrical-3", "tr-robot", "planar-3r")
PARAMS = (robot_param(ROBOTS, "planar-2r", dh=False), mode_param(), *joint_params("planar-2r"),
          *rate_params(), *twist_params(), *wrench_params(),
          Param("qd_max", "q̇_max", "deg/s", 10.0, 720.0, 5.0, 180.0, "the jog stops before a "
                "joint rate passes this (cm/s for a prismatic joint)", group="Jog"),
          Param("angles", "J_a", "", 0, 0, 0, "geometric", "orientation rates of the analytic "
                "Jacobian: none (geometric J), seed 001 ZYZ or seed 000 A, B, C", kind="choice",
                options=("geometric", "ZYZ", "ABC"), group="Jacobian"),
          Param("ellipsoid", "ellipsoid", "", 0, 0, 0, "velocity", "velocity (σ_i) or force "
                "(1/σ_i) ellipsoid at the TCP", kind="choice", options=("velocity", "force",
                                                                        "none"), group="View",
                route="view"))


PLOTS = (
    Plot("qd", "Joint rates (dashed: ±q̇_max)", "deg/s", (
        *joints_plot("qd", "", "deg/s", "q̇", 6, DEG).series,
        Series("qd_band", 0, "+q̇max", True), Series("qd_band", 1, "−q̇max", True)), DEG),
    Plot("measures", "σ_min, w and det J", "", (
        Series("sigma_min", None, "σ_min"), Series("w", None, "w"), Series("detJ", None, "det J"))),
    joints_plot("tau", "τ = Jᵀ [f; n]", "N m", "τ"),
    XYPlot("workspace", "TCP in the arm's plane (x_0, y_0; x_0, z_0 for the TR robot)", "x", "m",
           "y", "m", (XYSeries(Pick("tcp_plane", (0,)), Pick("tcp_plane", (1,)), "TCP path"),
                      XYSeries(Pick("tcp_plane", (0,), "state"), Pick("tcp_plane", (1,), "state"),
                               "TCP", "marker")), equal=True))

JOINTS = tuple(f"q{i}" for i in range(1, 7))
PANELS = (MatrixPanel("J", "Jacobian J (3.4)", "J", ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"),
                      JOINTS),
          MatrixPanel("Ja", "Analytic Jacobian J_a", "Ja", ("v_x", "v_y", "v_z", "α̇_1", "α̇_2",
                                                             "α̇_3"), JOINTS),
          MatrixPanel("B", "B(α): ω = B α̇", "B"))

RADIAL = -math.degrees(math.atan2(0.4, 0.5))  # planar-2r at θ2 = 90°: TCP on x_0
SIX = "articulated-6r"
PRESETS = (
    Preset("planar: jog into the stretched arm", {"mode": "jog", "q1": RADIAL, "q2": 90.0},
           "The TCP moves out along x_0 at 0.05 m/s; θ̇2 = −r ṙ/(a1 a2 sin θ2) grows as the arm "
           "stretches until the jog stops: singularity ahead."),
    Preset("planar statics q = (0°, 90°)", {"mode": "statics", "q1": 0.0, "q2": 90.0},
           "10 N down at the TCP: τ = (−5.0, 0.0) N m — the force line passes through joint 2."),
    Preset("planar stretched arm (θ2 = 0)", {"q1": 0.0, "q2": 0.0}, "det J = 0.2 sin θ2 = 0: "
           "rank 1, the dashed arrow along the arm is the direction no joint rate makes."),
    Preset("6R wrist singularity q5 = 0", {"robot": SIX, "q5": 0.0}, "Axes 4 and 6 line up: "
           "J loses rank far from the workspace boundary; σ_min = 0."),
    Preset("6R shoulder singularity (wrist centre on z_0)", {"robot": SIX, "q2": 120.0,
           "q3": -60.0, "q5": -60.0}, "The wrist centre sits on the axis of joint 1: turning "
           "q1 does not move it, and one tool direction is lost."),
    Preset("ZYZ representation singularity", {"robot": SIX, "angles": "ZYZ"}, "At home the tool z "
           "axis is antiparallel to z_0 (θ = 180°): J has rank 6, but J_a does not exist."),
    Preset("redundant planar-3r: least-norm jog", {"robot": "planar-3r", "mode": "jog"},
           "Three joints for (v_x, v_y): q̇ = J⁺ ξ, the joint rates of least norm."))


def build(params: Mapping[str, Any]) -> VelocityRuntime:
    """The running page: one catalogue arm in velocity, jog or statics mode."""
    return VelocityRuntime(params)


SPEC = LabSpec(
    id="jacobian-statics", title="Jacobian, statics and singularities",
    section="Seed 000 §3.5.2-3.5.3; seed 001 §1.4.3, §3.2-3.3",
    summary="Joint rates to tool twists, wrenches to joint torques, and a jog into a singularity.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, panels=PANELS, presets=PRESETS,
    build=build, actions=(Action("jog", "jog", "start the jog from where the arm is"),
                          Action("stop", "stop", "hold the arm"),
                          Action("back_to_start", "back to start", "the start pose, t = 0")),
    tasks=("Load the jog preset: which joint rate blows up, and when does the jog stop?",
           "Statics: turn q1 with f fixed — when does joint 2 carry no torque?",
           "Switch the ellipsoid to force: where the arm is fast, it pushes weakly.",
           "6R at home: pick ZYZ for J_a — is the arm singular or only the angles?",
           "Jog in the tool frame K_W: what changes in the path?"))
