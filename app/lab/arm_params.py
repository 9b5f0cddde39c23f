"""The sliders of a lab about a catalogue arm: robot picker, joint values, a live DH table.

Written for the largest arm (``n_max`` joints); the page's shape keeps the robot's
(`app.lab.spec.LabSpec.shaped`): q_i in degrees for a revolute joint and centimetres
for a prismatic one, within its limits. Choosing a robot brings its home pose and
(with ``dh=True``) its DH table into the sliders (``Param.implies``). The DH sliders
are seed 000 eq. (3.1)'s θ_i offset [deg], d_i [m], a_i [m], α_i [deg]; changing one
rebuilds the model (route "rebuild").

>>> values = robot_sliders("planar-2r")
>>> values["a1"], values["q2"], values["a3"]
(0.5, 90.0, 0.0)
>>> robot_sliders("articulated-6r", dh=False, pose="shoulder")["q2"]
120.0
>>> q = joints_from_sliders(robot_from_sliders({"robot": "planar-2r", **values}), values)
>>> np.degrees(q).round(9).tolist()
[-45.0, 90.0]
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.arm.robot import Robot
from app.lab.spec import Param, Params, Shape
from app.robots import shared

__all__ = ["PLANT_GROUP", "dh_params", "joint_params", "joints_from_sliders", "per_joint_params",
           "plant_params",
           "per_joint_values", "robot_from_sliders", "robot_param", "robot_sliders"]

KEYS = ("q", "theta", "d", "a", "alpha")
PLANT_GROUP = "Plant (unknown to the controller)"


def robot_sliders(name: str, n_max: int = 6, dh: bool = True,
                  pose: str = "home") -> dict[str, float]:
    """The slider values of catalogue robot ``name``: q_i of its named ``pose`` (slider
    units) and, with ``dh``, its DH table (joints beyond its n: 0)."""
    robot = shared(name)
    home, shape = robot.pose(pose), Shape.of(robot)
    keys = KEYS if dh else KEYS[:1]
    out = {f"{key}{i + 1}": 0.0 for key in keys for i in range(n_max)}
    for i, lk in enumerate(robot.links):
        values = (home[i] * shape.joint_unit(i, "position")[1], math.degrees(lk.theta), lk.d,
                  lk.a, math.degrees(lk.alpha))
        out.update({f"{key}{i + 1}": round(float(v), 9)
                    for key, v in zip(keys, values[:len(keys)], strict=True)})
    return out


def robot_param(robots: Sequence[str], default: str, dh: bool = True, n_max: int = 6,
                also: Mapping[str, Any] | None = None) -> Param:
    """The robot picker; a choice brings the robot's slider values (`robot_sliders`) and
    the values ``also`` (e.g. a joint index back to 1)."""
    return Param("robot", "Robot", "", 0, 0, 0, default, "catalogue robot; its home pose"
                 + (" and DH table load" if dh else " loads") + " into the sliders",
                 kind="choice", options=tuple(robots), route="rebuild", group="Robot",
                 implies={r: {**robot_sliders(r, n_max, dh), **(also or {})} for r in robots})


def joint_params(default: str, n_max: int = 6, group: str = "Joints") -> tuple[Param, ...]:
    """q_1 .. q_n_max: joint angle [deg] or travel [cm], within the joint's limits."""
    d0 = robot_sliders(default, n_max, dh=False)
    return tuple(Param(f"q{i}", f"q{i}", "deg", -270.0, 270.0, 1.0, d0[f"q{i}"],
                       f"joint {i}: angle or travel, within its limits", group=group, joint=i,
                       per_joint="position") for i in range(1, n_max + 1))


