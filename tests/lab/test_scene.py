"""The arm drawing follows the DH construction: capsules end where the DH frames say."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import app.lab.runtime
import app.lab.scene
from app.arm.dh import world_frames
from app.lab.scene import ArmScene
from app.robots import load, names


@pytest.mark.parametrize("name", names())
def test_link_capsules_run_from_frame_to_frame_along_z_then_x(name):
    robot = load(name)
    arm = ArmScene(robot)
    nodes = {n.name: n for n in arm.nodes()}
    rng = np.random.default_rng(0)
    lo, hi = robot.q_limits
    for _ in range(3):
        q = rng.uniform(lo, hi)
        F = world_frames(robot, q)
        P = arm.poses(F)
        assert set(P) == set(nodes)
        for i, lk in enumerate(robot.links, start=1):
            o_prev, o_i, x_i, z_prev = F[i - 1][:3, 3], F[i][:3, 3], F[i][:3, 0], F[i - 1][:3, 2]
            corner = o_i - lk.a * x_i
            if f"link{i}a" in nodes:
                T, length = P[f"link{i}a"], nodes[f"link{i}a"].size[0]
                np.testing.assert_allclose(T[:3, 3], corner, atol=1e-12)
                np.testing.assert_allclose(T[:3, 3] + length * T[:3, 2], o_i, atol=1e-12)
            if f"link{i}d" in nodes:
                T, length = P[f"link{i}d"], nodes[f"link{i}d"].size[0]
                np.testing.assert_allclose(np.abs(T[:3, 2] @ z_prev), 1.0, atol=1e-12)
                end = T[:3, 3] + length * T[:3, 2]
                if lk.kind == "R":
                    np.testing.assert_allclose(T[:3, 3], o_prev, atol=1e-12)
                np.testing.assert_allclose(end, corner, atol=1e-12)
            for T in P.values():  # every pose is a rigid transform
                np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
            np.testing.assert_allclose(P[f"K{i}"], F[i], atol=1e-15)


def test_ghost_nodes_are_prefixed_and_translucent():
    robot = load("planar-2r")
    ghost = ArmScene(robot, prefix="ghost/", opacity=0.3, frames=False)
    nodes = ghost.nodes()
    assert all(n.name.startswith("ghost/") and n.opacity == 0.3 for n in nodes)
    assert not any(n.kind == "frame" for n in nodes)


@pytest.mark.parametrize("module", [app.lab.scene, app.lab.runtime])
def test_docstring_examples(module):
    assert doctest.testmod(module).failed == 0
