"""How the flexible joint is drawn (seed 001 §7.7): link, spring, rotor, motor housing, stand.

Along the joint axis z_0 (horizontal, through the pivot K_0) from the link backwards:
the link (a capsule from K_0 along the link, turned by q1), a torsion spring (a helix
polyline from the link hub to the rotor, twisted by q2 - q1), the rotor disc (turned by
q2), the motor housing and the stand (meshes fixed in K_0, `app.robots.meshes`), with a
mark on link and rotor and the frames K_0, K_1. The layout numbers are in
`app.robots.flexible_link` (drawing only: the model has no lengths along z_0).

The spring is ``TURNS`` turns of radius SPRING_RADIUS between z = SPRING_Z[0] (attached
to the link at the link's angle q1) and z = SPRING_Z[1] (attached to the rotor at q2):
at a fraction s in [0, 1] from the link end its angle about z_0, from x_0, is

    phi(s) = q1 + s (q2 - q1) + 2 pi TURNS s,

so its ends turn with link and rotor and the coil winds tighter or looser by q2 - q1.

>>> from app.sim.flexible_plant import FlexiblePlant
>>> scene, plant = FlexibleJointScene(), FlexiblePlant()
>>> sorted(scene.poses(plant)) == sorted(n.name for n in scene.nodes())
True
>>> P = spring_points(0.0, 0.1)
>>> np.allclose(P[[0, -1], :2], [[SPRING_RADIUS, 0.0], [SPRING_RADIUS * np.cos(0.1),
...                                                       SPRING_RADIUS * np.sin(0.1)]])
True
"""

from __future__ import annotations

import numpy as np

from app.arm.rotations import homogeneous
from app.lab.spec import SceneNode
from app.robots.flexible_link import LENGTH, ROTOR_Z, SPRING_RADIUS, SPRING_Z
from app.sim.flexible_plant import FlexiblePlant

__all__ = ["FlexibleJointScene", "TURNS", "spring_points"]

TURNS = 4
_SAMPLES = 24 * TURNS + 1
_S = np.linspace(0.0, 1.0, _SAMPLES)
LINK_COLOR, ROTOR_COLOR, SPRING_COLOR = (70, 130, 200), (150, 152, 160), (200, 170, 40)


def spring_points(q1: float, q2: float) -> np.ndarray:
    """(M, 3) the spring's helix in K_0 coordinates [m] for link angle q1, motor angle q2
    [rad] (module docstring); row 0 at the link end, the last row at the rotor."""
    phi = q1 + _S * (q2 - q1) + 2.0 * np.pi * TURNS * _S
    z = SPRING_Z[0] + _S * (SPRING_Z[1] - SPRING_Z[0])
    return np.column_stack((SPRING_RADIUS * np.cos(phi), SPRING_RADIUS * np.sin(phi), z))


class FlexibleJointScene:
    """The nodes and their poses (module docstring); ``data(plant)`` the spring's points."""

    def nodes(self) -> list[SceneNode]:
        return [SceneNode("link", "capsule", (LENGTH, 0.02), LINK_COLOR),
                SceneNode("rotor", "box", (0.15, 0.15, 0.016), ROTOR_COLOR),
                SceneNode("rotor_mark", "sphere", (0.016,), (230, 160, 40), label="q2"),
                SceneNode("link_mark", "sphere", (0.016,), (200, 60, 60), label="q1"),
                SceneNode("spring", "polyline", (0.006,), SPRING_COLOR, label="k"),
                SceneNode("housing", "mesh", (1.0,), (58, 60, 66),
                          mesh="flexible-link/motor_housing.glb"),
                SceneNode("stand", "mesh", (1.0,), (120, 122, 130), mesh="flexible-link/stand.glb"),
                SceneNode("K0", "frame", (0.12,), label="K0"),
                SceneNode("K1", "frame", (0.12,), label="K1")]

    def poses(self, plant: FlexiblePlant) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every node from the plant's frames and rotor pose."""
        K0, K1 = plant.frames()
        x_link, z_axis = (K1[:3, 3] - K0[:3, 3]) / LENGTH, K0[:3, 2]  # z: the joint axis
        link = homogeneous(np.column_stack((np.cross(z_axis, x_link), z_axis, x_link)), K0[:3, 3])
        R_rotor = plant.rotor_pose()[:3, :3]
        centre = K0[:3, 3] + ROTOR_Z * z_axis
        rotor = homogeneous(R_rotor, centre)
        return {"link": link, "rotor": rotor, "K0": K0, "K1": K1, "spring": K0,
                "housing": K0, "stand": K0,
                "rotor_mark": homogeneous(R_rotor, centre + 0.075 * R_rotor[:, 0]
                                        + 0.01 * z_axis),
                "link_mark": homogeneous(link[:3, :3], K0[:3, 3] - 0.025 * z_axis
                                       + 0.08 * x_link)}

    def data(self, plant: FlexiblePlant) -> dict[str, np.ndarray]:
        """{"spring": (M, 3)} in K_0 coordinates (the node's frame)."""
        q1, q2 = plant.q
        return {"spring": spring_points(float(q1), float(q2))}
