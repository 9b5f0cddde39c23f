"""Frames: rotations composed about current or fixed axes, rigid motions, free vs position vectors.

Seed 001 §2.1.1-2.1.3 (composition: current axis on the right, fixed axis on the left; the
examples with two to five rotations), §2.1.5 (homogeneous transformations, SE(3)), §3.1.2-3.1.4
(spin matrix S = Ṙ Rᵀ, relative angular velocities add); seed 000 §2.1-2.4 (free and position
vectors (2.6), (2.7), the inverse (2.8), compound transforms (2.9), (2.10)). The runtime is
`app.lab.frames_runtime.FramesRuntime`.

>>> rt = SPEC.build({**SPEC.defaults(), "steps": 3})
>>> rt.values()["formula"]
'R = Rz(α) Rx(θ) Rz(φ)'
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from app.lab.charts import joints_plot
from app.lab.frames_runtime import STEP_DEFAULTS, STEPS_MAX, FramesRuntime, step_params
from app.lab.spec import DEG, LabSpec, MatrixPanel, Param, Plot, Preset, Series, Signal

TEXT = r"""### Composing rotations, moving frames

**Current or fixed axis** (seed 001 §2.1.3). A turn about an axis of the *current* frame
multiplies from the right, a turn about an axis of the *fixed* frame $K_0$ from the left. The
seed's five turns — $\theta$ about $x_0$, $\varphi$ about the current $z_1$, $\alpha$ about the
fixed $z_0$, $\beta$ about the current $y_3$, $\delta$ about the fixed $x_0$ — give
$$R_5^0 = R_{x,\delta}\,R_{z,\alpha}\,R_{x,\theta}\,R_{z,\varphi}\,R_{y,\beta}$$
because a fixed-axis turn, seen from the current frame, is $A^1 = (R_1^0)^T A^0 R_1^0$.
Turns do not commute: $R_{y,\varphi} R_{z,\theta} \neq R_{z,\theta} R_{y,\varphi}$.

**Rigid motion** (seed 000 §2.4, seed 001 §2.1.5): $T$ holds the axes of $K_n$ and its origin
$p$ in $K_0$,
$$T = \begin{pmatrix} A & p \\ 0 & 1 \end{pmatrix}, \qquad
T^{-1} = \begin{pmatrix} A^T & -A^T p \\ 0 & 1 \end{pmatrix} \tag{2.8}$$
A **free vector** $a$ has the 4th component 0 and only turns, $a^{(0)} = T a^{(n)}$ (2.6); it
may be shifted in parallel (drawn at $o_n$ and at $P$). A **position vector** has the 4th
component 1 and also moves with $p$, $u_P^{(0)} = T u_P^{(n)}$ (2.7). Frames compound,
$$T_{0n} = T_{01}\,T_{12} \cdots T_{n-1,n} \tag{2.10b}$$
(here $K_k$ is drawn at $k/n$ of the way to $o_n$).

