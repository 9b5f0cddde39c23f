"""Flexible joint: a link driven through a torsional spring — which angle should the PD see?

Seed 001 §7.7 (PD on the motor angle is stable for all gains, PD on the link angle
loses stability when the gain reaches the joint stiffness) and §8.3.3 (exact feedback
linearization with T1..T4, α, β, then pole placement on y'''' = v). The plant is
MuJoCo's rotor and link coupled by the spring k; the controller believes the same
I, J, k, Mgl, B. The root locus of the chosen PD over its K_P range is a state value
(``locus`` (N, 4, 2): Re, Im per branch) drawn with the current poles.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from functools import lru_cache
from typing import Any

import numpy as np

from app.control import flexible as fx
from app.control.base import Controller, Measurement, Setpoint
from app.lab.scene import pose_from
from app.lab.sim_runtime import SimRuntime
from app.lab.spec import (
    LabSpec,
    Param,
    Pick,
    Plot,
    Preset,
    SceneNode,
    Series,
    Shape,
    Signal,
    XYPlot,
    XYSeries,
)
from app.robots.flexible_link import FLEX, LENGTH, FlexibleJointParams
from app.sim.flexible_plant import FlexiblePlant
from app.sim.scenario import Steps

TEXT = r"""
### A flexible joint (seed 001 §7.7, §8.3.3)

Link angle $q_1$, motor angle $q_2$ (reflected through the gear), spring $k$ between them:
$$I\ddot q_1 + B_l\dot q_1 + Mgl\sin q_1 + k(q_1 - q_2) = 0, \qquad
J\ddot q_2 + B_m\dot q_2 + k(q_2 - q_1) = u$$
**PD on the motor angle**, $u = K_P(q_{2,d} - q_2) - K_D\dot q_2$ (plus the holding torque
$Mgl\sin q_d$): the root locus stays in the left half plane — stable for *all* gains.

**PD on the link angle**, $u = K_P(q_d - q_1) - K_D\dot q_1$: sensor and actuator sit on
opposite sides of the spring (non-collocated). Without friction it is never
asymptotically stable; with motor friction $B_m$ and $K_D = 0$ it loses stability when
**$K_P$ reaches $k$** (§7.7): the locus crosses the imaginary axis there.

