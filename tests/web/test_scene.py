"""The batched scene: quaternions, capsule caps and ellipsoid axes against independent maths."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from app.lab.spec import SceneNode
from app.session import Session, lab_ids
from app.web.posepack import wxyz
from app.web.scene import SceneLayout, _axes_and_scale


def test_quaternions_match_scipy_on_random_and_half_turn_rotations():
    rng = np.random.default_rng(0)
    R = Rotation.random(500, random_state=1).as_matrix()
    half_turns = Rotation.from_rotvec(np.pi * rng.normal(size=(50, 3)) /
                                      np.linalg.norm(rng.normal(size=(50, 3)), axis=1,
                                                     keepdims=True)).as_matrix()
    for mats in (R, half_turns, np.eye(3)[None]):
        q = wxyz(mats)
        ref = Rotation.from_matrix(mats).as_quat()[:, [3, 0, 1, 2]]  # scipy: x, y, z, w
        same = np.minimum(np.abs(q - ref).max(axis=1), np.abs(q + ref).max(axis=1))
        assert same.max() < 1e-9
        assert np.allclose(Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix(), mats, atol=1e-9)


def test_quaternions_of_exact_half_turns_keep_the_axis_signs():
    # R = 2 n n^T - I: w = 0 and the skew part vanishes exactly, so the signs of
    # (x, y, z) must come from the symmetric part (q = (0, n) up to sign)
    for n in ([1, -1, 0], [0, 1, -1], [-1, 0, 1], [1, 2, -3], [0, 0, 1], [-2, 1, 1]):
        n = np.asarray(n, dtype=float) / np.linalg.norm(n)
        q = wxyz((2.0 * np.outer(n, n) - np.eye(3))[None])[0]
        assert min(np.abs(q - (0, *n)).max(), np.abs(q + (0, *n)).max()) < 1e-12, (n, q)


def test_capsule_becomes_a_cylinder_and_two_caps_at_its_ends():
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", [0.3, -0.7, 1.1]).as_matrix()
    T[:3, 3] = (0.1, 0.2, 0.3)
    lay = SceneLayout(1, [SceneNode("link", "capsule", (0.4, 0.05), (10, 20, 30))])
    frame = lay.pack({"link": T})
    caps = frame["/lab/v1/solid_sphere"]["batched_positions"]
    assert np.allclose(caps[0], T[:3, 3]) and np.allclose(caps[1], T[:3, 3] + 0.4 * T[:3, 2])
    cyl = next(g for g in lay.groups if g.shape == "cylinder")
    assert cyl.scales == [(0.05, 0.05, 0.4)] and cyl.colors == [(10, 20, 30)]


def test_ghost_parts_are_a_separate_translucent_group():
    lay = SceneLayout(2, [SceneNode("a", "sphere", (0.1,)),
                          SceneNode("ghost/a", "sphere", (0.1,), opacity=0.3)])
    by_name = {g.name: g for g in lay.groups}
    assert by_name["/lab/v2/ghost_sphere"].translucent
    assert by_name["/lab/v2/ghost_sphere"].opacities == [0.3]
    assert not by_name["/lab/v2/solid_sphere"].translucent


def test_ellipsoid_block_splits_into_rotation_and_semi_axes_even_when_one_collapses():
    R = Rotation.from_euler("zyx", [0.4, 0.2, -0.9]).as_matrix()
    for s in ([0.3, 0.2, 0.1], [0.3, 0.0, 0.1]):
        M = R @ np.diag(s)
        R_out, s_out = _axes_and_scale(M[None].copy())
        assert np.allclose(R_out[0] @ np.diag(np.where(np.array(s) > 0, s, 0)), M, atol=1e-12)
        assert np.allclose(R_out[0].T @ R_out[0], np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(R_out[0]), 1.0)
        assert np.allclose(s_out[0], np.maximum(s, 1e-4))


def test_left_handed_ellipsoid_axes_become_a_rotation_drawing_the_same_ellipsoid():
    U = Rotation.from_euler("zyx", [0.4, 0.2, -0.9]).as_matrix() @ np.diag([-1.0, 1.0, 1.0])
    s = np.array([0.3, 0.2, 0.1])
    R, s_out = _axes_and_scale((U * s)[None].copy())
    assert np.isclose(np.linalg.det(R[0]), 1.0)
    shape = R[0] @ np.diag(s_out[0] ** 2) @ R[0].T  # the quadric x^T (R S^2 R^T)^-1 x = 1
    np.testing.assert_allclose(shape, U @ np.diag(s ** 2) @ U.T, atol=1e-12)
    q = wxyz(R)
    np.testing.assert_allclose(Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix(), R, atol=1e-12)


def test_the_camera_frames_the_finite_part_of_a_diverged_scene():
    lay = SceneLayout(1, [SceneNode("a", "sphere", (0.1,)), SceneNode("b", "sphere", (0.1,))])
    T = np.tile(np.eye(4), (2, 1, 1))
    T[0, :3, 3] = (1.0, 2.0, 3.0)
    T[1, :3, 3] = np.nan
    centre, radius = lay.extent(T)
    assert centre.tolist() == [1.0, 2.0, 3.0] and np.isfinite(radius)
    T[0, :3, 3] = np.inf
    centre, radius = lay.extent(T)
    assert centre.tolist() == [0.0, 0.0, 0.0] and radius == 1.0


@pytest.mark.parametrize("lab", lab_ids())
def test_packing_the_pose_array_equals_packing_the_poses_by_name(lab):
    s = Session.open(lab)
    try:
        s.run(0.2)
        version, nodes = s.scene_nodes()
        lay = SceneLayout(version, nodes)
        by_name = lay.pack(s.scene_poses()).data.copy()
        np.testing.assert_array_equal(lay.pack(s.scene_pose_array()).data, by_name)
        with pytest.raises(ValueError, match="expected poses"):
            lay.pack(np.zeros((len(nodes) + 1, 4, 4)))
    finally:
        s.close()


@pytest.mark.parametrize("lab", lab_ids())
def test_every_lab_scene_packs_to_finite_arrays_of_matching_sizes(lab):
    s = Session.open(lab)
    try:
        s.run(0.2)
        version, nodes = s.scene_nodes()
        lay = SceneLayout(version, nodes)
        frame = lay.pack(s.scene_poses())
        assert frame.moved(frame) == [] and len(frame.moved(None)) == len(lay.entries)
        for g in lay.groups:
            arr = frame[g.name]
            assert arr["batched_positions"].shape == (len(g.nodes), 3)
            assert arr["batched_wxyzs"].shape == (len(g.nodes), 4)
            assert all(np.isfinite(a).all() for a in arr.values())
        assert len(lay.labels) == sum(1 for n in nodes if n.label)
    finally:
        s.close()
