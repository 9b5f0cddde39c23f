"""A lab that exercises every piece the web renders, for the web tests only (not in labs/).

A planar two-link arm turned by q1, q2 (frames K0, K1, K2 and the TCP on K2, so two
labels coincide), a log-scale gain, a target gizmo bound to x, y, z, A, B, C, and
a switch ``mode`` whose shaped spec hides the parameter ``extra`` in mode "b"
(as a session's shaped spec does when the robot or the law changes). Signals: a
root-locus-like (N, 2, 2) curve over the gain, a rotation matrix with a 3e-17 entry,
an occupancy raster with a path overlay. Scene: every kind the web draws except
meshes (arrow, dashed arrow, polyline fixed and from scene_data, points from
scene_data, plane, frustum, a fixed and a scene_data label, the gizmo, two ghost
arms sharing one batched group).

`FixtureSession` is a `Session` whose ``spec`` is shaped by ``mode`` and which
forwards `scene_data` to the runtime (what the lab framework's sessions do).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from app.arm.rotations import euler_abc
from app.lab.runtime import KinematicRuntime
from app.lab.spec import (
    ImagePanel,
    LabSpec,
    MatrixPanel,
    Param,
    Pick,
    Plot,
    Preset,
    SceneNode,
    Series,
    Signal,
    XYPlot,
    XYSeries,
)
from app.session import Session

__all__ = ["FIXTURE", "FixtureSession", "LINK"]

LINK = 0.4  # [m] each link
GRID = (24, 36)  # occupancy raster rows, cols
LOCUS_N = 40

TEXT = r"""### A fixture

The torque $\tau = J^T F$ of a long row of symbols that must wrap inside the panel
without hiding the number at the right edge:

$$U_s = \tilde M^*(q)\left(\ddot q_d + \frac{2 d}{T}(\dot q_d - \dot q) + \frac{1}{T^2}(q_d - q)
\right) + \tilde b^*(q, \dot q) + K_1 K_2 K_3 K_4 K_5 K_6 K_7 K_8 K_9 \tag{5.11}$$

