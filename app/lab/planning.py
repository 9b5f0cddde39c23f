"""What one plan of the path-planning page shows: C-space rasters, roadmap, path, profiles.

`make_plan(problem)` answers a `app.arm.planning.PlanningProblem` (seed 001 ch. 4) the
way the page draws it; it is pure (it keeps the last rasters, `_cached`) and runs in the
background process (`app.lab.background`):

- the occupancy raster of QO on [-180, 180)^2 deg (`occupancy_grid`, `RASTER` cells a
  side) and a heat map of U(q) on the same cells, both as images (`as_image`: row 0 is
  theta_2 = +180 deg, columns run along theta_1);
- the method's answer: PRM (`plan_prm`, seed 001 §4.2.2) with its samples and edges, or
  the gradient descent on U (`descend`, §4.2.1) with its iterates;
- the via points to execute (§4.3.1): the PRM path itself, or the descent's iterates
  shortcut into straight pieces (`smooth_path`), every piece checked free
  (`edges_free`), unwrapped (`unwrap_path`) so a path through +-180 deg goes on past it;
- U, the clearance rho and |grad U| along the path (`field_at` on the path densified to
  `PATH_STEP`), against its arc length.

Angles in rad inside; what the panels draw is in deg (the sliders' unit).

>>> from app.arm.planning import Arm2R, DEFAULTS, problem_from_params
>>> plan = make_plan(problem_from_params(DEFAULTS, Arm2R(0.5, 0.4)))
>>> plan.success, plan.grid.shape, plan.profile.shape[1], bool(plan.profile[:, 2].min() > 0)
(True, (180, 180), 4, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.arm.planning import (
    Disc,
    PlanningProblem,
    PotentialField,
    densify,
    descend,
    disc_distance_gradients,
    distance,
    edges_free,
    grid_configurations,
    occupancy_grid,
    path_length,
    plan_prm,
    smooth_path,
    unwrap_path,
)
from app.arm.planning.potential import (
    attractive,
    attractive_gradient,
    repulsive,
    repulsive_gradient,
)
from app.lab.spec import Pick, XYPlot, XYSeries

__all__ = ["EXTENT", "MAX_DESCENT", "PATH_STEP", "RASTER", "Plan", "as_image",
           "cspace_overlays", "cspace_path_plot", "field_at", "make_plan", "profile_plot"]

RASTER = 180                        # cells per axis of the page's rasters (2 deg)
EXTENT = (-180.0, 180.0, -180.0, 180.0)  # theta_1, theta_2 [deg] of the rasters
PATH_STEP = np.radians(1.0)         # densified path: no joint moves more per point [rad]
EDGE_STEP = np.radians(3.0)         # roadmap edges drawn as dots this far apart [rad]
MAX_EDGE_DOTS = 3000                # about this many dots for the edges (coarser beyond)
MAX_DESCENT = 4000                  # descent iterations (each well under a ms)
CACHED = 16                         # rasters kept (`_cached`)
_RASTERS: dict[tuple, np.ndarray] = {}
DESCENT_VIAS = 8                    # via points along a descent (t_f each between them)


def field_at(field: PotentialField, q: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
    """U, rho and |grad U| at configurations q (..., 2) [rad] from ONE distance evaluation
    (`disc_distance_gradients` when every obstacle is a disc, else
    `PlanningScene.distance_gradients`): U = U_att + sum_i U_rep,i (seed 001 §4.2.1, terms of
    Spong et al. 2006 §5.2, `PotentialField`), rho = min_i rho_i [m] (+inf without
    obstacles), |grad U| [1/rad]. Equals `PotentialField.U`, `.gradient` and
    `PlanningScene.clearance` (without joint limits).

    >>> from app.arm.planning import Arm2R, Disc, PlanningScene
    >>> f = PotentialField(PlanningScene(Arm2R(0.5, 0.4), (Disc((0.3, 0.0), 0.05),)),
    ...                    np.zeros(2), zeta=1.0, d_star=1.0, eta=0.001, rho0=0.2)
    >>> U, rho, g = field_at(f, np.radians([30.0, 0.0]))   # rho = 0.3 sin 30 deg - 0.05 = 0.1 m
    >>> d = np.radians(30.0)                                # U_att + U_rep, both closed forms:
    >>> bool(abs(U - (0.5 * d**2 + 0.5 * 0.001 * (1 / 0.1 - 1 / 0.2)**2)) < 1e-12)
    True
    >>> # grad U = zeta Delta - eta (1/rho - 1/rho0) grad rho / rho^2, grad rho = (0.3 cos 30, 0)
    >>> round(float(rho), 12), bool(abs(g - (d - 0.5 * 0.3 * np.cos(d))) < 1e-12)
    (0.1, True)
    """
    q = np.asarray(q, dtype=float)
    scene = field.scene
    if scene.obstacles and all(isinstance(o, Disc) for o in scene.obstacles):
        rho_i, grad_rho = disc_distance_gradients(
            scene.arm, q, np.array([o.centre for o in scene.obstacles]),
            np.array([o.radius for o in scene.obstacles]))
    else:
        rho_i, grad_rho = scene.distance_gradients(q)
    U = attractive(q, field.q_f, field.zeta, field.d_star, field.metric)
    g = attractive_gradient(q, field.q_f, field.zeta, field.d_star, field.metric)
    if rho_i.shape[-1]:
        U = U + repulsive(rho_i, field.eta, field.rho0).sum(axis=-1)
        g = g + repulsive_gradient(rho_i, grad_rho, field.eta, field.rho0).sum(axis=-2)
        rho = rho_i.min(axis=-1)
    else:
        rho = np.full(U.shape, np.inf)
    return U, rho, np.linalg.norm(g, axis=-1)


def as_image(cells: np.ndarray) -> np.ndarray:
    """(n, n) cells [i, j] = (theta_1,i, theta_2,j) as an image: theta_1 to the right,
    theta_2 up (row 0 is the top), `app.lab.spec.ImagePanel`'s convention.

    >>> as_image(np.array([[1, 2], [3, 4]])).tolist()  # [theta_1][theta_2]
    [[2, 4], [1, 3]]
    """
    return np.ascontiguousarray(np.asarray(cells).T[::-1])


def _heat(U: np.ndarray, occupied: np.ndarray) -> np.ndarray:
    """(n, n) uint8 levels of log(1 + U) over the free cells, 0 at the lowest and 254 at the
    99th percentile and above (the repulsive terms grow without bound at QO: a plain scale
    would leave the rest of Q_free one colour), 255 on QO."""
    v = np.log1p(np.where(occupied | ~np.isfinite(U), 0.0, U))
    free = v[~occupied]
    lo, hi = (float(free.min()), float(np.percentile(free, 99))) if free.size else (0.0, 0.0)
    out = np.rint(254.0 * np.clip((v - lo) / (hi - lo), 0.0, 1.0)) if hi > lo \
        else np.zeros_like(v)
    return np.where(occupied, 255, out).astype(np.uint8)


def _edge_dots(ends: np.ndarray) -> np.ndarray:
    """(P, 2) points along the roadmap edges (E, 2, 2) [rad], wrapped, at most
    `MAX_EDGE_DOTS` plus the ends (the spacing grows beyond `EDGE_STEP` for a dense
    roadmap)."""
    if not len(ends):
        return np.zeros((0, 2))
    delta = ends[:, 1] - ends[:, 0]
    span = np.abs(delta).max(axis=1)
    step = max(EDGE_STEP, span.sum() / MAX_EDGE_DOTS)
    n = np.maximum(np.ceil(span / step), 1).astype(int)
    owner = np.repeat(np.arange(len(ends)), n + 1)
    first = np.concatenate([[0], np.cumsum(n + 1)[:-1]])
    t = (np.arange(owner.size) - first[owner]) / n[owner]
    pts = ends[owner, 0] + t[:, None] * delta[owner]
    return np.mod(pts + np.pi, 2 * np.pi) - np.pi


def _descent_vias(problem: PlanningProblem, path: np.ndarray, metric: str) -> np.ndarray:
    """Via points along the descent's iterates: `DESCENT_VIAS` of them evenly spaced in arc
    length, or, where a straight piece between two of them is not free (checked at 1 deg,
    `edges_free`), the iterates shortcut into free pieces (`smooth_path`); (0, 2) if even
    those are not all free (then the path is not executed)."""
    res = float(np.radians(1.0))
    s = np.concatenate([[0.0], np.cumsum(distance(path[:-1], path[1:], metric))])
    pick = np.unique(np.searchsorted(s, np.linspace(0.0, s[-1], DESCENT_VIAS)).clip(
        0, len(path) - 1))
    for vias in (path[np.r_[pick[pick < len(path) - 1], len(path) - 1]],
                 smooth_path(problem.scene, path, res, metric)):
        if len(vias) > 1 and edges_free(problem.scene, vias[:-1], vias[1:], res, metric).all():
            return vias
    return np.zeros((0, 2))


@dataclass(frozen=True, eq=False)
class Plan:
    """One answer of the page's planner.

    method, status ("path", "no_path", or a descent status: "goal", "local_minimum",
    ...), message (one sentence), success (a path to q_f), length [rad] (metric length,
    nan without a path); path (m, 2) [rad] wrapped; vias (v, 2) [rad] unwrapped, to
    execute ((0, 2): none); nodes (N, 2) and edges (E, 2, 2) [rad] of the roadmap (edge
    ends as `Roadmap.edge_ends`); grid, heat (RASTER, RASTER) uint8 images of QO (1 =
    occupied) and log U; dots (P, 2) [rad] the edges drawn as dots; dense (D, 2) [rad]
    the path every `PATH_STEP`; profile (D, 4): arc length s [deg], U, rho [m], |grad U|
    [1/rad] along it.
    """

    method: str
    status: str
    message: str
    success: bool
    length: float
    path: np.ndarray
    vias: np.ndarray
    nodes: np.ndarray
    edges: np.ndarray
    grid: np.ndarray
    heat: np.ndarray
    dots: np.ndarray
    dense: np.ndarray
    profile: np.ndarray


def _cached(key: tuple, compute) -> np.ndarray:
    """A raster by its key (obstacles, goal, field settings): the last `CACHED` of them are
    kept, so moving the start or changing N does not recompute QO or U."""
    if key not in _RASTERS:
        while len(_RASTERS) >= CACHED:
            _RASTERS.pop(next(iter(_RASTERS)))
        _RASTERS[key] = compute()
    return _RASTERS[key]


def make_plan(problem: PlanningProblem) -> Plan:
    """The page's plan for ``problem`` (see the module docstring)."""
    scene, metric = problem.scene, problem.field_params["metric"]
    occupied = _cached(("grid", scene.obstacles), lambda: occupancy_grid(scene, RASTER))
    f = problem.field()
    heat = _cached(("heat", scene.obstacles, tuple(f.q_f),
                    tuple(sorted(problem.field_params.items()))),
                   lambda: as_image(_heat(f.U(grid_configurations(RASTER)), occupied)))
    nodes, edges = np.zeros((0, 2)), np.zeros((0, 2, 2))
    if problem.method == "PRM":
        prm = plan_prm(scene, problem.q_s, problem.q_f, **problem.prm_params)
        nodes, edges = prm.roadmap.nodes, prm.roadmap.edge_ends()
        path, success = prm.path, prm.success
        status, message = ("path" if success else "no_path"), f"PRM: {prm.message}"
        vias = unwrap_path(path, metric) if success else np.zeros((0, 2))
    else:
        r = descend(f, problem.q_s, alpha=problem.alpha, max_iterations=MAX_DESCENT)
        path, success, status = r.path, r.success, r.status
        message = f"potential field: {r.message}"
        v = _descent_vias(problem, path, metric)
        vias = unwrap_path(v, metric) if len(v) else v
    shown = path if len(path) else problem.q_s[None]
    dense = densify(shown, float(PATH_STEP), metric)
    U, rho, gn = field_at(f, dense)
    s = np.degrees(np.concatenate([[0.0], np.cumsum(distance(dense[:-1], dense[1:], metric))]))
    length = path_length(path, metric) if success else float("nan")
    return Plan(problem.method, status, message, bool(success), length, path, vias, nodes,
                edges, as_image(occupied.astype(np.uint8)), heat, _edge_dots(edges),
                dense, np.stack([s, U, rho, gn], axis=1))


