"""The catalogue robots' meshes: committed, current, and wrapped around their DH chain."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from app.arm.dh import frames
from app.lab.scene import ArmScene
from app.robots import meshes, shared
from app.robots.visuals import ASSETS, mesh_path, visuals

MESHED = ["articulated-6r", "planar-2r", "cylindrical-3", "rrt", "tr-robot", "rr-sphere",
          "planar-3r"]


@pytest.mark.parametrize("name", MESHED)
def test_committed_meshes_are_what_the_generator_makes(name):
    """assets/ is data written by app.robots.meshes; a changed generator must be rerun."""
    made = {f"{name}/{p.name}.glb": p for p in meshes.parts(name)}
    listed = visuals(shared(name))
    assert [v.mesh for v in listed] == list(made)
    for v in listed:
        loaded = trimesh.load(mesh_path(v.mesh), force="mesh")
        fresh = made[v.mesh].mesh.copy()
        fresh.merge_vertices()
        assert v.frame == made[v.mesh].frame and v.color == made[v.mesh].color
        assert np.allclose(np.sort(loaded.vertices, axis=0), np.sort(fresh.vertices, axis=0),
                           atol=1e-6)
        assert len(loaded.faces) < 2000  # sent once per tab: keep it light


def _hull_distance(hull: trimesh.Trimesh, pts: np.ndarray) -> np.ndarray:
    """How far (m) each point lies outside a convex hull (<= 0: inside), from its faces'
    planes: the largest signed plane distance is a lower bound that is 0 inside."""
    n = hull.face_normals
    d = np.einsum("fk,fk->f", n, hull.triangles[:, 0])
    return np.max(pts @ n.T - d, axis=1)


@pytest.mark.parametrize("name", MESHED)
def test_the_meshes_wrap_the_dh_chain_in_every_pose(name):
    """Every point of every link segment o_{i-1} -> corner -> o_i (seed 000 §3.3) lies in,
    or within 3 cm of, one of the robot's mesh parts posed by forward kinematics."""
    robot = shared(name)
    parts = [(v.frame, trimesh.load(mesh_path(v.mesh), force="mesh").convex_hull)
             for v in visuals(robot)]
    for pose in robot.poses.values():
        F = frames(robot, pose)
        pts = []
        for i, lk in enumerate(robot.links):
            o0, o1 = F[i][:3, 3], F[i + 1][:3, 3]
            corner = o0 + lk.d * F[i][:3, 2]
            for a, b in ((o0, corner), (corner, o1)):
                pts += [a + s * (b - a) for s in np.linspace(0.0, 1.0, 9)]
        pts = np.asarray(pts)
        gap = np.min([_hull_distance(m.copy().apply_transform(F[k]), pts) for k, m in parts],
                     axis=0)
        assert np.all(gap < 0.03), (name, pts[gap >= 0.03], gap.max())


def test_an_edited_robot_falls_back_to_capsules():
    robot = shared("articulated-6r")
    meshed = [n.kind for n in ArmScene(robot).nodes()]
    edited = [n.kind for n in ArmScene(robot.with_link(1, a=0.5)).nodes()]
    assert "mesh" in meshed and "capsule" not in meshed
    assert "mesh" not in edited and "capsule" in edited
    assert "mesh" not in [n.kind for n in ArmScene(robot, meshes=False).nodes()]


def test_mesh_parts_ride_on_their_frames():
    robot = shared("articulated-6r")
    arm = ArmScene(robot)
    q = robot.pose("ready")
    F = robot.T_w_0 @ frames(robot, q)
    poses = arm.poses(F)
    for k, v in enumerate(arm.visuals):
        assert np.allclose(poses[f"part{k}"], F[v.frame])


def test_mesh_files_stay_inside_assets():
    with pytest.raises(ValueError):
        mesh_path("../pyproject.toml")
    assert ASSETS.is_dir()
