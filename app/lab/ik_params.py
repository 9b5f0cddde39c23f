"""The inverse-kinematics page's sliders and signals, and the robot facts they follow.

The robot picker (a robot brings its target and its closed form, and hides what it
cannot use: seed 001 §2.3.1, n < 6 reaches not every orientation), the branch picker
(shoulder front/back, elbow up/down, wrist noflip/flip of §2.3.2, or "nearest"), the
path of X_d(t), CLIK's K, Δt, λ_max, with R_d, integrator, start, and the null space's
k₀ and objective (§3.3.1-3.3.2), and the signals `app.lab.ik_runtime.IKRuntime` records.

>>> from app.robots import load
>>> task_rows_of(load("planar-3r"), False), task_rows_of(load("articulated-6r"), True)
((0, 1), (0, 1, 2, 3, 4, 5))
>>> task_rows_of(load("tr-robot"), False), plane_axis(load("tr-robot")), plane_axis(load("rrt"))
((0, 2), 1, None)
>>> branch_option(("front", "stretched", "flip")), branch_option(("down",))
('front up flip', 'down')
>>> closed_form(load("rrt")), closed_form(load("planar-2r")), closed_form(load("tr-robot"))
(False, True, True)
>>> clik_home(load("tr-robot")).tolist()   # its hanging home is singular (sin q2 = 0)
[0.0, 1.5707963267948966]
>>> matches(("back", "up", "flip"), "up"), matches(("up",), "front up flip")
(True, True)
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm.dh import fkine
from app.arm.ik import StructureError, solve_ik
from app.arm.jacobian import jacobian
from app.arm.robot import Robot
from app.lab.spec import Param, Route, Signal
from app.lab.target import ANGLES, POSITION
from app.robots import shared

__all__ = ["BRANCHES", "EPSILON", "OBJECTIVE", "PATHS", "SIGNALS", "branch_option", "choice",
           "clik_home", "clik_params", "closed_form", "matches", "orientation_rows",
           "path_params", "plane_axis", "robot_param", "task_rows_of", "zero_rows"]

#: The branch picker: "nearest", an elbow alone, or shoulder, elbow and wrist together; a
#: robot without a shoulder or wrist choice (the planar elbow) ignores those words. The TR
#: robot's two solutions (`app.arm.ik.ik_tr`) are the tool ahead of or behind its carriage.
BRANCHES = ("nearest", "up", "down", "ahead", "behind", *(
    f"{s} {e} {w}" for s in ("front", "back") for e in ("up", "down") for w in ("noflip", "flip")))
_CATEGORY = {"front": 0, "back": 0, "up": 1, "down": 1, "stretched": 1, "folded": 1,
             "ahead": 1, "behind": 1, "noflip": 2, "flip": 2}
_EITHER = ("stretched", "folded")  # elbow up and down coincide there
EPSILON = 0.05         # σ_min below which the damping starts (app.arm.ik.tracking's default)
OBJECTIVE = {"joint-limit distance": 0, "manipulability": 1}
PATHS = ("hold", "circle", "line", "through singularity")


def closed_form(robot: Robot) -> bool:
    """True if `solve_ik` has a closed form for the robot (planar elbow, 6R decoupling)."""
    known = _CLOSED.get(robot)
    if known is None:
        try:
            solve_ik(robot, fkine(robot, robot.pose("home")))
            known = True
        except StructureError:
            known = False
        _CLOSED[robot] = known
    return known


_CLOSED: dict[Robot, bool] = {}  # robots are immutable and hash by identity


def zero_rows(robot: Robot) -> tuple[int, ...]:
    """The rows of [v; ω] that are zero at every q: J (seed 001 §3.2.3) sampled at 8
    configurations in the joint ranges (a planar arm: v_z, ω_x, ω_y; the TR robot of seed
    000 App. A: v_y, ω_x, ω_z, it moves in the x_0-z_0 plane and turns about y_0 (A4))."""
    known = _ZERO.get(robot)
    if known is None:
        lo, hi = robot.q_limits
        qs = np.random.default_rng(0).uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi),
                                              size=(8, robot.n))
        peak = np.max([np.abs(jacobian(robot, q)).max(axis=1) for q in qs], axis=0)
        known = _ZERO[robot] = tuple(int(i) for i in np.flatnonzero(peak < 1e-12))
    return known


_ZERO: dict[Robot, tuple[int, ...]] = {}


def plane_axis(robot: Robot) -> int | None:
    """The coordinate of K_0 (0 x, 1 y, 2 z) an arm moving in a plane never changes (its
    slider is hidden, the target put on the plane), None for a spatial arm."""
    dead = [i for i in zero_rows(robot) if i < 3]
    return dead[0] if len(dead) == 1 else None


def orientation_rows(robot: Robot) -> tuple[int, ...]:
    """The orientation rows the robot can follow: the one angle of an arm in a plane (yaw
    ω_z of a planar arm, ω_y of the TR robot), all three of a 6-joint arm, none for a 2-
    or 3-joint spatial arm."""
    if plane_axis(robot) is None and robot.n < 6:
        return ()
    return tuple(i for i in (3, 4, 5) if i not in zero_rows(robot))


def task_rows_of(robot: Robot, orientation: bool) -> tuple[int, ...]:
    """CLIK's task rows of [v; ω]: the position rows the arm moves in (never a row that is
    zero at every q: its error could not be fed back), and with ``orientation`` its
    orientation rows (seed 001 §3.3.2; a planar arm: x, y, yaw)."""
    position = tuple(i for i in range(3) if i not in zero_rows(robot))
    return position + (orientation_rows(robot) if orientation else ())


def clik_home(robot: Robot) -> np.ndarray:
    """(n,) where CLIK's "home" start puts the arm: the home pose, unless the position task
    is singular there (σ_min < `EPSILON`: the TR robot's hanging rod, sin q_2 = 0, where
    the x_0 row of J vanishes), then the first named pose that is not."""
    rows = list(task_rows_of(robot, False))
    for name in ("home", *(k for k in robot.poses if k != "home")):
        q = robot.pose(name)
        if np.linalg.svd(jacobian(robot, q)[rows], compute_uv=False).min() >= EPSILON:
            return q
    return robot.pose("home")


def robot_param(targets: Mapping[str, Mapping[str, float]], default: str) -> Param:
    """The robot picker; a robot brings its target (``targets[name]``: slider values), the
    closed form where it has one, and hides what it cannot use (no orientation sliders for
    a position-only arm, no method and branch without a closed form)."""
    implies, hides = {}, {}
    for name, values in targets.items():
        robot = shared(name)
        rows, analytic, axis = orientation_rows(robot), closed_form(robot), plane_axis(robot)
        angles = (() if not rows or robot.n < 3 else ANGLES[:1] if rows == (5,)
                  else ANGLES if len(rows) == 3 else ())  # planar: yaw A; 2 joints: none
        hidden = tuple(a for a in ANGLES if a not in angles) + (
            () if axis is None else (POSITION[axis],))
        if not angles:
            hidden += ("orientation",)
        if not analytic:
            hidden += ("method", "branch")
        implies[name] = {**{k: 0.0 for k in ("x", "y", "z", *ANGLES)}, **values,
                         "method": "analytic" if analytic else "CLIK", "branch": "nearest",
                         "orientation": bool(angles) and robot.n >= 6}
        hides[name] = hidden
    return Param("robot", "Robot", "", 0, 0, 0, default, "catalogue robot: its target, its "
                 "closed form if it has one", kind="choice", options=tuple(targets),
                 route="rebuild", group="Robot", implies=implies, hides=hides)


def choice(name: str, label: str, options: tuple[str, ...], doc: str, group: str,
           route: Route = "controller", **kw: Any) -> Param:
    """A dropdown whose first option is the default."""
    return Param(name, label, "", 0, 0, 0, options[0], doc, kind="choice", options=options,
                 group=group, route=route, **kw)


def path_params() -> tuple[Param, ...]:
    """The desired motion X_d(t) from the target (`app.arm.ik.paths`): hold, a circle of
    radius ρ in the x_0-y_0 plane, a line of 2ρ and back, a line onto a singularity;
    one loop in P."""
    return (
        choice("path", "path", PATHS, "X_d(t) from the target", "Target", "scenario",
               hides={"hold": ("radius", "period"), "through singularity": ("radius",)}),
        Param("radius", "ρ", "m", 0.0, 0.3, 0.01, 0.1, "circle radius, half the line",
              group="Target", route="scenario"),
        Param("period", "P", "s", 1.0, 20.0, 0.5, 4.0, "one loop of the path", group="Target",
              route="scenario"),
    )


def clik_params() -> tuple[Param, ...]:
    """The sliders `IKRuntime` reads in CLIK (seed 001 §3.3.1-3.3.2): K, Δt, λ_max, with
    R_d, the integrator, the start pose, and k₀ and the objective of the null space."""
    return (
        Param("K", "K", "1/s", 0.0, 50.0, 0.5, 5.0, "feedback gain: ė + K e = 0", group="CLIK",
              route="gains"),
        Param("dt", "Δt", "ms", 1.0, 50.0, 1.0, 1.0, "integration step", group="CLIK",
              route="rebuild"),
        Param("lambda_max", "λ_max", "", 0.0, 0.2, 0.005, 0.05, "damping at σ_min = 0",
              group="CLIK", route="gains"),
        Param("orientation", "with R_d", "", 0, 1, 1, True, "track R_d too (else position "
              "only)", kind="bool", group="CLIK", route="controller"),
        choice("integrator", "integrator", ("Euler", "midpoint"), "q_{k+1} = q_k + Δt q'_k, or "
               "the 2nd-order midpoint rule", "CLIK"),
        choice("start", "start", ("home", "on target"), "the arm at t = 0: home pose or a "
               "solution of the target", "CLIK", "rebuild"),
        Param("k0", "k₀", "1/s", 0.0, 10.0, 0.5, 0.0, "gain of b = k₀ ∇w in the null space",
              group="Null space", route="gains"),
        choice("objective", "objective w", tuple(OBJECTIVE), "what the null-space motion "
               "maximises", "Null space"),
    )


def _signal(name: str, unit: str, shape: tuple[int, ...] = (), doc: str = "",
            **kw: Any) -> Signal:
    return Signal(name, unit, shape, doc, name, **kw)


#: What `IKRuntime` records (and, ``record=False``, what its state adds).
SIGNALS = (
    _signal("q", "rad", (6,), "joints in use", per_joint=True),
    _signal("qd", "rad/s", (6,), "CLIK joint rates", per_joint=True),
    *(_signal(k, u, (), d) for k, u, d in (
        ("e_pos", "m", "‖p_d − p‖"), ("e_rot", "rad", "angle of R_d Rᵀ"),
        ("e_norm", "", "‖e‖ of the task rows"),
        ("e_model", "", "‖e(t₀)‖ e^{−K(t − t₀)} (analytic: ‖e‖)"),
        ("sigma_min", "", "σ_min of the task Jacobian"), ("lam", "", "damping λ"),
        ("v_tcp", "m/s", "‖J_v q'‖"), ("w", "", "null-space objective w(q)"),
        ("n_solutions", "", "closed-form solutions"), ("n_valid", "", "within the ranges"),
        ("in_use", "", "row of the solution in use (−1: none)"),
        ("singular", "", "1 on a singularity"), ("in_limits", "", "1: q within the ranges"))),
    *(_signal(k, "m", (3,), d) for k, d in (("tcp", "TCP in K_0"), ("tcp_d", "p_d(t) in K_0"),
                                            ("wrist_centre", "o_c of X_d, §2.3.2"))),
    _signal("solutions", "rad", (8, 6), "every closed-form solution", per_joint=True,
            joint_axis=1, record=False),
    _signal("valid", "", (8,), "1: within the joint ranges", record=False),
    _signal("residual", "", (8,), "max |T_0_n(q_i) − T_d|", record=False),
    _signal("damping", "", (41, 2), "λ(σ_min) of the damping law", record=False),
)


def matches(labels: tuple[str, ...], branch: str) -> bool:
    """Does a solution's branch labels fit the picker's words (categories it has)?"""
    have = {_CATEGORY[b]: b for b in labels}
    return all(have.get(_CATEGORY[w], w) in (w, *_EITHER) for w in branch.split())


def branch_option(labels: tuple[str, ...]) -> str:
    """The picker's option for a solution's labels ("front up flip"; "up" for an elbow
    alone; a stretched or folded elbow counts as "up")."""
    words = ["up" if b in _EITHER else b for b in labels]
    return " ".join(words) if len(words) == 3 else words[1 if len(words) > 1 else 0]