def dh_params(default: str, n_max: int = 6) -> tuple[Param, ...]:
    """θ_i offset, d_i, a_i, α_i of every link i (seed 000 eq. (3.1)), route "rebuild"."""
    d0, out = robot_sliders(default, n_max), []
    for i in range(1, n_max + 1):
        kw = {"group": f"DH link {i}", "route": "rebuild", "joint": i}
        out += [Param(f"theta{i}", f"θ{i},0", "deg", -180.0, 180.0, 1.0, d0[f"theta{i}"],
                      f"angle offset about z_{i - 1}, (3.1)", **kw),
                Param(f"d{i}", f"d{i}", "m", -1.5, 1.5, 0.01, d0[f"d{i}"],
                      f"offset along z_{i - 1}, (3.1)", **kw),
                Param(f"a{i}", f"a{i}", "m", -1.5, 1.5, 0.01, d0[f"a{i}"],
                      f"length along x_{i}, (3.1)", **kw),
                Param(f"alpha{i}", f"α{i}", "deg", -180.0, 180.0, 1.0, d0[f"alpha{i}"],
                      f"twist about x_{i}, (3.1)", **kw)]
    return tuple(out)


def per_joint_params(name: str, label: str, unit: str, lo: float, hi: float, step: float,
                     default: float | Sequence[float], doc: str, n_max: int = 6,
                     **kw) -> tuple[Param, ...]:
    """``name``1 .. ``name``n_max: one slider per joint (``joint=i``: a joint the robot lacks
    has none), e.g. the diagonal entries T_i of seed 000 (5.9); ``default`` one value for
    all or one per joint.

    >>> [(p.name, p.label, p.joint, p.default) for p in per_joint_params(
    ...     "T", "T", "s", 0.01, 1, 0.01, (0.05, 0.1), "time constant", 2)]
    [('T1', 'T1', 1, 0.05), ('T2', 'T2', 2, 0.1)]
    """
    values = [default] * n_max if np.isscalar(default) else list(default)
    if len(values) != n_max:
        raise ValueError(f"{name}: need {n_max} defaults, got {len(values)}")
    return tuple(Param(f"{name}{i}", f"{label}{i}", unit, lo, hi, step, values[i - 1],
                       f"{doc}, joint {i}", joint=i, **kw) for i in range(1, n_max + 1))


def per_joint_values(params: Params, name: str, n: int, switch: str = "per_joint") -> Any:
    """params[name] (shared by all joints) or, with ``params[switch]`` on, the (n,) values
    of ``name``1 .. ``name``n (`per_joint_params`).

    >>> per_joint_values({"T": 0.1, "per_joint": False}, "T", 2)
    0.1
    >>> per_joint_values({"T": 0.1, "T1": 0.2, "T2": 0.3, "per_joint": True}, "T", 2).tolist()
    [0.2, 0.3]
    """
    if not params.get(switch, False):
        return params[name]
    return np.array([params[f"{name}{i}"] for i in range(1, n + 1)], dtype=float)


def plant_params(payload: float = 0.0, model_error: bool = True,
                 payload_doc: str = "point mass at the flange, added to the plant only",
                 group: str = PLANT_GROUP) -> tuple[Param, ...]:
    """What the plant has and its controller does not know (route "plant"): the payload
    m_L [kg] at the flange and, with ``model_error``, the factor M / M~ on the plant's link
    masses and inertias (`app.lab.sim_runtime.ArmSimRuntime.plant_robot`)."""
    out = (Param("payload", "m_L", "kg", 0.0, 20.0, 0.1, payload, payload_doc, route="plant",
                 group=group),)
    if model_error:
        out += (Param("model_error", "M / M̃", "", 0.5, 2.0, 0.05, 1.0, "plant link masses and "
                      "inertias scaled by this factor; the controller keeps its nominal model",
                      route="plant", group=group),)
    return out


def robot_from_sliders(params: Params) -> Robot:
    """The catalogue robot ``params["robot"]`` with the DH sliders' θ, d, a, α (inertia
    unchanged)."""
    robot = shared(params["robot"])
    for i in range(robot.n):
        k = i + 1
        robot = robot.with_link(i, theta=math.radians(params[f"theta{k}"]), d=params[f"d{k}"],
                                a=params[f"a{k}"], alpha=math.radians(params[f"alpha{k}"]))
    return robot


def joints_from_sliders(robot: Robot, params: Params) -> np.ndarray:
    """(n,) joint values in SI (rad, m) from the q_i sliders (deg, cm)."""
    shape = Shape.of(robot)
    return np.array([params[f"q{i + 1}"] / shape.joint_unit(i, "position")[1]
                     for i in range(robot.n)])
