"""Flexible joint: a link driven through a torsional spring — which angle should the PD see?

Seed 001 §7.7 (flexible transmission: PD on the motor angle is stable for all
gains, PD on the link angle loses stability when the gain reaches the joint
stiffness) and §8.3.3 (the single-link flexible-joint robot is exactly
feedback linearizable with T1..T4, alpha, beta; linear pole placement on
y'''' = v then fixes the error dynamics). The plant is MuJoCo's rotor and link
coupled by the spring k; the controller believes the same I, J, k, Mgl, B.

The closed-loop poles of the loop linearised at the set point are a signal
(real and imaginary parts, (4, 2)), and ``state()["locus"]`` holds the root
locus of the chosen PD over its whole K_P slider range ((N, 4, 2) with the
gains in ``state()["locus_Kp"]``) for a root-locus plot.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.run(0.05); rt.paused
False
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from app.arm.rotations import homogeneous as pose_from
from app.control import flexible as fx
from app.control.base import Controller, Measurement, Setpoint
from app.lab.runtime import SimRuntime
from app.lab.spec import LabSpec, Param, Plot, SceneNode, Series, Signal
from app.robots.flexible_link import FLEX, LENGTH, FlexibleJointParams
from app.sim.flexible_plant import FlexiblePlant
from app.sim.scenario import Steps

TEXT = """\
### A flexible joint (seed 001 §7.7, §8.3.3)

Link angle q1, motor angle q2 (reflected through the gear), spring k between them:

    I·q̈1 + B_l·q̇1 + Mgl·sin(q1) + k·(q1 − q2) = 0
    J·q̈2 + B_m·q̇2 + k·(q2 − q1)            = u

**PD on the motor angle**, u = K_P·(q2,d − q2) − K_D·q̇2 (plus the holding torque
Mgl·sin q_d): the root locus stays in the left half plane — stable for *all* gains.

**PD on the link angle**, u = K_P·(q_d − q1) − K_D·q̇1: the sensor and the actuator
sit on opposite sides of the spring (non-collocated). Without friction it is never
asymptotically stable; with motor friction B_m and K_D = 0 it loses stability when
**K_P reaches k** (§7.7).

**Feedback linearization** (§8.3.3): with y1 = q1, y2 = q̇1,

    y3 = −(Mgl·sin q1 + k·(q1 − q2))/I
    y4 = −(Mgl·cos q1 + k)/I · q̇1 + (k/I)·q̇2
    u  = α(x) + β(x)·v,   β = I·J/k

