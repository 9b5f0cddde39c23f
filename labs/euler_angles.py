"""Euler angles: three turns build an orientation, and the inverse map gets them back.

Seed 000 §2.4-2.5 (rotation matrices, Z-Y-X Euler angles A, B, C, eqs.
(2.11)-(2.14)) and seed 001 §2.1 (ZYZ Euler angles, roll-pitch-yaw). The
student turns three sliders, sees the intermediate frames K', K'' and the
target K_W, the matrix R, the angles recovered from R (both solutions), and
the singular configurations where the inverse map loses an angle.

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
from app.arm.rotations import homogeneous as pose_from
from app.lab.runtime import KinematicRuntime
from app.lab.spec import LabSpec, Param, Plot, SceneNode, Series, Signal

TEXT = """\
### Orientation by three angles

**Seed 000, Z-Y-X Euler angles A, B, C** (§2.5). Turn K_R about z_R by A (→ K′),
then about y′ by B — *in the negative y′ direction* — (→ K″, with x″ = x_W), then
about x″ by C (→ K_W):

    R = Rz(A) · Ry(−B) · Rx(C)                                   (2.12)

    l = x_W = (cA·cB, sA·cB, sB)ᵀ                                (2.13)

    A = atan2(l_y, l_x),  B = arcsin(l_z),  C = atan2(m_z, n_z)   (2.14)

⚠ Seed 000's B turns about −y′, so its R differs from the common
Rz(A)·Ry(B)·Rx(C) in the sign of B: seed 000 (A, B, C) is seed 001's roll-pitch-yaw
(φ, θ, ψ) = (A, −B, C).

**Seed 001, ZYZ** (§2.1.4): R = Rz(φ) · Ry(θ) · Rz(ψ), θ = atan2(±√(1 − r₃₃²), r₃₃).

**Seed 001, roll-pitch-yaw** (§2.1.4): R = Rz(φ) · Ry(θ) · Rx(ψ) — roll ψ about the
fixed x, pitch θ about fixed y, yaw φ about fixed z.

Every R has two angle triples (*angles* and *angles_alt*). At **B = ±90°** (ABC, RPY)
or **θ = 0°, 180°** (ZYZ) the first and last turn share an axis: only their sum or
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
        R = forward(*angles)
        first = inverse(R)
        second = inverse(R, branch=-1)
        frames = steps(*angles)
        return {
            "q": np.array(angles), "qd": np.zeros(3),
            "R": R,
            "angles": np.degrees(list(first)),
            "angles_alt": np.degrees(list(second)),
            "singular": float(first.singular),
            "R_R_1": frames.R_R_1,
            "R_R_2": frames.R_R_2,
        }

    def singular_message(self) -> str:
        return _SINGULAR[self.params["convention"]]

    def scene_nodes(self) -> list[SceneNode]:
        return [
            SceneNode("K_R", "frame", (0.4,), label="K_R"),
            SceneNode("K1", "frame", (0.4,), label="K′"),
            SceneNode("K2", "frame", (0.4,), label="K″"),
            SceneNode("K_W", "frame", (0.4,), label="K_W"),
            SceneNode("body", "box", (0.3, 0.18, 0.08), (90, 160, 220), 0.6),
        ]

    def scene_poses(self) -> dict[str, np.ndarray]:
        v = self._values
        rots = {"K_R": np.eye(3), "K1": v["R_R_1"], "K2": v["R_R_2"], "K_W": v["R"]}
        out = {name: pose_from(R, (0.0, _PLACES[name], _HEIGHT)) for name, R in rots.items()}
        out["body"] = out["K_W"].copy()
        return out


SPEC = LabSpec(
    id="euler-angles",
    title="Euler angles",
    section="Seed 000 §2.4-2.5; seed 001 §2.1",
    summary="Three turns make an orientation; get them back from R, and see gimbal lock.",
    text=TEXT,
    params=PARAMS,
    signals=SIGNALS,
    plots=PLOTS,
    build=EulerRuntime,
    presets={
        "gimbal lock (B = 90°)": {"convention": "abc", "A": 30.0, "B": 90.0, "C": 10.0},
        "second solution (B = 160°)": {"convention": "abc", "A": 30.0, "B": 160.0, "C": 10.0},
        "ZYZ singular (θ = 0°)": {"convention": "zyz", "A": 40.0, "B": 0.0, "C": 20.0},
        "RPY equals ABC with θ = −B": {"convention": "rpy", "A": 30.0, "B": -20.0, "C": 10.0},
    },
)
