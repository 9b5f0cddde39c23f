"""Inverse kinematics: every closed-form solution of a target, and CLIK converging to one.

Seed 001 §1.4.2 (the planar elbow by the cosine theorem, elbow up and down), §2.3.1
(multiple solutions, jumps when a solver switches), §2.3.2 (kinematic decoupling:
wrist centre, θ1..θ3, R_6^3 as ZYZ angles; the printed atan2 order corrected),
§3.3.1 (pseudo-inverse and null space), §3.3.2 (CLIK q' = J⁻¹(Ẋ_d + K e), ė + K e = 0,
the drift without K e); seed 000 §3.5.1 (Fig. 3.10-3.11: several solutions, the wrist
singularity's infinitely many (q4, q6)). The student drags the target frame; the
analytic method shows all solutions as ghost arms, CLIK runs in time at Δt.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.values()["n_solutions"], rt.values()["n_valid"]
(8.0, 2.0)
"""

from __future__ import annotations

import numpy as np

from app.arm.dh import fkine
from app.lab.charts import curve_marker_plot, joints_plot
from app.lab.ik_params import BRANCHES, SIGNALS, choice, clik_params, path_params, robot_param
from app.lab.ik_runtime import IKRuntime
from app.lab.spec import DEG, Action, LabSpec, MatrixPanel, Plot, Preset, Series
from app.lab.target import target_params, target_values
from app.robots import shared

TEXT = r"""### Inverse kinematics: closed forms, all solutions, CLIK

**Planar elbow** (seed 001 §1.4.2), by the cosine theorem:
$$\cos\theta_2 = \frac{x^2 + y^2 - a_1^2 - a_2^2}{2 a_1 a_2} =: D, \qquad
\theta_2 = \operatorname{atan2}\left(\pm\sqrt{1 - D^2},\, D\right)$$
$$\theta_1 = \operatorname{atan2}(y, x) - \operatorname{atan2}(a_2 \sin\theta_2,\,
a_1 + a_2 \cos\theta_2)$$
two solutions (elbow up and down) for $|a_1 - a_2| < r < a_1 + a_2$, none outside.
**TR robot** (seed 000 (A2)): $\cos q_2 = -x/L$, $q_1 = z - L \sin q_2$ (tool ahead/behind).

**Kinematic decoupling** (§2.3.2): the wrist centre $o_c = o - d_6 R\, e_z$ fixes
$\theta_1, \theta_2, \theta_3$, then $R_6^3 = (R_3^0)^T R$ gives $\theta_4, \theta_5,
\theta_6$ as ZYZ angles: shoulder front/back, elbow up/down, wrist noflip/flip make
**8 solutions** (ghost arms, the one in use highlighted). The seed prints
$\theta_1 = \operatorname{atan2}(x_c, y_c)$ in Spong's argument order; with the
$\operatorname{atan2}(y, x)$ of §2.1.4 it is $\theta_1 = \operatorname{atan2}(y_c, x_c)$.
At $\theta_5 = 0$ (seed 000 Fig. 3.11) only $\theta_4 + \theta_6$ is defined:
$(\theta_4 + \delta, \theta_6 - \delta)$ reach the same $T_d$ for every $\delta$.

**CLIK** (§3.3.2): integrate
$$\dot q = J^{-1}(q)\left(\dot X_d + K e\right), \quad e = X_d - f(q)
\quad\Rightarrow\quad \dot e + K e = 0$$
so $\|e(t)\| = \|e_0\| e^{-Kt}$ (dashed); with $K = 0$ the integration errors accumulate
and $e$ drifts. Here $e = (p_d - p,\ \vartheta k)$ with $\vartheta k$ the angle-axis of
$R_d R^T$ and the geometric $J$: the same law without Euler-angle singularities. The
page steps $q_{k+1} = q_k + \Delta t\, \dot q_k$ (stable for $K \Delta t < 2$) or the
midpoint rule. Near a singularity $J^{-1}$ becomes damped least squares,
$$\dot q = J^T (J J^T + \lambda^2 I)^{-1} u, \qquad
\lambda^2 = \lambda_{\max}^2 \left(1 - (\sigma_{\min}/\varepsilon)^2\right),
\ \varepsilon = 0.05$$
and a redundant task adds the null space of §3.3.1,
$\dot q = J^+ u + (I - J^+ J)\, k_0 \nabla w(q)$: the joints move, the TCP does not.
"""

ROBOT = shared("articulated-6r")
READY = target_values(fkine(ROBOT, ROBOT.pose("ready")))
TARGETS = {"articulated-6r": READY, "planar-2r": {"x": 0.6, "y": 0.3},
           "planar-3r": {"x": 0.6, "y": 0.4, "A": 20.0}, "rrt": {"x": 0.5, "z": -0.5},
           "cylindrical-3": {"x": -0.8, "z": 0.3}, "tr-robot": {"x": -0.3, "z": 0.2}}
CLIK = tuple(p.name for p in clik_params())


def _pose(q_deg) -> dict[str, float]:
    return target_values(fkine(ROBOT, np.radians(q_deg)))


