"""Model-based control with a reference model: choose the response, compute the voltages.

Seed 000 §4.2-4.3 (plant (4.15)), §5.1 (reference model (5.2)-(5.10) per joint or general,
r0 (5.11), law (5.14), Fig. 5.2/5.3) and §5.2's exact tracking (5.16). The controller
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
from app.lab.arm_params import plant_params
from app.lab.charts import joints_plot, progress_plot
from app.lab.model_based import JointLine, reference_gains, reference_model_params
from app.lab.sim_runtime import ArmSimRuntime
from app.lab.spec import DEG, Action, LabSpec, Param, Params, Plot, Preset, Series, Signal
from app.sim.scenario import Scenario, back_and_forth

TEXT = r"""### Control law to achieve a desired transfer function (seed 000 §5.1)

The plant, motors and gears included: $$U_s = M^*(q)\,\ddot q + b^*(q, \dot q) \tag{4.15}$$

1. Choose a reference model for each joint $i$:
$$\ddot q_i + a_{1,i}\dot q_i + a_{0,i} q_i
  = b_{2,i}\ddot q_{d,i} + b_{1,i}\dot q_{d,i} + b_{0,i} q_{d,i} \tag{5.2}$$
a PT2 $1/(1 + 2d_iT_i s + T_i^2 s^2)$ (5.5) ($b_1 = b_2 = 0$, $a_0 = b_0 = 1/T_i^2$,
$a_1 = 2d_i/T_i$) or a PT1 $1/(1 + T_i s)$ (5.7); **per joint**: each its own $T_i$, $d_i$
(the diagonal matrices (5.9)). **general**: $B_2 = I$, $B_1 = A_1$, $B_0 = A_0$ make (5.3)
equal to 1, and with $e = q_d - q$ $$\ddot e + A_1\dot e + A_0 e = 0 \tag{5.16}$$
exact tracking of a smooth $q_d$, where the PT2 lags by about $2dT\,\dot q_d$.
2. Solve it for $\ddot q$: $$r_0 = B_2\ddot q_d + B_1\dot q_d + B_0 q_d - A_0 q - A_1\dot q
\tag{5.11}$$
3. Ask the controller's own inverse model for the voltages that make $\ddot q = r_0$:
$$U_s = \tilde M^*(q)\,r_0 + \tilde b^*(q, \dot q) \tag{5.14}$$

The ghost arm is $q_{ref}$, $e = q_{ref} - q$. **The same dynamics for all joints improves
path tracking**: each joint keeps the same fraction $s_i = (q_i - q_{0,i})/\Delta q_i$ of its
move (the path plot on its diagonal, the TCP trail on the dashed image of the joint-space
line); different $T_i$ bend both. **Payload** and **model error** change only the plant:
$r_0$ has no I-term, so an unknown load leaves an error — the *cascade* lab (§5.2, still to
come) adds I-terms. With $d < 1$ on articulated-6r the motors' Coulomb friction ($M_R$, (4.7))
sticks where a joint reverses.

