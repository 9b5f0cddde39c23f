"""Velocity kinematics, statics and a Cartesian jog of a catalogue arm (the jacobian-statics lab).

Seed 000 §3.5.2-3.5.3 (ẋ = J_0 q̇ (3.4), q̇ = J_0⁻¹ ẋ (3.5), τ_ex = J_0ᵀ [f; n] (3.6), the
tool-frame wrench through J_Wᵀ = J_0ᵀ diag(A, A) (3.7)); seed 001 §1.4.3 (the planar elbow
is singular iff sin θ2 = 0: near it "very large joint velocities are needed"), §3.2.5
(ω = B(α) α̇, J = diag(I, B) J_a), §3.2.6 (singular directions), §3.3.1 (J⁺ = Jᵀ (J Jᵀ)⁻¹
on a redundant arm), §3.3.3 (velocity ellipsoid). Three modes (`MODES`):

- "velocity": the arm stands at the q sliders; the joint-rate sliders q̇ give the tool
  twist ξ = J q̇ in K_0.
- "jog": the tool twist (sliders, in the base frame K_0 or the tool frame K_W) becomes the
  joint rates q̇ = J⁻¹ ξ (J⁺ ξ on a redundant arm), integrated by explicit Euler at `JOG_DT`
  from the q sliders (the start pose). A step whose |q̇_i| would exceed q̇_max is refused:
  the jog stops with a "singularity ahead" event; it stops at a joint limit too. Actions
  jog, stop, back to start; entering the mode starts the jog.
- "statics": the arm held at q against the wrench [f; n] at the TCP (K_0 or K_W):
  τ = Jᵀ [f; n]. The wrench acts in the jog too (τ along the way); in velocity mode none.

The task rows (`task_rows`) are the rows of [v; ω] the arm moves along at some q, in the
frame the twist is given in: all six for six joints, else the linear rows that are not zero
at every q ((v_x, v_y) for a planar arm, (v_x, v_z) of K_0 for the TR robot). det J is the
determinant of that block in K_0 (hidden where it is not square: planar-3r is redundant).
Rows of the wrench that move no joint (f_z of a planar arm) are hidden, and so is every
twist component outside the task rows. The manipulability w = √det(J Jᵀ) is the product
of those singular values (seed 001 §3.3.3).

>>> rt = VelocityRuntime({**demo_params("planar-2r"), "q1": 0.0, "q2": 90.0, "mode": "statics"})
>>> rt.values()["tau"].round(12).tolist(), round(float(rt.values()["detJ"]), 12)
([-5.0, 0.0], 0.2)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import cache
from typing import Any

import numpy as np

from app.arm import dh
from app.arm.jacobian import (
    RepresentationSingularityError,
    analytic_jacobian,
    angle_rate_matrix,
    generic_rank,
    jacobian,
)
from app.arm.rotations import abc_from_matrix, zyz_from_matrix
from app.arm.statics import singular_directions, tool_jacobian
from app.lab.arm_params import joints_from_sliders, robot_sliders
from app.lab.scene import ArmScene, arrow_poses, ellipsoid_pose
from app.lab.spec import Param, Route, SceneNode, Shape, Signal
from app.lab.timed import TimedKinematicRuntime
from app.robots import shared

__all__ = ["JOG_DT", "MODES", "SIGNALS", "TWIST", "WRENCH", "VelocityRuntime", "demo_params",
           "mode_param", "rate_params", "task_rows", "twist_params", "wrench_params", "zero_rows"]

MODES = ("velocity", "jog", "statics")
ANGLES = {"geometric": None, "ZYZ": "zyz", "ABC": "abc"}
TWIST = ("vx", "vy", "vz", "wx", "wy", "wz")
WRENCH = ("fx", "fy", "fz", "nx", "ny", "nz")
QD = tuple(f"qd{i}" for i in range(1, 7))
JOG_DT = 5e-3  # [s] the jog's Euler step
AHEAD = 0.8  # |q̇_i|/q̇_max above which a jog step is checked ahead (and cut at q̇_max)
REP_TOL = 1e-6  # |det B| below which J_a does not exist (as analytic_jacobian)
# drawing: arrow lengths [m] per unit of the quantity, ellipsoid scales, when to draw u_min
V_SCALE, W_SCALE, F_SCALE, N_SCALE = 2.0, 0.2, 0.01, 0.05   # m/s, rad/s, N, N m
AXIS_SCALE = {"R": 0.15, "P": 1.0}                          # joint axis per rad/s, m/s
VEL_ELLIPSOID, FORCE_ELLIPSOID, FORCE_MAX = 0.25, 0.1, 0.6
NEAR, LOST_LENGTH = 0.15, 0.25  # σ_min/σ_1 below which the lost direction is drawn


def mode_param() -> Param:
    """velocity / jog / statics; each hides what it does not use (`Param.hides`)."""
    return Param("mode", "mode", "", 0, 0, 0, "velocity", "velocity: ξ = J q̇ (3.4); jog: "
                 "q̇ = J⁻¹ ξ (3.5) in time; statics: τ = Jᵀ [f; n] (3.6)", kind="choice",
                 options=MODES, group="Robot", route="rebuild",
                 hides={"velocity": (*TWIST, "frame", "qd_max", *WRENCH), "jog": QD,
                        "statics": (*QD, *TWIST, "qd_max")})


def rate_params(n_max: int = 6) -> tuple[Param, ...]:
    """q̇_i [deg/s or cm/s]: the joint rates of velocity mode (q̇_1 = 10 deg/s)."""
    return tuple(Param(f"qd{i}", f"q̇{i}", "deg/s", -90.0, 90.0, 1.0, 10.0 if i == 1 else 0.0,
                       f"joint {i} rate", group="Joint rates", joint=i, per_joint="rate")
                 for i in range(1, n_max + 1))


def twist_params() -> tuple[Param, ...]:
    """The jog's tool twist: v [m/s] and ω [deg/s] in K_0 or K_W (``frame``)."""
    v = tuple(Param(n, f"v_{c}", "m/s", -0.2, 0.2, 0.005, 0.05 if c == "x" else 0.0,
                    f"tool velocity along {c}", group="Tool twist", route="scenario")
              for n, c in zip(TWIST[:3], "xyz", strict=True))
    w = tuple(Param(n, f"ω_{c}", "deg/s", -45.0, 45.0, 1.0, 0.0, f"tool turn rate about {c}",
                    group="Tool twist", route="scenario") for n, c in zip(TWIST[3:], "xyz",
                                                                         strict=True))
    return (*v, *w, Param("frame", "frame", "", 0, 0, 0, "base", "base K_0 or tool K_W: the "
                          "frame of the twist (jog) and of the wrench (3.7)", kind="choice",
                          options=("base", "tool"), group="Tool twist"))


