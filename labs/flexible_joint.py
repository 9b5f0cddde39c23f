"""Flexible joint: a link driven through a torsional spring — which angle should the PD see?

Seed 001 §7.7 (motor-PD stable for all gains, link-PD unstable from K_P = k) and §8.3.3
(feedback linearization): MuJoCo's rotor and link coupled by the spring k, the PD's root
locus over its K_P range as a state value ``locus`` (N, 4, 2), drawn with the poles.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.control import flexible as fx
from app.control.base import Controller, Measurement, Setpoint
from app.lab.charts import root_locus_plot
from app.lab.flexible_runtime import FlexibleSimRuntime
from app.lab.spec import LabSpec, Param, Plot, Preset, Series, Signal
from app.robots.flexible_link import FLEX, FlexibleJointParams
from app.sim.scenario import Steps

TEXT = r"""### A flexible joint (seed 001 §7.7, §8.3.3)

Link angle $q_1$, motor angle $q_2$ (reflected through the gear), spring $k$ between them:
$$I\ddot q_1 + B_l\dot q_1 + Mgl\sin q_1 + k(q_1 - q_2) = 0, \qquad
J\ddot q_2 + B_m\dot q_2 + k(q_2 - q_1) = u$$
**PD on the motor angle**, $u = K_P(q_{2,d} - q_2) - K_D\dot q_2$ (plus the holding torque
$Mgl\sin q_d$): the root locus stays in the left half plane — stable for *all* gains.

**PD on the link angle**, $u = K_P(q_d - q_1) - K_D\dot q_1$: sensor and actuator sit on
opposite sides of the spring (non-collocated). Without friction it is never asymptotically
stable; with motor friction $B_m$ and $K_D = 0$ it loses stability when **$K_P$ reaches
$k$** (§7.7): the locus crosses the imaginary axis there.

