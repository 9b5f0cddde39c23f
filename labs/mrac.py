"""MRAC: single-axis loops whose gains K_P(t), K_V(t) adapt to the changing inertia.

Seed 000 §5.3 (Fig. 5.6-5.8, eqs. (5.23)-(5.25)). Each joint is its own loop
u = K_P (q_d − q) − K_V q̇; the coupling b*_i and M*_ik q̈_k are disturbances
and the pose dependence of M*_ii(q) is a time dependence M*_ii(t). The gains
are adapted from ε = q_R − q so that M*/K_P → a and (K_V + F_D)/K_P → b, the
reference model a q̈_R + b q̇_R + q_R = q_d. The default motion swings joint 1
while the arm folds and stretches, so M*_11 (the TRUE value from the plant's
model, payload included, is a signal) changes a lot; a payload can be added
and dropped ("weakly damped oscillations appear", §5.3).

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm.robot import Robot
from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.mrac import MRAC
from app.lab.runtime import ArmSimRuntime
from app.lab.spec import Action, LabSpec, Param, Plot, Series, Signal
from app.robots import shared
from app.sim.plant import Plant
from app.sim.scenario import QuinticMoves, Scenario, Steps

TEXT = """\
### Model-referenced adaptive control (seed 000 §5.3)

One loop per joint (Fig. 5.8): **u = K_P(t) · (q_d − q) − K_V(t) · q̇**. The plant seen by
joint i is M\\*_ii(t) · q̈ + F_D · q̇ = u − (coupling): its inertia changes with the
pose and the load. The closed loop is (5.24)

    (M*/K_P) · q̈ + ((K_V + F_D)/K_P) · q̇ + q = q_d

and should match the reference model (5.23), a PT2 with a = T², b = 2dT:

    a · q̈_R + b · q̇_R + q_R = q_d

i.e. (5.25) α(t) = M\\*/K_P ≈ a and β(t) = (K_V + F_D)/K_P ≈ b. The adaptation rule
moves K_P, K_V from ε = q_R − q. **Lyapunov rule** (default; stable for slowly
varying M\\*): with ε_f = λ·ε + ε̇,

    dK_P/dt = γ_P · ε_f · (q_d − q),    dK_V/dt = −γ_V · ε_f · q̇

**MIT rule** (gradient, Dubowsky & DesForges): dK_P/dt = γ_P · ε · z_P,
dK_V/dt = −γ_V · ε · z_V with the sensitivities z filtered by the reference model.

