"""Model-based control with a reference model: choose the response, compute the voltages.

Seed 000 §4.2-4.3 (the plant U_s = M*(q) q'' + b*(q, q'), eq. (4.15)) and §5.1 (reference
model (5.2)-(5.10), control vector r0 (5.11), control law (5.13)/(5.14)). The controller
inverts its OWN model; payload and model error change only the plant. planar-2r has no
drive: its input is the joint torque τ [N m].

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); round(rt.t, 6), rt.paused
(0.05, False)
"""

from __future__ import annotations

import math

import numpy as np

from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.reference_model import ReferenceModelController
from app.lab.charts import joints_plot
from app.lab.sim_runtime import ArmSimRuntime
from app.lab.spec import DEG, Action, LabSpec, Param, Params, Plot, Preset, Series, Signal
from app.sim.scenario import Scenario, back_and_forth

TEXT = r"""### Control law to achieve a desired transfer function (seed 000 §5.1)

The plant, motors and gears included: $$U_s = M^*(q)\,\ddot q + b^*(q, \dot q) \tag{4.15}$$

1. Choose a reference model per joint, a PT2 with time constant $T$ and damping $d$
$$\ddot q + \frac{2d}{T}\,\dot q + \frac{1}{T^2}\,q = \frac{1}{T^2}\,q_d \tag{5.4}$$
$$\frac{Q}{Q_d} = \frac{1}{1 + 2dT\,s + T^2 s^2} \tag{5.5}$$
or a PT1, $Q/Q_d = 1/(1 + T s)$ (5.6)-(5.7).
2. Solve it for $\ddot q$, the control vector
$$r_0 = B_2\,\ddot q_d + B_1\,\dot q_d + B_0\,q_d - A_0\,q - A_1\,\dot q \tag{5.11}$$
3. Ask the controller's own inverse model for the voltages that make $\ddot q = r_0$:
$$U_s = \tilde M^*(q)\,r_0 + \tilde b^*(q, \dot q) \tag{5.14}$$

The ghost arm is the reference model's response $q_{ref}$, and $e = q_{ref} - q$. With an
exact model $q$ follows $q_{ref}$. **Payload** and **model error** change only the plant
($\tilde M^* \ne M^*$): $r_0$ has no I-term, so under an unknown load a steady-state error
remains (§5.1, disadvantages). With $d < 1$ on articulated-6r the joints reverse and the
motors' Coulomb friction sticks ($M_R$ of (4.7)): the $\mathrm{sign}(\Omega)$ term of
$\tilde b^*$ cannot cancel it. planar-2r has no drive: there $U_s$ is the joint torque
$\tau$ [N m].
"""

START_POSE = {"articulated-6r": "ready", "planar-2r": "home"}
PLANT = "Plant (unknown to the controller)"
PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", kind="choice", route="rebuild",
          options=tuple(START_POSE), group="Robot",
          doc="articulated-6r (RV6 drive, U_s in V) or planar-2r (no drive, τ in N m)"),
    Param("kind", "Reference model", "", 0, 0, 0, "PT2", kind="choice", options=("PT2", "PT1"),
          route="gains", group="Reference model", doc="PT2 (5.4)/(5.9) or PT1 (5.6)/(5.10)"),
    Param("T", "T", "s", 0.002, 1.0, 0.001, 0.1, route="gains", group="Reference model",
          doc="time constant T of (5.4)/(5.6), shared by all joints"),
    Param("d", "d", "", 0.1, 2.0, 0.05, 1.0, route="gains", group="Reference model",
          doc="damping d of the PT2 (5.4); 1 = critically damped"),
    Param("h", "h", "ms", 0, 0, 0, "1", kind="choice", options=("1", "2", "5", "10", "20"),
          route="controller", group="Reference model",
          doc="controller sampling period (zero-order hold)"),
    Param("payload", "m_L", "kg", 0.0, 20.0, 0.1, 0.0, route="plant", group=PLANT,
          doc="point mass at the flange, added to the plant only"),
    Param("model_error", "M / M̃", "", 0.5, 2.0, 0.05, 1.0, route="plant", group=PLANT,
          doc="plant link masses and inertias scaled by this factor; the controller keeps "
              "its nominal model"),
    Param("trajectory", "q_d", "", 0, 0, 0, "steps", kind="choice", options=("steps", "quintic"),
          route="scenario", group="Desired motion",
          doc="steps (the step response of (5.5)) or quintic moves (seed 001 §4.3.2)"),
    Param("amplitude", "Δq_d", "deg", -60.0, 60.0, 1.0, 20.0, route="scenario",
          group="Desired motion", doc="step / move size from the start pose"),
    Param("joint", "joint", "", 0, 6, 1, 0, kind="int", per_joint="index", route="scenario",
          group="Desired motion", doc="which joint moves (0: all joints)"),
    Param("period", "P", "s", 0.5, 10.0, 0.1, 2.0, route="scenario", group="Desired motion",
          doc="time between steps (moves take half of it)"),
)
SIGNALS = tuple(Signal(name, unit, (6,), doc, label, per_joint=True) for name, unit, doc, label in (
    ("q", "rad", "joint angles of the plant", "q"), ("qd", "rad/s", "joint velocities", "q̇"),
    ("q_d", "rad", "desired joint angles", "q_d"),
    ("q_ref", "rad", "the reference model's response (ghost arm)", "q_ref"),
    ("e", "rad", "e = q_ref − q", "e"), ("U_s", "V", "plant input (5.14): U_s, or τ", "U_s")))
