"""Path planning for the planar 2R arm: C-space, potential fields, PRM (seed 001 ch. 4).

One module per concept, numpy and scipy only:

- `geometry`: obstacles in the arm plane (`Disc`, `Box`, turned or not) and
  their distance to segments (seed 001 §4.1.2's O_i);
- `arm2r`: the arm's links as segments from forward kinematics, A(q) (`Arm2R`);
- `scene`: arm + obstacles, clearance rho(q), its gradient, QO membership,
  refusing a start or goal in collision (`PlanningScene`, `CollisionError`);
- `discs`: the same distances and gradients for disc obstacles in a few array
  operations (`disc_distance_gradients`: a live page evaluates them at 50 Hz);
- `cspace`: the theta_1 x theta_2 occupancy raster of QO on [-pi, pi)^2;
- `metric`: torus and flat distances, path length, unwrapping for execution;
- `potential`: U_att + sum U_rep (terms from Spong et al.) and gradient
  descent with goal / local-minimum status (§4.2.1);
- `local`: the straight-line local planner and path smoothing;
- `prm`: sampling, k nearest within eps, components, enhancement, Dijkstra
  query (§4.2.2);
- `triangle`: the translating triangle's C-obstacle as a Minkowski sum (§4.1.2);
- `workspace`: the reachable annulus of the planar elbow (§1.3);
- `presets`: the path-planning lab's defaults and presets as plain dicts.

SI inside: angles in rad, lengths in m; configurations q have shape (..., 2).

The lab's default query around the default obstacle:

>>> import numpy as np
>>> arm = Arm2R(0.5, 0.4)
>>> problem = problem_from_params(DEFAULTS, arm)
>>> plan = plan_prm(problem.scene, problem.q_s, problem.q_f, **problem.prm_params)
>>> plan.success, bool(np.all(problem.scene.clearance(plan.path) > 0))
(True, True)
"""

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.cspace import cell_centres, cell_index, grid_configurations, occupancy_grid
from app.arm.planning.discs import disc_distance_gradients
from app.arm.planning.geometry import (
    Box,
    Disc,
    point_in_obstacle,
    segment_box_distance,
    segment_disc_distance,
    segment_distance,
)
from app.arm.planning.local import edges_free, smooth_path
from app.arm.planning.metric import (
    METRICS,
    densify,
    difference,
    distance,
    path_length,
    unwrap_path,
    wrap,
)
from app.arm.planning.potential import DescentResult, PotentialField, descend
from app.arm.planning.presets import (
    DEFAULTS,
    PRESETS,
    TRIANGLE,
    PlanningProblem,
    problem_from_params,
)
from app.arm.planning.prm import PRMPlan, Roadmap, build_roadmap, enhance, plan_prm, query
from app.arm.planning.scene import CollisionError, PlanningScene
from app.arm.planning.triangle import c_obstacle, minkowski_sum, point_in_convex_polygon
from app.arm.planning.workspace import reach_annulus

__all__ = [
    "Arm2R", "Disc", "Box", "PlanningScene", "CollisionError", "disc_distance_gradients",
    "segment_distance", "segment_disc_distance", "segment_box_distance", "point_in_obstacle",
    "occupancy_grid", "cell_centres", "cell_index", "grid_configurations",
    "METRICS", "wrap", "difference", "distance", "path_length", "unwrap_path", "densify",
    "PotentialField", "DescentResult", "descend",
    "edges_free", "smooth_path",
    "Roadmap", "PRMPlan", "build_roadmap", "enhance", "query", "plan_prm",
    "c_obstacle", "minkowski_sum", "point_in_convex_polygon",
    "reach_annulus",
    "DEFAULTS", "PRESETS", "TRIANGLE", "PlanningProblem", "problem_from_params",
]
