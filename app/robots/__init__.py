"""The robot catalogue: one module per robot, loaded by name.

>>> from app.robots import load, names
>>> "planar-2r" in names()
True
>>> load("planar-2r").n
2
"""

from __future__ import annotations

from functools import cache
from importlib import import_module

from app.arm.robot import Drive, Link, Robot

__all__ = ["Drive", "Link", "Robot", "load", "names", "shared"]

# catalogue id -> module in app.robots; each module defines ``make() -> Robot``.
_CATALOGUE: dict[str, str] = {
    "planar-2r": "planar_2r",
    "rr-sphere": "rr_sphere",
    "tr-robot": "tr_robot",
    "rrt": "rrt",
    "cylindrical-3": "cylindrical_3",
    "articulated-6r": "articulated_6r",
    "planar-3r": "planar_3r",
    "flexible-link": "flexible_link",
}


def names() -> list[str]:
    """The catalogue ids, in lecture order."""
    return list(_CATALOGUE)


def load(name: str) -> Robot:
    """A fresh `Robot` for catalogue id ``name`` (see `names()`)."""
    try:
        module = _CATALOGUE[name]
    except KeyError:
        raise KeyError(f"unknown robot {name!r}; catalogue: {names()}") from None
    return import_module(f"app.robots.{module}").make()


@cache
def shared(name: str) -> Robot:
    """The catalogue robot ``name``, built once per process and shared.

    A `Robot` is immutable (frozen dataclasses, read-only arrays; changes make
    copies), so one instance can serve every session; use `load` for a fresh one.
    """
    return load(name)
