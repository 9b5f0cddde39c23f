"""The path-planning lab's defaults and presets as plain data, and their conversion to SI.

`DEFAULTS` holds the lab's parameters (LABS.md §4.4 table) in the lab's own
names and slider units (degrees for angles, m, integers); `PRESETS` maps each
preset's name to a complete parameter set (DEFAULTS with its changes), so
applying one gives the same scene whatever was set before.
`problem_from_params` turns such a set into the SI objects of this package
(`PlanningScene`, q_s, q_f in rad, the potential-field and PRM settings) and
refuses a start or goal in collision with a message naming it.

The presets (designed and checked in tests/arm/test_planning_claims.py):

- "disc on link 1 (a band in C-space)": a disc r = 0.05 m at (0.3, 0) m
  blocks link 1 for |theta_1| < asin(0.05 / 0.3) = 9.594 deg, whatever theta_2
  (claim 1); the default query then has to go round through +-180 deg.
- "trap: potential-field local minimum": the default disc at (0.45, 0.35) m
  (r = 0.08 m) and potential parameters, start (-30, 90) deg: the descent is
  driven into the disc's band and settles at (25.2, -60) deg, 94.8 deg from
  the goal, with |grad U| -> 0 (claim 3); PRM solves the same query.
- "narrow passage (PRM)": discs r = 0.06 m at (0.15, +-0.26) m (0.3 m from
  the base at +-60 deg: two bands) and a disc r = 0.1 m at (0.65, 0) m
  (reached by link 2 only: a diagonal streak across the corridor between the
  bands); from (0, 90) deg to (0, -90) deg the only way leads over the folded
  arm (theta_2 = 180 deg) through two gaps between the bands and the curved
  C-obstacles of link 2. The two pockets are about 50 deg across; shrinking
  Q_free by 18 deg (Chebyshev) separates them. Over seeds 0..19 PRM
  succeeds 20/20 at N = 1000 and 4/20 at N = 50 (claim 4).
- "wrap-around (torus)": no obstacle, (170, 0) -> (-170, 0) deg: 20 deg with
  the torus metric, 340 deg with the flat one (claim 2).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.geometry import Box, Disc, Obstacle
from app.arm.planning.potential import PotentialField
from app.arm.planning.scene import PlanningScene

__all__ = ["DEFAULTS", "PRESETS", "TRIANGLE", "PlanningProblem", "obstacles_from_params",
           "problem_from_params"]

#: LABS.md §4.4's parameter table: lab names, slider units.
DEFAULTS: dict[str, Any] = {
    "method": "PRM",
    "n_obs": 1,
    "shape1": "disc", "shape2": "disc", "shape3": "disc",
    "ox1": 0.45, "oy1": 0.35,
    "ox2": -0.4, "oy2": 0.5,
    "ox3": 0.0, "oy3": -0.6,
    "size1": 0.08, "size2": 0.08, "size3": 0.08,
    "qs1": -60.0, "qs2": 90.0,
    "qg1": 120.0, "qg2": -60.0,
    "zeta": 1.0,        # 1/rad^2
    "d_star": 60.0,     # deg
    "eta": 0.001,       # m^2
    "rho0": 0.1,        # m
    "alpha": 1.0,       # deg
    "N": 300,
    "k": 8,
    "eps": 45.0,        # deg
    "res": 1.0,         # deg
    "seed": 1,
    "metric": "torus",
    "tf": 1.0,          # s per segment
}

_CHANGES: dict[str, dict[str, Any]] = {
    "disc on link 1 (a band in C-space)": {
        "n_obs": 1, "shape1": "disc", "ox1": 0.3, "oy1": 0.0, "size1": 0.05,
    },
    "trap: potential-field local minimum": {
        "method": "potential", "qs1": -30.0,
    },
    "narrow passage (PRM)": {
        "n_obs": 3, "shape1": "disc", "shape2": "disc", "shape3": "disc",
        "ox1": 0.15, "oy1": 0.26, "size1": 0.06,
        "ox2": 0.15, "oy2": -0.26, "size2": 0.06,
        "ox3": 0.65, "oy3": 0.0, "size3": 0.1,
        "qs1": 0.0, "qs2": 90.0, "qg1": 0.0, "qg2": -90.0,
    },
    "wrap-around (torus)": {
        "n_obs": 0, "qs1": 170.0, "qs2": 0.0, "qg1": -170.0, "qg2": 0.0, "metric": "torus",
    },
}

#: every preset as a complete parameter set
PRESETS: dict[str, dict[str, Any]] = {name: {**DEFAULTS, **ch} for name, ch in _CHANGES.items()}

#: the translating-triangle mode (seed 001 §4.1.2): A_0 relative to its reference
#: point and the rectangle O, in m (the seed's figure has no numbers; chosen).
TRIANGLE: dict[str, Any] = {
    "triangle": [[0.0, 0.0], [0.2, 0.0], [0.08, 0.15]],
    "rect_centre": [0.5, 0.3],
    "rect_half": [0.15, 0.1],
}

MAX_OBSTACLES = 3


def _get(params: Mapping[str, Any], name: str) -> Any:
    try:
        return params[name]
    except KeyError:
        raise ValueError(f"parameter {name!r} is missing") from None


def _number(params: Mapping[str, Any], name: str) -> float:
    v = _get(params, name)
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating) \
            or not np.isfinite(v):
        raise ValueError(f"parameter {name!r} must be a finite number, got {v!r}")
    return float(v)


def _integer(params: Mapping[str, Any], name: str, lo: int, hi: int) -> int:
    v = _get(params, name)
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or not lo <= v <= hi:
        raise ValueError(f"parameter {name!r} must be an int in {lo}..{hi}, got {v!r}")
    return int(v)


def obstacles_from_params(params: Mapping[str, Any]) -> tuple[Obstacle, ...]:
    """The first n_obs obstacles: shape<i> "disc" (radius size<i>) or "box" (half-width
    size<i>), centre (ox<i>, oy<i>) [m] in the arm plane.

    >>> obstacles_from_params(DEFAULTS)
    (Disc(centre=(0.45, 0.35), radius=0.08),)
    """
    out: list[Obstacle] = []
    for i in range(1, _integer(params, "n_obs", 0, MAX_OBSTACLES) + 1):
        shape = _get(params, f"shape{i}")
        c = (_number(params, f"ox{i}"), _number(params, f"oy{i}"))
        size = _number(params, f"size{i}")
        if size <= 0.0:
            raise ValueError(f"parameter 'size{i}' must be > 0 m, got {size!r}")
        if shape == "disc":
            out.append(Disc(c, size))
        elif shape == "box":
            out.append(Box(c, (size, size)))
        else:
            raise ValueError(f"parameter 'shape{i}' must be 'disc' or 'box', got {shape!r}")
    return tuple(out)


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """One planning query in SI units, built by `problem_from_params`.

    scene: the arm and its obstacles; q_s, q_f: (2,) start and goal [rad]
    (both collision-free); method: "potential" or "PRM".
    field_params: `PotentialField` keywords (zeta [1/rad^2], d_star [rad],
    eta [m^2], rho0 [m], metric); alpha: the descent step [rad].
    prm_params: `plan_prm` keywords (n, k, eps [rad], res [rad], metric, seed).
    tf: the time per path segment [s] for the time parametrisation.
    """

    scene: PlanningScene
    q_s: np.ndarray
    q_f: np.ndarray
    method: str
    field_params: dict[str, Any]
    alpha: float
    prm_params: dict[str, Any]
    tf: float

    def field(self) -> PotentialField:
        """The potential field U of this query (seed 001 §4.2.1)."""
        return PotentialField(self.scene, self.q_f, **self.field_params)


def problem_from_params(params: Mapping[str, Any], arm: Arm2R) -> PlanningProblem:
    """The lab's parameters (`DEFAULTS`' names and units) as a `PlanningProblem`.

    ``arm`` is the robot's `Arm2R` (e.g. ``Arm2R.from_robot(planar_2r.make())``).
    Raises ValueError naming a missing or bad parameter, and `CollisionError`
    naming the start q_s or the goal q_f if it is in collision.

    >>> p = problem_from_params(DEFAULTS, Arm2R(0.5, 0.4))
    >>> np.degrees(p.q_s).tolist(), p.method, p.prm_params["n"], round(p.alpha, 6)
    ([-60.0, 90.0], 'PRM', 300, 0.017453)
    """
    method = _get(params, "method")
    if method not in ("potential", "PRM"):
        raise ValueError(f"parameter 'method' must be 'potential' or 'PRM', got {method!r}")
    metric = _get(params, "metric")
    if metric not in ("torus", "flat"):
        raise ValueError(f"parameter 'metric' must be 'torus' or 'flat', got {metric!r}")
    scene = PlanningScene(arm, obstacles_from_params(params))
    q_s = np.radians([_number(params, "qs1"), _number(params, "qs2")])
    q_f = np.radians([_number(params, "qg1"), _number(params, "qg2")])
    scene.require_free(q_s, "start q_s")
    scene.require_free(q_f, "goal q_f")
    field_params = {"zeta": _number(params, "zeta"),
                    "d_star": float(np.radians(_number(params, "d_star"))),
                    "eta": _number(params, "eta"), "rho0": _number(params, "rho0"),
                    "metric": metric}
    prm_params = {"n": _integer(params, "N", 0, 20_000), "k": _integer(params, "k", 1, 20_000),
                  "eps": float(np.radians(_number(params, "eps"))),
                  "res": float(np.radians(_number(params, "res"))), "metric": metric,
                  "seed": _integer(params, "seed", 0, 2**31 - 1)}
    return PlanningProblem(scene, q_s, q_f, method, field_params,
                           float(np.radians(_number(params, "alpha"))), prm_params,
                           _number(params, "tf"))
