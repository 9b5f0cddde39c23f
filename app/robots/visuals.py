"""How a catalogue robot is drawn: the mesh parts of ``assets/<robot>/visuals.json``.

`app.robots.meshes` writes the files; this module only reads them (no trimesh,
no mesh building at run time). A part is rigid in one DH frame K_i (i = 0: the
base), authored in that frame's coordinates. A robot whose DH table or base
mounting differs from its catalogue entry (edited live in dh-kinematics) has
no parts: it is drawn with capsules.

>>> from app.robots import shared
>>> [(v.mesh, v.frame) for v in visuals(shared("planar-2r"))][:2]
[('planar-2r/base.glb', 0), ('planar-2r/link1.glb', 1)]
>>> visuals(shared("planar-2r").with_link(0, a=0.6))
()
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from app.arm.robot import Robot

__all__ = ["ASSETS", "Visual", "mesh_path", "visuals"]

ASSETS = Path(__file__).resolve().parents[2] / "assets"


@dataclass(frozen=True)
class Visual:
    """One mesh part: the file under ``assets/``, the DH frame it is rigid in, its colour."""

    mesh: str
    frame: int
    color: tuple[int, int, int]


@cache
def _catalogue_parts(name: str) -> tuple[Visual, ...]:
    index = ASSETS / name / "visuals.json"
    if not index.is_file():
        return ()
    table = json.loads(index.read_text())
    return tuple(Visual(str(p["mesh"]), int(p["frame"]), tuple(int(c) for c in p["color"]))
                 for p in table["parts"])


def _same_geometry(a: Robot, b: Robot) -> bool:
    return (a.n == b.n and a.kinds == b.kinds and np.array_equal(a.T_w_0, b.T_w_0)
            and np.array_equal(a.dh_table(), b.dh_table()))


def visuals(robot: Robot) -> tuple[Visual, ...]:
    """The mesh parts of ``robot`` if it is a catalogue robot as catalogued, else ()."""
    from app.robots import names, shared

    if robot.name not in names():
        return ()
    parts = _catalogue_parts(robot.name)
    if not parts or not _same_geometry(robot, shared(robot.name)):
        return ()
    return parts


def mesh_path(mesh: str) -> Path:
    """The file of a part's ``mesh`` name (a path under ``assets/``; never outside it)."""
    path = (ASSETS / mesh).resolve()
    if ASSETS.resolve() not in path.parents:
        raise ValueError(f"mesh {mesh!r} is not under {ASSETS}")
    return path