the plant becomes y1'''' = v; then v = −c0·(y1 − q_d) − c1·y2 − c2·y3 − c3·y4 puts the
four error poles where the sliders p1..p4 say (s⁴ + c3·s³ + c2·s² + c1·s + c0 =
(s − p1)(s − p2)(s − p3)(s − p4)). Seed 001 prints "(Mgl/I)·cos(x1)·x2²" in α; the
derivative gives (Mgl/I)·sin(x1)·x2², which the controller uses.

The *poles* plot shows the real parts of the loop's poles (linearised at the set
point); a positive one means the loop is unstable.
"""

CONTROLLERS = ("motor-PD", "link-PD", "FL")
_KIND = {"motor-PD": "motor_pd", "link-PD": "link_pd", "FL": "fl"}
KP_RANGE = (1.0, 200.0)
LOCUS_POINTS = 60

PARAMS = (
    Param("controller", "controller", "", 0, 0, 0, "motor-PD", kind="choice",
          options=CONTROLLERS, group="Controller",
          doc="PD on the motor angle q2, PD on the link angle q1 (§7.7), or feedback "
              "linearization with pole placement (§8.3.3)"),
    Param("Kp", "K_P", "N m/rad", KP_RANGE[0], KP_RANGE[1], 1.0, 30.0, group="Controller",
          doc="proportional gain of the PD"),
    Param("Kd", "K_D", "N m s/rad", 0.0, 10.0, 0.05, 1.0, group="Controller",
          doc="derivative gain of the PD"),
    Param("p1", "p1", "1/s", -40.0, -0.5, 0.5, -4.0, group="FL poles",
          doc="error pole of the linearised loop y'''' = v"),
    Param("p2", "p2", "1/s", -40.0, -0.5, 0.5, -8.0, group="FL poles", doc="error pole"),
    Param("p3", "p3", "1/s", -40.0, -0.5, 0.5, -12.0, group="FL poles", doc="error pole"),
    Param("p4", "p4", "1/s", -40.0, -0.5, 0.5, -16.0, group="FL poles", doc="error pole"),
    Param("k", "k", "N m/rad", 2.0, 200.0, 1.0, FLEX.k, group="Plant",
          doc="joint stiffness (torsional spring)"),
    Param("J", "J", "kg m²", 0.02, 1.0, 0.01, FLEX.J, group="Plant",
          doc="rotor inertia reflected through the gear, r² J_m"),
    Param("I", "I", "kg m²", 0.05, 1.0, 0.01, round(FLEX.I, 3), group="Plant",
          doc="link inertia about the joint axis"),
    Param("Mgl", "Mgl", "N m", 0.0, 10.0, 0.05, FLEX.Mgl, group="Plant",
          doc="gravity torque amplitude M g l of the link"),
    Param("B_m", "B_m", "N m s/rad", 0.0, 2.0, 0.01, 0.5, group="Plant",
          doc="motor-side viscous friction (§7.7)"),
    Param("B_l", "B_l", "N m s/rad", 0.0, 1.0, 0.01, 0.0, group="Plant",
          doc="link-side viscous friction (§7.7)"),
    Param("amplitude", "Δq_d", "deg", -90.0, 90.0, 1.0, 20.0, group="Desired motion",
          doc="link set-point step from hanging (q1 = 0)"),
    Param("period", "P", "s", 0.5, 20.0, 0.5, 4.0, group="Desired motion",
          doc="time between steps"),
)

SIGNALS = (
    Signal("q1", "rad", (), "link angle", "q1"),
    Signal("q2", "rad", (), "motor angle (reflected)", "q2"),
    Signal("q_d", "rad", (), "link set point", "q_d"),
    Signal("tau_s", "N m", (), "spring torque k (q2 − q1) on the link", "τ_s"),
    Signal("u", "N m", (), "motor torque", "u"),
    Signal("poles", "1/s", (4, 2), "closed-loop poles (Re, Im), linearised at q_d", "poles"),
    Signal("energy", "J", (), "plant energy ½Iq̇1² + ½Jq̇2² + Mgl(1 − cos q1) + ½k(q1 − q2)²",
           "E"),
)

PLOTS = (
    Plot("angles", "Link and motor", "rad", (Series("q1", None, "q1"), Series("q2", None, "q2"),
                                            Series("q_d", None, "q_d", True))),
    Plot("torques", "Torques", "N m", (Series("u", None, "u"), Series("tau_s", None, "τ_s"))),
    Plot("poles", "Re of the closed-loop poles", "1/s",
         tuple(Series("poles", 2 * i, f"Re p{i + 1}") for i in range(4))),
)


def plant_params(params: Mapping[str, Any]) -> FlexibleJointParams:
    """The plant's (and the controller's) parameters from the sliders; Mgl sets the mass."""
    p = replace(FLEX, I=params["I"], J=params["J"], k=params["k"], B_m=params["B_m"],
                B_l=params["B_l"])
    return replace(p, m=params["Mgl"] / (p.g * p.l))


def gains_of(params: Mapping[str, Any]) -> dict[str, Any]:
    if params["controller"] == "FL":
        return {"poles": [params[f"p{i}"] for i in range(1, 5)]}
    return {"Kp": params["Kp"], "Kd": params["Kd"]}


def controller_of(params: Mapping[str, Any], p: FlexibleJointParams) -> Controller:
    kind = params["controller"]
    if kind == "motor-PD":
        return fx.MotorPD(p, Kp=params["Kp"], Kd=params["Kd"])
    if kind == "link-PD":
        return fx.LinkPD(p, Kp=params["Kp"], Kd=params["Kd"])
    return fx.FeedbackLinearization(p, poles=gains_of(params)["poles"])