def _state(name: str, *index: int | None) -> Pick:
    return Pick(name, index, "state")


def cspace_overlays() -> tuple[XYSeries, ...]:
    """What the C-space pictures draw over the raster, in deg (the state values of
    `app.lab.planning_runtime`): roadmap edges and samples as dots, the path densely
    dotted (a torus path leaves the square at +-180 deg and comes back opposite, which a
    line would cut across), and markers at q_s, q_f and the arm's q."""
    dots = [XYSeries(_state(n, None, 0), _state(n, None, 1), label, "points")
            for n, label in (("edge_dots", "edges"), ("samples", "samples"),
                             ("path_pts", "path"))]
    return (*dots, *(XYSeries(_state("marks", i, 0), _state("marks", i, 1), label, "marker")
                     for i, label in enumerate(("q_s", "q_f", "q"))))


def profile_plot(col: int, title: str, unit: str) -> XYPlot:
    """Column ``col`` of the plan's ``profile`` (U, rho, |grad U|) against the arc length."""
    return XYPlot(f"along{col}", f"{title} along the path", "s", "deg", title, unit,
                  (XYSeries(_state("profile", None, 0), _state("profile", None, col), title),))


def cspace_path_plot() -> XYPlot:
    """theta_2 against theta_1 [deg] as continuous angles: the planned path (``path_line``,
    a torus path going on past +-180 deg), the executed motion (the recorded q, which does
    the same), markers at the path's start and end and at the arm's q."""
    deg = float(np.degrees(1.0))
    line = [_state("path_line", None, 0), _state("path_line", None, 1)]
    ends = [XYSeries(_state("path_line", i, 0), _state("path_line", i, 1), label, "marker")
            for i, label in ((0, "q_s"), (-1, "path end"))]
    return XYPlot("cpath", "Path in C-space (θ continuous)", "θ₁", "deg", "θ₂", "deg", (
        XYSeries(*line, "planned"),
        XYSeries(Pick("q", (0,), scale=deg), Pick("q", (1,), scale=deg), "executed"), *ends,
        XYSeries(Pick("q", (0,), scale=deg), Pick("q", (1,), scale=deg), "q", "marker")),
        equal=True)
