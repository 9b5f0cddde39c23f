"""MRAC: single-axis loops whose gains K_P(t), K_V(t) adapt to the changing inertia.

Seed 000 §5.3 (Fig. 5.6-5.8, eqs. (5.23)-(5.25)). The default swing of joint 1 while the arm
folds and stretches changes the TRUE M*_11 (a signal) a lot; the load can be dropped.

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
from app.lab.charts import joints_plot
from app.lab.sim_runtime import ArmSimRuntime
from app.lab.spec import DEG, Action, LabSpec, Param, Params, Plot, Preset, Series, Signal
from app.sim.scenario import Scenario, back_and_forth

TEXT = r"""### Model-referenced adaptive control (seed 000 §5.3)

One loop per joint (Fig. 5.8): $u = K_P(t)\,(q_d - q) - K_V(t)\,\dot q$. Joint $i$ sees
$M^*_{ii}(t)\,\ddot q + F_D\,\dot q = u$ − coupling: its inertia changes with pose and load.
The closed loop $$\frac{M^*}{K_P}\,\ddot q + \frac{K_V + F_D}{K_P}\,\dot q + q = q_d \tag{5.24}$$
should match the reference model, a PT2 with $a = T^2$, $b = 2dT$:
$$a\,\ddot q_R + b\,\dot q_R + q_R = q_d \tag{5.23}$$
i.e. $\alpha(t) = M^*/K_P \approx a$, $\beta(t) = (K_V + F_D)/K_P \approx b$ (5.25). The
adaptation moves $K_P$, $K_V$ from $\varepsilon = q_R - q$. **Lyapunov rule** (default, stable
for slowly varying $M^*$), with $\varepsilon_f = \lambda\,\varepsilon + \dot\varepsilon$:
$$\dot K_P = \gamma_P\,\varepsilon_f\,(q_d - q), \quad \dot K_V = -\gamma_V\,\varepsilon_f\,\dot q$$
**MIT rule** (gradient, Dubowsky & DesForges): $\dot K_P = \gamma_P\,\varepsilon\,z_P$,
$\dot K_V = -\gamma_V\,\varepsilon\,z_V$, the sensitivities $z$ filtered by the reference model.
The plot $\alpha/a$ shows how well (5.25) holds with the TRUE $M^*_{ii}$. **Drop load**: $M^*$
falls, the gains are suddenly too high — the seed's weakly damped oscillations in
$\varepsilon$ — until they re-adapt. Gravity and coupling stay uncompensated unless *g comp.*
"""

# Folded and stretched arm configurations of the "swing" motion [deg] (joint 1 swings).
SWING = {"articulated-6r": ((0.0, 90.0, -150.0, 0.0, 0.0, 0.0), (0.0, 10.0, -10.0, 0.0, 0.0, 0.0)),
         "planar-2r": ((0.0, 150.0), (0.0, 10.0))}
REF, ADAPT, PLANT, MOTION = ("Reference model", "Adaptation", "Plant (unknown to the "
                             "controller)", "Desired motion")
DROP = {"gravity": True, "motion": "steps", "period": 3.0, "amplitude": 20.0}  # 20° steps
PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", "articulated-6r (RV6 drive, u = U_s "
          "[V]) or planar-2r (u = τ [N m])", kind="choice", options=tuple(SWING), route="rebuild",
          group="Robot"),
    Param("T", "T", "s", 0.02, 1.0, 0.01, 0.1, "a = T² in (5.23)", route="gains", group=REF),
    Param("d", "d", "", 0.3, 2.0, 0.05, 1.0, "damping: b = 2 d T in (5.23)", route="gains",
          group=REF),
    Param("adapt", "adapt", "", 0, 1, 1, True, "off: K_P, K_V frozen at their start values",
          kind="bool", route="gains", group=ADAPT),
    Param("rule", "rule", "", 0, 0, 0, "lyapunov", "Lyapunov (Parks) or MIT gradient rule",
          kind="choice", options=("lyapunov", "mit"), route="controller", group=ADAPT),
    Param("gamma_P", "γ_P", "1/rad²", 0.0, 4000.0, 10.0, 400.0, "adaptation gain of K_P, "
          "relative to the start gain K_P0 = M*_ii/a", route="gains", group=ADAPT),
    Param("gamma_V", "γ_V", "1/rad²", 0.0, 400.0, 1.0, 40.0, "adaptation gain of K_V, relative "
          "to K_P0", route="gains", group=ADAPT),
    Param("mu", "μ", "", 0.0, 100.0, 0.5, 0.0, "normalisation 1/(1 + μ |w|²) (0: none)",
          route="gains", group=ADAPT),
    Param("gravity", "g comp.", "", 0, 1, 1, False, "add the model's gravity input (not in the "
          "seed's scheme)", kind="bool", route="gains", group=ADAPT),
    Param("payload", "m_L", "kg", 0.0, 20.0, 0.1, 5.0, "point mass at the flange; 'Drop load' "
          "removes it until reset", route="plant", group=PLANT),
    Param("motion", "q_d", "", 0, 0, 0, "swing", "swing: joint 1 swings while the arm folds and "
          "stretches; steps: on all joints from the stretched arm", kind="choice",
          options=("swing", "steps"), route="scenario", group=MOTION),
    Param("amplitude", "Δq_1", "deg", 0.0, 90.0, 1.0, 45.0, "joint 1 swing (±) or step size",
          route="scenario", group=MOTION),
    Param("period", "P", "s", 0.5, 10.0, 0.1, 2.0, "one move plus dwell", route="scenario",
          group=MOTION),
)
SIGNALS = tuple(Signal(name, unit, (6,), doc, label, per_joint=True) for name, unit, doc, label in (
    ("q", "rad", "joint angles", "q"), ("q_d", "rad", "desired joint angles", "q_d"),
    ("q_R", "rad", "reference model response (5.23)", "q_R"), ("eps", "rad", "ε = q_R − q", "ε"),
    ("K_P", "V/rad", "adapted proportional gains", "K_P"), ("K_V", "V s/rad", "adapted", "K_V"),
    ("M_star", "V s²/rad", "TRUE M*_ii of the plant (payload included)", "M*_ii"),
    ("alpha_ratio", "", "M*_ii / (K_P a): 1 when (5.25) holds", "α/a"), ("u", "V", "input", "u")))
PLOTS = (
    Plot("q1", "Joint 1: q vs q_R", "deg", (Series("q", 0, "q1"), Series("q_R", 0, "q_R,1", True),
                                            Series("q_d", 0, "q_d,1", True)), DEG),
    joints_plot("eps", "ε = q_R − q", "deg", "ε", 3, DEG),
    *(joints_plot(name, title, unit, label, 3) for name, title, unit, label in (
        ("K_P", "K_P", "V/rad", "K_P,"), ("K_V", "K_V", "V s/rad", "K_V,"),
        ("alpha_ratio", "α/a = M*/(K_P a)", "", "α"), ("M_star", "True M*_ii", "V s²/rad", "M*_"))),
)


class MRACRuntime(ArmSimRuntime):
    """Plant with a payload + MRAC (nominal model for the start gains) + swing or steps."""

    signal_names = ("q", "q_d", "q_R", "eps", "K_P", "K_V", "M_star", "alpha_ratio", "u")
    ghost_signal = "q_R"

    def build_controller(self, params: Params, model: RobotModel) -> MRAC:
        return MRAC(model, rule=params["rule"], **self.gains(params))

    def gains(self, params: Params) -> dict:
        return {k: params[k] for k in ("T", "d", "gamma_P", "gamma_V", "mu", "adapt", "gravity")}

    def build_scenario(self, params: Params, model: RobotModel) -> Scenario:
        """swing: folded/−Δq_1 <-> stretched/+Δq_1; steps: +Δq from the stretched arm."""
        folded, stretched = (np.radians(p) for p in SWING[model.robot.name])
        amp, P = math.radians(params["amplitude"]), params["period"]
        if params["motion"] == "swing":
            swing = amp * np.eye(model.n)[0]
            return back_and_forth("quintic", folded - swing, stretched + swing, P, 0.7)
        return back_and_forth("steps", stretched, stretched + amp, P)

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        s = self.controller.signals()
        M_true = np.diag(self.true_model().inertia(meas.q))
        return (meas.q, ref.q_d, s["q_R"], s["eps"], s["K_P"], s["K_V"], M_true,
                M_true / (s["K_P"] * self.controller.a), u)


SPEC = LabSpec(
    id="mrac", title="Model-referenced adaptive control", section="Seed 000 §5.3",
    summary="Single-joint loops that retune K_P, K_V while the arm's inertia changes — "
            "and ring when the load drops.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=MRACRuntime,
    actions=(Action("drop_load", "Drop load", "the payload falls off; reset brings it back"),),
    presets=(
        Preset("adaptation on", {}, "M*_11 swings with the pose; K_P follows it and α/a stays "
               "near 1, so ε stays small."),
        Preset("gains frozen", {"adapt": False}, "The same swing with K_P, K_V frozen: α/a "
               "wanders with M*_11 and ε grows several times larger."),
        Preset("MIT rule", {"rule": "mit"}, "The gradient rule: adapts too, without a "
               "stability guarantee — raise γ_P and watch it oscillate."),
        Preset("heavy load (15 kg)", {"payload": 15.0}, "A heavier arm than the start gains "
               "assume: K_P climbs to carry it."),
        Preset("with gravity compensation", {"gravity": True}, "The model's gravity input is "
               "added: joints 2 and 3 no longer sag."),
        Preset("drop the load, watch it ring", {**DROP, "payload": 20.0}, "Press Drop load "
               "between two steps: before, ε_2 swings one way at a step; after, the gains tuned "
               "for 20 kg swing it back by 70 % (weakly damped) until K_P re-adapts."),
        Preset("direct drive: drop the load, watch it ring", {**DROP, "robot": "planar-2r",
               "payload": 1.0}, "Press Drop load between two steps: M*_22 falls fivefold, the "
               "next steps ring in ε (an opposite swing of 50-80 %)."),
    ),
    tasks=("Freeze the gains (adapt off): how much larger does ε get during the swing?",
           "Press Drop load: the gains were tuned for the heavy arm — watch ε ring.",
           "Raise γ_P tenfold with the MIT rule: when does the adaptation oscillate?",
           "Compare α/a with 1 while the arm folds and stretches."),
)
