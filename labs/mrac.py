"""MRAC: single-axis loops whose gains K_P(t), K_V(t) adapt to the changing inertia.

Seed 000 §5.3 (Fig. 5.6-5.8, (5.23)-(5.25)). Joint 1 swings while the arm folds and stretches
(the TRUE M*_11 changes a lot); a frozen-gain twin (`app.lab.shadow`) measures the gain.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math

import numpy as np

from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.mrac import MRAC
from app.lab.arm_params import plant_params
from app.lab.charts import joints_plot
from app.lab.shadow import ShadowedArmRuntime, rms_plots, rms_signals
from app.lab.spec import DEG, Action, LabSpec, MatrixPanel, Param, Plot, Preset, Series, Signal
from app.sim.scenario import Scenario, back_and_forth

TEXT = r"""### Model-referenced adaptive control (seed 000 §5.3)

One loop per joint (Fig. 5.8): $u = K_P(t)\,(q_d - q) - K_V(t)\,\dot q$. Joint $i$ sees
$M^*_{ii}(t)\,\ddot q + F_D\,\dot q = u$ − coupling: its inertia changes with pose and load.
The closed loop $$\frac{M^*}{K_P}\,\ddot q + \frac{K_V + F_D}{K_P}\,\dot q + q = q_d \tag{5.24}$$
should match the reference model, a PT2 with $a = T^2$, $b = 2dT$ (the table beside the plots):
$$a\,\ddot q_R + b\,\dot q_R + q_R = q_d \tag{5.23}$$
i.e. $\alpha(t) = M^*/K_P \approx a$, $\beta(t) = (K_V + F_D^*)/K_P \approx b$ (5.25): the plots
$\alpha/a$ (TRUE $M^*_{ii}$) and $\beta/b$. **Lyapunov rule** (default, stable for slowly varying
$M^*$), from $\varepsilon = q_R - q$ and $\varepsilon_f = \lambda\varepsilon + \dot\varepsilon$:
$$\dot K_P = \gamma_P\,\varepsilon_f\,(q_d - q), \quad \dot K_V = -\gamma_V\,\varepsilon_f\,\dot q$$
**MIT rule** (gradient): $\dot K_P = \gamma_P\varepsilon z_P$, $\dot K_V = -\gamma_V\varepsilon
z_V$, $z$ filtered by the reference model (Dubowsky & DesForges). **Frozen shadow**: a twin
plant with $K_P$, $K_V$ held at their start values runs in step; RMS($\varepsilon$) of both
over 2 s shows what the adaptation gains — little when $M^*$ varies fast for a small
$\gamma$. **Drop load**: the gains are suddenly too high — weakly damped oscillations in
$\varepsilon$ — until they re-adapt. Gravity stays uncompensated unless *g comp.*
"""

# Folded and stretched arm configurations of the "swing" motion [deg] (joint 1 swings).
SWING = {"articulated-6r": ((0.0, 90.0, -150.0, 0.0, 0.0, 0.0), (0.0, 10.0, -10.0, 0.0, 0.0, 0.0)),
         "planar-2r": ((0.0, 150.0), (0.0, 10.0))}
REF, ADAPT, MOTION = "Reference model", "Adaptation", "Desired motion"
DROP = {"gravity": True, "motion": "steps", "period": 3.0, "amplitude": 20.0}  # 20° steps
PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", "RV6 drive (u = U_s [V]) or planar-2r "
          "(u = τ [N m])", kind="choice", options=tuple(SWING), route="rebuild", group="Robot"),
    *(Param(name, label, unit, lo, hi, step, default, doc, route=route, group=group)
      for name, label, unit, lo, hi, step, default, route, group, doc in (
          ("T", "T", "s", 0.02, 1.0, 0.01, 0.1, "gains", REF, "a = T² in (5.23)"),
          ("d", "d", "", 0.3, 2.0, 0.05, 1.0, "gains", REF, "damping: b = 2 d T in (5.23)"),
          ("gamma_P", "γ_P", "1/rad²", 0.0, 4000.0, 1.0, 400.0, "gains", ADAPT,
           "adaptation gain of K_P, relative to the start gain K_P0 = M*_ii/a"),
          ("gamma_V", "γ_V", "1/rad²", 0.0, 400.0, 0.1, 40.0, "gains", ADAPT,
           "adaptation gain of K_V, relative to K_P0"),
          ("mu", "μ", "", 0.0, 100.0, 0.5, 0.0, "gains", ADAPT, "normalisation 1/(1 + μ |w|²)"),
          ("amplitude", "Δq_1", "deg", 0.0, 90.0, 1.0, 45.0, "scenario", MOTION,
           "joint 1 swing (±) or step size"),
          ("period", "P", "s", 0.5, 10.0, 0.1, 2.0, "scenario", MOTION, "one move plus dwell"))),
    *(Param(name, label, "", 0, 1, 1, default, doc, kind="bool", route=route, group=group)
      for name, label, default, route, group, doc in (
          ("adapt", "adapt", True, "gains", ADAPT, "off: K_P, K_V frozen at their start values"),
          ("gravity", "g comp.", False, "gains", ADAPT, "add the model's gravity input (not in "
           "the seed's scheme)"),
          ("shadow", "frozen shadow", False, "rebuild", "Comparison", "a twin plant with the "
           "gains frozen at their start values, in step (restarts at t = 0; a second loop)"))),
    *(Param(name, label, "", 0, 0, 0, options[0], doc, kind="choice", options=options,
            route=route, group=group) for name, label, options, route, group, doc in (
        ("rule", "rule", ("lyapunov", "mit"), "controller", ADAPT, "Lyapunov (Parks) or MIT"),
        ("motion", "q_d", ("swing", "steps"), "scenario", MOTION, "swing: joint 1 swings while "
         "the arm folds and stretches; steps: on all joints from the stretched arm"))),
    *plant_params(5.0, False, "point mass at the flange; 'Drop load' removes it until reset"),
)
SIGNALS = (*(Signal(name, unit, (6,), doc, label, per_joint=True) for name, unit, doc, label in (
    ("q", "rad", "joint angles", "q"), ("q_d", "rad", "desired joint angles", "q_d"),
    ("q_R", "rad", "reference model response (5.23)", "q_R"), ("eps", "rad", "ε = q_R − q", "ε"),
    ("K_P", "V/rad", "adapted gain", "K_P"), ("K_V", "V s/rad", "adapted gain", "K_V"),
    ("M_star", "V s²/rad", "TRUE M*_ii of the plant (payload included)", "M*_ii"),
    ("alpha_ratio", "", "M*_ii / (K_P a): 1 when (5.25) holds", "α/a"), ("u", "V", "input", "u"),
    ("beta_ratio", "", "(K_V + F_D*) / (K_P b): 1 when (5.25) holds", "β/b"))),
    *rms_signals("ε", "rad"),
    Signal("ab", "s", (1, 2), "a = T² [s²], b = 2dT [s] of (5.23)", "a, b", col_units=("s²", "s")))
PLOTS = (
    Plot("q1", "Joint 1: q vs q_R", "deg", tuple(Series(x, 0, f"{x},1", x != "q")
                                                 for x in ("q", "q_R", "q_d")), DEG),
    joints_plot("eps", "ε = q_R − q", "deg", "ε", 3, DEG), *rms_plots("ε", "deg", DEG),
    *(joints_plot(name, title, unit, label, 3) for name, title, unit, label in (
        ("K_P", "K_P", "V/rad", "K_P,"), ("K_V", "K_V", "V s/rad", "K_V,"),
        ("alpha_ratio", "α/a = M*/(K_P a)", "", "α"), ("beta_ratio", "β/b", "", "β"),
        ("M_star", "True M*_ii", "V s²/rad", "M*_"))))


class MRACRuntime(ShadowedArmRuntime):
    """Plant + MRAC (nominal start gains) + swing or steps; the frozen twin with ``shadow``."""

    own_signals = ("q", "q_d", "q_R", "eps", "K_P", "K_V", "M_star", "alpha_ratio", "u",
                   "beta_ratio", "ab")
    ghost_signal, twin_overrides = "q_R", {"adapt": False}
    gain_names = ("T", "d", "gamma_P", "gamma_V", "mu", "adapt", "gravity")

    def build_controller(self, params: dict, model: RobotModel) -> MRAC:
        return MRAC(model, rule=params["rule"], **self.gains(params))

    def build_scenario(self, params: dict, model: RobotModel) -> Scenario:
        """swing: folded/−Δq_1 <-> stretched/+Δq_1; steps: +Δq from the stretched arm."""
        folded, stretched = (np.radians(p) for p in SWING[model.robot.name])
        amp, swing = math.radians(params["amplitude"]), params["motion"] == "swing"
        a, b = (folded - amp * np.eye(model.n)[0], stretched + amp * np.eye(model.n)[0]) \
            if swing else (stretched, stretched + amp)
        return back_and_forth("quintic" if swing else "steps", a, b, params["period"], 0.7)

    def own_sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        s, c = self.controller.signals(), self.controller
        M_true = np.diag(self.true_model().inertia(meas.q))
        return (meas.q, ref.q_d, s["q_R"], s["eps"], s["K_P"], s["K_V"], M_true,
                M_true / (s["K_P"] * c.a), u, s["beta"] / c.b, np.array([[c.a[0], c.b[0]]]))


SPEC = LabSpec(
    id="mrac", title="Model-referenced adaptive control", section="Seed 000 §5.3",
    summary="Single-joint loops that retune K_P, K_V while the arm's inertia changes — "
            "and ring when the load drops.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=MRACRuntime,
    panels=(MatrixPanel("ab", "Reference model (5.23)", "ab", ("PT2",), ("a = T²", "b = 2dT"),
                        ("s²", "s")),),
    actions=(Action("drop_load", "Drop load", "the payload falls off; reset brings it back"),),
    presets=(
        Preset("adaptation on", {}, "M*_11 swings with the pose; K_P follows, α/a stays near 1."),
        Preset("compare with frozen gains", {"shadow": True}, "A twin with K_P, K_V frozen runs "
               "the same swing: its RMS(ε) is about 5 times larger on joint 1 (ratio plot)."),
        Preset("fast swing, slow adaptation", {"period": 0.5, "gamma_P": 1.0, "gamma_V": 0.1,
               "shadow": True}, "M* changes faster than K_P can follow: the frozen twin's "
               "RMS(ε) is hardly larger (ratio about 2, 1.7, 1.2 on joints 1-3)."),
        Preset("MIT rule", {"rule": "mit"}, "The gradient rule: adapts too, without a "
               "stability guarantee — raise γ_P and watch it oscillate."),
        Preset("drop the load, watch it ring", {**DROP, "payload": 20.0}, "Press Drop load "
               "between two steps: the gains tuned for 20 kg swing ε_2 back by 70 %."),
        Preset("direct drive: drop the load, watch it ring", {**DROP, "robot": "planar-2r",
               "payload": 1.0}, "Drop load: M*_22 falls fivefold, the next steps ring in ε."),
    ),
    tasks=("Switch the frozen shadow on: how many times smaller is RMS(ε) with adaptation?",
           "Press Drop load: the gains were tuned for the heavy arm — watch ε ring.",
           "Fast swing (P = 0.5 s) with γ_P = 1: why does the adaptation gain so little?",
           "Compare α/a and β/b with 1 while the arm folds and stretches."),
)
