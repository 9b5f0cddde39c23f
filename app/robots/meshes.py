"""The catalogue robots' looks: meshes made with trimesh, written to ``assets/``.

``python -m app.robots.meshes`` (re)writes ``assets/<robot>/<part>.glb`` and
``assets/<robot>/visuals.json``; both are committed, so a server never builds
meshes. Each part is rigid in one DH frame K_i of its robot (i = 0 is the
base) and is authored in that frame's coordinates [m], so its world pose is
the frame's pose T_w_i: ``visuals.json`` lists ``{"mesh", "frame", "color"}``
per part. The shapes follow the DH geometry of the catalogue table (seed 000
§3.3: link i runs from o_{i-1} along z_{i-1} by d_i, then along x_i by a_i):

- articulated-6r: an industrial arm in the RV6 manner — pedestal with the
  joint-1 motor, waist turret, shoulder housing (joint-2 motor on its axis),
  tapered upper arm, elbow housing (joint-3 motor), forearm with the wrist
  motors at its rear, wrist and flange.
- planar-2r: two tapered links with their joint housings (direct drive).
- cylindrical-3, rrt, tr-robot: columns, carriages and rails for their prismatic
  joints, motor housings on the revolute axes.
- flexible-link: the motor housing on the joint axis behind the rotor and a stand (the
  link, rotor and spring move: `app.lab.flexible_runtime.FlexibleJointScene` draws them).

A robot edited live (dh-kinematics changes its table) no longer matches its
meshes; `app.lab.scene.ArmScene` then draws capsules.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

__all__ = ["ASSETS", "Part", "parts", "write"]

ASSETS = Path(__file__).resolve().parents[2] / "assets"

ORANGE = (232, 108, 28)
DARK = (58, 60, 66)
GREY = (120, 122, 130)
SILVER = (188, 190, 196)
BLUE = (70, 130, 200)


@dataclass(frozen=True)
class Part:
    """One mesh of a robot: ``mesh`` in frame K_``frame`` coordinates [m]."""

    name: str
    frame: int
    color: tuple[int, int, int]
    mesh: trimesh.Trimesh


def _axis_rotation(axis: str) -> np.ndarray:
    """(4, 4) rotation taking +z to the named axis (trimesh primitives run along z)."""
    if axis == "z":
        return np.eye(4)
    if axis == "x":
        return trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0))
    return trimesh.transformations.rotation_matrix(-np.pi / 2, (1, 0, 0))


def cylinder(axis: str, radius: float, z0: float, z1: float,
             at: Iterable[float] = (0.0, 0.0, 0.0), sections: int = 32) -> trimesh.Trimesh:
    """A cylinder along ``axis`` from coordinate z0 to z1 on that axis, through ``at``."""
    m = trimesh.creation.cylinder(radius=radius, height=abs(z1 - z0), sections=sections)
    m.apply_translation((0.0, 0.0, 0.5 * (z0 + z1)))
    m.apply_transform(_axis_rotation(axis))
    m.apply_translation(tuple(at))
    return m


def tapered(p0: Iterable[float], r0: float, p1: Iterable[float], r1: float) -> trimesh.Trimesh:
    """A tapered capsule: the convex hull of two spheres (a smooth cast link)."""
    a = trimesh.creation.icosphere(subdivisions=2, radius=r0)
    a.apply_translation(tuple(p0))
    b = trimesh.creation.icosphere(subdivisions=2, radius=r1)
    b.apply_translation(tuple(p1))
    return trimesh.util.concatenate([a, b]).convex_hull


def slab(corners: Iterable[Iterable[float]], half_width: float, axis: str) -> trimesh.Trimesh:
    """The convex hull of a planar outline (points in the plane normal to ``axis``),
    thickened by ``half_width`` on both sides: a flat link plate."""
    k = "xyz".index(axis)
    pts = []
    for c in corners:
        for s in (-half_width, half_width):
            p = list(c)
            p[k] = s
            pts.append(p)
    return trimesh.convex.convex_hull(np.asarray(pts, dtype=float))


def _articulated_6r() -> list[Part]:
    from app.robots.articulated_6r import A2, D1, D4, D6

    # K_0: floor, z_0 up. K_1: shoulder centre, z_1 = joint-2 axis, y_1 = z_0 (up).
    # K_2: elbow, x_2 along the upper arm (elbow -> shoulder is -x_2), z_2 = joint-3 axis.
    # K_3: elbow, z_3 along the forearm. K_4 = K_5: wrist centre (the forearm is -y_4 ...
    # +y_4 points back to the elbow), z_4 = joint-5 axis, z_5 = joint-6 axis. K_6: flange.
    return [
        Part("pedestal", 0, GREY, trimesh.util.concatenate([
            cylinder("z", 0.17, 0.0, 0.05),
            cylinder("z", 0.13, 0.05, D1 - 0.22),
        ])),
        Part("motor1", 0, DARK, cylinder("z", 0.06, 0.08, 0.24, at=(-0.16, 0.0, 0.0))),
        Part("turret", 1, ORANGE, trimesh.util.concatenate([
            cylinder("y", 0.15, -0.22, -0.12),
            slab([(-0.12, -0.13, 0), (0.12, -0.13, 0), (0.09, 0.06, 0), (-0.09, 0.06, 0)],
                 0.10, "z"),
        ])),
        Part("motor2", 1, DARK, cylinder("z", 0.085, 0.10, 0.24)),
        Part("upper_arm", 2, ORANGE, trimesh.util.concatenate([
            tapered((-A2, 0.0, 0.0), 0.095, (0.0, 0.0, 0.0), 0.075),
            slab([(-A2 - 0.02, -0.10, 0), (-A2 + 0.08, -0.11, 0), (-0.06, -0.08, 0),
                  (-0.02, 0.06, 0), (-A2 + 0.04, 0.09, 0)], 0.065, "z"),
        ])),
        Part("motor3", 2, DARK, cylinder("z", 0.07, -0.16, -0.07)),
        Part("forearm", 3, ORANGE, trimesh.util.concatenate([
            tapered((0.0, 0.0, 0.0), 0.085, (0.0, 0.0, D4 - 0.10), 0.05),
            cylinder("z", 0.08, -0.02, 0.12),
        ])),
        Part("wrist_motors", 3, DARK, cylinder("z", 0.07, -0.17, -0.02)),
        Part("wrist", 4, ORANGE, trimesh.util.concatenate([
            cylinder("y", 0.05, 0.0, 0.10),
            cylinder("z", 0.045, -0.06, 0.06),
        ])),
        Part("wrist_pitch", 5, SILVER, cylinder("z", 0.038, 0.0, 0.065)),
        Part("flange", 6, SILVER, cylinder("z", 0.042, -D6 + 0.065, 0.0)),
    ]


def _planar_2r() -> list[Part]:
    from app.robots.planar_2r import H1, H2

    # K_0: base, z_0 = joint-1 axis (horizontal in the world), x_0 along the arm at q = 0.
    # K_1 at the elbow (link 1 runs along -x_1 back to K_0), K_2 at the tip.
    return [
        Part("base", 0, GREY, trimesh.util.concatenate([
            cylinder("z", 0.07, -0.09, -0.03),
            slab([(-0.06, -0.22, 0), (0.06, -0.22, 0), (0.03, 0.0, 0), (-0.03, 0.0, 0)],
                 0.02, "z").apply_translation((0.0, 0.0, -0.06)),
        ])),
        Part("link1", 1, BLUE, tapered((-H1, 0.0, 0.0), 0.045, (0.0, 0.0, 0.0), 0.035)),
        Part("joint1", 1, DARK, cylinder("z", 0.055, -0.03, 0.03, at=(-H1, 0.0, 0.0))),
        Part("link2", 2, BLUE, tapered((-H2, 0.0, 0.0), 0.032, (0.0, 0.0, 0.0), 0.022)
             .apply_translation((0.0, 0.0, 0.04))),
        Part("joint2", 2, DARK, cylinder("z", 0.042, -0.03, 0.08, at=(-H2, 0.0, 0.0))),
    ]


def _cylindrical_3() -> list[Part]:
    from app.robots.cylindrical_3 import ARM, COLUMN, D1

    # K_1 on the column axis d_1 up, turning with q1; the carriage K_2 rides d_2 higher
    # with z_2 horizontal; the arm's tip is K_3, the arm runs back along -z_3.
    return [
        Part("base", 0, GREY, cylinder("z", 0.17, 0.0, 0.06)),
        Part("motor1", 0, DARK, cylinder("z", 0.05, 0.06, 0.20, at=(-0.17, 0.0, 0.0))),
        Part("column", 1, SILVER, cylinder("z", 0.06, 0.05 - D1, COLUMN - D1)),
        Part("carriage", 2, ORANGE, trimesh.creation.box(extents=(0.17, 0.17, 0.17))),
        Part("motor3", 2, DARK, cylinder("y", 0.045, 0.085, 0.16)),
        Part("arm", 3, SILVER, trimesh.util.concatenate([
            cylinder("z", 0.03, -ARM, 0.0),
            trimesh.creation.box(extents=(0.09, 0.04, 0.04)).apply_translation((0, 0, 0.02)),
        ])),
    ]


def _rrt() -> list[Part]:
    from app.robots.rrt import BOOM, H1

    # z_0 points down (K_0 on the floor); K_1 = K_2 at the shoulder, h_1 up, where the
    # column (down = +y_1) meets the joint-2 axis z_1 (= y_2); the boom slides along z_2
    # and its tip is K_3.
    return [
        Part("base", 0, GREY, cylinder("z", 0.16, -0.06, 0.0)),
        Part("motor1", 0, DARK, cylinder("z", 0.05, -0.22, -0.06, at=(-0.16, 0.0, 0.0))),
        Part("column", 1, ORANGE, cylinder("y", 0.07, 0.0, H1 - 0.05)),
        Part("motor2", 1, DARK, cylinder("z", 0.06, 0.09, 0.20)),
        Part("shoulder", 2, ORANGE, trimesh.util.concatenate([
            cylinder("y", 0.09, -0.09, 0.09),
            cylinder("z", 0.05, -0.15, 0.25),
        ])),
        Part("boom", 3, SILVER, cylinder("z", 0.03, -BOOM, 0.0)),
    ]


def _tr_robot() -> list[Part]:
    from app.robots.tr_robot import R2, SLIDE_HEIGHT, L

    # x_0 up, z_0 along the slide; the carriage K_1 rides q1 along z_0; the pendulum's tip
    # is K_2 (the rod runs back along -x_2 to the joint, whose axis is z_1).
    posts = [trimesh.creation.box(extents=(SLIDE_HEIGHT, 0.05, 0.05)).apply_translation(
        (-0.5 * SLIDE_HEIGHT, 0.0, z)) for z in (-0.72, 0.72)]
    return [
        Part("rail", 0, GREY, trimesh.util.concatenate([
            trimesh.creation.box(extents=(0.05, 0.05, 1.5)), *posts])),
        Part("carriage", 1, ORANGE, trimesh.creation.box(extents=(0.12, 0.2, 0.2))),
        Part("motor2", 1, DARK, cylinder("z", 0.05, 0.10, 0.18)),
        Part("pendulum", 2, BLUE, tapered((-L, 0.0, 0.0), R2, (0.0, 0.0, 0.0), R2)),
    ]


def _rr_sphere() -> list[Part]:
    from app.robots.rr_sphere import A2, D1

    # K_1 at the shoulder, the crossing of z_0 and z_1 (y_1 up, the column below it);
    # K_2 at the TCP on the sphere, the arm running back along -x_2.
    return [
        Part("base", 0, GREY, cylinder("z", 0.15, 0.0, 0.05)),
        Part("motor1", 0, DARK, cylinder("z", 0.05, 0.05, 0.20, at=(-0.15, 0.0, 0.0))),
        Part("column", 1, ORANGE, cylinder("y", 0.06, 0.04 - D1, -0.05)),
        Part("shoulder", 1, ORANGE, cylinder("z", 0.08, -0.08, 0.08)),
        Part("motor2", 1, DARK, cylinder("z", 0.055, 0.08, 0.17)),
        Part("arm", 2, BLUE, tapered((-A2, 0.0, 0.0), 0.045, (0.0, 0.0, 0.0), 0.03)),
    ]


def _planar_3r() -> list[Part]:
    from app.robots.planar_3r import LENGTHS

    a1, a2, a3 = LENGTHS
    return [  # as planar-2r, one more link, each link a layer further out along z
        *[p for p in _planar_2r() if p.name == "base"],
        Part("link1", 1, BLUE, tapered((-a1, 0.0, 0.0), 0.04, (0.0, 0.0, 0.0), 0.032)),
        Part("joint1", 1, DARK, cylinder("z", 0.05, -0.03, 0.03, at=(-a1, 0.0, 0.0))),
        Part("link2", 2, BLUE, tapered((-a2, 0.0, 0.0), 0.03, (0.0, 0.0, 0.0), 0.024)
             .apply_translation((0.0, 0.0, 0.03))),
        Part("joint2", 2, DARK, cylinder("z", 0.04, -0.03, 0.06, at=(-a2, 0.0, 0.0))),
        Part("link3", 3, BLUE, tapered((-a3, 0.0, 0.0), 0.022, (0.0, 0.0, 0.0), 0.016)
             .apply_translation((0.0, 0.0, 0.04))),
        Part("joint3", 3, DARK, cylinder("z", 0.03, 0.0, 0.08, at=(-a3, 0.0, 0.0))),
    ]


def _flexible_link() -> list[Part]:
    from app.robots.flexible_link import HOUSING_Z, PIVOT_HEIGHT, STAND_Z

    # K_0 at the pivot, z_0 the joint axis (horizontal), x_0 down: the motor housing behind
    # the rotor disc on z_0 (a can, a flange towards the rotor, the shaft stub), and the
    # stand from the housing down to the floor (x_0 = PIVOT_HEIGHT).
    z0, z1 = HOUSING_Z
    return [
        Part("motor_housing", 0, DARK, trimesh.util.concatenate([
            cylinder("z", 0.065, z0, z1 - 0.012),
            cylinder("z", 0.075, z1 - 0.014, z1),
            cylinder("z", 0.012, z1, z1 + 0.02),
        ])),
        Part("stand", 0, GREY, trimesh.util.concatenate([
            trimesh.creation.box(extents=(PIVOT_HEIGHT, 0.06, 0.05)).apply_translation(
                (PIVOT_HEIGHT / 2, 0.0, STAND_Z)),
            trimesh.creation.box(extents=(0.03, 0.3, 0.3)).apply_translation(
                (PIVOT_HEIGHT - 0.015, 0.0, STAND_Z + 0.08)),
        ])),
    ]


_BUILDERS = {"articulated-6r": _articulated_6r, "planar-2r": _planar_2r,
             "flexible-link": _flexible_link,
             "rr-sphere": _rr_sphere, "planar-3r": _planar_3r,
             "cylindrical-3": _cylindrical_3, "rrt": _rrt, "tr-robot": _tr_robot}


def parts(robot: str) -> list[Part]:
    """The parts of catalogue robot ``robot`` (empty: it is drawn with capsules)."""
    builder = _BUILDERS.get(robot)
    return builder() if builder is not None else []


def write(root: Path = ASSETS) -> list[Path]:
    """Write every robot's GLB parts and visuals.json under ``root``; the paths written."""
    written = []
    for robot in _BUILDERS:
        folder = root / robot
        folder.mkdir(parents=True, exist_ok=True)
        table = []
        for part in parts(robot):
            path = folder / f"{part.name}.glb"
            mesh = part.mesh.copy()
            mesh.merge_vertices()
            path.write_bytes(mesh.export(file_type="glb"))
            written.append(path)
            table.append({"mesh": f"{robot}/{part.name}.glb", "frame": part.frame,
                          "color": list(part.color)})
        index = folder / "visuals.json"
        index.write_text(json.dumps({"robot": robot, "parts": table}, indent=1) + "\n")
        written.append(index)
    return written


if __name__ == "__main__":
    for p in write():
        print(p.relative_to(ASSETS.parent))