PARAMS = (
    robot_param(TARGETS, "articulated-6r"),
    choice("method", "method", ("analytic", "CLIK"), "closed form (§1.4.2, §2.3.2) or "
            "closed-loop IK (§3.3.2)", "Solver", "rebuild", hides={"analytic": CLIK,
                                                                   "CLIK": ("branch",)}),
    choice("branch", "branch", BRANCHES, "the solution in use; nearest: within the joint "
            "ranges, nearest the q in use", "Solver", "scenario"),
    *target_params(READY),
    *path_params(),
    *clik_params(),
)

PLOTS = (
    Plot("error", "Task error and ‖e₀‖ e^(−Kt), in decades", "", (
        Series("e_norm", None, "‖e‖"), Series("e_model", None, "‖e₀‖ e^(−Kt)", True),
        Series("e_pos", None, "‖e_pos‖ [m]"), Series("e_rot", None, "‖e_rot‖ [rad]")),
         log=True),
    Plot("damping", "σ_min and λ", "", (Series("sigma_min", None, "σ_min"),
                                        Series("lam", None, "λ"))),
    joints_plot("q", "Joints q(t)", "deg", "q", scale=DEG),
    Plot("null", "Null-space objective w(q)", "", (Series("w", None, "w"),)),
    curve_marker_plot("law", "Damping law λ(σ_min)", ("σ_min", ""), ("λ", ""), "damping",
                      ("sigma_min", "lam")),
)

PRESETS = (
    Preset("seed 001 §1.4.2: planar elbow to (0.6, 0.3) m", {"robot": "planar-2r"},
           "D = 0.1, θ2 = ±84.26°: up (62.96°, −84.26°) and down (−9.83°, 84.26°)."),
    Preset("all 8 solutions (6R, ready)", {}, "Eight ghosts reach T_d; only ready and its wrist "
           "flip (20, 60, −100, −150, 50, −170)° lie within the joint ranges."),
    Preset("wrist singularity θ5 = 0", _pose((0, 90, -90, 0, 0, 90)), "Axes 4 and 6 in "
           "line: the extra ghosts (θ4 ± 30°, θ6 ∓ 30°) reach the same T_d."),
    Preset("shoulder singularity", _pose((0, 150, -120, 0, 60, 0)), "The wrist "
           "centre on z_0: θ1 is free, four solutions flagged 'shoulder'."),
    Preset("unreachable target", {"x": 1.2, "y": 1.2, "z": 1.2}, "Beyond the reach: no "
           "solution, the arm stays and the status says why."),
    Preset("CLIK K = 5", {"method": "CLIK"}, "From home to the ready target: ‖e‖ follows the "
           "dashed ‖e₀‖ e^(−5t), 37 % of ‖e₀‖ at t = 0.2 s."),
    Preset("TR robot: CLIK in x-z", {"robot": "tr-robot", "method": "CLIK"},
           "Its task has 2 rows (x, z): ‖e‖ falls as e^(−5t)."),
    Preset("CLIK without feedback (K = 0): drift", {"method": "CLIK", "K": 0.0, "path": "circle",
           "start": "on target"}, "Feed-forward only: the Euler errors add up, ‖e‖ grows "
           "about linearly; with K = 5 it stays below 0.1 mm."),
    Preset("null space: elbow moves, TCP stays", {"method": "CLIK", "orientation": False,
           "k0": 5.0, "start": "on target", "integrator": "midpoint"}, "Position task, 3 free "
           "joints: they turn towards mid-range, ‖v_TCP‖ < 1e-9 m/s."),
    Preset("CLIK through the shoulder singularity", {"method": "CLIK", "path": "through "
           "singularity", "period": 8.0, "start": "on target"}, "σ_min → 0 at t = 2 s: λ rises "
           "to λ_max, trading a tracking error for smaller joint rates; try λ_max = 0."),
    Preset("planar-3r: self-motion", {"robot": "planar-3r", "x": 0.25, "y": -0.1, "k0": 10.0,
           "objective": "manipulability", "start": "on target"}, "Three joints, a tip in "
           "the plane: the elbow swings towards more manipulability, the tip stays."),
)

SPEC = LabSpec(
    id="inverse-kinematics", title="Inverse kinematics", section="Seed 001 §1.4.2, §2.3, "
    "§3.3; seed 000 §3.5.1", summary="Drag a target: all closed-form solutions as ghosts, "
    "or CLIK converging at e^(−Kt).", text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS,
    build=lambda params: IKRuntime(params), presets=PRESETS,
    actions=(Action("solve", "solve", "solve again from the start pose"),
             Action("next_branch", "next branch", "the next closed-form solution"),
             Action("random_target", "random reachable target", "T_0_n of a random q")),
    panels=(MatrixPanel("solutions", "Closed-form solutions [deg] (✗: out of range)",
                        "solutions", tuple(map(str, range(1, 9))), tuple(f"q{i}" for i in "123456"),
                        ("deg",) * 6, (DEG,) * 6),),
    tasks=("Drag the target: when does 'nearest' make the arm jump to another branch?",
           "Step 'next branch' through the 8 solutions: which two respect the joint ranges?",
           "Planar elbow: move the target inside r = 0.185 m. Why 'outside joint range'?",
           "CLIK on the circle: K = 0 drifts, K = 5 holds. Then raise Δt until K Δt > 2.",
           "Null space: k₀ = 5 with the position-only task; the elbow moves, the TCP stays."),
)
