"""Model-based control with a reference model: choose the response, compute the voltages.

Seed 000 §4.2-4.3 (the plant U_s = M*(q) q'' + b*(q, q'), eq. (4.15)) and
§5.1 (reference model (5.2)-(5.10), control vector r0 (5.11), control law
(5.13)/(5.14)). Each joint is asked to behave like a PT2 (T, d) or a PT1 (T);
the controller inverts its OWN model of the arm. The payload and model-error
sliders change only the plant, so the student sees the seed's disadvantage:
with an unknown load the law has no I-term and a steady-state error remains.

planar-2r has no drive: its plant input is the joint torque τ = M~ r0 + b~
(eq. 4.4a) and the signal U_s carries τ [N m]. articulated-6r has the Reis RV6
drive train: U_s [V] (±10 V, clamped by the amplifiers).

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); round(rt.t, 6), rt.paused
(0.05, False)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm.robot import Robot
from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.reference_model import ReferenceModelController
from app.lab.runtime import ArmSimRuntime
from app.lab.spec import Action, LabSpec, Param, Plot, Series, Signal
from app.robots import shared
from app.sim.plant import Plant
from app.sim.scenario import QuinticMoves, Scenario, Steps

TEXT = """\
### Control law to achieve a desired transfer function (seed 000 §5.1)

The plant, motors and gears included (4.15): **U_s = M\\*(q) · q̈ + b\\*(q, q̇)**.

1. Choose a reference model per joint. PT2 with time constant T and damping d (5.4):

       q̈ + (2d/T) · q̇ + (1/T²) · q = (1/T²) · q_d,    Q/Q_d = 1 / (1 + 2dT·s + T²·s²)   (5.5)

   or PT1 (5.6)-(5.7): Q/Q_d = 1 / (1 + T·s).
2. Solve it for q̈ — the control vector (5.11):

       r0 = B2·q̈_d + B1·q̇_d + B0·q_d − A0·q − A1·q̇

3. Ask the inverse model for the voltages that make q̈ = r0 (5.14):

       U_s = M̃*(q) · r0 + b̃*(q, q̇)

The ghost arm is the reference model's own response q_ref; e = q_ref − q.
With an exact model q follows q_ref. The **payload** and **model error** sliders
change only the plant (M̃\\* ≠ M\\*): r0 has no I-term, so under an unknown load a
steady-state error remains (§5.1, disadvantages). Even the "exact" model is exact
only while the joints move one way: with d < 1 on articulated-6r they reverse, the
motors' Coulomb friction sticks (M_R of (4.7)) and the sign(Ω) term of b\\* cannot
cancel it. planar-2r has no drive: there U_s stands for the joint torque τ [N m].
"""

ROBOTS = ("articulated-6r", "planar-2r")
START_POSE = {"articulated-6r": "ready", "planar-2r": "home"}
PERIODS_MS = (1, 2, 5, 10, 20)

PARAMS = (
    Param("robot", "Robot", "", 0, 0, 0, "articulated-6r", kind="choice", options=ROBOTS,
          route="rebuild", group="Robot", doc="articulated-6r (RV6 drive, U_s in V) or planar-2r "
                                           "(no drive, τ in N m)"),
    Param("kind", "Reference model", "", 0, 0, 0, "PT2", kind="choice", options=("PT2", "PT1"),
          group="Reference model", doc="PT2 (5.4)/(5.9) or PT1 (5.6)/(5.10), every joint"),
    Param("T", "T", "s", 0.002, 1.0, 0.001, 0.1, group="Reference model",
          doc="time constant T of (5.4)/(5.6), shared by all joints"),
    Param("d", "d", "", 0.1, 2.0, 0.05, 1.0, group="Reference model",
          doc="damping d of the PT2 (5.4); 1 = critically damped"),
    Param("h", "h", "ms", 0, 0, 0, "1", kind="choice", options=tuple(map(str, PERIODS_MS)),
          group="Reference model", doc="controller sampling period (zero-order hold)"),
    Param("payload", "m_L", "kg", 0.0, 20.0, 0.1, 0.0, group="Plant (unknown to the controller)",
          doc="point mass at the flange, added to the plant only"),
    Param("model_error", "M / M̃", "", 0.5, 2.0, 0.05, 1.0,
          group="Plant (unknown to the controller)",
          doc="plant link masses and inertias scaled by this factor; the controller keeps "
              "its nominal model"),
    Param("trajectory", "q_d", "", 0, 0, 0, "steps", kind="choice", options=("steps", "quintic"),
          group="Desired motion", doc="steps (the step response of (5.5)) or quintic "
                                      "rest-to-rest moves (seed 001 §4.3.2)"),
    Param("amplitude", "Δq_d", "deg", -60.0, 60.0, 1.0, 20.0, group="Desired motion",
          doc="step / move size from the start pose"),
    Param("joint", "joint", "", 0, 6, 1, 0, kind="int", group="Desired motion",
          doc="which joint moves (0: all joints; beyond n: none)"),
    Param("period", "P", "s", 0.5, 10.0, 0.1, 2.0, group="Desired motion",
          doc="time between steps (moves take half of it)"),
)

SIGNALS = (
    Signal("q", "rad", (6,), "joint angles of the plant (shape (n,))", "q"),
    Signal("qd", "rad/s", (6,), "joint velocities", "q̇"),
    Signal("q_d", "rad", (6,), "desired joint angles", "q_d"),
    Signal("q_ref", "rad", (6,), "the reference model's response (ghost arm)", "q_ref"),
    Signal("e", "rad", (6,), "e = q_ref − q", "e"),
    Signal("U_s", "V | N m", (6,), "plant input (5.14): U_s [V], τ [N m] for planar-2r", "U_s"),
)


def _joint_plots() -> tuple[Plot, ...]:
    plots = []
    for i in range(3):
        plots.append(Plot(f"q{i + 1}", f"Joint {i + 1}", "rad", (
            Series("q", i, f"q{i + 1}"), Series("q_ref", i, f"q_ref,{i + 1}", True),
            Series("q_d", i, f"q_d,{i + 1}", True))))
    plots.append(Plot("e", "Error e = q_ref − q", "rad",
                      tuple(Series("e", i, f"e{i + 1}") for i in range(6))))
    plots.append(Plot("U_s", "Plant input U_s", "V | N m",
                      tuple(Series("U_s", i, f"U_s,{i + 1}") for i in range(6))))
    return tuple(plots)



def start_pose(robot: Robot) -> np.ndarray:
    return robot.pose(START_POSE[robot.name])


def scenario_of(params: Mapping[str, Any], q0: np.ndarray) -> Scenario:
    """The desired motion: steps or quintic moves between q0 and q0 + Δq_d (masked joints)."""
    mask = np.ones(q0.size) if params["joint"] == 0 else \
        (np.arange(q0.size) == params["joint"] - 1).astype(float)
    target = q0 + math.radians(params["amplitude"]) * mask
    if params["trajectory"] == "steps":
        return Steps([target, q0], period=params["period"])
    return QuinticMoves([q0, target], move_time=0.5 * params["period"],
                        dwell=0.5 * params["period"])


def controller_of(params: Mapping[str, Any], model: RobotModel) -> ReferenceModelController:
    return ReferenceModelController(model, kind=params["kind"], T=params["T"], d=params["d"],
                                    dt=int(params["h"]) * 1e-3)


def plant_robot(params: Mapping[str, Any]) -> Robot:
    """The plant's robot: the nominal one with its inertia scaled (model error)."""
    robot = shared(params["robot"])
    f = params["model_error"]
    return robot if f == 1.0 else robot.scaled_inertia(f)


