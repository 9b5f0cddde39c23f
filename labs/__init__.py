"""The lab registry: every module in ``labs/`` that defines ``SPEC`` (a LabSpec) is a lab.

A lab module is one lecture section made tangible: its docstring cites the
seed sections, ``SPEC`` declares the parameters (the lecture's symbols,
units, ranges), signals, plots, actions and the text shown beside the scene,
and ``SPEC.build(params)`` assembles the running model (app.lab.runtime).

Lecture order first, any further labs after them by id:

>>> ids().index("euler-angles") < ids().index("dh-kinematics") < ids().index("mrac")
True
>>> spec("mrac").section.startswith("Seed 000")
True
"""

from __future__ import annotations

import pkgutil
from functools import cache
from importlib import import_module

from app.lab.spec import LabSpec

__all__ = ["ids", "spec", "specs"]

#: The order of the landing page (lecture order).
ORDER = ("frames", "euler-angles", "dh-kinematics", "jacobian-statics", "inverse-kinematics",
         "path-planning", "trajectories", "dynamics", "actuators", "joint-pid",
         "reference-model", "cascade", "mrac", "nonlinear-control", "flexible-joint",
         "constrained-dynamics", "impedance", "camera-vision", "visual-servo")


@cache
def specs() -> dict[str, LabSpec]:
    """Every lab's spec by id, lecture order first."""
    found: dict[str, LabSpec] = {}
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_"):
            continue
        module = import_module(f"{__name__}.{info.name}")
        lab = getattr(module, "SPEC", None)
        if isinstance(lab, LabSpec):
            if lab.id in found:
                raise RuntimeError(f"two labs share the id {lab.id!r}")
            found[lab.id] = lab
    rank = {lab_id: i for i, lab_id in enumerate(ORDER)}
    return dict(sorted(found.items(), key=lambda kv: (rank.get(kv[0], len(ORDER)), kv[0])))


def ids() -> list[str]:
    """Lab ids in landing-page order."""
    return list(specs())


def spec(lab_id: str) -> LabSpec:
    """The spec of ``lab_id`` (KeyError naming the known ids otherwise)."""
    try:
        return specs()[lab_id]
    except KeyError:
        raise KeyError(f"unknown lab {lab_id!r}; labs: {ids()}") from None
