"""MRAC: single-axis loops whose gains K_P(t), K_V(t) adapt to the changing inertia.

Seed 000 §5.3 (Fig. 5.6-5.8, eqs. (5.23)-(5.25)). Each joint is its own loop
u = K_P (q_d − q) − K_V q̇; coupling is a disturbance and the pose dependence of
M*_ii(q) a time dependence. The default motion swings joint 1 while the arm folds
and stretches, so the TRUE M*_11 (a signal, payload included) changes a lot; a load
can be dropped ("weakly damped oscillations appear", §5.3).

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.mrac import MRAC
from app.lab.sim_runtime import ArmSimRuntime
from app.lab.spec import Action, LabSpec, Param, Plot, Preset, Series, Signal
from app.sim.scenario import QuinticMoves, Scenario, Steps

TEXT = r"""
### Model-referenced adaptive control (seed 000 §5.3)

One loop per joint (Fig. 5.8): $u = K_P(t)\,(q_d - q) - K_V(t)\,\dot q$. Joint $i$ sees
$M^*_{ii}(t)\,\ddot q + F_D\,\dot q = u$ − coupling: its inertia changes with the pose and
the load. The closed loop
$$\frac{M^*}{K_P}\,\ddot q + \frac{K_V + F_D}{K_P}\,\dot q + q = q_d \tag{5.24}$$
should match the reference model, a PT2 with $a = T^2$, $b = 2dT$:
$$a\,\ddot q_R + b\,\dot q_R + q_R = q_d \tag{5.23}$$
i.e. $\alpha(t) = M^*/K_P \approx a$ and $\beta(t) = (K_V + F_D)/K_P \approx b$ (5.25).
The adaptation moves $K_P$, $K_V$ from $\varepsilon = q_R - q$. **Lyapunov rule**
(default, stable for slowly varying $M^*$), with $\varepsilon_f = \lambda\,\varepsilon +
\dot\varepsilon$:
$$\dot K_P = \gamma_P\,\varepsilon_f\,(q_d - q), \qquad \dot K_V = -\gamma_V\,\varepsilon_f\,
\dot q$$
**MIT rule** (gradient, Dubowsky & DesForges): $\dot K_P = \gamma_P\,\varepsilon\,z_P$,
$\dot K_V = -\gamma_V\,\varepsilon\,z_V$, the sensitivities $z$ filtered by the reference
model.