def wrench_params() -> tuple[Param, ...]:
    """The external wrench at the TCP: f [N] (default (0, −10, 0)), n [N m]."""
    f = tuple(Param(n, f"f_{c}", "N", -50.0, 50.0, 0.5, -10.0 if c == "y" else 0.0,
                    f"force at the TCP along {c}", group="Wrench")
              for n, c in zip(WRENCH[:3], "xyz", strict=True))
    return (*f, *(Param(n, f"n_{c}", "N m", -5.0, 5.0, 0.05, 0.0, f"torque on the tool about {c}",
                        group="Wrench") for n, c in zip(WRENCH[3:], "xyz", strict=True)))


@cache
def zero_rows(robot_name: str, frame: str = "base") -> tuple[int, ...]:
    """Rows of [v; ω] that are zero at every q, in K_0 (``frame`` "base") or K_W ("tool"):
    J (or J_W, (3.7)) sampled at 8 configurations in the joint ranges (as
    `app.arm.jacobian.generic_rank`)."""
    robot = shared(robot_name)
    lo, hi = robot.q_limits
    qs = np.random.default_rng(0).uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi),
                                          size=(8, robot.n))
    of = jacobian if frame == "base" else tool_jacobian
    peak = np.max([np.abs(of(robot, q)).max(axis=1) for q in qs], axis=0)
    return tuple(int(i) for i in np.nonzero(peak < 1e-12)[0])