**Angular velocity** (seed 001 §3.1.4): $S = \dot R R^T$ is skew, $S = S(\omega)$, and the
relative angular velocities add,
$$\omega_{0n}^0 = \omega_{01}^0 + R_1^0\,\omega_{12}^1 + \dots + R_{n-1}^0\,\omega_{n-1,n}^{n-1}$$
with $R_{k-1}^0$ the product of the factors *left of* factor $k$ in $R$. With $\dot\theta \neq 0$
every angle turns at $\dot\theta$: the plot sets $\omega$ from $\dot R R^T$ against the sum.
"""

def _xyz(names: str, label: str, lim: float, values: tuple, group: str, doc: str) -> tuple:
    return tuple(Param(n, f"{label}{c}", "m", -lim, lim, 0.01, v, doc, group=group)
                 for n, c, v in zip(names.split(), "xyz", values, strict=True))


PARAMS = (Param("steps", "turns n", "", 1, STEPS_MAX, 1, 2, "number of turns (seed 001 "
                "§2.1.3: 2 to 5)", kind="int", route="rebuild", group="Sequence"),
          *(p for k, values in enumerate(STEP_DEFAULTS, 1) for p in step_params(k, *values)),
          *_xyz("px py pz", "o_n⁰ ", 1.0, (0.4, 0.2, 0.3), "Translation", "origin of K_n in K_0"),
          *_xyz("Px Py Pz", "Pⁿ ", 0.5, (0.1, 0.0, 0.0), "Point / vector", "point P in K_n"),
          *_xyz("ax ay az", "aⁿ ", 0.5, (0.0, 0.2, 0.0), "Point / vector", "free vector a in K_n"),
          Param("rate", "θ̇", "deg/s", -90.0, 90.0, 1.0, 0.0, "every angle turns at this rate",
                group="Motion"))


def _sig(name: str, unit: str, shape: tuple, doc: str, record: bool = True, **kw) -> Signal:
    return Signal(name, unit, shape, doc, name, record=record, **kw)  # False: state only


N1, TU, PU = STEPS_MAX + 1, ("", "", "", "m"), ("m", "m", "m", "")
SIGNALS = (
    _sig("q", "rad", (STEPS_MAX,), "step angles θ_k(t)", per_joint=True),
    _sig("qd", "rad/s", (STEPS_MAX,), "step angle rates", per_joint=True),
    _sig("R", "", (3, 3), "R_0_n, the composed rotation"),
    _sig("T", "", (4, 4), "T_0_n (2.5)", col_units=TU),
    _sig("T_inv", "", (4, 4), "T_0_n⁻¹ (2.8)", False, col_units=TU),
    _sig("frames", "", (N1, 4, 4), "T_0_k, k = 0..n", False, per_joint=True, col_units=TU),
    _sig("T_last", "", (4, 4), "T_{n-1,n}, the last step (2.10b)", False, col_units=TU),
    _sig("P0", "m", (3,), "P in K_0: u_P = T Pⁿ (2.7)"),
    _sig("a0", "m", (3,), "a in K_0: T aⁿ, w = 0 (2.6)"),
    _sig("Pa", "m", (N1, 8), "P and a (homogeneous) in each K_k", False, per_joint=True,
         col_units=PU + PU),
    _sig("axes", "", (STEPS_MAX, 3), "axis of each step in K_0 when made", False, per_joint=True),
    _sig("omega", "rad/s", (3,), "ω = vee(Ṙ Rᵀ), Ṙ by finite difference"),
    _sig("omega_sum", "rad/s", (3,), "Σ R_0_{k-1} ω_{k-1,k} (seed 001 §3.1.4)"),
    _sig("S", "rad/s", (3, 3), "spin matrix Ṙ Rᵀ", False),
    _sig("R_rev", "", (3, 3), "the same turns in the reverse order", False),
    _sig("order_gap", "", (), "‖R − R_rev‖_F: 0 only if the turns commute"),
    _sig("formula", "", (), "the product in the seed's order", False),
)

PLOTS = (Plot("omega", "ω from Ṙ Rᵀ (solid) and Σ relative (dashed)", "deg/s", (
    *(Series("omega", i, f"ω{c}") for i, c in enumerate("xyz")),
    *(Series("omega_sum", i, f"Σ{c}", True) for i, c in enumerate("xyz"))), DEG),
    joints_plot("q", "Step angles", "deg", "θ", STEPS_MAX, DEG))

FRAMES = ("x_n", "y_n", "z_n", "o_n")
PANELS = (
    MatrixPanel("R", "R = R_0_n", "R", ("x_0", "y_0", "z_0"), FRAMES[:3]),
    MatrixPanel("T", "T_0_n (2.5)", "T", cols=FRAMES, col_units=TU),
    MatrixPanel("T_inv", "T_0_n⁻¹ (2.8)", "T_inv", cols=("x_0", "y_0", "z_0", "o_0"), col_units=TU),
    MatrixPanel("Pa", "P and a in every frame (w = 1: position, 0: free)", "Pa",
                tuple(f"K{k}" for k in range(N1)), tuple(f"{v}_{c}" for v in "Pa" for c in "xyzw"),
                PU + PU),
    MatrixPanel("T_last", "T_{n−1,n}: the last step", "T_last", cols=FRAMES, col_units=TU))

_ORDER = {"axis1": "y", "angle1": 30.0, "axis2": "z", "angle2": 45.0}
PRESETS = (
    Preset("two rotations (seed 001 §2.1.3)", {"steps": 2}, "θ about x_0, then φ about the "
           "current z_1: both on the right, R = Rx(θ) Rz(φ)."),
    Preset("three rotations", {"steps": 3}, "α about the fixed z_0 multiplies from the left: "
           "R = Rz(α) Rx(θ) Rz(φ). Switch step 3 to current and see it jump to the right."),
    Preset("four rotations", {"steps": 4}, "β about the current y_3 goes on the right: "
           "R = Rz(α) Rx(θ) Rz(φ) Ry(β)."),
    Preset("five rotations", {"steps": 5}, "δ about the fixed x_0 goes on the left: "
           "R = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β); first row (−0.0180, −0.8839, 0.4674)."),
    Preset("five rotations, δ about x_1 (R̃_5)", {"steps": 5}, "The seed's variant turns δ about "
           "x_1 — but step 1 turns about x_0, so x_1 = x_0: R̃_5 = R_5 for any angles."),
    Preset("order matters (y 30°, z 45°)", {"steps": 2, **_ORDER}, "R = Ry(30°) Rz(45°); R_rev "
           "= Rz(45°) Ry(30°) differs by ‖R − R_rev‖ = 0.5575. Make step 2 fixed: R becomes "
           "Rz Ry, the same as z first and then y about the current y_1."),
    Preset("seed 000 Fig. 2.5 compound", {"steps": 3, "axis1": "z", "angle1": 30.0, "axis2": "y",
           "angle2": -40.0, "axis3": "x", "angle3": 60.0, "about3": "current", "px": 0.6},
           "Three frames, each turned and shifted from the one before: T_0_3 = T_0_2 T_2_3 "
           "(2.9); compare T_0_n with the frames K_1, K_2, K_3."),
    Preset("free vs position vector", {"steps": 1, "angle1": 0.0}, "A pure translation: a keeps "
           "its coordinates in every frame (w = 0), P shifts by o_n (w = 1). Now turn θ."),
    Preset("angular velocity of five turns", {"steps": 5, "rate": 30.0}, "Every angle turns at "
           "30°/s: ω from Ṙ Rᵀ (solid) lies on the sum of the relative rates (dashed)."),
)

def build(params: Mapping[str, Any]) -> FramesRuntime:
    """The running page: the sequence, the rigid motion and the animation."""
    return FramesRuntime(params)


SPEC = LabSpec(
    id="frames", title="Frames and composed rotations",
    section="Seed 000 §2.1-2.4; seed 001 §2.1, §3.1",
    summary="Turn about current or fixed axes, move frames, and watch ω add up.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, panels=PANELS, presets=PRESETS,
    build=build, n_max=STEPS_MAX,
    tasks=("Step through the rotation presets: where does each new factor go?",
           "Switch a step between current and fixed: watch its factor change ends.",
           "Set θ to 0 and compare a and P in K_0 and K_n (the P and a panel).",
           "Give θ̇ a value: does ω from Ṙ Rᵀ lie on the sum of the relative rates?",
           "Order matters: swap the two turns of the preset and read ‖R − R_rev‖."),
)