Compare *adapt* on and off (gains frozen at their start values). The plot $\alpha/a$
shows how well (5.25) holds with the TRUE $M^*_{ii}$. **Drop load**: $M^*$ falls, the
gains are suddenly too high — the seed's weakly damped oscillations in $\varepsilon$ —
until they re-adapt. Gravity and Coriolis coupling are not compensated unless
*g comp.* is on.
"""

DEG = math.degrees(1.0)
# Folded and stretched arm configurations of the "swing" motion [deg] (joint 1 swings).
SWING = {"articulated-6r": ((0.0, 90.0, -150.0, 0.0, 0.0, 0.0), (0.0, 10.0, -10.0, 0.0, 0.0, 0.0)),
         "planar-2r": ((0.0, 150.0), (0.0, 10.0))}
ADAPT, PLANT, MOTION = "Adaptation", "Plant (unknown to the controller)", "Desired motion"
PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", kind="choice", options=tuple(SWING),
          route="rebuild", group="Robot",
          doc="articulated-6r (RV6 drive, u = U_s [V]) or planar-2r (u = τ [N m])"),
    Param("T", "T", "s", 0.02, 1.0, 0.01, 0.1, route="gains", group="Reference model",
          doc="reference model (5.23) with a = T², shared by all joints"),
    Param("d", "d", "", 0.3, 2.0, 0.05, 1.0, route="gains", group="Reference model",
          doc="damping of (5.23): b = 2 d T"),
    Param("adapt", "adapt", "", 0, 1, 1, True, kind="bool", route="gains", group=ADAPT,
          doc="off: K_P, K_V frozen at their start values M*_ii/a, b K_P − F_D*"),
    Param("rule", "rule", "", 0, 0, 0, "lyapunov", kind="choice", options=("lyapunov", "mit"),
          route="controller", group=ADAPT, doc="Lyapunov (Parks) or MIT gradient rule"),
    Param("gamma_P", "γ_P", "1/rad²", 0.0, 4000.0, 10.0, 400.0, route="gains", group=ADAPT,
          doc="adaptation gain of K_P, relative to the start gain K_P0 = M*_ii/a"),
    Param("gamma_V", "γ_V", "1/rad²", 0.0, 400.0, 1.0, 40.0, route="gains", group=ADAPT,
          doc="adaptation gain of K_V, relative to K_P0"),
    Param("mu", "μ", "", 0.0, 100.0, 0.5, 0.0, route="gains", group=ADAPT,
          doc="normalisation 1/(1 + μ |w|²) against blow-up (0: none)"),
    Param("gravity", "g comp.", "", 0, 1, 1, False, kind="bool", route="gains", group=ADAPT,
          doc="add the model's gravity input (not in the seed's scheme)"),
    Param("payload", "m_L", "kg", 0.0, 20.0, 0.1, 5.0, route="plant", group=PLANT,
          doc="point mass at the flange; 'Drop load' removes it until reset"),
    Param("motion", "q_d", "", 0, 0, 0, "swing", kind="choice", options=("swing", "steps"),
          route="scenario", group=MOTION, doc="swing: joint 1 swings while the arm folds and "
                                              "stretches (M*_11 varies); steps on all joints"),
    Param("amplitude", "Δq_1", "deg", 0.0, 90.0, 1.0, 45.0, route="scenario", group=MOTION,
          doc="joint 1 swing (±) or step size"),
    Param("period", "P", "s", 0.5, 10.0, 0.1, 2.0, route="scenario", group=MOTION,
          doc="duration of one move plus dwell"),
)
SIGNALS = tuple(Signal(name, unit, (6,), doc, label, per_joint=True) for name, unit, doc, label in (
    ("q", "rad", "joint angles", "q"), ("q_d", "rad", "desired joint angles", "q_d"),
    ("q_R", "rad", "reference model response (5.23)", "q_R"), ("eps", "rad", "ε = q_R − q", "ε"),
    ("K_P", "V/rad", "adapted proportional gains", "K_P"),
    ("K_V", "V s/rad", "adapted velocity gains", "K_V"),
    ("M_star", "V s²/rad", "TRUE M*_ii of the plant (payload included)", "M*_ii"),
    ("alpha_ratio", "", "M*_ii / (K_P a): 1 when (5.25) holds", "α/a"),
    ("u", "V", "plant input", "u")))
PLOTS = (
    Plot("q1", "Joint 1: q vs q_R", "deg", (Series("q", 0, "q1"), Series("q_R", 0, "q_R,1", True),
                                            Series("q_d", 0, "q_d,1", True)), DEG),
    Plot("eps", "ε = q_R − q", "deg", tuple(Series("eps", i, f"ε{i + 1}") for i in range(3)), DEG),
    *(Plot(name, title, unit, tuple(Series(name, i, f"{label}{i + 1}") for i in range(3)))
      for name, title, unit, label in (
          ("K_P", "K_P", "V/rad", "K_P,"), ("K_V", "K_V", "V s/rad", "K_V,"),
          ("alpha_ratio", "α/a = M*_ii/(K_P a)", "", "α"),
          ("M_star", "True M*_ii", "V s²/rad", "M*_"))),
)


class MRACRuntime(ArmSimRuntime):
    """Plant with a payload + MRAC (nominal model for the start gains) + swing or steps."""

    signal_names = ("q", "q_d", "q_R", "eps", "K_P", "K_V", "M_star", "alpha_ratio", "u")
    ghost_signal = "q_R"
    drive_units = {"K_P": "N m/rad", "K_V": "N m s/rad", "M_star": "kg m²", "u": "N m"}
    GAINS = ("T", "d", "gamma_P", "gamma_V", "mu", "adapt", "gravity")

    def __init__(self, params: Mapping[str, Any]) -> None:
        super().__init__(params)
        self.actions = {"drop_load": self.drop_load}

    def build_controller(self, params: Mapping[str, Any], model: RobotModel) -> MRAC:
        return MRAC(model, rule=params["rule"], **self.gains(params))

    def gains(self, params: Mapping[str, Any]) -> dict[str, Any]:
        return {k: params[k] for k in self.GAINS}

    def build_scenario(self, params: Mapping[str, Any], model: RobotModel) -> Scenario:
        """swing: quintic moves folded/−Δq_1 <-> stretched/+Δq_1; steps: +Δq on every joint."""
        folded, stretched = (np.radians(p) for p in SWING[model.robot.name])
        amp = math.radians(params["amplitude"])
        swing = amp * np.eye(model.n)[0]
        if params["motion"] == "swing":
            return QuinticMoves([folded - swing, stretched + swing],
                                move_time=0.7 * params["period"], dwell=0.3 * params["period"])
        return Steps([folded + amp, folded], period=params["period"])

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
        Preset("direct drive: drop the load, watch it ring", {
            "robot": "planar-2r", "payload": 1.0, "gravity": True, "motion": "steps",
            "period": 3.0, "amplitude": 20.0}, "Wait for a step, press Drop load between two "
               "steps: the next step rings in ε (an opposite swing) until K_P re-adapts."),
    ),
    tasks=("Freeze the gains (adapt off): how much larger does ε get during the swing?",
           "Press Drop load: the gains were tuned for the heavy arm — watch ε ring.",
           "Raise γ_P tenfold with the MIT rule: when does the adaptation oscillate?",
           "Compare α/a with 1 while the arm folds and stretches."),
)