def scenario_of(params: Mapping[str, Any]) -> Steps:
    """Link set point: a step of Δq_d at t = 0, back to hanging after P, and so on."""
    return Steps([[math.radians(params["amplitude"]), 0.0], [0.0, 0.0]],
                 period=params["period"])


class FlexibleJointRuntime(SimRuntime):
    """FlexiblePlant (MuJoCo) + MotorPD / LinkPD / FeedbackLinearization + steps."""

    signal_names = ("q1", "q2", "q_d", "tau_s", "u", "poles", "energy")

    def __init__(self, params: Mapping[str, Any]) -> None:
        super().__init__(params)
        p = plant_params(self.params)
        self.model_params = p
        self._poles_cache: tuple[float, np.ndarray] | None = None
        self._locus = self._root_locus(self.params, p)
        self.start(FlexiblePlant(p), controller_of(self.params, p), scenario_of(self.params),
                   np.zeros(2), guard=self.guard)
        self.scene_version += 1

    # -- parameters ------------------------------------------------------------------
    def update(self, params: Mapping[str, Any], changed: set[str]) -> dict[str, Any]:
        plant_keys = {"k", "J", "I", "Mgl", "B_m", "B_l"}
        p = plant_params(params) if changed & plant_keys else self.model_params
        controller = controller_of(params, p) if "controller" in changed else None
        gains = gains_of(params)
        if controller is None and changed & {"Kp", "Kd", "p1", "p2", "p3", "p4"}:
            fx.char_poly(_KIND[params["controller"]], gains, p)  # rejects bad poles first
        scenario = scenario_of(params) if changed & {"amplitude", "period"} else None
        locus = self._root_locus(params, p)
        # -- commit -------------------------------------------------------------------
        self.params = dict(params)
        if changed & plant_keys:
            self.plant.set_params(I=p.I, J=p.J, k=p.k, Mgl=p.Mgl, B_m=p.B_m, B_l=p.B_l)
            self.model_params = p
            self.controller.set_params(p)
        if controller is not None:
            self.replace_controller(controller)
        elif "controller" not in changed:
            live = {k: v for k, v in gains.items() if k in ("Kp", "Kd", "poles")}
            self.controller.set_gains(**live)
        if scenario is not None:
            self.replace_scenario(scenario)
        self._locus = locus
        self._poles_cache = None
        return dict(self.params)

    def guard(self) -> str | None:
        """The physical blow-up of an unstable loop: the spring wound past half a turn."""
        q1, q2 = self.plant.q
        if abs(q2 - q1) > math.pi:
            return (f"unstable: the spring is twisted by {math.degrees(q2 - q1):.0f}° at "
                    f"t = {self.plant.t:.2f} s (oscillation grew without bound)")
        return None

    # -- signals -------------------------------------------------------------------------
    def poles_at(self, q_d: float) -> np.ndarray:
        """(4, 2) Re, Im of the loop's poles linearised at q1 = q_d (cached per set point)."""
        cache = self._poles_cache
        if cache is None or cache[0] != q_d:
            kind = _KIND[self.params["controller"]]
            pl = fx.closed_loop_poles(kind, gains_of(self.params), self.model_params, q1_eq=q_d)
            cache = (q_d, np.column_stack((pl.real, pl.imag)))
            self._poles_cache = cache
        return cache[1]

    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        q1, q2 = float(meas.q[0]), float(meas.q[1])
        w1, w2 = float(meas.qd[0]), float(meas.qd[1])
        p = self.model_params
        q_d = float(ref.q_d[0])
        energy = (0.5 * p.I * w1 * w1 + 0.5 * p.J * w2 * w2 + p.Mgl * (1.0 - math.cos(q1))
                  + 0.5 * p.k * (q1 - q2) ** 2)
        return q1, q2, q_d, p.k * (q2 - q1), float(u[0]), self.poles_at(q_d), energy

    def _root_locus(self, params: Mapping[str, Any], p: FlexibleJointParams) -> np.ndarray:
        """(N, 4, 2) poles over the K_P slider range (PD) or the chosen poles (FL)."""
        kind = _KIND[params["controller"]]
        if kind == "fl":
            pl = fx.closed_loop_poles(kind, gains_of(params), p)
            return np.column_stack((pl.real, pl.imag))[None]
        out = np.empty((LOCUS_POINTS, 4, 2))
        for j, Kp in enumerate(self.locus_gains()):
            pl = fx.closed_loop_poles(kind, {"Kp": Kp, "Kd": params["Kd"]}, p)
            out[j, :, 0], out[j, :, 1] = pl.real, pl.imag
        return out

    @staticmethod
    def locus_gains() -> np.ndarray:
        return np.linspace(KP_RANGE[0], KP_RANGE[1], LOCUS_POINTS)

    def values(self) -> dict[str, Any]:
        out = super().values()
        out["locus"] = self._locus
        out["locus_Kp"] = self.locus_gains() if self.params["controller"] != "FL" else []
        out["link_pd_limit"] = fx.link_pd_stability_limit(self.model_params,
                                                          Kd=self.params["Kd"])
        return out

    # -- scene -------------------------------------------------------------------------------
    def scene_nodes(self) -> list[SceneNode]:
        return [
            SceneNode("link", "capsule", (LENGTH, 0.02), (70, 130, 200)),
            SceneNode("rotor", "box", (0.18, 0.18, 0.02), (120, 120, 120)),
            SceneNode("rotor_mark", "sphere", (0.018,), (230, 160, 40), label="q2"),
            SceneNode("link_mark", "sphere", (0.018,), (200, 60, 60), label="q1"),
            SceneNode("K0", "frame", (0.12,), label="K0"),
            SceneNode("K1", "frame", (0.12,), label="K1"),
        ]

    def scene_poses(self) -> dict[str, np.ndarray]:
        F = self.plant.frames()
        K0, K1 = F[0], F[1]
        x_link = (K1[:3, 3] - K0[:3, 3]) / LENGTH
        z_axis = K0[:3, 2]  # the joint axis
        y_link = np.array([z_axis[1] * x_link[2] - z_axis[2] * x_link[1],
                           z_axis[2] * x_link[0] - z_axis[0] * x_link[2],
                           z_axis[0] * x_link[1] - z_axis[1] * x_link[0]])
        link = pose_from(np.column_stack((y_link, z_axis, x_link)), K0[:3, 3])
        rotor = self.plant.rotor_pose()
        rotor_mark = pose_from(rotor[:3, :3], rotor[:3, 3] + 0.08 * rotor[:3, 0])
        link_mark = pose_from(link[:3, :3], rotor[:3, 3] + 0.025 * z_axis + 0.08 * x_link)
        return {"link": link, "rotor": rotor, "rotor_mark": rotor_mark, "link_mark": link_mark,
                "K0": K0, "K1": K1}


SPEC = LabSpec(
    id="flexible-joint",
    title="Flexible joint",
    section="Seed 001 §7.7, §8.3.3",
    summary="PD on the motor is always stable, PD on the link is not; feedback linearization "
            "puts the poles where you want.",
    text=TEXT,
    params=PARAMS,
    signals=SIGNALS,
    plots=PLOTS,
    build=FlexibleJointRuntime,
    presets={
        "motor-PD, high gains (still stable)": {"controller": "motor-PD", "Kp": 200.0,
                                                "Kd": 10.0},
        "link-PD below k (stable)": {"controller": "link-PD", "Kp": 15.0, "Kd": 0.0,
                                     "B_m": 0.5, "B_l": 0.0},
        "link-PD above k (unstable)": {"controller": "link-PD", "Kp": 30.0, "Kd": 0.0,
                                       "B_m": 0.5, "B_l": 0.0},
        "feedback linearization": {"controller": "FL", "B_m": 0.0, "B_l": 0.0},
    },
)