**Feedback linearization** (§8.3.3): with $y_1 = q_1$, $y_2 = \dot q_1$,
$$y_3 = -\frac{Mgl\sin q_1 + k(q_1 - q_2)}{I}, \qquad
y_4 = -\frac{Mgl\cos q_1 + k}{I}\,\dot q_1 + \frac{k}{I}\,\dot q_2$$
and $u = \alpha(x) + \beta(x)\,v$, $\beta = IJ/k$, the plant becomes $y_1^{(4)} = v$; then
$v = -c_0(y_1 - q_d) - c_1 y_2 - c_2 y_3 - c_3 y_4$ puts the error poles at $p_1 \ldots p_4$:
$s^4 + c_3 s^3 + c_2 s^2 + c_1 s + c_0 = \prod_i (s - p_i)$. Seed 001 prints
$\frac{Mgl}{I}\cos(x_1)\,x_2^2$ in $\alpha$; the derivative gives $\frac{Mgl}{I}\sin(x_1)\,x_2^2$.
"""

KP_RANGE, LOCUS_POINTS = (1.0, 200.0), 60
LOCUS_KP = np.linspace(*KP_RANGE, LOCUS_POINTS)
_KIND = {"motor-PD": "motor_pd", "link-PD": "link_pd", "FL": "fl"}
POLES = ("p1", "p2", "p3", "p4")


PARAMS = (
    Param("controller", "controller", "", 0, 0, 0, "motor-PD", kind="choice",
          options=tuple(_KIND), route="controller", group="Controller",
          implies={"link-PD": {"Kp": 10.0, "Kd": 0.0}, "motor-PD": {"Kp": 30.0, "Kd": 1.0}},
          hides={"motor-PD": POLES, "link-PD": POLES, "FL": ("Kp", "Kd")},
          doc="PD on the motor angle q2, PD on the link angle q1 (§7.7; comes with K_P = 10 "
              "< k, K_D = 0), or feedback linearization with pole placement (§8.3.3)"),
    *(Param(name, label, unit, lo, hi, step, default, doc, route=route, group=group)
      for name, label, unit, lo, hi, step, default, route, group, doc in (
          ("Kp", "K_P", "N m/rad", *KP_RANGE, 1.0, 30.0, "gains", "Controller", "PD gain"),
          ("Kd", "K_D", "N m s/rad", 0.0, 10.0, 0.05, 1.0, "gains", "Controller", "PD damping"),
          *((name, name, "1/s", -40.0, -0.5, 0.5, -4.0 * (i + 1), "gains", "FL poles",
             "error pole, FL (§8.3.3)") for i, name in enumerate(POLES)),
          ("k", "k", "N m/rad", 2.0, 200.0, 1.0, FLEX.k, "model", "Plant", "joint stiffness"),
          ("J", "J", "kg m²", 0.02, 1.0, 0.01, FLEX.J, "model", "Plant", "rotor inertia r² J_m"),
          ("I", "I", "kg m²", 0.05, 1.0, 0.01, round(FLEX.I, 3), "model", "Plant", "link inertia"),
          ("Mgl", "Mgl", "N m", 0.0, 10.0, 0.05, FLEX.Mgl, "model", "Plant", "gravity torque"),
          ("B_m", "B_m", "N m s/rad", 0.0, 2.0, 0.01, 0.5, "model", "Plant", "motor friction"),
          ("B_l", "B_l", "N m s/rad", 0.0, 1.0, 0.01, 0.0, "model", "Plant", "link friction"),
          ("amplitude", "Δq_d", "deg", -90.0, 90.0, 1.0, 20.0, "scenario", "Desired motion",
           "link set-point step from hanging"),
          ("period", "P", "s", 0.5, 20.0, 0.5, 4.0, "scenario", "Desired motion", "step period"))),
)
SIGNALS = (
    Signal("q1", "rad", (), "link angle", "q1"), Signal("q2", "rad", (), "motor angle", "q2"),
    Signal("q_d", "rad", (), "link set point", "q_d"), Signal("u", "N m", (), "motor torque", "u"),
    Signal("tau_s", "N m", (), "spring torque k (q2 − q1) on the link", "τ_s"),
    Signal("poles", "1/s", (4, 2), "closed-loop poles (Re, Im), linearised at q_d", "poles"),
    Signal("energy", "J", (), "½Iq̇1² + ½Jq̇2² + Mgl(1 − cos q1) + ½k(q1 − q2)²", "E"),
    Signal("locus", "1/s", (LOCUS_POINTS, 4, 2), "root locus (Re, Im) over the K_P range",
           "locus", record=False),
    Signal("locus_Kp", "N m/rad", (LOCUS_POINTS,), "the gains of the locus", record=False),
    Signal("link_pd_limit", "N m/rad", (), "link-PD's K_P limit (Routh-Hurwitz)", record=False),
)
PLOTS = (
    Plot("angles", "Link and motor", "deg", (Series("q1", None, "q1"), Series("q2", None, "q2"),
                                            Series("q_d", None, "q_d", True)), math.degrees(1)),
    Plot("torques", "Torques", "N m", (Series("u", None, "u"), Series("tau_s", None, "τ_s"))),
    root_locus_plot("locus", "Root locus over K_P (markers: the poles now)"),
)


class FlexibleJointRuntime(FlexibleSimRuntime):
    """FlexiblePlant (MuJoCo) + MotorPD / LinkPD / FeedbackLinearization + steps."""

    signal_names = ("q1", "q2", "q_d", "tau_s", "u", "poles", "energy")
    kinds = _KIND

    def gains(self, params: Mapping[str, Any]) -> dict[str, Any]:
        if params["controller"] == "FL":
            return {"poles": [params[name] for name in POLES]}
        return {"Kp": params["Kp"], "Kd": params["Kd"]}

    def build_controller(self, params: Mapping[str, Any], p: FlexibleJointParams) -> Controller:
        laws = {"motor-PD": fx.MotorPD, "link-PD": fx.LinkPD, "FL": fx.FeedbackLinearization}
        return laws[params["controller"]](p, **self.gains(params))

    def build_scenario(self, params: Mapping[str, Any], p: FlexibleJointParams) -> Steps:
        """Link set point: Δq_d at t = 0, back to hanging after P, and so on."""
        return Steps([[math.radians(params["amplitude"]), 0.0], [0.0, 0.0]],
                     period=params["period"])

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        q1, q2, q_d = float(meas.q[0]), float(meas.q[1]), float(ref.q_d[0])
        return (q1, q2, q_d, self.model.k * (q2 - q1), float(u[0]), self.poles_at(q_d),
                self.energy(meas.q, meas.qd))

    def values(self) -> dict[str, Any]:
        out = super().values()
        out.update(locus=self.locus(LOCUS_KP, out["q_d"]), locus_Kp=LOCUS_KP,
                   link_pd_limit=fx.link_pd_stability_limit(self.model, Kd=self.params["Kd"]))
        return out


SPEC = LabSpec(
    id="flexible-joint", title="Flexible joint", section="Seed 001 §7.7, §8.3.3",
    summary="PD on the motor is always stable, PD on the link is not; feedback linearization "
            "puts the poles where you want.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=FlexibleJointRuntime,
    presets=(
        Preset("motor-PD, high gains (still stable)", {"Kp": 200.0, "Kd": 10.0}, "Every "
               "branch of the locus stays left of the imaginary axis: the step settles."),
        Preset("link-PD below k (stable)", {"controller": "link-PD", "Kp": 15.0},
               "K_P = 15 < k = 20: poles just left of the axis, the link rings down slowly."),
        Preset("link-PD above k (unstable)", {"controller": "link-PD", "Kp": 30.0}, "K_P = 30 "
               "> k: two poles right of the axis; it grows until the spring winds past 180°."),
        Preset("feedback linearization", {"controller": "FL", "B_m": 0.0}, "The error decays "
               "as the four chosen poles say, slowest p1 = −4 1/s, whatever Mgl."),
    ),
    tasks=("Motor-PD: push K_P and K_D to their maxima — does any pole cross the axis?",
           "Link-PD with K_D = 0: raise K_P past k and watch the marked poles cross.",
           "Halve k: where does link-PD's limit move (link_pd_limit)?",
           "FL: move p1 towards 0 — the step response gets slower, never oscillates."),
)
