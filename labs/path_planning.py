"""Path planning: configuration space, potential fields and PRM, then the path on the plant.

Seed 001 §4.1 (T², W, O_i, A(q), QO, Q_free; the elbow's reachable annulus, §1.3), §4.2
(γ: [0, 1] → Q_free), §4.2.1 (U = U_att + Σ U_rep, terms from Spong et al., the seeds' source:
LABS.md §6), §4.2.2 (PRM), §4.3.1 (path to trajectory), §6.3.1 (computed torque runs it).
Maths: `app.arm.planning`; the planner runs off the loop (`app.lab.planning_runtime`).
"""

from __future__ import annotations

from app.arm.planning import DEFAULTS, PRESETS
from app.lab.planning import EXTENT, cspace_overlays, cspace_path_plot, profile_plot
from app.lab.planning_runtime import PRODUCT_SIGNALS, PathPlanningRuntime
from app.lab.spec import DEG, Action, ImagePanel, LabSpec, Param, Plot, Preset, Series, Signal

TEXT = r"""### Configuration space (seed 001 §4.1)

The planar elbow's configuration $q = (\theta_1, \theta_2)$ lives on the torus
$Q = \mathbb{S}^1 \times \mathbb{S}^1 = \mathbb{T}^2$: the square $[-180°, 180°)^2$ with opposite
edges glued. With $A(q)$ the arm (its two links as segments) and $O_i$ the obstacles,
$$\mathcal{QO} = \{q \in Q : A(q) \cap O_i \neq \emptyset\}, \qquad
Q_{free} = Q \setminus \mathcal{QO}$$
(shaded in the C-space image). A disc of radius $r$ at distance $c$ from the base on $x_0$
blocks link 1 for $|\theta_1| < \arcsin(r/c)$, whatever $\theta_2$: a band. A path is
$\gamma: [0, 1] \to Q_{free}$ with $\gamma(0) = q_s$, $\gamma(1) = q_f$ (§4.2).

### Potential field (§4.2.1)

$$U(q) = U_{att}(q) + \sum_{i=1}^{N} U_{rep}^{(i)}(q)$$
The seed gives only this sum; the terms follow Spong, Hutchinson & Vidyasagar, the seeds'
source: with $d = \|q - q_f\|$ (wrapped on the torus) and $\rho_i(q)$ the arm-obstacle distance,
$$U_{att} = \begin{cases} \tfrac12 \zeta d^2 & d \le d^* \\ d^* \zeta d - \tfrac12 \zeta d^{*2}
& d > d^* \end{cases} \qquad U_{rep}^{(i)} = \begin{cases} \tfrac12 \eta
\left(\frac{1}{\rho_i} - \frac{1}{\rho_0}\right)^2 & \rho_i \le \rho_0 \\ 0 & \rho_i > \rho_0
\end{cases}$$
and the particle descends, $q_{k+1} = q_k - \alpha_k \nabla U / \|\nabla U\|$ ($\alpha_k \le
\alpha$, halved until $U$ drops). Where $\nabla U = 0$ away from $q_f$ it is trapped: a
**local minimum**, the reason for sampling planners.

### Probabilistic road map (§4.2.2)

Sample $N$ configurations, drop those in $\mathcal{QO}$, join each to its $k$ nearest within
$\varepsilon$ (distance $d(\cdot)$: torus or flat) by straight lines checked every
"resolution", connect $q_s$, $q_f$ and search (Dijkstra). On the torus a path may leave the
square at $\pm 180°$ and come back opposite.

### Executing it (§4.3.1)

The via points $q_s, q_1, \dots, q_f$, $t_f$ apart and at rest at each (cubics, so each piece
stays on its checked line), drive computed torque on the MuJoCo arm, $\tau = \tilde M(q)(\ddot
q_d + K_d \dot e + K_p e) + \tilde b(q, \dot q)$ with both error poles at $-20$ 1/s
(§6.3.1). The planner ignores the catalogue's $|\theta_2| \le 160°$ (the presets use the
whole torus; the plant has no limit either): the reach is $0.1 \le r \le 0.9$ m, or $0.185$ m
inward under the limit (grey circles).
"""

OBSTACLES = tuple(p for i in (1, 2, 3) for p in (
    Param(f"shape{i}", f"O{i}", "", 0, 0, 0, "disc", kind="choice", options=("disc", "box"),
          group="Obstacles", route="scenario", doc="a disc (radius) or an upright square"),
    Param(f"ox{i}", f"x_0 of O{i}", "m", -1.0, 1.0, 0.01, DEFAULTS[f"ox{i}"],
          group="Obstacles", route="scenario", doc="centre in the arm plane"),
    Param(f"oy{i}", f"y_0 of O{i}", "m", -1.0, 1.0, 0.01, DEFAULTS[f"oy{i}"],
          group="Obstacles", route="scenario", doc="centre in the arm plane (y_0 up)"),
    Param(f"size{i}", f"r of O{i}", "m", 0.02, 0.4, 0.01, DEFAULTS[f"size{i}"],
          group="Obstacles", route="scenario", doc="radius, or half the width of a box")))
