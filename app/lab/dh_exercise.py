"""The frame-assignment exercise of dh-kinematics: the student places K_i, the page checks it.

Seed 000 §3.2 a-d and seed 001 §2.2.2 Steps 1-3: with z_{i-1} and z_i along the joint axes
(Step 1), choose the origin o_i on z_i and the axis x_i ⊥ z_i (Step 2; y_i = z_i × x_i,
Step 3) so that

    DH1: x_i is perpendicular to z_{i-1},   DH2: x_i intersects z_{i-1};

then K_{i-1} -> K_i is a DH matrix and (θ_i, d_i, a_i, α_i) can be read off
(`app.arm.dh_frames.check_dh_frame`). K_{i-1} and the axis z_i are the robot's own (its
DH frames at the current q). The student's two sliders place K_i:

    c_i = the point of the axis z_i nearest to o_{i-1},
    u_i = the unit vector from o_{i-1} to c_i (⊥ z_i), or x_{i-1} made ⊥ z_i when o_{i-1}
          lies on z_i,
    o_i = c_i + s z_i   (``o_shift`` s [m]),
    x_i = cos φ u_i + sin φ (z_i × u_i)   (``x_angle`` φ [deg]).

The case of the two axes (skew, parallel, intersecting, collinear) says how much freedom
DH1/DH2 leave; the procedure's own frame (`propose_dh_frame`) is the hint. A frame passes
within ``TOL`` (|x_i · z_{i-1}| and the gap between the lines x_i and z_{i-1} [m]), the
resolution of the sliders.

>>> from app.arm.dh import frames
>>> from app.robots import shared
>>> arm = shared("planar-2r")
>>> ex = FrameExercise(arm, frames(arm, [0.3, 0.5]), link=2, x_angle=0.0, o_shift=0.1)
>>> ex.case, ex.check.ok, [round(float(v), 9) for v in ex.check.params]  # any common normal
('parallel', True, [0.5, 0.1, 0.4, 0.0])
>>> FrameExercise(arm, frames(arm, [0.3, 0.5]), 2, 30.0, 0.1).check.dh2
False
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm.dh_frames import DHCheck, check_dh_frame, frame_from_axes, propose_dh_frame
from app.arm.robot import Robot
from app.lab.spec import DEG, MatrixPanel, Param, SceneNode, Signal

__all__ = ["ASSIGN", "MODE", "PANELS", "PARAMS", "SIGNALS", "TOL", "FrameExercise", "axes_case"]

TOL = 5e-3            # DH1 |x_i . z_{i-1}| and DH2 gap [m] accepted from slider settings
LINE = 0.8            # half length of the drawn axis lines [m]
LINE_COLOR, X_COLOR, GAP_COLOR = (90, 90, 200), (220, 60, 60), (240, 150, 0)

PARAMS = (
    Param("link", "link i", "", 1, 6, 1, 1, "the frame K_i to place (K_{i-1} is the robot's)",
          kind="int", per_joint="index", group="Assign frames"),
    Param("x_angle", "φ (x_i about z_i)", "deg", -180.0, 180.0, 1.0, 30.0, "direction of x_i: "
          "turned by φ about z_i from u_i, the way from o_{i-1} to z_i", group="Assign frames"),
    Param("o_shift", "s (o_i along z_i)", "m", -1.0, 1.0, 0.01, 0.2, "origin o_i = c_i + s z_i, "
          "c_i the point of z_i nearest to o_{i-1}", group="Assign frames"),
    Param("hint", "show the procedure's K_i", "", 0, 1, 1, False, "the frame seed 001 §2.2.2 "
          "Step 2 places", kind="bool", route="view", group="Assign frames"),
)

ASSIGN = "assign frames"
MODE = Param("mode", "Mode", "", 0, 0, 0, "explore", "explore: the DH table builds the frames; "
             "assign frames: place K_i yourself, the page checks DH1 and DH2", kind="choice",
             options=("explore", ASSIGN), hides={"explore": tuple(p.name for p in PARAMS)},
             group="Robot")

SIGNALS = (
    Signal("ex_check", "", (1, 4), "your K_i: |x_i·z_{i-1}| (DH1 if 0), gap x_i to z_{i-1} [m] "
           "(DH2 if 0), DH1, DH2 (1 = holds)", "DH check", col_units=("", "m", "", "")),
    Signal("ex_dh", "", (2, 4), "(θ_i, d_i, a_i, α_i) read off your K_i (NaN until DH1 and DH2 "
           "hold) and off the procedure's", "your DH row", col_units=("rad", "m", "m", "rad")),
)

PANELS = (
    MatrixPanel("ex_check", "Assign frames: DH1, DH2 for your K_i", "ex_check", ("yours",),
                ("|x_i·z_i−1|", "gap", "DH1", "DH2"), ("", "m", "", "")),
    MatrixPanel("ex_dh", "Assign frames: the DH row read off K_i", "ex_dh", ("yours", "procedure"),
                ("θ", "d", "a", "α"), ("deg", "m", "m", "deg"), (DEG, 1.0, 1.0, DEG)),
)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def axes_case(T_prev: np.ndarray, point: np.ndarray, z: np.ndarray, tol: float = 1e-9) -> str:
    """How the axes z_{i-1} (of T_prev) and z_i (through ``point`` along unit ``z``) lie:
    "skew", "parallel", "intersecting" or "collinear" (seed 001 §2.2.2 cases (a)-(c)).

    >>> axes_case(np.eye(4), np.array([0.0, 0.0, 0.3]), np.array([0.0, 1.0, 0.0]))
    'intersecting'
    """
    z0, o0 = T_prev[:3, 2], T_prev[:3, 3]
    n, w = np.cross(z0, z), point - o0
    if np.linalg.norm(n) < tol:
        return "collinear" if np.linalg.norm(np.cross(w, z0)) < tol else "parallel"
    return "intersecting" if abs(float(w @ n)) / np.linalg.norm(n) < tol else "skew"


class FrameExercise:
    """The student's K_i for link ``link`` of ``robot`` at the frames F = T_0_j (n+1, 4, 4).

    T:        (4, 4) the student's K_i in K_0; check: its `DHCheck` (within ``TOL``);
    proposal: (4, 4) the procedure's K_i; case: the two axes' case (`axes_case`).
    """

    def __init__(self, robot: Robot, F: np.ndarray, link: int, x_angle: float,
                 o_shift: float) -> None:
        self.i = i = min(max(int(link), 1), robot.n)
        prev = F[i - 1]
        z, p, o_prev, x_prev = F[i][:3, 2], F[i][:3, 3], prev[:3, 3], prev[:3, 0]
        c = p + float((o_prev - p) @ z) * z
        u = c - o_prev
        if np.linalg.norm(u) < 1e-9:
            u = x_prev - float(x_prev @ z) * z
            if np.linalg.norm(u) < 1e-9:
                u = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        u = _unit(u)
        phi = math.radians(x_angle)
        x = math.cos(phi) * u + math.sin(phi) * np.cross(z, u)
        self.prev, self.z = prev, z
        self.T = frame_from_axes(c + o_shift * z, z, x)
        self.check: DHCheck = check_dh_frame(prev, self.T, tol=TOL)
        self.proposal = propose_dh_frame(prev, p, z)
        self.case = axes_case(prev, p, z)

    @classmethod
    def of(cls, robot: Robot, F: np.ndarray, params: Mapping[str, Any]) -> FrameExercise:
        """The exercise as the parameters ``link``, ``x_angle``, ``o_shift`` set it."""
        return cls(robot, F, params["link"], params["x_angle"], params["o_shift"])

    def signals(self) -> dict[str, np.ndarray]:
        c = self.check
        mine = np.full(4, np.nan) if c.params is None else np.array(c.params)
        theirs = np.array(check_dh_frame(self.prev, self.proposal).params)
        return {"ex_check": np.array([[c.cos_angle, c.distance, float(c.dh1), float(c.dh2)]]),
                "ex_dh": np.vstack([mine, theirs])}

    def message(self) -> str:
        """What the page says about the student's K_i (an info event)."""
        c, i = self.check, self.i
        if not c.ok:
            return f"K_{i} ({self.case} axes z_{i - 1}, z_{i}): {c.message}"
        th, d, a, al = c.params
        return (f"K_{i} meets DH1 and DH2 ({self.case} axes): θ_{i} = {math.degrees(th):.1f}°, "
                f"d_{i} = {d:.3f} m, a_{i} = {a:.3f} m, α_{i} = {math.degrees(al):.1f}°")

    @staticmethod
    def nodes(hint: bool) -> list[SceneNode]:
        out = [SceneNode("ex_K", "frame", (0.25,), label="yours"),
               SceneNode("ex_label", "label"),
               *(SceneNode(name, "polyline", (0.004,), color) for name, color in (
                   ("ex_z_prev", LINE_COLOR), ("ex_z", LINE_COLOR), ("ex_x", X_COLOR),
                   ("ex_gap", GAP_COLOR)))]
        return out + ([SceneNode("ex_hint", "frame", (0.1,), label="procedure")] if hint else [])

    def poses(self, T_w_0: np.ndarray) -> dict[str, np.ndarray]:
        label = T_w_0 @ self.T
        label[:3, 3] += 0.08 * label[:3, 2]
        return {"ex_K": T_w_0 @ self.T, "ex_hint": T_w_0 @ self.proposal, "ex_label": label}

    def data(self, T_w_0: np.ndarray) -> dict[str, np.ndarray | str]:
        """The lines z_{i-1}, z_i, x_i and the gap between x_i and z_{i-1} (world, m), the
        label text."""
        def world(points: list[np.ndarray]) -> np.ndarray:
            P = np.asarray(points, dtype=float)
            return P @ T_w_0[:3, :3].T + T_w_0[:3, 3]

        o0, z0 = self.prev[:3, 3], self.prev[:3, 2]
        o, x = self.T[:3, 3], self.T[:3, 0]
        n = np.cross(x, z0)   # closest points of the lines o + t x and o0 + s z0
        if np.linalg.norm(n) > 1e-12:
            w = o0 - o
            t = float(np.cross(w, z0) @ n) / float(n @ n)
            s = float(np.cross(w, x) @ n) / float(n @ n)
            gap = [o + t * x, o0 + s * z0]
        else:
            gap = [o, o0 + float((o - o0) @ z0) * z0]
        c = self.check
        mark = {True: "✓", False: "✗"}
        return {"ex_z_prev": world([o0 - LINE * z0, o0 + LINE * z0]),
                "ex_z": world([o - LINE * self.z, o + LINE * self.z]),
                "ex_x": world([o - LINE * x, o + LINE * x]), "ex_gap": world(gap),
                "ex_label": f"K_{self.i}: DH1 {mark[c.dh1]} DH2 {mark[c.dh2]} ({self.case})"}
