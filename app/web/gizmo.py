"""A `gizmo` node's pose from its bound parameters, and the parameters from a drag.

A gizmo binds 2 parameters (x, y: a target in its node's x-y plane), 3 (x, y, z)
or 6 (x, y, z, A, B, C): a position in metres (the parameters' own unit, m / cm /
mm, is converted) and seed 000's Z-Y-X Euler angles, R = Rz(A) Ry(-B) Rx(C) (eq.
(2.12)), inverse (2.14) (`app.arm.rotations.abc_from_matrix`), in degrees or
radians as the parameters say. The bound values are expressed in the gizmo
node's frame (its pose from the runtime; the identity: the world).

>>> from app.lab.spec import Param
>>> ps = {p.name: p for p in (Param("x", "x", "cm", -100, 100, 1, 0),
...                          Param("y", "y", "m", -1, 1, 0.01, 0),
...                          Param("z", "z", "m", -1, 1, 0.01, 0))}
>>> T = bound_pose(("x", "y", "z"), {"x": 50.0, "y": 0.25, "z": 0.0}, ps)
>>> T[:3, 3].tolist()
[0.5, 0.25, 0.0]
>>> bound_values(("x", "y", "z"), T, ps)
{'x': 50.0, 'y': 0.25, 'z': 0.0}
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.arm.rotations import abc_from_matrix, euler_abc
from app.lab.spec import Param

__all__ = ["bound_pose", "bound_values", "unit_factor"]

_LENGTH = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_ANGLE = {"deg": math.pi / 180.0, "rad": 1.0}


def unit_factor(p: Param, angle: bool) -> float:
    """SI units per unit of ``p`` (m per cm, rad per deg); ValueError for another unit."""
    table = _ANGLE if angle else _LENGTH
    if p.unit not in table:
        raise ValueError(f"gizmo parameter {p.name!r}: unit {p.unit!r} is not one of "
                         f"{sorted(table)}")
    return table[p.unit]


def bound_pose(binds: Sequence[str], params: Mapping[str, Any],
               spec_params: Mapping[str, Param]) -> np.ndarray:
    """(4, 4) pose of the bound values in the gizmo node's frame."""
    T = np.eye(4)
    for i, name in enumerate(binds[:3]):
        T[i, 3] = float(params[name]) * unit_factor(spec_params[name], angle=False)
    if len(binds) == 6:
        A, B, C = (float(params[n]) * unit_factor(spec_params[n], angle=True)
                   for n in binds[3:])
        T[:3, :3] = euler_abc(A, B, C)
    return T


def bound_values(binds: Sequence[str], T: np.ndarray, spec_params: Mapping[str, Param]
                 ) -> dict[str, float]:
    """The bound parameters of a pose (4, 4) in the gizmo node's frame (the drag), in
    their own units; rounded to 1e-9 of a unit (float noise of the round trip)."""
    out = {}
    for i, name in enumerate(binds[:3]):
        out[name] = round(float(T[i, 3]) / unit_factor(spec_params[name], angle=False), 9)
    if len(binds) == 6:
        abc = abc_from_matrix(np.asarray(T[:3, :3], dtype=float))
        for name, v in zip(binds[3:], (abc.A, abc.B, abc.C), strict=True):
            out[name] = round(float(v) / unit_factor(spec_params[name], angle=True), 9)
    return out
