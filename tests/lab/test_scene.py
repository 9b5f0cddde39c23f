"""The arm drawing follows the DH construction: capsules end where the DH frames say."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import app.lab.charts
import app.lab.ghosts
import app.lab.ik_scene
import app.lab.runtime
import app.lab.scene
import app.lab.shape
import app.lab.sim_runtime
from app.arm.dh import world_frames
from app.lab.ghosts import GHOST_COLORS, GhostArms, batched_frames
from app.lab.scene import ArmScene, arrow_pose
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


@pytest.mark.parametrize("module", [app.lab.scene, app.lab.runtime, app.lab.ghosts, app.lab.shape,
                                    app.lab.sim_runtime, app.lab.charts, app.lab.ik_scene])
def test_docstring_examples(module):
    assert doctest.testmod(module).failed == 0


@given(tail=st.lists(st.floats(-2, 2), min_size=3, max_size=3),
       v=st.lists(st.floats(-3, 3), min_size=3, max_size=3))
@settings(max_examples=80, deadline=None)
def test_an_arrow_pose_carries_its_vector_in_z_on_a_right_handed_frame(tail, v):
    T = arrow_pose(tail, v)
    np.testing.assert_allclose(T[:3, 3], tail, atol=0)
    np.testing.assert_allclose(T[:3, 2], v, atol=1e-12)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    x, y = T[:3, 0], T[:3, 1]
    np.testing.assert_allclose([x @ x, y @ y, x @ y], [1, 1, 0], atol=1e-12)
    if np.linalg.norm(v) > 1e-9:
        np.testing.assert_allclose(np.cross(x, y), np.asarray(v) / np.linalg.norm(v), atol=1e-9)


@pytest.mark.parametrize("name", names())
def test_ghost_arms_are_each_arm_posed_by_forward_kinematics(name):
    robot = load(name)
    rng = np.random.default_rng(3)
    lo, hi = robot.q_limits
    Q = rng.uniform(lo, hi, size=(5, robot.n))
    ghosts = GhostArms(robot, 5, active=2)
    poses = ghosts.pose_array(Q)
    nodes = ghosts.nodes()
    assert len(nodes) == len(poses) and len({n.name for n in nodes}) == len(nodes)
    per = len(nodes) // 5
    for k in range(5):
        single = ArmScene(robot, prefix=f"ghost{k}/", frames=False, meshes=False)
        np.testing.assert_allclose(poses[k * per:(k + 1) * per],
                                   single.pose_array(world_frames(robot, Q[k])), atol=1e-12)
        assert {n.style for n in nodes[k * per:(k + 1) * per]} == {"highlight" if k == 2 else ""}
        assert {n.color for n in nodes[k * per:(k + 1) * per]} == {GHOST_COLORS[k]}
    assert ghosts.names == [n.name for n in nodes]
    np.testing.assert_array_equal(ghosts.pose_array(Q, batched_frames(robot, Q)), poses)
    assert ghosts.set_active(0) and not ghosts.set_active(0)
    assert ghosts.names == [n.name for n in ghosts.nodes()]
    with pytest.raises(ValueError, match="1 to 8"):
        GhostArms(robot, 9)