![Fig. 5.2/5.3: reference model, r0, inverse model, robot](/static/figures/model_based_control.svg)
"""

START_POSE = {"articulated-6r": "ready", "planar-2r": "home"}
PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", kind="choice", route="rebuild",
          options=tuple(START_POSE), group="Robot",
          doc="articulated-6r (RV6 drive, U_s in V) or planar-2r (no drive, τ in N m)"),
    *reference_model_params(),
    *plant_params(),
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
SIGNALS = (*(Signal(name, unit, (6,), doc, label, per_joint=True) for name, unit, doc, label in (
    ("q", "rad", "joint angles of the plant", "q"), ("qd", "rad/s", "joint velocities", "q̇"),
    ("q_d", "rad", "desired joint angles", "q_d"), ("q_ref", "rad", "ghost arm (5.2)", "q_ref"),
    ("e", "rad", "e = q_ref − q", "e"), ("U_s", "V", "plant input (5.14): U_s, or τ", "U_s"),
    ("s", "", "s_i = (q_i − q_0,i)/Δq_i: the fraction of its move joint i has made", "s"))),
    Signal("spread", "", (), "max − min of s_i of the moving joints (0: on the line)", "Δs"))
PLOTS = (*(Plot(f"q{i + 1}", f"Joint {i + 1}", "deg", (
    Series("q", i, f"q{i + 1}"), Series("q_ref", i, f"q_ref,{i + 1}", True),
    Series("q_d", i, f"q_d,{i + 1}", True)), DEG) for i in range(3)),
    joints_plot("e", "Error e = q_ref − q", "deg", "e", scale=DEG),
    joints_plot("U_s", "Plant input U_s", "V", "U_s,"),
    progress_plot("path", "Path: s_j against s_1 (diagonal: the joint-space line)", "s"))


class ReferenceModelRuntime(JointLine, ArmSimRuntime):
    """Plant (MuJoCo) + ReferenceModelController (own Pinocchio model) + steps or moves."""

    signal_names = ("q", "qd", "q_d", "q_ref", "e", "U_s", "s", "spread")
    ghost_signal, trail_seconds, path_node = "q_ref", 4.0, True

    def build_controller(self, params: Params, model: RobotModel) -> ReferenceModelController:
        return ReferenceModelController(model, **reference_gains(params, model.n),
                                        dt=int(params["h"]) * 1e-3)

    def gains(self, params: Params) -> dict:
        return reference_gains(params, self.model.n)

    def start_pose(self, model: RobotModel, scenario: Scenario | None = None) -> np.ndarray:
        return model.robot.pose(START_POSE[model.robot.name])

    def ends(self, params: Params, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
        """(q_0, q_0 + Δq_d) of the chosen joint (0: all): the move's two poses."""
        q0, j = self.start_pose(model), params["joint"]
        mask = np.ones(q0.size) if j == 0 else np.eye(q0.size)[j - 1]
        return q0, q0 + math.radians(params["amplitude"]) * mask

    def build_scenario(self, params: Params, model: RobotModel) -> Scenario:
        """Steps or quintic moves between q0 and q0 + Δq_d on the chosen joint (0: all)."""
        return back_and_forth(params["trajectory"], *self.ends(params, model), params["period"])

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        c = self.controller.signals()
        return (meas.q, meas.qd, ref.q_d, c["q_ref"], c["e"], u, *self.line_progress(meas.q))


SPEC = LabSpec(
    id="reference-model", title="Reference-model control", section="Seed 000 §4.2-4.3, §5.1",
    summary="Pick a PT2 or PT1 per joint, or exact tracking; the inverse model makes the arm "
            "follow it — until the load is unknown.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=ReferenceModelRuntime,
    actions=(Action("step", "Step now", "jump q_d to the next target now"),),
    presets=(
        Preset("exact model, PT2 d = 1", {}, "q follows the ghost q_ref and every joint answers "
               "like (5.5): the path plot stays on the diagonal, Δs < 0.001."),
        Preset("underdamped PT2 d = 0.3", {"robot": "planar-2r", "d": 0.3}, "q_ref overshoots "
               "by e^(−πd/√(1−d²)) ≈ 37 % and q follows it: the reference model chose it."),
        Preset("PT1: no overshoot", {"kind": "PT1"}, "q rises like 1 − e^(−t/T): no overshoot."),
        Preset("exact tracking B2 = I, B1 = A1", {"kind": "general", "trajectory": "quintic"},
               "e = q_d − q stays below 0.1 mrad during the moves (5.16); switch to PT2: q lags "
               "q_d by about 2dT·q̇_d."),
        Preset("per joint: T1 = 0.05 s, T3 = 0.3 s", {"per_joint": True},
               "The joints no longer move in step: the path plot bows off the diagonal and "
               "the TCP trail leaves the dashed line."),
        Preset("unknown payload 10 kg", {"payload": 10.0}, "The controller does not know the "
               "10 kg: e settles away from 0 — (5.11) has no I-term."),
        Preset("model error: plant 1.5 × heavier", {"model_error": 1.5}, "M̃* < M*: q lags "
               "q_ref during every move (e grows with the acceleration) and catches up at rest."),
        Preset("too fast for the sampling (diverges)", {"robot": "planar-2r", "T": 0.002,
               "d": 2.0, "model_error": 0.5}, "T = 2 ms against h = 1 ms and a plant half as "
               "heavy: the sampled loop blows up and the session pauses; raise T to go on."),
    ),
    tasks=("Step with d = 1, then d = 0.5: compare the overshoot of q_ref and of q.",
           "Per joint: give joint 1 a smaller T — where does the TCP trail go?",
           "Quintic moves: compare e for PT2 and for general (b1/a1 = b2 = 1).",
           "Add 5 kg of payload: read the steady-state error on the e plot. Why does it stay?",
           "Switch to planar-2r: the input is the joint torque τ [N m], there are no motors."),
)
