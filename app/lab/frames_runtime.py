"""The frames lab's runtime: composed rotations, a rigid motion, a body with a point and a vector.

Seed 001 §2.1.3 (composition about current or fixed axes), §2.1.5 (homogeneous
transformations), §3.1.2-3.1.4 (spin matrix, relative angular velocities add);
seed 000 §2.1-2.4 (free and position vectors (2.6), (2.7), the inverse (2.8),
compound transforms (2.9), (2.10)).

Up to five basic rotations (step k: ``axis<k>`` x/y/z, ``angle<k>`` [deg], ``about<k>``
current/fixed) build R_0_n by `app.arm.composition.compose`; the translation o_n⁰ =
(px, py, pz) [m] completes T_0_n. The steps are the page's "joints": the shape's n
is the number of steps, so per-step signals have one row per step and the
sliders of unused steps are hidden (`shape_of`). The intermediate frames K_k
(orientation after k steps) are drawn at k/n of the way to o_n, so that they do
not cover each other; T_0_k carries that origin, and T_{k-1,k} = T_0_{k-1}⁻¹ T_0_k
multiply to T_0_n (2.10b). With ``rate`` θ̇ ≠ 0 [deg/s] every angle advances as
θ_k + θ̇ t (the state is the common advance θ̇ t [rad]); ω is then read from the
spin matrix S = Ṙ Rᵀ (Ṙ by a five-point difference in time, step `FD_STEP`) and set
against the sum of the relative angular velocities (`angular_velocity`).

>>> rt = FramesRuntime({**_DEMO, "steps": 5})
>>> rt.values()["formula"], rt.values()["R"][0].round(4).tolist()
('R = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β)', [-0.018, -0.8839, 0.4674])
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.arm.composition import (
    Step,
    angular_velocity,
    compose,
    product_formula,
    spin,
)
from app.arm.rotations import homogeneous, inverse_homogeneous, rot_x, rot_y, rot_z, vee
from app.lab.scene import arrow_poses
from app.lab.spec import Param, Route, SceneNode, Shape
from app.lab.timed import TimedKinematicRuntime

__all__ = ["FD_STEP", "STEPS_MAX", "STEP_DEFAULTS", "SYMBOLS", "FramesRuntime", "step_names",
           "step_params"]

STEPS_MAX = 5
#: The seed's names of the five angles of its §2.1.3 examples, step by step.
SYMBOLS = ("θ", "φ", "α", "β", "δ")
FD_STEP = 5e-4  # [s] five-point difference of R(t) for Ṙ (error < 1e-10 rad/s up to 8 rad/s)
CURRENT, FIXED = (235, 120, 20), (150, 150, 150)  # arrow colours of the step axes
OMEGA_SCALE = 0.1  # drawn ω [m] per rad/s
PERIOD = 0.025  # [s] the animation's step and record period (40 Hz)
#: (axis, angle [deg], about) of the five steps: the seed's five-rotation example.
STEP_DEFAULTS = tuple(zip("xzzyx", (30.0, 45.0, 60.0, -20.0, 10.0),
                          ("current", "current", "fixed", "current", "fixed"), strict=True))


def step_names(k: int) -> tuple[str, str, str]:
    """The three slider names of step k (1-based): axis, angle, about."""
    return f"axis{k}", f"angle{k}", f"about{k}"


def step_params(k: int, axis: str, angle: float, about: str) -> tuple[Param, ...]:
    """The sliders of step k (1-based): its axis x/y/z, its angle [deg] named by the seed's
    symbol (`SYMBOLS`), and whether it turns about the current or the fixed axis."""
    return (Param(f"axis{k}", f"axis {k}", "", 0, 0, 0, axis, f"step {k} turns about x, y or z",
                  kind="choice", options=("x", "y", "z"), group="Sequence"),
            Param(f"angle{k}", SYMBOLS[k - 1], "deg", -180.0, 180.0, 1.0, angle,
                  f"angle of step {k} (the seed's {SYMBOLS[k - 1]})", group="Sequence"),
            Param(f"about{k}", f"about {k}", "", 0, 0, 0, about, f"step {k} about an axis of the "
                  "current frame (multiply on the right) or of K_0 (on the left)",
                  kind="choice", options=("current", "fixed"), group="Sequence"))


_DEMO = {"steps": 2, **{name: v for k, step in enumerate(STEP_DEFAULTS, 1)
                        for name, v in zip(step_names(k), step, strict=True)},
         "px": 0.4, "py": 0.2, "pz": 0.3, "Px": 0.1, "Py": 0.0, "Pz": 0.0,
         "ax": 0.0, "ay": 0.2, "az": 0.0, "rate": 0.0}


_BASIC = {"x": rot_x, "y": rot_y, "z": rot_z}


def _in_frames(frames: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """(m, 4): one homogeneous vector v⁰ (4,) in each frame K_k (m, 4, 4), batched:
    v^(k) = T_0_k⁻¹ v⁰ = [A_kᵀ (v − w o_k); w], seed 000 eq. (2.8) (as
    `app.arm.composition.in_frames`, whose tests pin it)."""
    A, o = frames[:, :3, :3], frames[:, :3, 3]
    return np.column_stack([np.einsum("kji,kj->ki", A, v0[:3] - v0[3] * o),
                            np.full(len(frames), v0[3])])


def _product(steps: list[Step], order: tuple[int, ...], delta: float) -> np.ndarray:
    """R with every angle moved by ``delta`` [rad]: the basic rotations multiplied in the
    product order ``order`` of `compose` (for the time difference of R)."""
    R = _BASIC[steps[order[0]].axis](steps[order[0]].angle + delta)
    for k in order[1:]:
        R = R @ _BASIC[steps[k].axis](steps[k].angle + delta)
    return R


class FramesRuntime(TimedKinematicRuntime):
    """State: the common angle advance θ̇ t [rad]; outputs (recorded): R, T, the vectors in
    K_0, ω both ways; the frames, T⁻¹, P and a in every frame, S, R_rev: state only."""

    method = "euler"  # the advance is linear in t: Euler is exact
    dt = PERIOD  # one step per record: a display tick needs no extra evaluation

    def __init__(self, params: Mapping[str, Any]) -> None:
        self._scene_key: tuple = ()
        self._rev_order: tuple = ((), ())
        super().__init__(params, record_period=PERIOD, capacity=1000, archive=2000)
        self._rescene()

    # -- shape and time -------------------------------------------------------------------
    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        n = int(params["steps"])
        hidden = {name for k in range(n + 1, STEPS_MAX + 1) for name in step_names(k)}
        return Shape(n, "R" * n, (-math.pi,) * n, (math.pi,) * n, frozenset(hidden),
                     f"a sequence of {n} step{'s' if n > 1 else ''}")

    def initial(self, params: Mapping[str, Any]) -> np.ndarray:
        return np.zeros(1)

    def rate(self, x: np.ndarray, t: float) -> np.ndarray:
        return np.array([math.radians(self.params["rate"])])

    def moving(self) -> bool:
        return self.params["rate"] != 0.0

    def turns(self, advance: float) -> list[Step]:
        """The first n steps with every angle advanced by ``advance`` [rad]."""
        p = self.params
        return [Step(p[f"axis{k}"], math.radians(p[f"angle{k}"]) + advance, p[f"about{k}"],
                     SYMBOLS[k - 1]) for k in range(1, int(p["steps"]) + 1)]

    # -- signals -----------------------------------------------------------------------------
    def outputs(self, x: np.ndarray, t: float) -> dict[str, Any]:
        p, adv = self.params, float(x[0])
        steps = self.turns(adv)
        n, c = len(steps), compose(steps)
        R, o_n = c.R, np.array([p["px"], p["py"], p["pz"]])
        T = homogeneous(R, o_n)
        frames = np.zeros((n + 1, 4, 4))  # T_0_k: orientation after k steps, at k/n of o_n
        frames[:, :3, :3], frames[:, :3, 3], frames[:, 3, 3] = c.frames, np.outer(
            np.arange(n + 1) / n, o_n), 1.0
        rates = np.full(n, math.radians(p["rate"]))
        R_dot = np.zeros((3, 3))
        if rates[0] != 0.0:  # Ṙ by a five-point difference of R(t) in time
            for k, w in ((-2, 1.0), (-1, -8.0), (1, 8.0), (2, -1.0)):
                R_dot += w * _product(steps, c.order, k * rates[0] * FD_STEP)
            R_dot /= 12.0 * FD_STEP
        S = spin(R, R_dot)
        P0 = T @ np.array([p["Px"], p["Py"], p["Pz"], 1.0])   # position vector, (2.7)
        a0 = T @ np.array([p["ax"], p["ay"], p["az"], 0.0])   # free vector, (2.6)
        R_rev = _product(steps[::-1], self._reversed_order(), 0.0)
        angles = np.array([s.angle for s in steps])
        self._panels = {"T_inv": inverse_homogeneous(T), "frames": frames,  # state only
                        "T_last": inverse_homogeneous(frames[-2]) @ frames[-1],
                        "Pa": np.hstack([_in_frames(frames, P0), _in_frames(frames, a0)]),
                        "axes": c.axes, "S": S, "R_rev": R_rev}
        return {"q": np.angle(np.exp(1j * angles)), "qd": rates, "R": R, "T": T,
                "P0": P0[:3], "a0": a0[:3], "omega": vee(S),
                "omega_sum": angular_velocity(steps, rates).omega,
                "order_gap": float(np.linalg.norm(R - R_rev))}

    def _reversed_order(self) -> tuple[int, ...]:
        """The product order of the steps made in reverse (`compose`'s rule), kept per
        sequence of current / fixed choices (all the order depends on)."""
        key = tuple(self.params[f"about{k}"] for k in range(1, int(self.params["steps"]) + 1))
        if self._rev_order[0] != key:
            self._rev_order = (key, compose(self.turns(0.0)[::-1]).order)
        return self._rev_order[1]

    def values(self) -> dict[str, Any]:
        out = super().values()
        out.update(self._panels, formula=product_formula(self.turns(0.0)))
        return out

    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        out = super().update(params, changed)
        if not set(changed.values()) & {"rebuild"}:
            self._record()  # a slider move shows in the history, as on a kinematic page
        self._rescene()
        return out

    # -- scene -------------------------------------------------------------------------------
    def _rescene(self) -> None:
        key = (self.params["steps"], *(self.params[f"about{k}"] for k in range(1, 6)))
        if key != self._scene_key:
            self._scene_key = key
            self.scene_version += 1

    def scene_nodes(self) -> list[SceneNode]:
        n = int(self.params["steps"])
        out = [SceneNode("K0", "frame", (0.3,), label="K0")]
        out += [SceneNode(f"K{k}", "frame", (0.2,), label=f"K{k}") for k in range(1, n + 1)]
        out += [SceneNode(f"axis{k}", "arrow", (0.006,), CURRENT if self.params[f"about{k}"]
                          == "current" else FIXED) for k in range(1, n + 1)]
        out += [SceneNode("body", "box", (0.24, 0.14, 0.08), (90, 160, 220), 0.45),
                SceneNode("P", "sphere", (0.018,), (210, 40, 40), label="P"),
                SceneNode("a_at_o", "arrow", (0.006,), (130, 60, 200)),
                SceneNode("a_at_P", "arrow", (0.006,), (130, 60, 200)),
                SceneNode("u_P", "arrow", (0.005,), (40, 160, 60)),
                SceneNode("o_n", "arrow", (0.003,), (120, 120, 120), style="dashed"),
                SceneNode("omega", "arrow", (0.008,), (20, 170, 200)),
                SceneNode("formula", "label")]
        return out

    def scene_poses(self) -> dict[str, np.ndarray]:
        v = {**self._outputs, **self._panels}
        frames, T, n = v["frames"], v["T"], len(v["frames"]) - 1
        out = {f"K{k}": frames[k] for k in range(n + 1)}
        o, P0, a0 = T[:3, 3], v["P0"], v["a0"]
        # step k+1 turns K_k about its axis, drawn at K_k's origin; a at o_n and at P (free:
        # the same arrow shifted), u_P from o_0 to P, o_n, ω at o_n
        tails = np.vstack([frames[:n, :3, 3], [o, P0, np.zeros(3), np.zeros(3), o]])
        vectors = np.vstack([0.35 * v["axes"], [a0, a0, P0, o, OMEGA_SCALE * v["omega"]]])
        names = (*(f"axis{k}" for k in range(1, n + 1)), "a_at_o", "a_at_P", "u_P", "o_n",
                 "omega")
        out.update(zip(names, arrow_poses(tails, vectors), strict=True))
        out["body"] = T.copy()
        out["P"] = homogeneous(np.eye(3), P0)
        out["formula"] = homogeneous(np.eye(3), (0.0, 0.0, 0.75))
        return out

    def scene_data(self) -> dict[str, np.ndarray | str]:
        return {"formula": product_formula(self.turns(0.0))}