def task_rows(robot_name: str, frame: str = "base") -> tuple[int, ...]:
    """The rows a twist commands (in ``frame``): all six for n >= 6 joints, else the linear
    rows that are not zero at every q.

    >>> task_rows("planar-2r"), task_rows("tr-robot"), task_rows("tr-robot", "tool")
    ((0, 1), (0, 2), (0, 1))
    """
    rows = range(6) if shared(robot_name).n >= 6 else range(3)
    return tuple(i for i in rows if i not in zero_rows(robot_name, frame))


def demo_params(robot: str) -> dict[str, Any]:
    """Every parameter at its default value for ``robot`` (for examples and tests)."""
    return {"robot": robot, "mode": "velocity", "angles": "geometric", "ellipsoid": "velocity",
            "frame": "base", "qd_max": 180.0, **robot_sliders(robot, dh=False),
            **{p.name: p.default for p in (*rate_params(), *twist_params()[:-1],
                                           *wrench_params())}}


def _sig(name: str, unit: str, shape: tuple, doc: str, **kw: Any) -> Signal:
    return Signal(name, unit, shape, doc, name, **kw)


TWIST_UNITS, WRENCH_UNITS = ("m/s",) * 3 + ("rad/s",) * 3, ("N",) * 3 + ("N m",) * 3
#: What `VelocityRuntime` reports (n_max = 6 joints; J, J_a, B are state only: panels).
SIGNALS = (
    _sig("q", "rad", (6,), "joint values", per_joint=True),
    _sig("qd", "rad/s", (6,), "joint rates (sliders, or the jog's J⁻¹ ξ)", per_joint=True),
    _sig("J", "", (6, 6), "geometric Jacobian in K_0 (3.4)", per_joint=True, joint_axis=1,
         record=False),
    _sig("Ja", "", (6, 6), "analytic Jacobian diag(I, B⁻¹) J (NaN: does not exist)",
         per_joint=True, joint_axis=1, record=False),
    _sig("B", "", (3, 3), "ω = B(α) α̇ (seed 001 §3.2.5)", record=False),
    _sig("detJ", "", (), "det of the square task Jacobian"), _sig("detB", "", (), "det B(α)"),
    _sig("sigma", "", (6,), "singular values of J (NaN beyond min(rows, n))", per_joint=True),
    _sig("sigma_min", "", (), "smallest singular value"), _sig("w", "", (), "√det(J Jᵀ)"),
    _sig("rank", "", (), "rank of J"), _sig("xi", "", (6,), "tool twist J q̇", units=TWIST_UNITS),
    _sig("wrench", "", (6,), "[f; n] in K_0", units=WRENCH_UNITS),
    _sig("tau", "N m", (6,), "τ = Jᵀ [f; n] (3.6)", per_joint=True),
    _sig("singular", "", (), "1 where J loses rank"),
    _sig("rep_singular", "", (), "1 where J_a does not exist (det B = 0)"),
    _sig("tcp", "m", (3,), "TCP in K_0"), _sig("tcp_plane", "m", (2,), "TCP in its plane"),
    _sig("qd_band", "rad/s", (2,), "±q̇_max"), _sig("jogging", "", (), "1 while the jog runs"))