PRM_ONLY, POTENTIAL_ONLY = ("N", "k", "eps", "res", "seed"), ("alpha",)
ROWS = (  # name, label, unit, min, max, step, group, doc
    ("qs1", "θ₁ of q_s", "deg", -180, 180, 1, "Query", "start, joint 1"),
    ("qs2", "θ₂ of q_s", "deg", -180, 180, 1, "Query", "start, joint 2"),
    ("qg1", "θ₁ of q_f", "deg", -180, 180, 1, "Query", "goal, joint 1"),
    ("qg2", "θ₂ of q_f", "deg", -180, 180, 1, "Query", "goal, joint 2"),
    ("zeta", "ζ", "1/rad²", 0.1, 10, 0.1, "Potential", "attractive gain of U_att"),
    ("d_star", "d*", "deg", 10, 180, 1, "Potential", "U_att parabolic within, conic beyond"),
    ("eta", "η", "m²", 0, 0.01, 0.0001, "Potential", "repulsive gain of U_rep"),
    ("rho0", "ρ₀", "m", 0.01, 0.3, 0.01, "Potential", "obstacles repel within this distance"),
    ("alpha", "α", "deg", 0.1, 5, 0.1, "Potential", "largest descent step"),
    ("N", "N", "", 20, 2000, 10, "PRM", "collision-free samples"),
    ("k", "k", "", 1, 30, 1, "PRM", "neighbours tried per sample"),
    ("eps", "ε", "deg", 5, 180, 1, "PRM", "longest edge"),
    ("res", "resolution", "deg", 0.25, 5, 0.25, "PRM", "edges checked every res"),
    ("seed", "seed", "", 0, 999, 1, "PRM", "of the random samples"),
    ("tf", "t_f", "s", 0.2, 5, 0.1, "Execute", "time per path segment"))
PARAMS = (
    Param("method", "method", "", 0, 0, 0, "PRM", kind="choice", options=("potential", "PRM"),
          group="Planner", route="scenario", doc="gradient descent on U (§4.2.1) or PRM (§4.2.2)",
          hides={"potential": PRM_ONLY, "PRM": POTENTIAL_ONLY}),
    Param("n_obs", "obstacles", "", 0, 3, 1, 1, kind="int", group="Obstacles",
          route="scenario", doc="how many of O1..O3"), *OBSTACLES,
    *(Param(n, lb, u, lo, hi, st, DEFAULTS[n], doc, "int" if n in ("N", "k", "seed")
            else "float", group=g, route="scenario") for n, lb, u, lo, hi, st, g, doc in ROWS),
    Param("metric", "d(·)", "", 0, 0, 0, "torus", kind="choice", options=("torus", "flat"),
          group="Planner", route="scenario", doc="torus: through ±180°; flat: the square"))
SIGNALS = (
    *(Signal(n, u, (2,), d, lb) for n, u, d, lb in (
        ("q", "rad", "joint angles of the plant", "q"), ("qd", "rad/s", "joint rates", "q̇"),
        ("q_d", "rad", "the executed trajectory", "q_d"), ("e", "rad", "q_d − q", "e"))),
    Signal("U", "", (), "U at the arm's q", "U"), Signal("rho", "m", (), "clearance ρ(q)", "ρ"),
    Signal("grad_norm", "1/rad", (), "‖∇U‖ at q", "‖∇U‖"),
    Signal("success", "", (), "the plan reaches q_f"), Signal("path_length", "rad", (), "in d(·)"),
    Signal("planning", "", (), "1 while the planner works"),
    Signal("T_exec", "s", (), "how long executing the plan takes"),
    *PRODUCT_SIGNALS)


class PathPlanning(PathPlanningRuntime):
    """Planner off the loop, plant run by computed torque (`app.lab.planning_runtime`)."""

    pole = -20.0  # [1/s] both error poles of e'' + K_d e' + K_p e = 0


PLOTS = (
    cspace_path_plot(),
    profile_plot(1, "U", ""), profile_plot(2, "ρ", "m"), profile_plot(3, "‖∇U‖", "1/rad"),
    Plot("e", "Tracking error e = q_d − q", "deg", tuple(Series("e", i, f"e{i + 1}")
                                                          for i in (0, 1)), DEG))
PANELS = (ImagePanel("cspace", "C-space θ₁ → θ₂ ↑: QO shaded", "qo_grid", EXTENT, "occupancy",
                     cspace_overlays(), 4.0),
          ImagePanel("heat", "U(q), log scale, QO brightest", "U_map", EXTENT, "heat",
                     cspace_overlays(), 4.0))
TEXTS = {
    "disc on link 1 (a band in C-space)": "The disc at (0.3, 0) m, r = 0.05 m, is a band "
    "|θ₁| < asin(1/6) = 9.59° for every θ₂ (link 2 joins in at |θ₂| ≥ 135.6°): the path "
    "goes round through ±180°.",
    "trap: potential-field local minimum": "The descent stops 95° from q_f where ∇U = 0: a "
    "local-minimum event. Switch the method to PRM: it solves the same query.",
    "narrow passage (PRM)": "Two discs near the base and one far out leave a passage over "
    "the folded arm: N = 50 often fails, N = 1000 finds it. Try seeds with Resample.",
    "wrap-around (torus)": "From 170° to −170°: 20° through ±180° on the torus, 340° flat."}
SPEC = LabSpec(
    id="path-planning", title="Path planning", section="Seed 001 §4.1-4.3",
    summary="Obstacles become shapes in C-space; a potential field gets trapped, PRM finds "
            "the way, the arm drives it.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, panels=PANELS,
    build=PathPlanning,
    actions=(Action("plan", "Plan", "plan again, the arm back at q_s"),
             Action("resample", "Resample", "next seed: a new roadmap"),
             Action("execute", "Execute", "run the path on the plant by computed torque")),
    presets=tuple(Preset(name, {k: v for k, v in values.items() if v != DEFAULTS[k]},
                         TEXTS[name]) for name, values in PRESETS.items()),
    tasks=("Drag O1 over link 1's band: watch QO in the C-space image change.",
           "Trap preset: where is ∇U = 0? Switch to PRM and execute.",
           "Narrow passage: lower N until PRM fails; Resample a few seeds.",
           "Wrap-around: compare d(·) torus and flat.",
           "Execute with t_f = 0.3 s: how large does the tracking error get?"),
    n_max=2,
)