PLOTS = (*(Plot(f"q{i + 1}", f"Joint {i + 1}", "deg", (
    Series("q", i, f"q{i + 1}"), Series("q_ref", i, f"q_ref,{i + 1}", True),
    Series("q_d", i, f"q_d,{i + 1}", True)), DEG) for i in range(3)),
    joints_plot("e", "Error e = q_ref − q", "deg", "e", scale=DEG),
    joints_plot("U_s", "Plant input U_s", "V", "U_s,"))


class ReferenceModelRuntime(ArmSimRuntime):
    """Plant (MuJoCo) + ReferenceModelController (own Pinocchio model) + steps or moves."""

    signal_names = ("q", "qd", "q_d", "q_ref", "e", "U_s")
    ghost_signal = "q_ref"

    def build_controller(self, params: Params, model: RobotModel) -> ReferenceModelController:
        return ReferenceModelController(model, **self.gains(params), dt=int(params["h"]) * 1e-3)

    def gains(self, params: Params) -> dict:
        return {k: params[k] for k in ("kind", "T", "d")}

    def start_pose(self, model: RobotModel, scenario: Scenario | None = None) -> np.ndarray:
        return model.robot.pose(START_POSE[model.robot.name])

    def build_scenario(self, params: Params, model: RobotModel) -> Scenario:
        """Steps or quintic moves between q0 and q0 + Δq_d on the chosen joint (0: all)."""
        q0, j = self.start_pose(model), params["joint"]
        mask = np.ones(q0.size) if j == 0 else np.eye(q0.size)[j - 1]
        target = q0 + math.radians(params["amplitude"]) * mask
        return back_and_forth(params["trajectory"], q0, target, params["period"])

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        s = self.controller.signals()
        return meas.q, meas.qd, ref.q_d, s["q_ref"], s["e"], u


SPEC = LabSpec(
    id="reference-model", title="Reference-model control", section="Seed 000 §4.2-4.3, §5.1",
    summary="Pick a PT2 or PT1 per joint; the inverse model makes the arm follow it — "
            "until the load is unknown.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=ReferenceModelRuntime,
    actions=(Action("step", "Step now", "jump q_d to the next target now"),),
    presets=(
        Preset("exact model, PT2 d = 1", {}, "q follows the ghost q_ref: e stays near 0 while "
               "every joint answers the step like (5.5), without overshoot."),
        Preset("underdamped PT2 d = 0.3", {"robot": "planar-2r", "d": 0.3},
               "q_ref overshoots by e^(−πd/√(1−d²)) ≈ 37 % and q follows it: the overshoot is "
               "chosen by the reference model, not a fault of the loop."),
        Preset("PT1: no overshoot", {"kind": "PT1"}, "q rises like 1 − e^(−t/T): no overshoot, "
               "the velocity jumps at each step."),
        Preset("unknown payload 10 kg", {"payload": 10.0}, "The controller does not know the "
               "10 kg: e settles away from 0 — (5.11) has no I-term."),
        Preset("model error: plant 1.5 × heavier", {"model_error": 1.5}, "M̃* < M*: q lags "
               "q_ref during every move (e grows with the acceleration) and catches up at rest."),
        Preset("too fast for the sampling (diverges)", {"robot": "planar-2r", "T": 0.002,
               "d": 2.0, "model_error": 0.5}, "T = 2 ms against h = 1 ms and a plant half as "
               "heavy: the sampled loop blows up and the session pauses; raise T to go on."),
    ),
    tasks=("Step with d = 1, then d = 0.5: compare the overshoot of q_ref and of q.",
           "Add 5 kg of payload: read the steady-state error on the e plot. Why does it stay?",
           "Set h = 20 ms: how much worse does q track q_ref?",
           "Switch to planar-2r: the input is the joint torque τ [N m], there are no motors."),
)
