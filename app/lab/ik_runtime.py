"""The inverse-kinematics page in time: every closed-form solution, or CLIK converging.

Seed 001 §1.4.2 (the planar elbow by the cosine theorem), §2.3 (every solution,
kinematic decoupling), §3.3.1-3.3.2 (pseudo-inverse and null space, CLIK
q' = J⁻¹(Ẋ_d + K e)), seed 000 §3.5.1 (multiple solutions, the wrist singularity).
`IKRuntime` is a `TimedKinematicRuntime` over the joint vector q in one of two modes:

- "analytic": q is the closed-form solution (`app.arm.ik.solve_ik`) of the branch the
  student picks ("nearest": the one within the joint ranges nearest to the q in use,
  so a path shows the jumps of a solver switching solutions, §2.3.1), sampled every
  20 ms along the path; every solution is kept for the ghost arms
  (`app.lab.ik_scene`), and at a wrist singularity the family (θ4 + δ, θ6 − δ);
- "CLIK": q' = the law of `app.arm.ik.tracking` at Δt (the compiled
  `app.control.clik_kernel.clik_sample`), explicit Euler (the seed's discrete CLIK)
  or the midpoint rule, from the robot's home pose (`app.lab.ik_params.clik_home`: the
  TR robot's hanging home is singular, it starts horizontal) or from a solution of the
  target.

The target T_d is the gizmo's pose (`app.lab.target`); the path (hold / circle / line /
through a singularity) starts there when it or the target changes. Every change of
the target, the path, the gains or the method anchors the model curve
‖e(t₀)‖ e^{−K(t − t₀)} of ė + K e = 0.

The sliders it reads and the signals it records are declared in `app.lab.ik_params`.

>>> from app.lab.ik_params import clik_params, path_params
>>> rt = IKRuntime({**{p.name: p.default for p in (*path_params(), *clik_params())},
...                 "robot": "planar-2r", "method": "analytic", "branch": "up",
...                 "x": 0.6, "y": 0.3, "z": 0.0, "A": 0.0, "B": 0.0, "C": 0.0})
>>> np.degrees(rt.values()["q"]).round(2).tolist(), rt.values()["branches"]
([62.96, -84.26], 'up; down')
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from app.arm.dh import fkine
from app.arm.ik import (
    Circle,
    Hold,
    IKReport,
    Line,
    clik,
    singular_line,
    solve_ik,
    wrap_angle,
)
from app.arm.robot import Robot
from app.arm.velocity import task_rows
from app.control.clik_kernel import INFO, clik_sample, clik_steps, dh_arrays, path_array
from app.lab.ik_params import (
    EPSILON,
    OBJECTIVE,
    branch_option,
    clik_home,
    closed_form,
    matches,
    orientation_rows,
    plane_axis,
    task_rows_of,
)
from app.lab.ik_scene import IKScene
from app.lab.runtime import jsonable
from app.lab.spec import ParamError, Params, Route, SceneNode, Shape
from app.lab.target import ANGLES, target_pose, target_values
from app.lab.timed import TimedKinematicRuntime
from app.robots import shared

__all__ = ["IKRuntime", "Solved"]

ANALYTIC_STEP = 0.02   # closed-form samples along a path [s]
SEED = 15              # the "random reachable target" generator of every session
FAMILY = (30.0, -30.0)  # δ [deg] of the wrist-singular family drawn


@dataclass(frozen=True, eq=False)
class Solved:
    """The closed-form solutions of one pose, the one in use and what to tell the student."""

    report: IKReport | None
    index: int | None
    q: np.ndarray | None
    note: str = ""

    @cached_property
    def counts(self) -> tuple[float, float, float, float]:
        """(solutions, within the ranges, row in use or −1, 1 if that row is singular)."""
        if self.report is None:
            return 0.0, 0.0, -1.0, 0.0
        sols = self.report.solutions
        use = -1 if self.index is None else self.index
        return (float(len(sols)), float(sols.within_limits.sum()), float(use),
                float(use >= 0 and bool(sols.singular[use])))


class IKRuntime(TimedKinematicRuntime):
    """Analytic or CLIK inverse kinematics of a catalogue robot (see the module doc)."""

    singular_signal = "singular"

    @property
    def method(self) -> str:  # type: ignore[override]
        """The integrator: explicit Euler (the seed's discrete CLIK) or the midpoint rule."""
        return "midpoint" if self.params.get("integrator") == "midpoint" else "euler"

    def __init__(self, params: Params, **options: Any) -> None:
        self.rng = np.random.default_rng(SEED)
        self._pending: tuple[dict[str, Any], dict[str, Any]] | None = None
        self._status = ("", "")
        super().__init__(params, **options)

    # -- the page's shape and step -----------------------------------------------------
    def shape_of(self, params: Params) -> Shape:
        robot, hidden = shared(params["robot"]), set()
        if params["method"] == "CLIK":
            if len(task_rows_of(robot, params["orientation"])) >= robot.n:
                hidden |= {"k0", "objective"}
            if not params["orientation"]:
                hidden |= set(ANGLES)
        return Shape.of(robot, hidden)

    def step_size(self, params: Params) -> float:
        return params["dt"] * 1e-3 if params["method"] == "CLIK" else ANALYTIC_STEP

    # -- building a situation ------------------------------------------------------------
    def _situation(self, params: Params, t0: float, q_now: np.ndarray | None) -> dict[str, Any]:
        """Everything a set of parameters leads to, built before anything changes (raises
        ParamError naming the parameter). ``q_now``: the arm goes on from there (a new
        target, gain, path); None: a fresh start (home, or a solution of the target)."""
        robot = shared(params["robot"])
        analytic = params["method"] == "analytic"
        has_closed = closed_form(robot)
        if analytic and not has_closed:
            raise ParamError("method", f"{robot.name} has no closed-form inverse kinematics "
                                       "(seed 001 §2.3.2 needs a spherical wrist); use CLIK")
        orientation = bool(params["orientation"]) and bool(orientation_rows(robot))
        T_d = target_pose(params)
        axis = plane_axis(robot)
        if axis is not None:  # the arm's plane (z = Σ d_i of a planar arm, y = 0 of the TR)
            T_d[axis, 3] = fkine(robot, robot.pose("home"))[axis, 3]
        held = T_d[:3, :3] if (orientation or analytic) and robot.n >= 3 else None
        path = self._path(robot, params, T_d, held)
        home = robot.pose("home")
        q_ref = home if q_now is None else q_now
        solved = self._solve(robot, params["branch"], path(0.0), T_d, q_ref) if has_closed \
            else Solved(None, None, None)
        if analytic:
            q0 = solved.q if solved.q is not None else q_ref
        elif q_now is not None:
            q0 = q_now
        else:
            q0 = self._start_pose(robot, params, solved, T_d, orientation)
        dh, kinds = dh_arrays(robot)
        rows = task_rows_of(robot, orientation)
        k0 = params["k0"] if len(rows) < robot.n and not analytic else 0.0
        K = 0.0 if analytic else params["K"]
        return {"robot": robot, "analytic": analytic, "T_d": T_d, "path": path, "t0": t0,
                "solved": solved, "q0": np.array(q0, dtype=float), "dh": dh, "kinds": kinds,
                "rows": np.array(rows, dtype=np.int64), "orientation": orientation,
                "wrows": np.array(task_rows(robot, "auto"), dtype=np.int64),
                "gains": np.array([K, 0.0 if analytic else params["lambda_max"], EPSILON, k0]),
                "xd": path_array(path, T_d[:3, :3]),
                "objective": OBJECTIVE[params["objective"]], "limits": np.array(robot.q_limits),
                "has_closed": has_closed}

    @staticmethod
    def _path(robot: Robot, params: Params, T_d: np.ndarray, R: np.ndarray | None):
        p, kind, rho, P = T_d[:3, 3], params["path"], params["radius"], params["period"]
        normal = np.eye(3)[2 if plane_axis(robot) is None else plane_axis(robot)]
        if kind == "hold":
            return Hold(p, R)
        if kind == "circle":
            return Circle(p, rho, P, R, normal)
        if kind == "line":
            return Line(p, p + 2.0 * rho * Circle(p, rho, P, None, normal).axes[1], P, R)
        line = singular_line(robot, T_d, P, orientation=robot.n >= 6)
        return Line(line.start, line.end, P, R)

    def _solve(self, robot: Robot, branch: str, x, T_d: np.ndarray, q_ref: np.ndarray) -> Solved:
        """The closed-form solutions of the pose X_d = (x.p, x.R or R_d) and the branch's."""
        T = T_d.copy()
        T[:3, 3] = x.p
        target = T[:3, 3] if robot.n == 2 else T
        rep = solve_ik(robot, target, q_ref=q_ref)
        sols = rep.solutions
        if len(sols) == 0:
            return Solved(rep, None, None, rep.message)
        dist = np.abs(wrap_angle(sols.q - q_ref)).max(axis=1)
        note = ""
        if branch == "nearest":
            index = rep.nearest
            if index is None:
                return Solved(rep, None, None, rep.message)
        else:
            fits = [i for i, b in enumerate(sols.branches) if matches(b, branch)]
            if not fits:
                note = f"no '{branch}' solution here: the nearest is used"
                fits = list(range(len(sols)))
            index = min(fits, key=lambda i: dist[i])
            if not sols.within_limits[index]:
                note = (f"'{' '.join(sols.branches[index])}' lies outside the joint ranges; "
                        "it is drawn anyway")
        return Solved(rep, index, self._unwrapped(robot, sols.q[index], q_ref), note)

    @staticmethod
    def _unwrapped(robot: Robot, q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """q with each revolute joint turned by 2π k to lie nearest q_ref, inside its range."""
        lo, hi = robot.q_limits
        out = q.copy()
        for i, lk in enumerate(robot.links):
            if lk.kind == "R":
                shifted = q[i] + 2.0 * math.pi * round((q_ref[i] - q[i]) / (2.0 * math.pi))
                if lo[i] - 1e-9 <= shifted <= hi[i] + 1e-9:
                    out[i] = shifted
        return out

    @staticmethod
    def _start_pose(robot: Robot, params: Params, solved: Solved, T_d: np.ndarray,
                    orientation: bool) -> np.ndarray:
        home = clik_home(robot)
        if params["start"] == "home":
            return home
        if solved.q is not None:
            return solved.q
        target = T_d if orientation else T_d[:3, 3]
        rep = clik(robot, target, home, max_iter=500, orientation=orientation)
        return rep.q if rep.converged else home

    # -- TimedKinematicRuntime ---------------------------------------------------------------
    def initial(self, params: Params) -> np.ndarray:
        if self._pending is not None and self._pending[0] == dict(params):
            s = dict(self._pending[1])
        else:
            s = self._situation(params, 0.0, None)
        self._adopt(s)
        return s["q0"]

    def update(self, params: Params, changed: Mapping[str, Route]) -> dict[str, Any]:
        routes = set(changed.values())
        if routes & {"rebuild", "plant", "model"}:
            self._pending = (dict(params), self._situation(params, 0.0, None))
            try:
                return super().update(params, changed)
            finally:
                self._pending = None
        # a new target or path starts X_d(t) now; a gain goes on along the same X_d(t)
        t0 = self.t if "scenario" in routes else self.s["t0"]
        s = self._situation(params, t0, self.x)
        self._adopt(s)
        self.x = s["q0"]
        return super().update(params, changed)

    def _adopt(self, s: dict[str, Any]) -> None:
        """Make situation ``s`` the one in force (nothing here raises)."""
        self.s, self.robot = s, s["robot"]
        self._cache: tuple[Any, float, bool, np.ndarray, np.ndarray] | None = None
        self._anchor = None
        self.scene = getattr(self, "scene", None)
        if self.scene is None or self.scene.robot is not s["robot"] or self.scene.mode != (
                s["analytic"], s["orientation"]):
            self.scene = IKScene(s["robot"], s["analytic"], s["orientation"])
            self.scene_version += 1
        # CLIK draws the closed-form solutions of a held target (where it may converge to),
        # not of the start of a moving path
        shown = s["solved"] if s["analytic"] or isinstance(s["path"], Hold) else Solved(
            None, None, None)
        if self.scene.show(shown, self._family(shown)):
            self.scene_version += 1
        self._tell(s["solved"])

    def _family(self, solved: Solved) -> np.ndarray:
        """(k, n) the wrist-singular family (θ4 + δ, θ6 ∓ δ) of the solution in use, seed 000
        Fig. 3.11: at sin θ5 = 0 only θ4 ± θ6 is defined (none if it is regular)."""
        rep = solved.report
        if rep is None or solved.index is None or "wrist" not in rep.solutions.singular[
                solved.index] or len(rep.solutions) + len(FAMILY) > 8:
            return np.zeros((0, self.robot.n))
        q = solved.q
        phi5 = q[4] + self.robot.links[4].theta
        sign = -1.0 if math.cos(phi5) > 0 else 1.0    # θ5 = 0: θ4 + θ6 fixed; θ5 = π: θ4 − θ6
        rows = []
        for d in np.radians(FAMILY):
            f = q.copy()
            f[3] += d
            f[5] += sign * d
            rows.append(f)
        return np.array(rows)

    def _tell(self, solved: Solved) -> None:
        """An info event when the closed form's status or the branch note changes."""
        rep = solved.report
        status = ("", "") if rep is None else (rep.status, solved.note)
        if status != self._status:
            self._status = status
            if rep is not None and (rep.status != "ok" or solved.note):
                text = rep.message if rep.status != "ok" else solved.note
                self.log.emit(self.t, "info", f"{rep.status}: {text}")

    # -- the law ------------------------------------------------------------------------------
    def _sample(self, x: np.ndarray, t: float, objective: bool) -> tuple[np.ndarray, np.ndarray]:
        """(qd (n,), info) of the CLIK law at (x, t); the last one is kept for the outputs."""
        c = self._cache
        if c is not None and c[0] is x and abs(c[1] - t) < 1e-9 and (c[2] or not objective):
            return c[3], c[4]
        s = self.s
        qd, info = np.empty(self.robot.n), np.empty(INFO)
        use = objective or s["gains"][3] > 0.0
        clik_sample(s["dh"], s["kinds"], x, s["xd"], t - s["t0"], s["rows"], s["gains"],
                    s["objective"] if use else -1, s["limits"], s["wrows"], qd, info)
        self._cache = (x, t, use, qd, info)
        return qd, info

    def rate(self, x: np.ndarray, t: float) -> np.ndarray:
        return self._sample(x, t, False)[0].copy()

    def steps(self, x: np.ndarray, t: float, k: int) -> np.ndarray:
        """CLIK: k steps in one compiled call (`clik_steps`), the law at the end kept."""
        s = self.s
        if s["analytic"]:
            return super().steps(x, t, k)
        c = self._cache
        have = c is not None and c[0] is x and abs(c[1] - t) < 1e-9
        qd = c[3].copy() if have else np.empty(self.robot.n)
        info = np.empty(INFO)
        x = clik_steps(s["dh"], s["kinds"], x, s["xd"], t - s["t0"], self.dt, k,
                       self.method == "midpoint", s["rows"], s["gains"], s["objective"],
                       s["limits"], s["wrows"], qd, have, info)
        self._cache = (x, t + k * self.dt, True, qd, info)
        return x

    def step(self, x: np.ndarray, t: float) -> np.ndarray:
        """Analytic mode: the closed-form solution of the branch at the path's next sample
        (the solver's own choice along a path, seed 001 §2.3.1); CLIK: the integrator."""
        if not self.s["analytic"]:
            return super().step(x, t)
        if isinstance(self.s["path"], Hold):
            return x
        s = self.s
        solved = self._solve(self.robot, self.params["branch"], s["path"](t + self.dt - s["t0"]),
                             s["T_d"], x)
        if self.scene.show(solved, self._family(solved)):
            self.scene_version += 1
        s["solved"] = solved
        self._tell(solved)
        return solved.q if solved.q is not None else x.copy()

    def outputs(self, x: np.ndarray, t: float) -> dict[str, Any]:
        s = self.s
        qd, info = self._sample(x, t, True)
        e_norm = float(info[2])
        if self._anchor is None:
            self._anchor = (t, e_norm)
        K = float(s["gains"][0])
        e_model = e_norm if s["analytic"] else \
            self._anchor[1] * math.exp(-K * (t - self._anchor[0]))
        n_sol, n_valid, in_use, singular = s["solved"].counts
        if not (s["analytic"] and in_use >= 0):
            singular = float(info[3] < EPSILON)
        return {
            "q": x.copy(), "qd": np.zeros_like(x) if s["analytic"] else qd.copy(),
            "e_pos": float(info[0]), "e_rot": float(info[1]), "e_norm": e_norm,
            "e_model": e_model, "sigma_min": float(info[3]), "lam": float(info[4]),
            "v_tcp": 0.0 if s["analytic"] else float(info[6]), "w": float(info[5]),
            "tcp": info[8:11].copy(), "tcp_d": info[11:14].copy(),
            "wrist_centre": self.scene.wrist_centre(info[11:14], s["T_d"][:3, :3]),
            "n_solutions": n_sol, "n_valid": n_valid, "in_use": in_use,
            "singular": singular, "in_limits": float(info[14]),
        }

    # -- what the page reads besides the history ---------------------------------------------
    def values(self) -> dict[str, Any]:
        out = super().values()
        out.update(self._table())
        return out

    def state(self) -> dict[str, Any]:
        """As `LabRuntime.state`, with the JSON of the solution table kept while it stays."""
        table = self._table()
        if getattr(self, "_table_json", (None,))[0] is not table:
            self._table_json = (table, jsonable(table))
        out = {"t": self.t, "paused": self.paused}
        out.update(jsonable(super().values()))
        out.update(self._table_json[1])
        return out

    def _table(self) -> dict[str, Any]:
        """The state the history does not keep: every closed-form solution, its range flag
        and residual, the branch names, the status, the damping law (kept until they
        change)."""
        s, lam_max = self.s, self.params["lambda_max"]
        key = (s["solved"], lam_max, self.scene.family_q)
        if getattr(self, "_table_key", None) == key:
            return self._table_value
        n, rep = self.robot.n, s["solved"].report
        sol, valid, res = np.full((8, n), np.nan), np.zeros(8), np.full(8, np.nan)
        names, status, message = [], "no closed form", "CLIK only (no closed form)"
        if rep is not None:
            k = len(rep.solutions)
            sol[:k], valid[:k], res[:k] = rep.solutions.q, rep.solutions.within_limits, \
                rep.residual
            names = [" ".join(b) for b in rep.solutions.branches]
            status, message = rep.status, rep.message
        sigma = np.linspace(0.0, 4.0 * EPSILON, 41)
        lam = lam_max * np.sqrt(np.clip(1.0 - (sigma / EPSILON) ** 2, 0.0, 1.0))
        note = s["solved"].note
        self._table_key = key
        self._table_value = {
            "solutions": sol, "valid": valid, "residual": res,
            "damping": np.column_stack((sigma, lam)), "family": self.scene.family_q,
            "branches": "; ".join(names), "status": status,
            "message": message + (f" ({note})" if note and note != message else "")}
        return self._table_value

    def singular_message(self) -> str:
        solved = self.s["solved"]
        if self.s["analytic"] and solved.index is not None:
            flags = ", ".join(solved.report.solutions.singular[solved.index])
            extra = " — only θ4 ± θ6 is defined: (θ4 + δ, θ6 ∓ δ) reach the same T_d" \
                if "wrist" in flags else ""
            return f"the solution in use is singular ({flags}){extra}"
        return (f"σ_min = {self._outputs['sigma_min']:.3g} < ε = {EPSILON:g}: damped least "
                f"squares, λ = {self._outputs['lam']:.3g}")

    # -- actions --------------------------------------------------------------------------------
    def _set(self, **values: Any) -> None:
        new = {**self.params, **values}
        self.update(new, {k: "scenario" for k in values if new[k] != self.params.get(k)})

    def act_solve(self) -> None:
        """Solve again from the start: analytic, the branch's solution nearest the home pose;
        CLIK, back to the start pose and converge again (the model curve anchored now)."""
        s = self._situation(self.params, self.t, None)
        self._adopt(s)
        self.x = s["q0"]
        self._outputs = self.outputs(self.x, self.t)

    def act_next_branch(self) -> None:
        """The branch picker moves to the next closed-form solution (analytic mode)."""
        rep, solved = self.s["solved"].report, self.s["solved"]
        if rep is None or not len(rep.solutions) or not self.s["analytic"]:
            self.log.emit(self.t, "info", "next branch: the closed-form solutions of the "
                                          "analytic method are picked")
            return
        k = 0 if solved.index is None else (solved.index + 1) % len(rep.solutions)
        self._set(branch=branch_option(rep.solutions.branches[k]))

    def act_random_target(self) -> None:
        """A target the arm reaches within its joint ranges: T_0_n(q) of a random q."""
        robot, lo, hi = self.robot, *self.robot.q_limits
        for _ in range(100):
            q = self.rng.uniform(lo, hi)
            v = target_values(fkine(robot, q), 3)
            if all(abs(v[k]) <= 1.2 for k in ("x", "y", "z")):
                break
        if self.robot.n <= 3:
            v = {k: v[k] for k in ("x", "y", "z")} | ({"A": v["A"]} if plane_axis(robot) == 2
                                                       and robot.n == 3 else {})
        self._set(**{k: round(val, 1) if k in ANGLES else val for k, val in v.items()})

    # -- scene ----------------------------------------------------------------------------------
    def scene_nodes(self) -> list[SceneNode]:
        return self.scene.nodes()

    def scene_poses(self) -> dict[str, np.ndarray]:
        out = self._outputs
        return self.scene.poses(self.x, out["tcp_d"], self.s["T_d"], out["wrist_centre"])

    def scene_data(self) -> dict[str, np.ndarray | str]:
        trail = self.history_arrays(["tcp"], since=max(0.0, self.t - 10.0),
                                    max_points=400)["tcp"]
        return self.scene.data(trail, self.values()["message"])