**Feedback linearization** (§8.3.3): with $y_1 = q_1$, $y_2 = \dot q_1$,
$$y_3 = -\frac{Mgl\sin q_1 + k(q_1 - q_2)}{I}, \qquad
y_4 = -\frac{Mgl\cos q_1 + k}{I}\,\dot q_1 + \frac{k}{I}\,\dot q_2$$
and $u = \alpha(x) + \beta(x)\,v$, $\beta = IJ/k$, the plant becomes $y_1^{(4)} = v$; then
$v = -c_0(y_1 - q_d) - c_1 y_2 - c_2 y_3 - c_3 y_4$ puts the four error poles at
$p_1 \ldots p_4$: $s^4 + c_3 s^3 + c_2 s^2 + c_1 s + c_0 = \prod_i (s - p_i)$. Seed 001
prints $\frac{Mgl}{I}\cos(x_1)\,x_2^2$ in $\alpha$; the derivative gives
$\frac{Mgl}{I}\sin(x_1)\,x_2^2$, which the controller uses.
"""

DEG = math.degrees(1.0)
KP_RANGE, LOCUS_POINTS = (1.0, 200.0), 60
_KIND = {"motor-PD": "motor_pd", "link-PD": "link_pd", "FL": "fl"}
POLES = ("p1", "p2", "p3", "p4")
PLANT_KEYS = ("k", "J", "I", "Mgl", "B_m", "B_l")


def _p(name: str, label: str, unit: str, lo: float, hi: float, step: float, default: float,
       route: str, group: str, doc: str) -> Param:
    return Param(name, label, unit, lo, hi, step, default, doc, route=route, group=group)


PARAMS = (
    Param("controller", "controller", "", 0, 0, 0, "motor-PD", kind="choice",
          options=tuple(_KIND), route="controller", group="Controller",
          implies={"link-PD": {"Kp": 10.0, "Kd": 0.0}, "motor-PD": {"Kp": 30.0, "Kd": 1.0}},
          doc="PD on the motor angle q2, PD on the link angle q1 (§7.7; comes with K_P = 10 "
              "< k, K_D = 0), or feedback linearization with pole placement (§8.3.3)"),
    _p("Kp", "K_P", "N m/rad", *KP_RANGE, 1.0, 30.0, "gains", "Controller", "PD gain"),
    _p("Kd", "K_D", "N m s/rad", 0.0, 10.0, 0.05, 1.0, "gains", "Controller", "PD damping"),
    *(_p(name, name, "1/s", -40.0, -0.5, 0.5, -4.0 * (i + 1), "gains", "FL poles",
         "error pole of the linearised loop y'''' = v") for i, name in enumerate(POLES)),
    _p("k", "k", "N m/rad", 2.0, 200.0, 1.0, FLEX.k, "model", "Plant", "joint stiffness"),
    _p("J", "J", "kg m²", 0.02, 1.0, 0.01, FLEX.J, "model", "Plant", "rotor inertia r² J_m"),
    _p("I", "I", "kg m²", 0.05, 1.0, 0.01, round(FLEX.I, 3), "model", "Plant", "link inertia"),
    _p("Mgl", "Mgl", "N m", 0.0, 10.0, 0.05, FLEX.Mgl, "model", "Plant", "gravity torque M g l"),
    _p("B_m", "B_m", "N m s/rad", 0.0, 2.0, 0.01, 0.5, "model", "Plant", "motor-side friction"),
    _p("B_l", "B_l", "N m s/rad", 0.0, 1.0, 0.01, 0.0, "model", "Plant", "link-side friction"),
    _p("amplitude", "Δq_d", "deg", -90.0, 90.0, 1.0, 20.0, "scenario", "Desired motion",
       "link set-point step from hanging (q1 = 0)"),
    _p("period", "P", "s", 0.5, 20.0, 0.5, 4.0, "scenario", "Desired motion",
       "time between steps"),
)
SIGNALS = (
    Signal("q1", "rad", (), "link angle", "q1"),
    Signal("q2", "rad", (), "motor angle (reflected)", "q2"),
    Signal("q_d", "rad", (), "link set point", "q_d"),
    Signal("tau_s", "N m", (), "spring torque k (q2 − q1) on the link", "τ_s"),
    Signal("u", "N m", (), "motor torque", "u"),
    Signal("poles", "1/s", (4, 2), "closed-loop poles (Re, Im), linearised at q_d", "poles"),
    Signal("energy", "J", (), "½Iq̇1² + ½Jq̇2² + Mgl(1 − cos q1) + ½k(q1 − q2)²", "E"),
    Signal("locus", "1/s", (LOCUS_POINTS, 4, 2), "root locus (Re, Im) over the K_P range",
           "locus", record=False),
    Signal("locus_Kp", "N m/rad", (LOCUS_POINTS,), "the gains of the locus", record=False),
    Signal("link_pd_limit", "N m/rad", (), "link-PD's K_P limit (Routh-Hurwitz)", record=False),
)
PLOTS = (
    Plot("angles", "Link and motor", "deg", (Series("q1", None, "q1"), Series("q2", None, "q2"),
                                            Series("q_d", None, "q_d", True)), DEG),
    Plot("torques", "Torques", "N m", (Series("u", None, "u"), Series("tau_s", None, "τ_s"))),
    XYPlot("locus", "Root locus over K_P (markers: the poles now)", "Re", "1/s", "Im", "1/s",
           (*(XYSeries(Pick("locus", (None, b, 0), "state"), Pick("locus", (None, b, 1), "state"),
                       f"branch {b + 1}") for b in range(4)),
            *(XYSeries(Pick("poles", (b, 0), "state"), Pick("poles", (b, 1), "state"),
                       f"p{b + 1}", "marker") for b in range(4))), equal=True),
)


def plant_params(params: Mapping[str, Any]) -> FlexibleJointParams:
    """What the plant is and the controller believes; Mgl sets the mass."""
    p = replace(FLEX, **{k: params[k] for k in ("I", "J", "k", "B_m", "B_l")})
    return replace(p, m=params["Mgl"] / (p.g * p.l))


@lru_cache(maxsize=64)
def locus_of(kind: str, Kd: float, p: FlexibleJointParams) -> np.ndarray:
    """(N, 4, 2) Re, Im of the PD's poles over the K_P slider range (FL: its poles)."""
    if kind == "fl":
        return np.zeros((LOCUS_POINTS, 4, 2))
    L = fx.root_locus(kind, np.linspace(*KP_RANGE, LOCUS_POINTS), Kd, p)
    return np.stack((L.real, L.imag), axis=-1)


