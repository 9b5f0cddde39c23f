"""Euler angles: three numbers make an orientation, R gives them back, their rates turn it.

Seed 000 §2.4-2.5 (A, B, C, eqs. (2.11)-(2.14)), seed 001 §2.1.4 (ZYZ, RPY, angle-axis),
§3.1.4, §3.2.5 (ω = B(α) α̇); maths in app.arm.orientation, scene in app.lab.rotation_view.

>>> SPEC.build(SPEC.defaults()).values()["angles"].round(9).tolist()
[30.0, 20.0, 10.0]
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm import orientation
from app.lab.rotation_view import RotationView
from app.lab.runtime import KinematicRuntime
from app.lab.spec import DEG, LabSpec, MatrixPanel, Param, Plot, Preset, SceneNode, Series, Signal

TEXT = r"""### Orientation by three numbers

**Seed 000, Z-Y-X Euler angles $A, B, C$** (§2.5). Turn $K_R$ about $z_R$ by $A$ (→ $K'$),
then about $y'$ by $B$ — *in the negative $y'$ direction* — (→ $K''$, $x'' = x_W$), then
about $x''$ by $C$ (→ $K_W$). Turns about the current axes multiply from the right:
$$R = R_z(A)\,R_y(-B)\,R_x(C) \tag{2.12}$$
$$A = \operatorname{atan2}(l_y, l_x), \quad B = \arcsin l_z, \quad
C = \operatorname{atan2}(m_z, n_z) \tag{2.14}$$
($l, m, n$: the columns of $R$). Seed 000 prints the factors with $R_y$ twice and the product
as ${}^1A\,{}^2A\,{}^0A$: the third factor is $R_x(C)$, the product (2.12), first turn leftmost.

**Seed 001** (§2.1.4): ZYZ $R = R_z(\phi)\,R_y(\theta)\,R_z(\psi)$; roll-pitch-yaw
$R = R_z(\phi)\,R_y(\theta)\,R_x(\psi)$ (seed 000's $A, B, C$ are $\phi, -\theta, \psi$).
**Angle-axis**: a turn by $\theta$ about $k$, $\alpha = \operatorname{atan2}(k_y, k_x)$,
$\beta = \operatorname{atan2}(\sqrt{k_x^2 + k_y^2}, k_z)$, $K'' = \bar R$ has $z'' = k$:
$$R_{k,\theta} = \bar R\, R_{z,\theta}\, \bar R^{-1}, \quad \bar R = R_{z,\alpha} R_{y,\beta}$$
(Rodrigues: $k k^T + \cos\theta\,(I - k k^T) + \sin\theta\, S(k)$); back from $R$:
$\cos\theta = (\operatorname{tr} R - 1)/2$, $S(k) = (R - R^T)/(2 \sin\theta)$ — no axis at
$\theta = 0$, $k$ and $-k$ alike at $\theta = 180°$.

**Angle rates** (§3.1.4, §3.2.5). Moving the angles at $\dot\alpha$ spins $K_W$:
$$\dot R\, R^T = S(\omega), \qquad \omega = B(\alpha)\,\dot\alpha$$
column $i$ of $B$ is the axis of turn $i$ (thin arrows: its share of $\omega$). ZYZ:
$B = \begin{pmatrix} 0 & -s_\phi & c_\phi s_\theta \\ 0 & c_\phi & s_\phi s_\theta \\ 1 & 0 &
c_\theta \end{pmatrix}$, $\det B = -\sin\theta$; $A, B, C$: axes $z_R, -y', x''$,
$\det B = \cos B$; angle-axis: $\det B = -2 \sin\beta\,(1 - \cos\theta)$. Where $\det B = 0$
(gimbal lock) the turning axes lie in one plane: no rates make $\omega$ along its normal
(dashed arrow), and the inverse map keeps only a sum or difference of two angles.
"""

ANGLES, RATES = ("A", "B", "C"), ("A_dot", "B_dot", "C_dot")
SYMBOLS = ("A | φ | α", "B | θ | β", "C | ψ | θ")
PARAMS = (
    Param("convention", "Convention", "", 0, 0, 0, "abc", kind="choice",
          options=orientation.CONVENTIONS, group="Angles", doc="abc: seed 000 Z-Y-X (2.12); "
          "zyz, rpy: seed 001 ZYZ, roll-pitch-yaw; axis-angle: seed 001, axis k (α, β), θ"),
    *(Param(name, label, "deg", -180.0, 180.0, 1.0, default, doc, group="Angles")
      for name, label, default, doc in zip(ANGLES, SYMBOLS, (30.0, 20.0, 10.0), (
          "first: A (seed 000), φ (ZYZ, yaw of RPY), α = atan2(k_y, k_x) of the axis",
          "second: B about −y′ (seed 000), θ (ZYZ, pitch of RPY), β of the axis from z",
          "third: C about x″ (seed 000), ψ (ZYZ), roll ψ about x (RPY), θ about k"), strict=True)),
    *(Param(name, label.replace(" | ", "̇ | ") + "̇", "deg/s", -90.0, 90.0, 1.0, default,
            "rate of the angle above: ω = B(α) α̇ (seed 001 §3.2.5)", group="Angle rates")
      for name, label, default in zip(RATES, SYMBOLS, (20.0, 10.0, 20.0), strict=True)),
)
SIGNALS = (
    Signal("R", "", (3, 3), "rotation matrix of K_W in K_R, (2.12)", "R"),
    Signal("angles", "deg", (3,), "angles recovered from R, (2.14); first solution", "angles"),
    Signal("angles_alt", "deg", (3,), "the second solution of the inverse map", "angles′"),
    Signal("singular", "", (), "1 where the inverse map is singular (gimbal lock)", "singular"),
    Signal("R_R_1", "", (3, 3), "orientation of K′ in K_R after the first turn", "K′"),
    Signal("R_R_2", "", (3, 3), "orientation of K″ in K_R after the second turn", "K″"),
    Signal("omega", "rad/s", (3,), "angular velocity of K_W in K_R, ω = B(α) α̇", "ω"),
    Signal("B", "", (3, 3), "ω = B(α) α̇: column i is the axis of turn i in K_R", "B"),
    Signal("det_B", "", (), "det B(α): 0 where the rates cannot make every ω", "det B"),
    Signal("S", "rad/s", (3, 3), "spin Ṙ Rᵀ = S(ω), Ṙ by the product rule", "S"),
    Signal("lost", "", (3,), "unit ω direction the angle rates serve worst", "lost"),
)
PLOTS = (
    Plot("angles", "Recovered angles", "deg", tuple(
        Series("angles", i, label) for i, label in enumerate(SYMBOLS))),
    Plot("omega", "Angular velocity ω", "deg/s", tuple(
        Series("omega", i, f"ω_{c}") for i, c in enumerate("xyz")), scale=DEG),
    Plot("det_B", "det B and singular", "", (Series("det_B", None, "det B"),
                                            Series("singular", None, "singular", True))),
)
XYZ = ("x_R", "y_R", "z_R")
PANELS = (MatrixPanel("R", "R: the axes of K_W in K_R, (2.12)", "R", XYZ, ("x_W", "y_W", "z_W")),
          MatrixPanel("B", "B(α): ω = B α̇", "B", ("ω_x", "ω_y", "ω_z"), SYMBOLS),
          MatrixPanel("S", "S = Ṙ Rᵀ = S(ω) [deg/s]", "S", XYZ, XYZ, col_scale=(DEG,) * 3))


class EulerRuntime(KinematicRuntime):
    """R, the recovered angles and ω as pure functions of the sliders (app.arm.orientation)."""

    view = RotationView()

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        conv = params["convention"]
        angles, rates = (np.radians([params[k] for k in keys]) for keys in (ANGLES, RATES))
        R, F = orientation.rotation(conv, angles), orientation.frames(conv, angles)
        first, r = orientation.angles_from_matrix(conv, R), orientation.rates(conv, angles, rates)
        second = orientation.angles_from_matrix(conv, R, branch=-1)
        return {"q": angles, "qd": rates, "R": R, "angles": np.degrees(first.angles),
                "angles_alt": np.degrees(second.angles), "singular": float(first.singular),
                "R_R_1": F.R_R_1, "R_R_2": F.R_R_2, "omega": r.omega, "B": r.B, "det_B": r.det_B,
                "S": orientation.rotation_rate(conv, angles, rates) @ R.T, "lost": r.lost}

    def commit(self) -> None:
        conv, q, qd = self.params["convention"], self._values["q"], self._values["qd"]
        self._poses = self.view.poses(orientation.frames(conv, q), orientation.rates(conv, q, qd))

    def singular_message(self) -> str:
        return orientation.angles_from_matrix(self.params["convention"], self._values["R"]).message

    def scene_nodes(self) -> list[SceneNode]:
        return self.view.nodes()

    def scene_poses(self) -> dict[str, np.ndarray]:
        return self._poses


SPEC = LabSpec(
    id="euler-angles", title="Euler angles", section="Seed 000 §2.4-2.5; seed 001 §2.1.4, §3.2.5",
    summary="Three numbers make an orientation; get them back from R, turn it with their rates, "
    "see gimbal lock.", text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, panels=PANELS,
    build=EulerRuntime,
    presets=(
        Preset("gimbal lock (B = 90°)", {"B": 90.0}, "x_W along z_R: A and C turn about one axis, "
               "only A + C is recovered; det B = 0: no rates turn K_W about x′ (dashed arrow)."),
        Preset("second solution (B = 160°)", {"B": 160.0}, "The recovered angles differ from "
               "the sliders, yet rebuild the same R: (A ± 180°, 180° − B, C ± 180°)."),
        Preset("ZYZ singular (θ = 0°)", {"convention": "zyz", "A": 40.0, "B": 0.0, "C": 20.0},
               "Both turns about z: only φ + ψ = 60° is defined, det B = −sin θ = 0."),
        Preset("RPY equals ABC with θ = −B", {"convention": "rpy", "B": -20.0}, "The same R as "
               "the default seed 000 angles (30°, 20°, 10°): seed 000's B is −θ."),
        Preset("axis (1, 1, 1)/√3, θ = 120°", {"convention": "axis-angle", "A": 45.0,
               "B": float(np.degrees(np.arctan(np.sqrt(2.0)))), "C": 120.0}, "α = 45°, "
               "β = 54.74°: R = [[0, 0, 1], [1, 0, 0], [0, 1, 0]] turns x → y → z → x."),
        Preset("angle-axis at θ = 0", {"convention": "axis-angle", "C": 0.0}, "No rotation: "
               "R = I, the axis is undefined (singular event), and α̇, β̇ make no ω at all."),
    ),
    tasks=("Turn B to 90°: which two sliders now move K_W the same way?",
           "At B = 90°, which way can no angle rates turn K_W? Find the dashed arrow.",
           "Read the second solution: check that it rebuilds the same R.",
           "ZYZ: find the two values of θ where det B = 0.",
           "Angle-axis: set θ = 180°; which two axes give the same R?"),
)
