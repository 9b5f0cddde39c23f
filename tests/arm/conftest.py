"""Robots shared by the tests of app.arm.

Fixtures, because with --import-mode=importlib the test modules cannot import each other:

- ``catalogue``: the loader ``catalogue(name)``; it skips (visibly) only while a
  catalogue module is not written yet.
- ``robot``: runs a test once per catalogue robot and random DH robot
  (`RANDOM_KINDS`), or once per name in the test's own
  ``@pytest.mark.parametrize("robot", [...], indirect=True)``: a catalogue
  name or "random-<kinds>".
- ``random_robot``: runs a test once per random DH robot.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from app.arm.robot import Robot
from app.robots import load, names

#: Joint kinds of the random DH robots; robot i is drawn with seed i + 1.
RANDOM_KINDS = ("R", "RP", "RRP", "PRRRPR", "RRRRRR", "RRRRRRR")
RANDOM_NAMES = [f"random-{kinds}" for kinds in RANDOM_KINDS]


def load_catalogue(name: str) -> Robot:
    """Load a catalogue robot; skip (visibly) only if its module is not written yet."""
    try:
        return load(name)
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.startswith("app.robots."):
            pytest.skip(f"catalogue module for {name} not in the tree yet")
        raise


def random_dh_robot(kinds: str, seed: int) -> Robot:
    """A robot with an arbitrary DH table (offsets, twists, lengths all non-zero)."""
    rng = np.random.default_rng(seed)
    table = np.column_stack([rng.uniform(-np.pi, np.pi, len(kinds)),
                             rng.uniform(-0.5, 0.5, len(kinds)),
                             rng.uniform(0.0, 0.6, len(kinds)),
                             rng.uniform(-np.pi, np.pi, len(kinds))])
    return Robot.from_dh(table, kinds=kinds, name=f"random-{kinds}")


def robot_named(name: str) -> Robot:
    """A catalogue robot, or the `RANDOM_KINDS` robot called "random-<kinds>"."""
    if name in RANDOM_NAMES:
        i = RANDOM_NAMES.index(name)
        return random_dh_robot(RANDOM_KINDS[i], seed=i + 1)
    return load_catalogue(name)


@pytest.fixture
def catalogue() -> Callable[[str], Robot]:
    return load_catalogue


@pytest.fixture(params=[*names(), *RANDOM_NAMES])
def robot(request: pytest.FixtureRequest) -> Robot:
    return robot_named(request.param)


@pytest.fixture(params=RANDOM_NAMES)
def random_robot(request: pytest.FixtureRequest) -> Robot:
    return robot_named(request.param)