class FlexibleJointRuntime(SimRuntime):
    """FlexiblePlant (MuJoCo) + MotorPD / LinkPD / FeedbackLinearization + steps."""

    signal_names = ("q1", "q2", "q_d", "tau_s", "u", "poles", "energy")

    def build_model(self, params: Mapping[str, Any]) -> FlexibleJointParams:
        return plant_params(params)

    def build_plant(self, params: Mapping[str, Any], p: FlexibleJointParams) -> FlexiblePlant:
        return FlexiblePlant(p)

    def plant_change(self, params: Mapping[str, Any], p: FlexibleJointParams):
        return lambda: self.plant.set_params(**{k: getattr(p, k) for k in PLANT_KEYS})

    def gains(self, params: Mapping[str, Any]) -> dict[str, Any]:
        if params["controller"] == "FL":
            return {"poles": [params[name] for name in POLES]}
        return {"Kp": params["Kp"], "Kd": params["Kd"]}

    def build_controller(self, params: Mapping[str, Any], p: FlexibleJointParams) -> Controller:
        cls = {"motor-PD": fx.MotorPD, "link-PD": fx.LinkPD}.get(params["controller"])
        return fx.FeedbackLinearization(p, **self.gains(params)) if cls is None \
            else cls(p, **self.gains(params))

    def build_scenario(self, params: Mapping[str, Any], p: FlexibleJointParams) -> Steps:
        """Link set point: Δq_d at t = 0, back to hanging after P, and so on."""
        return Steps([[math.radians(params["amplitude"]), 0.0], [0.0, 0.0]],
                     period=params["period"])

    def start_pose(self, p: FlexibleJointParams, scenario: Steps) -> np.ndarray:
        return np.zeros(2)  # hanging at rest: the first step comes at t = 0

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        return Shape(hidden=frozenset(("Kp", "Kd") if params["controller"] == "FL" else POLES))

    def guard(self) -> str | None:
        """The physical blow-up of an unstable loop: the spring wound past half a turn."""
        q1, q2 = self.plant.q
        if abs(q2 - q1) > math.pi:
            return (f"unstable: the spring is twisted by {math.degrees(q2 - q1):.0f}° at "
                    f"t = {self.plant.t:.2f} s (oscillation grew without bound)")
        return None

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        (q1, q2), (w1, w2), p, q_d = meas.q, meas.qd, self.model, float(ref.q_d[0])
        energy = (0.5 * p.I * w1 * w1 + 0.5 * p.J * w2 * w2 + p.Mgl * (1.0 - math.cos(q1))
                  + 0.5 * p.k * (q1 - q2) ** 2)
        return q1, q2, q_d, p.k * (q2 - q1), float(u[0]), self.poles_at(q_d), energy

    def poles_at(self, q_d: float) -> np.ndarray:
        """(4, 2) Re, Im of the loop's poles linearised at q1 = q_d (kept per set point and
        parameter values: the set point changes only at a step)."""
        key = getattr(self, "_poles", None)
        if key is None or key[0] != q_d or key[1] is not self.params:
            pl = fx.closed_loop_poles(_KIND[self.params["controller"]],
                                      self.gains(self.params), self.model, q1_eq=q_d)
            key = self._poles = (q_d, self.params, np.column_stack((pl.real, pl.imag)))
        return key[2]

    def values(self) -> dict[str, Any]:
        out, kind = super().values(), _KIND[self.params["controller"]]
        out["locus"] = locus_of(kind, self.params["Kd"], self.model).copy()
        if kind == "fl":
            out["locus"] = np.broadcast_to(out["poles"], out["locus"].shape)
        out["locus_Kp"] = np.linspace(*KP_RANGE, LOCUS_POINTS)
        out["link_pd_limit"] = fx.link_pd_stability_limit(self.model, Kd=self.params["Kd"])
        return out

    def scene_nodes(self) -> list[SceneNode]:
        return [SceneNode("link", "capsule", (LENGTH, 0.02), (70, 130, 200)),
                SceneNode("rotor", "box", (0.18, 0.18, 0.02), (120, 120, 120)),
                SceneNode("rotor_mark", "sphere", (0.018,), (230, 160, 40), label="q2"),
                SceneNode("link_mark", "sphere", (0.018,), (200, 60, 60), label="q1"),
                SceneNode("K0", "frame", (0.12,), label="K0"),
                SceneNode("K1", "frame", (0.12,), label="K1")]

    def scene_poses(self) -> dict[str, np.ndarray]:
        K0, K1 = self.plant.frames()
        x_link, z_axis = (K1[:3, 3] - K0[:3, 3]) / LENGTH, K0[:3, 2]  # z: the joint axis
        link = pose_from(np.column_stack((np.cross(z_axis, x_link), z_axis, x_link)), K0[:3, 3])
        rotor = self.plant.rotor_pose()
        return {"link": link, "rotor": rotor, "K0": K0, "K1": K1,
                "rotor_mark": pose_from(rotor[:3, :3], rotor[:3, 3] + 0.08 * rotor[:3, 0]),
                "link_mark": pose_from(link[:3, :3], rotor[:3, 3] + 0.025 * z_axis
                                       + 0.08 * x_link)}


