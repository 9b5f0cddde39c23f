"""The target sliders and gizmo (app.lab.target): seed 000 (2.12) one way, (2.14) back."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

import app.lab.target
from app.arm.rotations import euler_abc
from app.lab.target import TARGET, target_gizmo, target_params, target_pose, target_values


def test_pose_and_values_are_inverse_and_follow_2_12():
    rng = np.random.default_rng(4)
    for _ in range(50):
        v = dict(zip(TARGET, [*rng.uniform(-1.2, 1.2, 3), *rng.uniform(-179, 179, 2),
                              rng.uniform(-89, 89)], strict=True))
        v["B"], v["C"] = v["C"], v["B"]          # B within ±90: the first (2.14) branch
        T = target_pose(v)
        np.testing.assert_allclose(T[:3, :3], euler_abc(*(math.radians(v[k]) for k in "ABC")),
                                   atol=1e-15)
        np.testing.assert_allclose(T[:3, 3], [v["x"], v["y"], v["z"]])
        back = target_values(T)
        assert back == pytest.approx(v, abs=1e-8)


def test_params_cover_the_reach_and_the_gizmo_binds_them():
    params = {p.name: p for p in target_params({"x": 0.3, "C": 10.0}, reach=1.2)}
    assert list(params) == list(TARGET)
    assert (params["x"].min, params["x"].max, params["x"].unit) == (-1.2, 1.2, "m")
    assert (params["A"].unit, params["C"].default, params["y"].default) == ("deg", 10.0, 0.0)
    assert all(p.route == "scenario" for p in params.values())
    assert target_gizmo().binds == TARGET and target_gizmo(("x", "y")).kind == "gizmo"
    with pytest.raises(ValueError, match="bind 2"):
        target_gizmo(("x", "y", "z", "A"))


def test_docstring_examples():
    assert doctest.testmod(app.lab.target).failed == 0