class ReferenceModelRuntime(ArmSimRuntime):
    """Plant (MuJoCo) + ReferenceModelController (own Pinocchio model) + scenario."""

    signal_names = ("q", "qd", "q_d", "q_ref", "e", "U_s")
    ghost_signal = "q_ref"

    def __init__(self, params: Mapping[str, Any]) -> None:
        super().__init__(params)
        self._install(self._assemble(self.params))
        self.actions = {"step": self._step}

    def _assemble(self, params: Mapping[str, Any]) -> tuple:
        """Every part for ``params``, built before anything is replaced."""
        nominal = shared(params["robot"])
        model = RobotModel(nominal)
        plant = Plant(plant_robot(params), payload_mass=params["payload"])
        q0 = start_pose(nominal)
        return nominal, model, plant, controller_of(params, model), scenario_of(params, q0), q0

    def _install(self, parts: tuple) -> None:
        self.nominal, self.model, plant, controller, scenario, q0 = parts
        self.start(plant, controller, scenario, q0)

    def update(self, params: Mapping[str, Any], changed: set[str]) -> dict[str, Any]:
        if "robot" in changed:
            return self.rebuild(params)
        controller = controller_of(params, self.model) if "h" in changed else None
        scenario = scenario_of(params, self.q0) if changed & {
            "trajectory", "amplitude", "joint", "period"} else None
        robot = plant_robot(params) if "model_error" in changed else None
        # -- nothing below can fail: commit ------------------------------------------
        self.params = dict(params)
        if robot is not None:
            self.plant.rebuild(robot)
        if "payload" in changed:
            self.set_payload(params["payload"])
        if scenario is not None:
            self.replace_scenario(scenario)
        if controller is not None:
            self.replace_controller(controller)
        else:
            gains = {k: params[k] for k in ("kind", "T", "d") if k in changed}
            if gains:
                self.controller.set_gains(**gains)
        return dict(self.params)

    def _step(self) -> None:
        self.scenario.trigger(self.t)
        self.log.emit(self.t, "info", "step: next target now")

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        s = self.controller.signals()
        return meas.q, meas.qd, ref.q_d, s["q_ref"], s["e"], u


SPEC = LabSpec(
    id="reference-model",
    title="Reference-model control",
    section="Seed 000 §4.2-4.3, §5.1",
    summary="Pick a PT2 or PT1 per joint; the inverse model makes the arm follow it — "
            "until the load is unknown.",
    text=TEXT,
    params=PARAMS,
    signals=SIGNALS,
    plots=_joint_plots(),
    actions=(Action("step", "Step now", "jump q_d to the next target now"),),
    build=ReferenceModelRuntime,
    presets={
        "exact model, PT2 d = 1": {"kind": "PT2", "d": 1.0, "payload": 0.0, "model_error": 1.0},
        "underdamped PT2 d = 0.3": {"kind": "PT2", "d": 0.3},
        "PT1: no overshoot": {"kind": "PT1"},
        "unknown payload 10 kg": {"payload": 10.0},
        "model error: plant 1.5 × heavier": {"model_error": 1.5},
        "too fast for the sampling (diverges)": {"robot": "planar-2r", "T": 0.002, "d": 2.0,
                                                 "h": "1", "model_error": 0.5},
    },
)