class VelocityRuntime(TimedKinematicRuntime):
    """State: the joint vector q (n,) [rad or m]; it moves only while jogging."""

    dt = JOG_DT

    def __init__(self, params: Mapping[str, Any]) -> None:
        self._flags, self._jogging, self._jog_on_start = (False, False), False, True
        self._cmd: tuple = (None,)
        self._ratio = 0.0
        self._jog_carry = 0.0
        self._scene_key: tuple = ()
        super().__init__(params, record_period=0.02, capacity=1000, archive=2000)
        self._rescene()

    @property
    def robot(self):
        return shared(self.params["robot"])

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        name, frame = params["robot"], params["frame"]
        rows = task_rows(name, frame)
        hidden = {TWIST[i] for i in range(6) if i not in rows}
        hidden |= {WRENCH[i] for i in zero_rows(name, frame)}
        if len(task_rows(name)) != shared(name).n:
            hidden.add("detJ")  # a redundant arm's task Jacobian is not square
        return Shape.of(shared(name), hidden)

    # -- the jog -------------------------------------------------------------------------
    def initial(self, params: Mapping[str, Any]) -> np.ndarray:
        return joints_from_sliders(shared(params["robot"]), params)

    def _start(self) -> None:
        self._jogging = self.params["mode"] == "jog" and self._jog_on_start
        self._flags = (False, False)
        super()._start()

    def moving(self) -> bool:
        return self._jogging

    def _limits(self) -> np.ndarray:
        """q̇_max per joint: the slider [deg/s] in rad/s, or the same number in cm/s as m/s."""
        v = self.params["qd_max"]
        return np.array([math.radians(v) if k == "R" else v / 100.0 for k in self.robot.kinds])

    def _command(self) -> tuple[list[int], np.ndarray, np.ndarray]:
        """(task rows, the twist ξ in them [m/s, rad/s], q̇_max per joint), kept per params
        (with the joint limits, ``self._q_range``)."""
        if self._cmd[0] is not self.params:
            p = self.params
            rows = list(task_rows(p["robot"], p["frame"]))
            twist = np.array([p[k] if i < 3 else math.radians(p[k]) for i, k in enumerate(TWIST)])
            self._cmd = (p, rows, twist[rows], self._limits())
            self._q_range = self.robot.q_limits
        return self._cmd[1:]

    def _rates(self, q: np.ndarray, J: np.ndarray | None = None) -> tuple[np.ndarray, str | None]:
        """(q̇, why not) for the commanded twist at q: J⁻¹ ξ, or J⁺ ξ = Jᵀ (J Jᵀ)⁻¹ ξ, seed
        001 §3.3.1, with J the task rows of J_0 or J_W (3.7) (``J``: J_0 at q if known);
        why: "singularity ahead" when a |q̇_i| would pass q̇_max. The largest |q̇_i|/q̇_max
        is kept in ``self._ratio``."""
        rows, xi, lim = self._command()
        if self.params["frame"] == "tool":
            J = tool_jacobian(self.robot, q)
        elif J is None:
            J = jacobian(self.robot, q)
        J = J[rows]
        try:
            qd = np.linalg.solve(J, xi) if J.shape[0] == J.shape[1] else \
                J.T @ np.linalg.solve(J @ J.T, xi)
        except np.linalg.LinAlgError:
            self._ratio = math.inf
            return np.zeros(len(q)), "singularity ahead: J is singular here"
        ratio = np.abs(qd) / lim
        self._ratio = float(ratio.max())
        if not self._ratio <= 1.0:  # (NaN compares False)
            i = int(np.argmax(np.where(np.isfinite(ratio), ratio, np.inf)))
            unit = "rad/s" if self.robot.kinds[i] == "R" else "m/s"
            return qd, (f"singularity ahead: |q̇{i + 1}| = {abs(qd[i]):.4g} {unit} would "
                        f"exceed q̇_max = {lim[i]:.4g} {unit}")
        return qd, None

    def rate(self, x: np.ndarray, t: float) -> np.ndarray:
        return self._rates(x)[0] if self._jogging else np.zeros_like(x)

    def step(self, x: np.ndarray, t: float) -> np.ndarray:
        """One Euler step of the jog. Near q̇_max (`AHEAD`) the step is checked ahead: if
        the rates at its end would pass q̇_max, it is cut (bisection to 1/16 of a step) to
        end where they reach it, and the jog stops there: singularity ahead."""
        if not self._jogging:
            return x
        qd, why = self._rates(x)
        if why is not None:
            return self._halt(t, why, x)
        x1 = x + self.dt * qd
        lo, hi = self._q_range
        if not ((x1 >= lo) & (x1 <= hi)).all():
            i = int(np.argmax((x1 < lo) | (x1 > hi)))
            return self._halt(t, f"q{i + 1} reached its joint limit", x, "info")
        if self._ratio > AHEAD and self._rates(x1)[1] is not None:
            a, b = 0.0, self.dt
            for _ in range(4):
                m = 0.5 * (a + b)
                a, b = (m, b) if self._rates(x + m * qd)[1] is None else (a, m)
            x1 = x + a * qd
            ratio = np.abs(self._rates(x1)[0]) / self._command()[2]
            i = int(np.argmax(ratio))
            return self._halt(t, f"singularity ahead: |q̇{i + 1}| reached {ratio[i]:.0%} of "
                              "q̇_max", x1)
        return x1

    def _halt(self, t: float, why: str, x: np.ndarray, kind: str = "singular") -> np.ndarray:
        self._jogging = False
        self.log.emit(t, kind, f"{why} — jog stopped")
        return x

    def act_jog(self) -> None:
        """The action "jog": (re)start the jog from where the arm is."""
        if self.params["mode"] != "jog":
            self.log.emit(self.t, "info", "jog: switch the mode to jog first")
            return
        self._jogging = True
        self.log.emit(self.t, "info", "jog: running")
        self._outputs = self.outputs(self.x, self.t)

    def act_stop(self) -> None:
        """The action "stop": hold the arm where it is."""
        if self._jogging:
            self._jogging = False
            self.log.emit(self.t, "info", "jog stopped")
            self._outputs = self.outputs(self.x, self.t)

    def act_back_to_start(self) -> None:
        """The action "back to start": the start pose (the q sliders) at t = 0, held."""
        self._jog_on_start = False
        try:
            self._start()
        finally:
            self._jog_on_start = True
        self.log.emit(0.0, "info", "back to start: t = 0; press jog to run")

    # -- signals -------------------------------------------------------------------------
    def outputs(self, x: np.ndarray, t: float) -> dict[str, Any]:
        robot, p, q = self.robot, self.params, x
        F = dh.frames(robot, q)
        R, J = F[-1][:3, :3], jacobian(robot, q)
        if p["mode"] == "velocity":
            qd = np.array([p[f"qd{i + 1}"] / (math.degrees(1.0) if k == "R" else 100.0)
                           for i, k in enumerate(robot.kinds)])
        else:
            qd = self._rates(q, J)[0] if self._jogging else np.zeros(robot.n)
        wrench = np.zeros(6)
        if p["mode"] != "velocity":
            wrench = np.array([p[k] for k in WRENCH])
            if p["frame"] == "tool":  # (3.7): f^(0) = A f^(W), n^(0) = A n^(W)
                wrench = np.concatenate([R @ wrench[:3], R @ wrench[3:]])
        d = singular_directions(robot, q)
        k = generic_rank(robot, "full" if robot.n >= 6 else "linear")
        sigma = np.full(robot.n, np.nan)
        sigma[:d.sigma.size] = d.sigma
        convention = ANGLES[p["angles"]]
        B, Ja = np.eye(3), J
        if convention is not None:
            angles = (zyz_from_matrix if convention == "zyz" else abc_from_matrix)(R)
            B = angle_rate_matrix(tuple(angles), convention)
            try:
                Ja = analytic_jacobian(robot, q, convention, singular_tol=REP_TOL)
            except RepresentationSingularityError:
                Ja = np.full_like(J, np.nan)
        rows = list(task_rows(p["robot"]))
        Jt = J[rows]
        lim = math.radians(p["qd_max"])
        plane = rows if len(rows) == 2 else [0, 1]
        # state only (panels) and what the scene draws: kept beside the recorded outputs
        self._drawn = {"F": F, "u_min": d.u_min, "near": bool(d.sigma[k - 1] < NEAR * d.sigma[0]),
                       "J": J, "Ja": Ja, "B": B, "poses": None}
        return {"q": q.copy(), "qd": qd,
                "detJ": float(np.linalg.det(Jt)) if Jt.shape[0] == Jt.shape[1] else math.nan,
                "detB": float(np.linalg.det(B)) + 0.0, "sigma": sigma,
                "sigma_min": float(d.sigma[k - 1]), "w": float(np.prod(d.sigma)),
                "rank": float(d.rank), "xi": J @ qd, "wrench": wrench, "tau": J.T @ wrench,
                "singular": float(d.singular), "rep_singular": float(not np.isfinite(Ja[3, 0])),
                "tcp": F[-1][:3, 3].copy(), "tcp_plane": F[-1][plane, 3],
                "qd_band": np.array([lim, -lim]), "jogging": float(self._jogging)}

    def values(self) -> dict[str, Any]:
        out = super().values()
        out.update(J=self._drawn["J"], Ja=self._drawn["Ja"], B=self._drawn["B"])
        return out

    def advance(self, seconds: float) -> None:
        """While jogging, time moves in whole record periods (the rest is carried to the next
        call): every call ends at a recorded state, which needs no evaluation of its own."""
        if not self._jogging:
            self._jog_carry = 0.0
            return super().advance(seconds)
        total = seconds + self._jog_carry
        whole = math.floor(total / self.record_period + 1e-9) * self.record_period
        self._jog_carry = total - whole
        if whole > 0.0:
            super().advance(whole)

    def _record(self) -> None:
        super()._record()
        v = self._outputs
        flags = (bool(v["singular"]), bool(v["rep_singular"]))
        if flags[0] and not self._flags[0]:
            k = generic_rank(self.robot, "full" if self.robot.n >= 6 else "linear")
            self.log.emit(self.t, "singular", f"kinematic singularity: rank J = {int(v['rank'])}"
                          f" < {k}; no joint rates move the tool along the dashed direction (3.5)")
        if flags[1] and not self._flags[1]:
            self.log.emit(self.t, "singular", f"representation singularity of the "
                          f"{self.params['angles']} angles (det B = {v['detB']:.2g}): J_a does "
                          "not exist" + ("" if flags[0] else ", but J has full rank: the tool "
                                         "can still move and turn every way"))
        self._flags = flags

    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        joints = [k for k in changed if k[0] == "q" and k[1:].isdigit()]
        if params["mode"] == "jog" and joints:  # a new start pose: the jog starts again
            changed = {**changed, **{k: "rebuild" for k in joints}}
        rebuild = bool(set(changed.values()) & {"rebuild", "plant", "model"})
        if joints and not rebuild:  # the arm goes to the sliders, time goes on
            self.params, self.x = dict(params), self.initial(params)
            self._outputs = self.outputs(self.x, self.t)
        else:
            super().update(params, changed)
        if not rebuild:
            self._record()  # a slider move shows in the history
        self._rescene()
        return dict(self.params)

    # -- scene ---------------------------------------------------------------------------
    def _rescene(self) -> None:
        key = (self.params["robot"], self.params["ellipsoid"])
        if key != self._scene_key:
            self._scene_key, self._arm, n = key, ArmScene(self.robot), self.robot.n
            self._axis_scale = np.array([AXIS_SCALE[kind] for kind in self.robot.kinds])
            self._arrow_names = ("v", "w", "f", "n", *(f"axis{i}" for i in range(1, n + 1)),
                                 "lost_v", "lost_w")
            self._label_names = tuple(f"tau{i}" for i in range(1, n + 1))
            self.scene_version += 1

    def scene_nodes(self) -> list[SceneNode]:
        n, arrow = self.robot.n, "arrow"
        out = [*self._arm.nodes(), SceneNode("v", arrow, (0.008,), (30, 160, 60)),
               SceneNode("w", arrow, (0.008,), (20, 170, 200)),
               *(SceneNode(f"axis{i}", arrow, (0.006,), (230, 160, 40)) for i in range(1, n + 1)),
               SceneNode("f", arrow, (0.008,), (220, 40, 40)),
               SceneNode("n", arrow, (0.008,), (150, 60, 200)),
               *(SceneNode(f"tau{i}", "label") for i in range(1, n + 1)),
               SceneNode("lost_v", arrow, (0.006,), (90, 90, 90), style="dashed"),
               SceneNode("lost_w", arrow, (0.006,), (90, 90, 90), style="dashed"),
               SceneNode("trail", "polyline", (0.004,), (30, 160, 60))]
        if self.params["ellipsoid"] != "none":
            out.append(SceneNode("ellipsoid", "ellipsoid", (1.0,), (240, 120, 60), 0.35))
        return out

    def scene_poses(self) -> dict[str, np.ndarray]:
        drawn = self._drawn
        if drawn["poses"] is None or drawn["poses"][0] is not self.params:
            drawn["poses"] = (self.params, self._poses())  # the same until the outputs change
        return dict(drawn["poses"][1])

    def _poses(self) -> dict[str, np.ndarray]:
        robot, v, drawn = self.robot, self._outputs, self._drawn
        Rw, n = robot.T_w_0[:3, :3], robot.n
        Fw = robot.T_w_0 @ drawn["F"]
        out = self._arm.poses(Fw)
        tcp = Fw[-1][:3, 3]
        xi, wrench = v["xi"], v["wrench"]
        lost = np.zeros((2, 3))  # the v and ω parts of u_min, drawn where one is large
        if drawn["near"]:
            lost.ravel()[:drawn["u_min"].size] = drawn["u_min"]
            norm = np.linalg.norm(lost, axis=1)
            lost *= np.where(norm > 0.2, LOST_LENGTH / np.maximum(norm, 0.2), 0.0)[:, None]
        tails, vectors = np.empty((n + 6, 3)), np.empty((n + 6, 3))
        tails[:4], tails[4:n + 4], tails[n + 4:] = tcp, Fw[:n, :3, 3], tcp
        vectors[:4] = np.array([V_SCALE * xi[:3], W_SCALE * xi[3:], F_SCALE * wrench[:3],
                                N_SCALE * wrench[3:]]) @ Rw.T
        vectors[4:n + 4] = Fw[:n, :3, 2] * (v["qd"] * self._axis_scale)[:, None]  # z_{i-1} q̇_i
        vectors[n + 4:] = lost @ Rw.T
        out.update(zip(self._arrow_names, arrow_poses(tails, vectors), strict=True))
        labels = np.tile(np.eye(4), (n, 1, 1))
        labels[:, :3, 3] = Fw[:n, :3, 3] + (0.0, 0.0, 0.06)  # τ_i beside joint i
        out.update(zip(self._label_names, labels, strict=True))
        out["trail"] = np.eye(4)
        if self.params["ellipsoid"] != "none":  # SVD J_v = U S Vᵀ: σ_i (or 1/σ_i) along u_i
            U, sigma, _ = np.linalg.svd(drawn["J"][:3])
            lengths = np.zeros(3)
            if self.params["ellipsoid"] == "force":
                with np.errstate(divide="ignore"):
                    lengths[:sigma.size] = FORCE_ELLIPSOID / sigma
            else:
                lengths[:sigma.size] = VEL_ELLIPSOID * sigma
            out["ellipsoid"] = ellipsoid_pose(tcp, Rw @ U, np.clip(lengths, 1e-3, FORCE_MAX))
        return out

    def scene_data(self) -> dict[str, np.ndarray | str]:
        robot, v = self.robot, self._outputs
        tcp = self.history_arrays(["tcp"], since=self.t - 20.0)["tcp"]
        if len(tcp) < 2:
            tcp = np.vstack([tcp, v["tcp"][None], v["tcp"][None]])[-2:]
        out: dict[str, np.ndarray | str] = {
            "trail": tcp @ robot.T_w_0[:3, :3].T + robot.T_w_0[:3, 3]}
        for i, kind in enumerate(robot.kinds):
            if self.params["mode"] == "velocity":
                rate = v["qd"][i] * (math.degrees(1.0) if kind == "R" else 100.0)
                out[f"tau{i + 1}"] = f"q̇{i + 1} = {rate:.1f} {'°/s' if kind == 'R' else 'cm/s'}"
            else:
                out[f"tau{i + 1}"] = f"τ{i + 1} = {v['tau'][i]:.2f} {'N m' if kind == 'R' else 'N'}"
        return out
