"""The path-planning page's runtime: a planner off the loop, its plan executed on the plant.

Seed 001 ch. 4 on planar-2r, in one `ArmSimRuntime`:

- the planner: every change of the problem (obstacles, query, method and its settings)
  builds the `PlanningProblem` at once (a start or goal in collision is refused with the
  maths' message naming it, and nothing changes), puts the arm back at rest at q_s
  (t = 0) and asks the background process for a `Plan` (`app.lab.background`,
  `app.lab.planning.make_plan`). Until it is in, the signal ``planning`` is 1 and the
  panels keep the last plan; the session's lock is never held while it computes, and a
  headless run (`settle`) waits for it;
- the plant: MuJoCo's planar-2r held at q_s by computed torque (seed 001 §6.3.1, its own
  Pinocchio model, both error poles at `POLE`); the action "execute" runs the plan's via
  points, t_f apart and at rest at each (`app.sim.scenario.ViaPath`), from t = 0.

The links are the planner's segments of `ARM`: the catalogue arm WITHOUT its
|q2| <= 160 deg limit (the torus T^2 of seed 001 §4.1.1, as the presets assume: the
narrow passage leads over the folded arm, q2 = 180 deg; the plant enforces no limit
either).

Recorded every `RECORD_PERIOD`: q, q̇, q_d, e = q_d - q, and at the plant's q: U, rho,
|grad U| (`field_at`, once per `advance` for all its records, and not again while q stays
within `HELD`), success, path_length, planning, T_exec. The panels' values (``qo_grid``,
``U_map``, ``path``, ``roadmap``, ...) are state values of the plan in force (`PRODUCTS`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm.planning import (
    Arm2R,
    Box,
    PlanningProblem,
    problem_from_params,
    reach_annulus,
    unwrap_path,
    wrap,
)
from app.arm.robot import Robot
from app.control.computed_torque import ComputedTorque
from app.control.model import RobotModel
from app.lab.background import BackgroundJob
from app.lab.ghosts import GhostArms, batched_frames
from app.lab.planning import RASTER, Plan, field_at, make_plan
from app.lab.runtime import jsonable
from app.lab.sim_runtime import ArmSimRuntime, SimRuntime
from app.lab.spec import ParamError, Route, SceneNode, Signal
from app.robots import shared
from app.sim.scenario import Hold, Scenario, ViaPath

__all__ = ["ARM", "POLE", "PRODUCTS", "PRODUCT_SIGNALS", "PathPlanningRuntime"]

ROBOT = shared("planar-2r")
ARM = Arm2R.from_robot(ROBOT)            # segments a1 = 0.5 m, a2 = 0.4 m, no joint limits
POLE = -20.0                             # [1/s] double error pole of computed torque
RECORD_PERIOD = 0.02                     # [s] 50 Hz
#: the plan's state values for the panels (not recorded)
PRODUCTS = ("qo_grid", "U_map", "path", "vias", "roadmap", "roadmap_edges", "samples",
            "edge_dots", "path_pts", "path_line", "profile", "annulus")
#: their declarations (variable lengths declared 0), and the markers
PRODUCT_SIGNALS = tuple(Signal(n, u, s, d, record=False) for n, u, s, d in (
    ("marks", "deg", (3, 2), "q_s, q_f and the arm's q, wrapped"),
    ("qo_grid", "", (RASTER, RASTER), "QO raster, 1 = occupied (row 0: θ₂ = 180°)"),
    ("U_map", "", (RASTER, RASTER), "log U raster, 255 on QO"),
    ("path", "rad", (0, 2), "the path, wrapped"), ("vias", "rad", (0, 2), "its via points, "
                                                  "unwrapped"),
    ("roadmap", "rad", (0, 2), "PRM samples"),
    ("roadmap_edges", "rad", (0, 2, 2), "PRM edges (start, start + Δ)"),
    ("samples", "deg", (0, 2), "PRM samples"), ("edge_dots", "deg", (0, 2), "edges as dots"),
    ("path_pts", "deg", (0, 2), "the path every 1°, wrapped"),
    ("path_line", "deg", (0, 2), "the path every 1°, continuous (past ±180°)"),
    ("profile", "", (0, 4), "s [deg], U, ρ [m], ‖∇U‖ [1/rad] along the path"),
    ("annulus", "m", (3,), "reach: r_min (|θ₂| ≤ 160°), r_max, r_min (torus)")))
OBSTACLE_COLOR, PATH_COLOR, REACH_COLOR = (210, 70, 60), (20, 120, 200), (150, 150, 150)
DEPTH = 0.08                             # [m] a box's extent across the arm plane
HELD = 1e-9                              # [rad] the arm counts as still within this


def _circle(r: float, n: int = 96) -> tuple[tuple[float, float, float], ...]:
    a = np.linspace(0.0, 2.0 * np.pi, n + 1)
    return tuple((float(r * np.cos(x)), float(r * np.sin(x)), 0.0) for x in a)


class PathPlanningRuntime(ArmSimRuntime):
    """Planner (background) + plant (MuJoCo, computed torque) of the path-planning page."""

    signal_names = ("q", "qd", "q_d", "e", "U", "rho", "grad_norm", "success",
                    "path_length", "planning", "T_exec")
    #: parameters that leave the planning problem alone
    execution_only = frozenset({"tf"})
    #: [1/s] both error poles of computed torque (seed 001 §6.3.1)
    pole: float = POLE

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.problem = self.problem_of(params, ())
        self.field = self.problem.field()
        self.job = BackgroundJob()
        self.plan: Plan | None = None
        self._plan_version, self._rows = 0, []
        self._held: tuple[np.ndarray | None, np.ndarray] = (None, np.zeros(3))
        self._products: tuple[Any, dict, dict] = (None, {}, {})
        self._static: tuple[Any, np.ndarray, dict] | None = None
        self._nodes: tuple[int, list[SceneNode]] = (-1, [])
        super().__init__(params, record_period=RECORD_PERIOD)
        self._request()

    # -- builders --------------------------------------------------------------------
    def robot_of(self, params: Mapping[str, Any]) -> Robot:
        """planar-2r, always (its C-space is the drawable torus)."""
        return ROBOT

    def hidden(self, params: Mapping[str, Any]) -> set[str]:
        """The obstacles beyond ``n_obs``."""
        return {f"{p}{i}" for i in range(int(params["n_obs"]) + 1, 4)
                for p in ("shape", "ox", "oy", "size")}

    def build_controller(self, params: Mapping[str, Any], model: RobotModel) -> ComputedTorque:
        return ComputedTorque.from_poles(model, self.pole)

    def build_scenario(self, params: Mapping[str, Any], model: RobotModel) -> Scenario:
        return Hold(self.problem.q_s)

    @staticmethod
    def problem_of(params: Mapping[str, Any], names) -> PlanningProblem:
        """The SI problem of ``params`` (`problem_from_params`), or `ParamError` naming the
        changed parameters and why (a start or goal in collision: which, with what)."""
        try:
            return problem_from_params(params, ARM)
        except ValueError as exc:
            raise ParamError(", ".join(sorted(names)) or "params", str(exc)) from None

    # -- planning --------------------------------------------------------------------
    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        if set(changed) <= self.execution_only:
            self.params = dict(params)
            return dict(self.params)
        problem = self.problem_of(params, changed)
        nodes_before = self._obstacle_nodes()
        self.params, self.problem, self.field = dict(params), problem, problem.field()
        if self._obstacle_nodes() != nodes_before:
            self.scene_version += 1
        self._hold()
        self._request()
        self.log.emit(0.0, "info", f"{', '.join(sorted(changed))}: planning; the arm waits "
                                   "at q_s, t = 0")
        return dict(self.params)

    def _request(self) -> None:
        self.job.submit(make_plan, self.problem)

    def _sync(self) -> None:
        """Take a finished plan in (on the session's thread)."""
        out = self.job.poll()
        if out is None:
            return
        if out.error is not None:
            self.plan = None
            self.log.emit(self.t, "info", f"planning failed: {out.error}")
        else:
            self.plan = out.value
            self.log.emit(self.t, "info", f"{out.value.message} ({1e3 * out.seconds:.0f} ms)")
        self._plan_version += 1

    def settle(self, timeout: float = 60.0) -> None:
        self.job.wait(timeout)
        self._sync()

    def _hold(self) -> None:
        self._run(Hold(self.problem.q_s), self.problem.q_s)

    def _run(self, scenario: Scenario, q0: np.ndarray) -> None:
        """The arm at rest at q0, t = 0, a fresh history, ``scenario`` from now on."""
        self.scenario, self.q0 = scenario, np.array(q0, dtype=float)
        self._new_loop()
        self.restart()
        self.new_recorder()
        self.pause_reason = None

    def act_plan(self) -> None:
        """Plan again now (the arm back at q_s, t = 0)."""
        self._hold()
        self._request()
        self.log.emit(0.0, "info", "plan: planning; the arm waits at q_s, t = 0")

    def act_resample(self) -> None:
        """A new random roadmap: the next seed, then plan."""
        self.params = {**self.params, "seed": (int(self.params["seed"]) + 1) % 1000}
        self.problem = self.problem_of(self.params, ("seed",))
        self.act_plan()

    def act_execute(self) -> None:
        """Run the plan's via points on the plant from q_s, t = 0."""
        self._sync()
        plan = self.plan
        if self.job.busy or plan is None or len(plan.vias) < 2:
            why = "still planning" if self.job.busy else (
                plan.message if plan is not None else "no plan")
            self.log.emit(self.t, "info", f"nothing to execute: {why}")
            return
        tf = float(self.params["tf"])
        ts = tf * np.arange(len(plan.vias))
        self._run(ViaPath(plan.vias, ts), plan.vias[0])
        self.log.emit(0.0, "info", f"execute: {len(plan.vias)} via points, t_f = {tf:g} s "
                                   f"each, {ts[-1]:g} s in all, by computed torque")

    # -- signals ---------------------------------------------------------------------
    def _field(self, Q: np.ndarray) -> np.ndarray:
        """(m, 3) U, rho, |grad U| at the arm's configurations Q (m, 2), in one vectorised
        `field_at`; not recomputed while the arm stays within `HELD` of the last one."""
        q_held, values = self._held
        if q_held is not None and np.max(np.abs(Q - q_held), initial=0.0) <= HELD:
            return np.repeat(values[None], len(Q), axis=0)
        out = np.stack(field_at(self.field, Q), axis=-1)
        self._held = (Q[-1].copy(), out[-1])
        return out

    def sample(self, meas, ref, u: np.ndarray) -> tuple:
        """The signals now; U, rho, |grad U| as at the last record (`_flush`)."""
        return self._row(meas.q, meas.qd, ref.q_d, self._held[1])

    def _row(self, q, qd, q_d, field: np.ndarray) -> tuple:
        plan, busy = self.plan, self.job.busy
        ready = plan is not None and not busy
        n_via = len(plan.vias) if ready else 0
        return (q, qd, q_d, q_d - q, float(field[0]), float(field[1]), float(field[2]),
                float(ready and plan.success), plan.length if ready else float("nan"),
                float(busy), float(self.params["tf"]) * max(n_via - 1, 0))

    def _record(self, t: float, meas, ref, u: np.ndarray) -> None:
        """The loop's record hook: the sample waits for `_flush` (one field evaluation for
        all the records of an `advance`)."""
        self._rows.append((t, meas.q.copy(), meas.qd.copy(), ref.q_d.copy()))

    def _flush(self) -> None:
        rows, self._rows = self._rows, []
        if rows:
            field = self._field(np.array([r[1] for r in rows]))
            for (t, q, qd, q_d), f in zip(rows, field, strict=True):
                self.recorder.append(t, self._row(q, qd, q_d, f))

    def advance(self, seconds: float) -> None:
        self._sync()
        try:
            super().advance(seconds)
        finally:
            self._flush()

    def restart(self) -> None:
        super().restart()
        self._rows, self._held = [], (None, self._held[1])  # the field may be a new one
        self._field(self.q0[None])

    def _product_values(self) -> tuple[dict, dict]:
        """The plan's panel values (arrays, and their JSON-able form), one per plan."""
        key, arrays, listed = self._products
        if key == self._plan_version:
            return arrays, listed
        p = self.plan
        empty = np.zeros((0, 2))
        lo, hi = ROBOT.q_limits
        arrays = {
            "qo_grid": p.grid if p else np.zeros((RASTER, RASTER), np.uint8),
            "U_map": p.heat if p else np.zeros((RASTER, RASTER), np.uint8),
            "path": p.path if p else empty, "vias": p.vias if p else empty,
            "roadmap": p.nodes if p else empty,
            "roadmap_edges": p.edges if p else np.zeros((0, 2, 2)),
            "samples": np.degrees(p.nodes) if p else empty,
            "edge_dots": np.degrees(p.dots) if p else empty,
            "path_pts": np.degrees(p.dense) if p else empty,
            "path_line": np.degrees(unwrap_path(p.dense, self.problem.field_params["metric"]))
            if p and len(p.dense) else empty,
            "profile": p.profile if p else np.zeros((0, 4)),
            "annulus": np.array([*reach_annulus(ARM.a1, ARM.a2, lo[1], hi[1]),
                                 reach_annulus(ARM.a1, ARM.a2)[0]]),
        }
        self._products = (self._plan_version, arrays, jsonable(arrays))
        return arrays, self._products[2]

    def _marks(self) -> np.ndarray:
        """(3, 2) deg: q_s, q_f and the arm's q, wrapped to [-180, 180)."""
        return np.degrees(wrap(np.array([self.problem.q_s, self.problem.q_f, self.plant.q])))

    def values(self) -> dict[str, Any]:
        self._sync()
        out = super().values()
        out["marks"] = self._marks()
        out.update(self._product_values()[0])
        return out

    def state(self) -> dict[str, Any]:
        """As `LabRuntime.state`, the plan's values converted once per plan (their lists
        are shared between calls: read them, do not change them)."""
        self._sync()
        out = {"t": self.t, "paused": self.paused}
        out.update(jsonable(SimRuntime.values(self)))
        out["marks"] = jsonable(self._marks())
        out.update(self._product_values()[1])
        return out

    # -- scene -----------------------------------------------------------------------
    def _scene(self) -> None:
        super()._scene()
        self.ghosts = GhostArms(self.nominal, 8)

    def _obstacle_nodes(self) -> list[SceneNode]:
        out = []
        for i, o in enumerate(self.problem.scene.obstacles, start=1):
            if isinstance(o, Box):
                out.append(SceneNode(f"obstacle{i}", "box", (2 * o.half[0], 2 * o.half[1],
                                                             DEPTH), OBSTACLE_COLOR))
            else:
                out.append(SceneNode(f"obstacle{i}", "sphere", (o.radius,), OBSTACLE_COLOR))
        return out

    def scene_nodes(self) -> list[SceneNode]:
        """The plant's arm, 8 ghosts (q_s, q_f, six along the path), labels, obstacles,
        the TCP path and the reach circles; built once per scene version."""
        if self._nodes[0] != self.scene_version:
            self._nodes = (self.scene_version, self._build_nodes())
        return list(self._nodes[1])

    def _build_nodes(self) -> list[SceneNode]:
        r_lim, r_max, r_free = self._product_values()[0]["annulus"]
        return [*self.arm.nodes(), *self.ghosts.nodes(),
                SceneNode("label_qs", "label", label="q_s"),
                SceneNode("label_qf", "label", label="q_f"), *self._obstacle_nodes(),
                SceneNode("tcp_path", "polyline", (0.006,), PATH_COLOR),
                SceneNode("reach_outer", "polyline", (0.003,), REACH_COLOR,
                          points=_circle(r_max)),
                SceneNode("reach_inner", "polyline", (0.003,), REACH_COLOR,
                          points=_circle(r_lim)),
                SceneNode("reach_torus", "polyline", (0.003,), REACH_COLOR,
                          points=_circle(r_free), style="dashed")]

    def _static_scene(self) -> tuple[np.ndarray, dict]:
        """Poses of everything but the plant's arm, and the TCP path, per plan and problem."""
        key = (self._plan_version, self.problem, self.scene_version)
        if self._static is not None and self._static[0] == key:
            return self._static[1], self._static[2]
        p, T0 = self.plan, ROBOT.T_w_0
        dense = p.dense if p is not None and len(p.dense) else self.problem.q_s[None]
        along = np.linspace(0, len(dense) - 1, 8)[1:-1] if p is not None and p.success \
            else np.linspace(0, len(dense) - 1, 7)[1:]
        Q = np.vstack([self.problem.q_s, self.problem.q_f, dense[along.round().astype(int)]])
        ends = batched_frames(ROBOT, Q[:2])[:, -1]
        labels = np.tile(np.eye(4), (2, 1, 1))
        labels[:, :3, 3] = ends[:, :3, 3] + (0.0, 0.0, 0.06)
        obstacles = []
        for o in self.problem.scene.obstacles:
            a = o.angle if isinstance(o, Box) else 0.0
            T = np.eye(4)
            T[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
            T[:2, 3] = o.centre
            obstacles.append(T0 @ T)
        poses = np.concatenate([self.ghosts.pose_array(Q), labels,
                                np.reshape(obstacles, (-1, 4, 4)), np.eye(4)[None],
                                np.repeat(T0[None], 3, axis=0)])
        tcp = batched_frames(ROBOT, dense)[:, -1, :3, 3]
        data = {"tcp_path": tcp if len(tcp) > 1 else np.repeat(tcp, 2, axis=0)}
        self._static = (key, poses, data)
        return poses, data

    def scene_pose_array(self) -> np.ndarray:
        self._sync()
        return np.concatenate([self.arm.pose_array(self.plant.frames()),
                               self._static_scene()[0]])

    def scene_data(self) -> dict[str, np.ndarray | str]:
        self._sync()
        return dict(self._static_scene()[1])

    def close(self) -> None:
        self.job.close()
        super().close()
