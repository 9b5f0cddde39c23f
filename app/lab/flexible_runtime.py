"""A `SimRuntime` of the single flexible joint (seed 001 §7.7, §8.3.3), and its drawing.

`FlexibleSimRuntime` supplies the plant side of a flexible-joint lab: the model
is the `FlexibleJointParams` of the parameters k, J, I, Mgl, B_m, B_l (what the
plant is and what its controller believes: route "model"), the plant is
`app.sim.flexible_plant.FlexiblePlant`, the link starts hanging at rest, the loop
stops when the spring winds past half a turn (the physical blow-up of an unstable
loop), and the scene is `FlexibleJointScene`. It also gives the closed-loop poles of
the loop linearised at a set point (`poles_at`, kept per set point: it changes only
at a step) and the root locus of a PD over a gain range (`locus`). A lab adds the
controllers, their gains, the set points and the recorded signals.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import replace
from functools import lru_cache
from typing import Any

import numpy as np

from app.arm.rotations import homogeneous
from app.control import flexible as fx
from app.lab.sim_runtime import SimRuntime
from app.lab.spec import SceneNode
from app.robots.flexible_link import FLEX, LENGTH, FlexibleJointParams
from app.sim.flexible_plant import FlexiblePlant
from app.sim.scenario import Scenario

__all__ = ["PLANT_KEYS", "FlexibleJointScene", "FlexibleSimRuntime", "flexible_params"]

#: The parameters a flexible-joint lab names its plant by (and their FlexibleJointParams).
PLANT_KEYS = ("k", "J", "I", "Mgl", "B_m", "B_l")


def flexible_params(params: Mapping[str, Any]) -> FlexibleJointParams:
    """`FlexibleJointParams` of the sliders k, J, I, B_m, B_l and Mgl (which sets the mass).

    >>> flexible_params({"k": 20.0, "J": 0.1, "I": 0.2, "Mgl": 4.905, "B_m": 0.5, "B_l": 0.0}).m
    2.0
    """
    p = replace(FLEX, **{k: float(params[k]) for k in ("I", "J", "k", "B_m", "B_l")})
    return replace(p, m=params["Mgl"] / (p.g * p.l))


@lru_cache(maxsize=64)
def _locus(kind: str, Kd: float, gains: tuple[float, ...], p: FlexibleJointParams,
           q1_eq: float) -> np.ndarray:
    L = fx.root_locus(kind, np.array(gains), Kd, p, q1_eq)
    return np.stack((L.real, L.imag), axis=-1)


class FlexibleSimRuntime(SimRuntime):
    """Plant side of a flexible-joint lab (see the module docstring)."""

    def build_model(self, params: Mapping[str, Any]) -> FlexibleJointParams:
        return flexible_params(params)

    def build_plant(self, params: Mapping[str, Any], p: FlexibleJointParams) -> FlexiblePlant:
        return FlexiblePlant(p)

    def plant_change(self, params: Mapping[str, Any], p: FlexibleJointParams
                     ) -> Callable[[], None]:
        return lambda: self.plant.set_params(**{k: getattr(p, k) for k in PLANT_KEYS})

    def start_pose(self, p: FlexibleJointParams, scenario: Scenario) -> np.ndarray:
        return np.zeros(2)  # hanging at rest: a first step comes at t = 0

    def guard(self) -> str | None:
        """The physical blow-up of an unstable loop: the spring wound past half a turn."""
        q1, q2 = self.plant.q
        if abs(q2 - q1) > math.pi:
            return (f"unstable: the spring is twisted by {math.degrees(q2 - q1):.0f}° at "
                    f"t = {self.plant.t:.2f} s (oscillation grew without bound)")
        return None

    def poles_at(self, kind: str, gains: Mapping[str, Any], q_d: float) -> np.ndarray:
        """(4, 2) Re, Im of the poles of loop ``kind`` ("motor_pd", "link_pd", "fl";
        `app.control.flexible.char_poly`) linearised at q1 = q_d, kept per set point and
        parameter values."""
        kept = getattr(self, "_poles", None)
        if kept is None or kept[0] != q_d or kept[1] is not self.params:
            pl = fx.closed_loop_poles(kind, gains, self.model, q1_eq=q_d)
            kept = self._poles = (q_d, self.params, np.column_stack((pl.real, pl.imag)))
        return kept[2]

    def locus(self, kind: str, Kd: float, gains: np.ndarray, q1_eq: float = 0.0) -> np.ndarray:
        """(N, 4, 2) Re, Im of a PD's poles at each K_P of ``gains`` (N,), one branch per
        column (`app.control.flexible.root_locus`), K_D = Kd, linearised at q1 = q1_eq (the
        set point, as `poles_at`); a copy."""
        return _locus(kind, float(Kd), tuple(map(float, gains)), self.model,
                      float(q1_eq)).copy()

    def scene_nodes(self) -> list[SceneNode]:
        return FlexibleJointScene().nodes()

    def scene_poses(self) -> dict[str, np.ndarray]:
        return FlexibleJointScene().poses(self.plant)


class FlexibleJointScene:
    """The link (a capsule from the pivot K_0 along the link), the rotor (a disc on the
    joint axis turned by q2), a mark on each, and the frames K_0, K_1: the spring's twist
    q2 − q1 shows as the angle between the marks.

    >>> scene, plant = FlexibleJointScene(), FlexiblePlant()
    >>> sorted(scene.poses(plant)) == sorted(n.name for n in scene.nodes())
    True
    """

    def nodes(self) -> list[SceneNode]:
        return [SceneNode("link", "capsule", (LENGTH, 0.02), (70, 130, 200)),
                SceneNode("rotor", "box", (0.18, 0.18, 0.02), (120, 120, 120)),
                SceneNode("rotor_mark", "sphere", (0.018,), (230, 160, 40), label="q2"),
                SceneNode("link_mark", "sphere", (0.018,), (200, 60, 60), label="q1"),
                SceneNode("K0", "frame", (0.12,), label="K0"),
                SceneNode("K1", "frame", (0.12,), label="K1")]

    def poses(self, plant: FlexiblePlant) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every node from the plant's frames and rotor pose."""
        K0, K1 = plant.frames()
        x_link, z_axis = (K1[:3, 3] - K0[:3, 3]) / LENGTH, K0[:3, 2]  # z: the joint axis
        link = homogeneous(np.column_stack((np.cross(z_axis, x_link), z_axis, x_link)), K0[:3, 3])
        rotor = plant.rotor_pose()
        return {"link": link, "rotor": rotor, "K0": K0, "K1": K1,
                "rotor_mark": homogeneous(rotor[:3, :3], rotor[:3, 3] + 0.08 * rotor[:3, 0]),
                "link_mark": homogeneous(link[:3, :3],
                                       rotor[:3, 3] + 0.025 * z_axis + 0.08 * x_link)}