Compare *adapt* on and off (gains frozen at their start values). The plot
α/a shows how well (5.25) holds with the TRUE M\\*_ii. Drop the load: M\\* falls,
the gains are suddenly too high — the seed's weakly damped oscillations — until
they re-adapt. The coupling b\\*_i (gravity, Coriolis) is not compensated: joints
2 and 3 sag under gravity unless *g comp.* is on.
"""

ROBOTS = ("articulated-6r", "planar-2r")
# Folded and stretched arm configurations of the "swing" motion [deg] (joint 1 swings).
SWING = {
    "articulated-6r": ((0.0, 90.0, -150.0, 0.0, 0.0, 0.0), (0.0, 10.0, -10.0, 0.0, 0.0, 0.0)),
    "planar-2r": ((0.0, 150.0), (0.0, 10.0)),
}

PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", kind="choice", options=ROBOTS,
          route="rebuild", group="Robot", doc="articulated-6r (RV6 drive, u = U_s [V]) or "
                                           "planar-2r (u = τ [N m])"),
    Param("T", "T", "s", 0.02, 1.0, 0.01, 0.1, group="Reference model",
          doc="reference model (5.23) with a = T², shared by all joints"),
    Param("d", "d", "", 0.3, 2.0, 0.05, 1.0, group="Reference model",
          doc="damping of (5.23): b = 2 d T"),
    Param("adapt", "adapt", "", 0, 1, 1, True, kind="bool", group="Adaptation",
          doc="off: K_P, K_V frozen at their start values M*_ii/a, b K_P − F_D*"),
    Param("rule", "rule", "", 0, 0, 0, "lyapunov", kind="choice", options=("lyapunov", "mit"),
          group="Adaptation", doc="Lyapunov (Parks) or MIT gradient rule"),
    Param("gamma_P", "γ_P", "1/rad²", 0.0, 4000.0, 10.0, 400.0, group="Adaptation",
          doc="adaptation gain of K_P, relative to the start gain K_P0 = M*_ii/a"),
    Param("gamma_V", "γ_V", "1/rad²", 0.0, 400.0, 1.0, 40.0, group="Adaptation",
          doc="adaptation gain of K_V, relative to K_P0"),
    Param("mu", "μ", "", 0.0, 100.0, 0.5, 0.0, group="Adaptation",
          doc="normalisation 1/(1 + μ |w|²) against blow-up (0: none)"),
    Param("gravity", "g comp.", "", 0, 1, 1, False, kind="bool", group="Adaptation",
          doc="add the model's gravity input (not in the seed's scheme)"),
    Param("payload", "m_L", "kg", 0.0, 20.0, 0.1, 5.0, group="Plant (unknown to the controller)",
          doc="point mass at the flange; 'Drop load' removes it until reset"),
    Param("motion", "q_d", "", 0, 0, 0, "swing", kind="choice", options=("swing", "steps"),
          group="Desired motion", doc="swing: joint 1 swings while the arm folds and stretches "
                                      "(M*_11 varies); steps: steps on all joints"),
    Param("amplitude", "Δq_1", "deg", 0.0, 90.0, 1.0, 45.0, group="Desired motion",
          doc="joint 1 swing (±) or step size"),
    Param("period", "P", "s", 0.5, 10.0, 0.1, 2.0, group="Desired motion",
          doc="duration of one move plus dwell"),
)

SIGNALS = (
    Signal("q", "rad", (6,), "joint angles (n,)", "q"),
    Signal("q_d", "rad", (6,), "desired joint angles", "q_d"),
    Signal("q_R", "rad", (6,), "reference model response (5.23)", "q_R"),
    Signal("eps", "rad", (6,), "ε = q_R − q", "ε"),
    Signal("K_P", "V/rad | N m/rad", (6,), "adapted proportional gains", "K_P"),
    Signal("K_V", "V s/rad | N m s/rad", (6,), "adapted velocity gains", "K_V"),
    Signal("M_star", "V s²/rad | kg m²", (6,), "TRUE M*_ii of the plant (payload included)",
           "M*_ii"),
    Signal("alpha_ratio", "", (6,), "M*_ii / (K_P a): 1 when (5.25) holds", "α/a"),
    Signal("u", "V | N m", (6,), "plant input", "u"),
)

PLOTS = (
    Plot("q1", "Joint 1: q vs q_R", "rad", (Series("q", 0, "q1"), Series("q_R", 0, "q_R,1", True),
                                            Series("q_d", 0, "q_d,1", True))),
    Plot("eps", "ε = q_R − q", "rad", tuple(Series("eps", i, f"ε{i + 1}") for i in range(3))),
    Plot("gains", "K_P", "V/rad", tuple(Series("K_P", i, f"K_P,{i + 1}") for i in range(3))),
    Plot("KV", "K_V", "V s/rad", tuple(Series("K_V", i, f"K_V,{i + 1}") for i in range(3))),
    Plot("alpha", "α/a = M*_ii/(K_P a)", "", tuple(Series("alpha_ratio", i, f"α{i + 1}/a")
                                                   for i in range(3))),
    Plot("M", "True M*_ii", "V s²/rad", tuple(Series("M_star", i, f"M*_{i + 1}{i + 1}")
                                              for i in range(3))),
)



def scenario_of(params: Mapping[str, Any], robot: Robot) -> Scenario:
    """swing: quintic moves folded/−Δq_1 <-> stretched/+Δq_1; steps: ±Δq on every joint."""
    folded, stretched = (np.radians(p) for p in SWING[robot.name])
    amp = math.radians(params["amplitude"])
    swing = np.zeros(robot.n)
    swing[0] = amp
    if params["motion"] == "swing":
        return QuinticMoves([folded - swing, stretched + swing],
                            move_time=0.7 * params["period"], dwell=0.3 * params["period"])
    return Steps([folded + amp, folded], period=params["period"])


def controller_of(params: Mapping[str, Any], model: RobotModel) -> MRAC:
    return MRAC(model, T=params["T"], d=params["d"], gamma_P=params["gamma_P"],
                gamma_V=params["gamma_V"], rule=params["rule"], mu=params["mu"],
                adapt=params["adapt"], gravity=params["gravity"])


class MRACRuntime(ArmSimRuntime):
    """Plant with a payload + MRAC (nominal model for the start gains) + swing motion."""

    signal_names = ("q", "q_d", "q_R", "eps", "K_P", "K_V", "M_star", "alpha_ratio", "u")
    ghost_signal = "q_R"

    def __init__(self, params: Mapping[str, Any]) -> None:
        super().__init__(params)
        self._install(self._assemble(self.params))
        self.actions = {"drop_load": self.drop_load}

    def _assemble(self, params: Mapping[str, Any]) -> tuple:
        nominal = shared(params["robot"])
        model = RobotModel(nominal)
        scenario = scenario_of(params, nominal)
        plant = Plant(nominal, payload_mass=params["payload"])
        return nominal, model, plant, controller_of(params, model), scenario

    def _install(self, parts: tuple) -> None:
        self.nominal, self.model, plant, controller, scenario = parts
        self.truth = self._truth_model(plant.payload_mass, plant)
        self.start(plant, controller, scenario, scenario.start)

    def _truth_model(self, mass: float, plant: Plant | None = None) -> RobotModel:
        """The TRUE plant model (payload included) for the M*_ii display signal."""
        plant = plant or self.plant
        return RobotModel(self.nominal.with_payload(mass, plant.payload_offset))

    def update(self, params: Mapping[str, Any], changed: set[str]) -> dict[str, Any]:
        if "robot" in changed:
            return self.rebuild(params)
        scenario = scenario_of(params, self.nominal) if changed & {
            "motion", "amplitude", "period"} else None
        truth = None
        if "payload" in changed:
            truth = self._truth_model(params["payload"])
        gains = {k: params[k] for k in ("T", "d", "gamma_P", "gamma_V", "mu", "adapt",
                                        "gravity") if k in changed}
        controller = controller_of(params, self.model) if "rule" in changed else None
        if gains and controller is None:
            self.controller.set_gains(**gains)  # validates everything before changing anything
        # -- commit -------------------------------------------------------------------
        self.params = dict(params)
        if truth is not None:
            self.set_payload(params["payload"])
            self.truth = truth
        if scenario is not None:
            self.replace_scenario(scenario)
        if controller is not None:
            self.replace_controller(controller)
        return dict(self.params)

    def drop_load(self) -> None:
        """The payload falls off now (the controller is not told); reset brings it back."""
        if self.plant.payload_mass == 0.0:
            self.log.emit(self.t, "info", "no load to drop")
            return
        self.set_payload(0.0)
        self.truth = self._truth_model(0.0)
        self.log.emit(self.t, "info", "load dropped: M* falls, the gains are too high")

    def restart(self) -> None:
        if hasattr(self, "truth") and self.plant.payload_mass != self.params["payload"]:
            self.set_payload(self.params["payload"])
            self.truth = self._truth_model(self.params["payload"])
        super().restart()

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        s = self.controller.signals()
        M_true = np.diag(self.truth.inertia(meas.q))
        return (meas.q, ref.q_d, s["q_R"], s["eps"], s["K_P"], s["K_V"], M_true,
                M_true / (s["K_P"] * self.controller.a), u)


SPEC = LabSpec(
    id="mrac",
    title="Model-referenced adaptive control",
    section="Seed 000 §5.3",
    summary="Single-joint loops that retune K_P, K_V while the arm's inertia changes — "
            "and ring when the load drops.",
    text=TEXT,
    params=PARAMS,
    signals=SIGNALS,
    plots=PLOTS,
    actions=(Action("drop_load", "Drop load", "the payload falls off; reset brings it back"),),
    build=MRACRuntime,
    presets={
        "adaptation on": {"adapt": True},
        "gains frozen": {"adapt": False},
        "MIT rule": {"rule": "mit"},
        "heavy load (15 kg)": {"payload": 15.0},
        "with gravity compensation": {"gravity": True},
        "direct drive: drop the load, watch it ring": {
            "robot": "planar-2r", "payload": 1.0, "gravity": True, "motion": "steps",
            "period": 3.0, "amplitude": 20.0},
    },
)
