"""Flexible joint: a link driven through a torsional spring — which angle should the PD see?

Seed 001 §7.7 (transfer functions, resonance; motor-PD stable for all gains, link-PD
unstable from K_P = k), §8.1-8.3 (ad_f^k g, Frobenius, feedback linearization), §5.2 (the
geared link): MuJoCo's rotor and link coupled by the spring k, swept by sines.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math

import numpy as np

from app.control import flexible as fx
from app.control.base import Controller, Measurement, Setpoint
from app.lab import flexible_runtime as fr
from app.lab.charts import root_locus_plot
from app.lab.spec import Action, LabSpec, Param, Plot, Preset, Series, Signal
from app.robots.flexible_link import FLEX, FlexibleJointParams
from app.sim.scenario import Steps

TEXT = r"""### A flexible joint (seed 001 §7.7, §8)

Link angle $q_1$, motor angle $q_2$, spring $k$ (§5.2's geared link reflected: $\theta_m
\leftarrow \theta_m/r$, $J_m \leftarrow r^2 J_m = J$; as $k \to \infty$ the rigid
$(r^2J_m + J_l)\ddot\theta + Mgl\sin\theta = r\,u$):
$$I\ddot q_1 + B_l\dot q_1 + Mgl\sin q_1 + k(q_1 - q_2) = 0, \qquad
J\ddot q_2 + B_m\dot q_2 + k(q_2 - q_1) = u$$
With $p_l = Is^2 + B_ls + k$, $p_m = Js^2 + B_ms + k$ (§7.7, $Mgl = 0$):
$$\frac{\Theta_l}{U} = \frac{k}{p_l p_m - k^2}, \qquad
\frac{\Theta_m}{U} = \frac{p_l}{p_l p_m - k^2}$$
without friction: resonance $\omega_r = \sqrt{k(J+I)/(JI)}$, in $\Theta_m/U$ antiresonance
$\omega_a = \sqrt{k/I}$ (the Bode plot; **Sine sweep** measures both). **Motor-PD**,
$u = K_P(q_{2,d} - q_2) - K_D\dot q_2$ (+ $Mgl\sin q_d$): stable for all gains. **Link-PD**
(sensor and actuator on opposite sides of the spring): with $B_m$, $K_D = 0$ unstable from
**$K_P = k$**. **Feedback linearization** (§8.1-8.3): $\dot x = f(x) + g u$, $g = (0, 0, 0,
1/J)$; $X_{k+1} = \mathrm{ad}_f^k g = [f, X_k]$, $[f, g] = \frac{\partial g}{\partial x}f -
\frac{\partial f}{\partial x}g$, are constant: $[X_1\,X_2\,X_3\,X_4]$ (the panel) has
$\det = k^2/(J^4I^2)$, rank 4 iff $k \ne 0$, and $[X_i, X_j] = 0$ (involutive, Frobenius).
$L_{X_1}T_1 = L_{X_2}T_1 = L_{X_3}T_1 = 0$ gives $y_1 = T_1 = q_1$, $y_2 = \dot q_1$,
$$y_3 = -\frac{Mgl\sin q_1 + k(q_1 - q_2)}{I}, \qquad
y_4 = -\frac{Mgl\cos q_1 + k}{I}\,\dot q_1 + \frac{k}{I}\,\dot q_2$$
and $u = \alpha(x) + \beta(x)\,v$, $\beta = IJ/k$, makes $\dot y_4 = y_1^{(4)} = v$;
$v = -c_0(y_1 - q_d) - c_1 y_2 - c_2 y_3 - c_3 y_4$ puts the error poles at $p_1 \ldots p_4$.
Seed 001 prints $\frac{Mgl}{I}\cos(x_1)\,x_2^2$ in $\alpha$; the derivative gives $\sin(x_1)$.
"""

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
          ("Kp", "K_P", "N m/rad", *fr.KP_RANGE, 1.0, 30.0, "gains", "Controller", "PD gain"),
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
    *(Signal(name, unit, (), doc, label) for name, unit, doc, label in (
        ("q1", "rad", "link angle", "q1"), ("q2", "rad", "motor angle", "q2"),
        ("q_d", "rad", "link set point", "q_d"), ("u", "N m", "motor torque", "u"),
        ("tau_s", "N m", "spring torque k (q2 − q1) on the link", "τ_s"),
        ("energy", "J", "½Iq̇1² + ½Jq̇2² + Mgl(1 − cos q1) + ½k(q1 − q2)²", "E"),
        ("v", "rad/s⁴", "input of the chain ẏ4 = v: the FL law's, else (u − α)/β", "v"))),
    Signal("poles", "1/s", (4, 2), "closed-loop poles (Re, Im), linearised at q_d", "poles"),
    Signal("y", "rad", (4,), "linearising coordinates y = T(x) (§8.3.3 Step 4)", "y",
           units=("rad", "rad/s", "rad/s²", "rad/s³")),
    *fr.locus_signals(), *fr.analysis_signals(),
)
PLOTS = (
    Plot("angles", "Link and motor", "deg", tuple(Series(x, None, x, x == "q_d")
                                                  for x in ("q1", "q2", "q_d")), math.degrees(1)),
    Plot("torques", "Torques", "N m", (Series("u", None, "u"), Series("tau_s", None, "τ_s"))),
    root_locus_plot("locus", "Root locus over K_P (markers: the poles now)"), fr.bode_plot(),
)


class FlexibleJointRuntime(fr.FlexibleSimRuntime):
    """FlexiblePlant (MuJoCo) + MotorPD / LinkPD / FeedbackLinearization + steps."""

    signal_names = ("q1", "q2", "q_d", "tau_s", "u", "poles", "energy", "y", "v")

    def gains(self, params: dict) -> dict:
        if params["controller"] == "FL":
            return {"poles": [params[name] for name in POLES]}
        return {"Kp": params["Kp"], "Kd": params["Kd"]}

    def build_controller(self, params: dict, p: FlexibleJointParams) -> Controller:
        laws = {"motor-PD": fx.MotorPD, "link-PD": fx.LinkPD, "FL": fx.FeedbackLinearization}
        return laws[params["controller"]](p, **self.gains(params))

    def build_scenario(self, params: dict, p: FlexibleJointParams) -> Steps:
        """Link set point: Δq_d at t = 0, back to hanging after P, and so on."""
        return Steps([[math.radians(params["amplitude"]), 0.0], [0.0, 0.0]],
                     period=params["period"])

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        (q1, q2), q_d, kind = meas.q, float(ref.q_d[0]), _KIND[self.params["controller"]]
        poles = self.poles_at(kind, self.gains(self.params), q_d)
        return (q1, q2, q_d, self.model.k * (q2 - q1), float(u[0]), poles,
                self.energy(meas.q, meas.qd), *self.fl_signals(meas, float(u[0])))

    def values(self) -> dict:
        out, kind = super().values(), _KIND[self.params["controller"]]
        return {**out, **self.locus_values(kind, self.params["Kd"], out["poles"], out["q_d"])}


SPEC = LabSpec(
    id="flexible-joint", title="Flexible joint", section="Seed 001 §5.2, §7.7, §8.1-8.3",
    summary="PD on the motor is always stable, PD on the link is not; a sine sweep finds the "
            "resonances; feedback linearization puts the poles where you want.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=FlexibleJointRuntime,
    panels=fr.analysis_panels(),
    actions=(Action("sweep", "Sine sweep", "measure Θ_l/U, Θ_m/U of the plant now (a copy)"),),
    presets=(
        Preset("motor-PD, high gains (still stable)", {"Kp": 200.0, "Kd": 10.0}, "Every "
               "branch of the locus stays left of the imaginary axis: the step settles."),
        Preset("link-PD below k (stable)", {"controller": "link-PD", "Kp": 15.0},
               "K_P = 15 < k = 20: poles just left of the axis, the link rings down slowly."),
        Preset("link-PD above k (unstable)", {"controller": "link-PD", "Kp": 30.0}, "K_P = 30 "
               "> k: two poles right of the axis; it grows until the spring winds past 180°."),
        Preset("feedback linearization", {"controller": "FL", "B_m": 0.0}, "The error decays "
               "as the four chosen poles say, slowest p1 = −4 1/s, whatever Mgl."),
        Preset("sine sweep: no gravity, no friction", {"Mgl": 0.0, "B_m": 0.0}, "Press Sine "
               "sweep: the points find ω_r = 17.9 and ω_a = 10.9 rad/s on the model curves."),
    ),
    tasks=("Motor-PD: push K_P and K_D to their maxima — does any pole cross the axis?",
           "Link-PD with K_D = 0: raise K_P past k and watch the marked poles cross.",
           "Sine sweep with Mgl = 0, B_m = 0: where are the peak and the dip? Halve k.",
           "FL: move p1 towards 0 — the step response gets slower, never oscillates."),
)
