"""Euler angles: three turns build an orientation, and the inverse map gets them back.

Seed 000 §2.4-2.5 (Z-Y-X Euler angles A, B, C, eqs. (2.11)-(2.14)) and seed 001 §2.1 (ZYZ,
roll-pitch-yaw): three sliders, the frames K', K'' and K_W, the matrix R, the angles
recovered from R (both solutions), and the singular cases where the inverse loses an angle.

>>> rt = SPEC.build(SPEC.defaults())
>>> rt.values()["angles"].round(9).tolist()
[30.0, 20.0, 10.0]
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm import rotations as rot
from app.arm.rotations import homogeneous
from app.lab.runtime import KinematicRuntime
from app.lab.spec import LabSpec, MatrixPanel, Param, Plot, Preset, SceneNode, Series, Signal

TEXT = r"""### Orientation by three angles

**Seed 000, Z-Y-X Euler angles $A, B, C$** (§2.5). Turn $K_R$ about $z_R$ by $A$ (→ $K'$),
then about $y'$ by $B$ — *in the negative $y'$ direction* — (→ $K''$, with $x'' = x_W$),
then about $x''$ by $C$ (→ $K_W$):
$$R = R_z(A)\,R_y(-B)\,R_x(C) \tag{2.12}$$
$$l = x_W = (\cos A\cos B,\; \sin A\cos B,\; \sin B)^T \tag{2.13}$$
$$A = \operatorname{atan2}(l_y, l_x), \quad B = \arcsin l_z, \quad
C = \operatorname{atan2}(m_z, n_z) \tag{2.14}$$
Seed 000's $B$ turns about $-y'$, so its $R$ differs from the common
$R_z(A)\,R_y(B)\,R_x(C)$ in the sign of $B$: seed 000's $(A, B, C)$ is seed 001's
roll-pitch-yaw $(\phi, \theta, \psi) = (A, -B, C)$. (Seed 000 prints the elementary
matrices with $R_y$ twice; the third is $R_x(C)$.)

**Seed 001, ZYZ** (§2.1.4): $R = R_z(\phi)\,R_y(\theta)\,R_z(\psi)$,
$\theta = \operatorname{atan2}(\pm\sqrt{1 - r_{33}^2},\, r_{33})$.

**Seed 001, roll-pitch-yaw** (§2.1.4): $R = R_z(\phi)\,R_y(\theta)\,R_x(\psi)$ — roll $\psi$
about the fixed $x$, pitch $\theta$ about the fixed $y$, yaw $\phi$ about the fixed $z$.

Every $R$ has two angle triples (*angles* and *angles_alt*). At $B = \pm 90°$ (ABC, RPY)
or $\theta = 0°, 180°$ (ZYZ) the first and last turn share an axis: only their sum or
difference is defined — the inverse map is *singular* (gimbal lock).
"""

CONVENTIONS = ("abc", "zyz", "rpy")

PARAMS = (
    Param("convention", "Convention", "", 0, 0, 0, "abc", kind="choice", options=CONVENTIONS,
          doc="abc: seed 000 Z-Y-X (2.12); zyz: seed 001 ZYZ; rpy: seed 001 roll-pitch-yaw",
          group="Angles"),
    Param("A", "A | φ", "deg", -180.0, 180.0, 1.0, 30.0, group="Angles",
          doc="first turn, about z: A (seed 000), φ (ZYZ, yaw of RPY)"),
    Param("B", "B | θ", "deg", -180.0, 180.0, 1.0, 20.0, group="Angles",
          doc="second turn, about y: B about −y′ (seed 000), θ (ZYZ, pitch of RPY)"),
    Param("C", "C | ψ", "deg", -180.0, 180.0, 1.0, 10.0, group="Angles",
          doc="third turn: C about x″ (seed 000), ψ about z (ZYZ), roll ψ about x (RPY)"),
)

SIGNALS = (
    Signal("R", "", (3, 3), "rotation matrix of K_W in K_R, (2.12)", "R"),
    Signal("angles", "deg", (3,), "angles recovered from R, (2.14); first solution", "angles"),
    Signal("angles_alt", "deg", (3,), "the second solution of the inverse map", "angles′"),
    Signal("singular", "", (), "1 where the inverse map is singular (gimbal lock)", "singular"),
    Signal("R_R_1", "", (3, 3), "orientation of K′ in K_R after the first turn", "K′"),
    Signal("R_R_2", "", (3, 3), "orientation of K″ in K_R after the second turn", "K″"),
)

PLOTS = (
    Plot("angles", "Recovered angles", "deg", tuple(
        Series("angles", i, label) for i, label in enumerate(("A | φ", "B | θ", "C | ψ")))),
    Plot("singular", "Singular", "", (Series("singular", None, "singular"),)),
)
PANELS = (MatrixPanel("R", "R: the axes of K_W in K_R, (2.12)", "R", ("x_R", "y_R", "z_R"),
                      ("x_W", "y_W", "z_W")),)

#: Forward map, inverse map and intermediate frames of each convention (app.arm.rotations).
_MAPS = {
    "abc": (rot.euler_abc, rot.abc_from_matrix, rot.abc_frames),
    "zyz": (rot.euler_zyz, rot.zyz_from_matrix, rot.zyz_frames),
    "rpy": (rot.rpy, rot.rpy_from_matrix, rot.rpy_frames),
}

_SINGULAR = {
    "abc": "B = ±90°: only A + C (B = +90°) or A − C (B = −90°) is defined (gimbal lock)",
    "zyz": "θ = 0° or 180°: only φ + ψ or φ − ψ is defined",
    "rpy": "θ = ±90°: only φ − ψ or φ + ψ is defined (gimbal lock)",
}

# Where the four frames are drawn: side by side along the world y axis [m].
_PLACES = {"K_R": -0.9, "K1": -0.3, "K2": 0.3, "K_W": 0.9}
_HEIGHT = 0.6


class EulerRuntime(KinematicRuntime):
    """R and the recovered angles as pure functions of the three sliders."""

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        forward, inverse, steps = _MAPS[params["convention"]]
        angles = [math.radians(params[k]) for k in ("A", "B", "C")]
        R, frames = forward(*angles), steps(*angles)
        first, second = inverse(R), inverse(R, branch=-1)
        return {"q": np.array(angles), "qd": np.zeros(3), "R": R,
                "angles": np.degrees(list(first)), "angles_alt": np.degrees(list(second)),
                "singular": float(first.singular), "R_R_1": frames.R_R_1, "R_R_2": frames.R_R_2}

    def singular_message(self) -> str:
        return _SINGULAR[self.params["convention"]]

    def scene_nodes(self) -> list[SceneNode]:
        return [*(SceneNode(name, "frame", (0.4,), label=label) for name, label in (
            ("K_R", "K_R"), ("K1", "K′"), ("K2", "K″"), ("K_W", "K_W"))),
            SceneNode("body", "box", (0.3, 0.18, 0.08), (90, 160, 220), 0.6)]

    def scene_poses(self) -> dict[str, np.ndarray]:
        v = self._values
        rots = {"K_R": np.eye(3), "K1": v["R_R_1"], "K2": v["R_R_2"], "K_W": v["R"]}
        out = {name: homogeneous(R, (0.0, _PLACES[name], _HEIGHT)) for name, R in rots.items()}
        out["body"] = out["K_W"].copy()
        return out


SPEC = LabSpec(
    id="euler-angles", title="Euler angles", section="Seed 000 §2.4-2.5; seed 001 §2.1",
    summary="Three turns make an orientation; get them back from R, and see gimbal lock.",
    text=TEXT, params=PARAMS, signals=SIGNALS, plots=PLOTS, build=EulerRuntime, panels=PANELS,
    presets=(
        Preset("gimbal lock (B = 90°)", {"B": 90.0}, "x_W points along z_R: A and C turn "
               "about the same axis, only A + C is recovered — the singular event fires."),
        Preset("second solution (B = 160°)", {"B": 160.0}, "The recovered angles differ from "
               "the sliders, yet rebuild the same R: (A ± 180°, 180° − B, C ± 180°)."),
        Preset("ZYZ singular (θ = 0°)", {"convention": "zyz", "A": 40.0, "B": 0.0, "C": 20.0},
               "Both turns about z: only φ + ψ = 60° is defined."),
        Preset("RPY equals ABC with θ = −B", {"convention": "rpy", "B": -20.0}, "The same R as "
               "the default seed 000 angles (30°, 20°, 10°): seed 000's B is −θ."),
    ),
    tasks=("Turn B to 90°: which two sliders now move K_W the same way?",
           "Compare R for abc and rpy with the same three numbers.",
           "Read the second solution: check that it rebuilds the same R.",
           "ZYZ: find the two values of θ where the inverse map is singular."),
)
