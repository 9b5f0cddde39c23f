"""A target pose on the page: p_d = (x, y, z) [m] and seed 000's A, B, C [deg] (LABS.md S4).

Six sliders in K_0 (the robot's base frame), the pose they make (seed 000 eq. (2.12):
R = Rz(A) Ry(−B) Rx(C)), the slider values of a pose (eq. (2.14)), and the draggable
`gizmo` scene node bound to them: dragging it in the browser is a validated
`app.session.Session.set` of the bound names, its pose follows the sliders. A gizmo
binds (x, y) in its node's x-y plane for a planar arm (the node posed at T_w_0, the
arm's plane), (x, y, z) for a position target, all six for a pose.
Used by inverse-kinematics (T_d); written for any lab with a target (a jog goal,
x_d of impedance control, the goal pose of visual servoing).

>>> ps = {p.name: p.default for p in target_params({"x": 0.5, "A": 30.0})}
>>> T = target_pose(ps)
>>> T[:3, 3].tolist(), target_values(T)["A"]
([0.5, 0.0, 0.0], 30.0)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from app.arm.rotations import abc_from_matrix, euler_abc
from app.lab.spec import Param, Params, Route, SceneNode

__all__ = ["ANGLES", "POSITION", "TARGET", "target_gizmo", "target_params", "target_pose",
           "target_values"]

POSITION, ANGLES = ("x", "y", "z"), ("A", "B", "C")
TARGET = POSITION + ANGLES


def target_params(default: Mapping[str, float], *, reach: float = 1.2, group: str = "Target",
                  route: Route = "scenario", symbol: str = "p_d") -> tuple[Param, ...]:
    """x, y, z [m] within ±``reach`` and A, B, C [deg] (seed 000 §2.5) of the target in K_0;
    ``default``: values by name (0 where not given)."""
    pos = tuple(Param(k, f"{symbol},{k}", "m", -reach, reach, 0.01, float(default.get(k, 0.0)),
                      f"target position {k} in K_0", group=group, route=route) for k in POSITION)
    doc = {"A": "about z_0 (first)", "B": "about −y′ (second)", "C": "about x″ (third)"}
    ang = tuple(Param(k, k, "deg", -180.0, 180.0, 1.0, float(default.get(k, 0.0)),
                      f"target orientation, seed 000 (2.12): {doc[k]}", group=group, route=route)
                for k in ANGLES)
    return pos + ang


def target_pose(params: Params) -> np.ndarray:
    """(4, 4) the target pose in K_0: p = (x, y, z), R = Rz(A) Ry(−B) Rx(C) (2.12)."""
    T = np.eye(4)
    T[:3, :3] = euler_abc(*(math.radians(float(params[k])) for k in ANGLES))
    T[:3, 3] = [float(params[k]) for k in POSITION]
    return T


def target_values(T: np.ndarray, digits: int = 9) -> dict[str, float]:
    """The six slider values of a pose T (4, 4) in K_0 (A, B, C by (2.14)), rounded to
    ``digits`` decimals (the noise of the round trip, or a slider's resolution).

    >>> v = target_values(target_pose({"x": 0.1, "y": 0.2, "z": 0.3, "A": 10, "B": 20,
    ...                                "C": -30}))
    >>> [v[k] for k in TARGET]
    [0.1, 0.2, 0.3, 10.0, 20.0, -30.0]
    """
    abc = abc_from_matrix(np.asarray(T, dtype=float)[:3, :3])
    out = {k: round(float(T[i, 3]), digits) + 0.0 for i, k in enumerate(POSITION)}
    out.update({k: round(math.degrees(v), digits) + 0.0 for k, v in zip(ANGLES, abc,
                                                                         strict=False)})
    return out


def target_gizmo(binds: Sequence[str] = TARGET, name: str = "target",
                 scale: float = 0.15) -> SceneNode:
    """The draggable target bound to ``binds`` (2: x, y; 3: x, y, z; 6: the pose); its
    node pose is the frame the values are expressed in (T_w_0 for K_0)."""
    return SceneNode(name, "gizmo", (scale,), (240, 120, 20), binds=tuple(binds))