SPEC = LabSpec(
    id="flexible-joint", title="Flexible joint", section="Seed 001 §7.7, §8.3.3",
    summary="PD on the motor is always stable, PD on the link is not; feedback linearization "
            "puts the poles where you want.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=FlexibleJointRuntime,
    presets=(
        Preset("motor-PD, high gains (still stable)", {"Kp": 200.0, "Kd": 10.0}, "Every "
               "branch of the locus stays left of the imaginary axis: the step settles."),
        Preset("link-PD below k (stable)", {"controller": "link-PD", "Kp": 15.0, "Kd": 0.0},
               "K_P = 15 < k = 20: the poles sit just left of the axis, the link rings down "
               "slowly."),
        Preset("link-PD above k (unstable)", {"controller": "link-PD", "Kp": 30.0, "Kd": 0.0},
               "K_P = 30 > k: two poles are right of the axis; the oscillation grows until "
               "the spring winds past half a turn and the session pauses."),
        Preset("feedback linearization", {"controller": "FL", "B_m": 0.0}, "The error decays "
               "as the four chosen poles say, slowest p1 = −4 1/s, whatever Mgl."),
    ),
    tasks=("Motor-PD: push K_P and K_D to their maxima — does any pole cross the axis?",
           "Link-PD with K_D = 0: raise K_P past k and watch the marked poles cross.",
           "Halve k: where does link-PD's limit move (link_pd_limit)?",
           "FL: move p1 towards 0 — the step response gets slower, never oscillates."),
)