Inline $a_1 + a_2$ and `code $x$` stay apart.
"""

PARAMS = (
    Param("q1", "q1", "deg", -180.0, 180.0, 1.0, 30.0, group="Arm"),
    Param("q2", "q2", "deg", -180.0, 180.0, 1.0, 0.0, group="Arm"),
    Param("gain", "K", "N m/A", 1e-4, 10.0, 0.0, 1e-2, scale="log", group="Arm",
          doc="a constant over decades"),
    Param("mode", "mode", "", 0, 0, 0, "a", kind="choice", options=("a", "b"), group="Arm"),
    Param("extra", "extra", "s", 0.0, 1.0, 0.1, 0.5, group="Arm"),
    Param("x", "x", "m", -1.0, 1.0, 0.01, 0.5, group="Target"),
    Param("y", "y", "cm", -100.0, 100.0, 1.0, 20.0, group="Target"),
    Param("z", "z", "m", 0.0, 1.0, 0.01, 0.3, group="Target"),
    Param("A", "A", "deg", -180.0, 180.0, 1.0, 0.0, group="Target"),
    Param("B", "B", "deg", -89.0, 89.0, 1.0, 0.0, group="Target"),
    Param("C", "C", "deg", -180.0, 180.0, 1.0, 0.0, group="Target"),
)

SIGNALS = (
    Signal("tip", "m", (2,), "TCP x, y"),
    Signal("locus", "1/s", (LOCUS_N, 2, 2), "two branches (Re, Im) over the gain"),
    Signal("poles", "1/s", (2, 2), "the poles at the current gain"),
    Signal("R", "", (3, 3), "a rotation with a rounding-noise entry"),
    Signal("occ", "", GRID, "occupancy"),
    Signal("path", "deg", (5, 2), "a path over the raster"),
)

PLOTS = (
    Plot("tip", "TCP", "m", (Series("tip", 0, "x"), Series("tip", 1, "y"))),
    XYPlot("locus", "Root locus", "Re", "1/s", "Im", "1/s", (
        XYSeries(Pick("locus", (None, 0, 0), "state"), Pick("locus", (None, 0, 1), "state"),
                 "branch 1"),
        XYSeries(Pick("locus", (None, 1, 0), "state"), Pick("locus", (None, 1, 1), "state"),
                 "branch 2"),
        XYSeries(Pick("poles", (None, 0), "state"), Pick("poles", (None, 1), "state"),
                 "poles", kind="marker")), equal=True),
    XYPlot("path", "Tip path", "x", "m", "y", "m",
           (XYSeries(Pick("tip", (0,)), Pick("tip", (1,)), "tip"),
            XYSeries(Pick("tip", (0,)), Pick("tip", (1,)), "now", kind="marker"))),
)

PANELS = (
    MatrixPanel("R", "Rotation R", "R", rows=("x", "y", "z"), cols=("l", "m", "n"),
                col_units=("", "", "")),
    ImagePanel("occ", "C-space", "occ", extent=(-180.0, 180.0, -120.0, 120.0),
               colormap="occupancy", overlays=(
                   XYSeries(Pick("path", (None, 0), "state"), Pick("path", (None, 1), "state"),
                            "path"),
                   XYSeries(Pick("path", (-1, 0), "state"), Pick("path", (-1, 1), "state"),
                            "goal", kind="marker")), max_hz=5.0),
)

PRESETS = (
    Preset("folded", {"q2": 150.0, "gain": 1.0}, text="Folded: the links overlap, $q_2$ = 150°."),
    Preset("stretched", {"q1": 0.0}, text="Stretched along x."),
)

TASKS = ("Turn q1 and watch the labels follow.", "Drag the target.")


def _tip(q1: float, q2: float) -> np.ndarray:
    a, b = math.radians(q1), math.radians(q1 + q2)
    return np.array([LINK * (math.cos(a) + math.cos(b)), LINK * (math.sin(a) + math.sin(b))])


class FixtureRuntime(KinematicRuntime):
    """Signals from the sliders; the scene of every node kind."""

    singular_signal = None

    def compute(self, params: Mapping[str, Any]) -> dict[str, Any]:
        q1, q2 = float(params["q1"]), float(params["q2"])
        k = np.logspace(-4, 1, LOCUS_N)
        locus = np.zeros((LOCUS_N, 2, 2))
        locus[:, 0, 0] = locus[:, 1, 0] = -1.0 - 0.1 * np.log10(k)
        locus[:, 0, 1], locus[:, 1, 1] = np.sqrt(k), -np.sqrt(k)
        g = float(params["gain"])
        poles = np.array([[-1.0 - 0.1 * math.log10(g), math.sqrt(g)],
                          [-1.0 - 0.1 * math.log10(g), -math.sqrt(g)]])
        R = euler_abc(math.radians(q1), 0.0, 0.0)
        R[2, 0] = 3.062e-17  # rounding noise where the exact value is 0
        rows, cols = np.mgrid[0:GRID[0], 0:GRID[1]]
        occ = ((rows - 12) ** 2 + (cols - 24) ** 2 < 30).astype(float)
        path = np.array([[-150.0, -100.0], [-60.0, 0.0], [q1, q2 / 2], [60.0, 60.0],
                         [150.0, 100.0]])
        return {"q": np.radians([q1, q2]), "qd": np.zeros(2), "tip": _tip(q1, q2),
                "locus": locus, "poles": poles, "R": R, "occ": occ, "path": path}

    def _frames(self, q1: float, q2: float) -> list[np.ndarray]:
        a, b = math.radians(q1), math.radians(q1 + q2)
        out = []
        for ang, p in ((0.0, (0.0, 0.0)), (a, (0.0, 0.0)),
                       (b, (LINK * math.cos(a), LINK * math.sin(a)))):
            T = np.eye(4)
            T[:3, :3] = euler_abc(ang, 0.0, 0.0)
            T[:2, 3] = p
            out.append(T)
        T = np.eye(4)
        T[:3, :3] = euler_abc(b, 0.0, 0.0)
        T[:2, 3] = _tip(q1, q2)
        out.append(T)
        return out  # K0 (base), K0 turned by q1, K1 at the elbow, K2 at the tip

    def scene_nodes(self) -> list[SceneNode]:
        return [
            SceneNode("K0", "frame", (0.1,), label="K0"),
            SceneNode("K1", "frame", (0.1,), label="K1"),
            SceneNode("K2", "frame", (0.1,), label="K2"),
            SceneNode("tcp", "frame", (0.15,), label="TCP"),
            SceneNode("link1", "capsule", (LINK, 0.02), (70, 130, 200)),
            SceneNode("link2", "capsule", (LINK, 0.02), (70, 130, 200)),
            SceneNode("ghost1/link1", "capsule", (LINK, 0.02), (240, 120, 20), 0.3),
            SceneNode("ghost2/link1", "capsule", (LINK, 0.02), (240, 120, 20), 0.3,
                      style="highlight"),
            SceneNode("force", "arrow", (0.01,), (200, 40, 40)),
            SceneNode("blocked", "arrow", (0.008,), (90, 90, 90), style="dashed"),
            SceneNode("square", "polyline", (0.005,), (20, 20, 20),
                      points=((0.6, -0.2, 0.0), (0.8, -0.2, 0.0), (0.8, 0.0, 0.0))),
            SceneNode("trail", "polyline", (0.006,), (40, 160, 40)),
            SceneNode("cloud", "points", (0.02,), (150, 60, 200)),
            SceneNode("wall", "plane", (0.4, 0.3), (180, 180, 220), 0.5),
            SceneNode("camera", "frustum", (0.8, 4 / 3, 0.15), (30, 30, 30)),
            SceneNode("note", "label", label="target"),
            SceneNode("tau", "label"),
            SceneNode("target", "gizmo", (0.15,), binds=("x", "y", "z", "A", "B", "C")),
        ]

    def scene_poses(self) -> dict[str, np.ndarray]:
        q1, q2 = float(self.params["q1"]), float(self.params["q2"])
        F0, F1, F2, Ftip = self._frames(q1, q2)
        along_x = np.array([[0.0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]])
        force = np.eye(4)
        force[:3, 3] = Ftip[:3, 3]
        force[:3, 2] *= 0.3  # an arrow 0.3 m long, straight up
        blocked = Ftip @ along_x
        blocked[:3, 2] *= 0.2
        note = np.eye(4)
        note[:3, 3] = (0.5, 0.2, 0.45)
        wall, camera = np.eye(4), np.eye(4)
        wall[:3, 3] = (-0.5, 0.0, 0.15)
        camera[:3, 3] = (0.0, -0.6, 0.3)
        return {"K0": np.eye(4), "K1": F1, "K2": F2, "tcp": Ftip,
                "link1": F1 @ along_x, "link2": F2 @ along_x,
                "ghost1/link1": F0 @ along_x, "ghost2/link1": F1 @ along_x,
                "force": force, "blocked": blocked, "wall": wall, "camera": camera,
                "note": note, "tau": Ftip, "target": np.eye(4)}

    def scene_data(self) -> dict[str, Any]:
        """The trail of the tip over q1 from 0 to now, a cloud, a torque label."""
        q1, q2 = float(self.params["q1"]), float(self.params["q2"])
        trail = [[*_tip(a, q2), 0.0] for a in np.linspace(0.0, q1, 12)]
        cloud = [[0.3 * math.cos(t), 0.3 * math.sin(t), 0.05] for t in np.linspace(0, 6, 9)]
        return {"trail": np.asarray(trail), "cloud": np.asarray(cloud),
                "tau": f"τ = {q1 / 10:.1f} N m"}


def _build(params: Mapping[str, Any]) -> FixtureRuntime:
    return FixtureRuntime(params)


FIXTURE = LabSpec("fixture", "Fixture lab", "Seed 000 §0", "every rendered piece", TEXT,
                  PARAMS, SIGNALS, PLOTS, build=_build, presets=PRESETS, panels=PANELS,
                  tasks=TASKS)


class FixtureSession(Session):
    """A session of `FIXTURE`: its ``spec`` loses ``extra`` in mode "b" (one object per
    mode, as a session's shaped spec is one object while its shape stays)."""

    def __init__(self, spec: LabSpec, runtime: Any) -> None:
        super().__init__(spec, runtime)
        self._modes = {"a": spec, "b": replace(spec, params=tuple(
            p for p in spec.params if p.name != "extra"))}

    @classmethod
    def open_fixture(cls, **initial: Any) -> FixtureSession:
        s = cls(FIXTURE, FIXTURE.build(FIXTURE.defaults()))
        if initial:
            s.set(**initial)
        return s

    @property
    def spec(self) -> LabSpec:
        modes = self.__dict__.get("_modes")
        if modes is None or self._rt is None:  # (while Session.__init__ runs)
            return FIXTURE
        return modes[self._rt.params.get("mode", "a")]

    @spec.setter
    def spec(self, value: LabSpec) -> None:
        """Session.__init__ may keep the spec it was given: this one is derived."""

    def scene_data(self) -> dict[str, Any]:
        return self._runtime.scene_data()
