"""The 3D view of one orientation: the frames of its turns side by side, a body, ω arrows.

For a lab about orientation parameters (euler-angles: seed 000 §2.5, seed 001 §2.1.4,
§3.2.5): the reference frame K_R, the frames after the first and second turn (K′, K″)
and the result K_W stand side by side, left to right as the page's camera looks at the
scene (from (1, -1.3, 0.8): its screen-right is the world direction (1.3, 1, 0)); a box
rides on K_W. At
K_W's origin the angular velocity ω = B(α) α̇ (`app.arm.orientation.rates`) is a solid
arrow, the share of each turn (column i of B times α̇_i) a thin one, and the direction the
angle rates serve worst a dashed one whose length grows as B loses rank:
``LOST_LENGTH (1 - σ_min/σ_max)``, the full length at a singularity (det B = 0), where no
angle rates turn K_W about it.

>>> from app.arm.orientation import frames, rates
>>> view = RotationView()
>>> F = frames("abc", (0.0, np.pi / 2, 0.0))
>>> P = view.poses(F, rates("abc", (0.0, np.pi / 2, 0.0), (0.1, 0.2, 0.3)))
>>> round(float(np.linalg.norm(P["lost"][:3, 2])), 12), P["lost"][:3, 3].round(4).tolist()
(0.35, [0.5944, 0.4572, 0.6])
"""

from __future__ import annotations

import numpy as np

from app.arm.orientation import Rates
from app.arm.rotations import EulerFrames, homogeneous
from app.lab.scene import arrow_pose
from app.lab.spec import SceneNode

__all__ = ["ACROSS", "ARROW_SCALE", "LOST_LENGTH", "RotationView"]

ARROW_SCALE = 0.8   # drawn arrow length [m] per rad/s of angular velocity
ACROSS = np.array([1.3, 1.0, 0.0]) / np.hypot(1.3, 1.0)  # screen-right of the page's camera
LOST_LENGTH = 0.35  # [m] the dashed arrow at a singularity
OMEGA_COLOR, TERM_COLOR, LOST_COLOR = (235, 120, 20), (120, 120, 130), (200, 30, 30)


class RotationView:
    """Scene nodes and poses of K_R, K′, K″, K_W, a body and the ω arrows.

    places: where each frame's origin is along ``ACROSS`` [m]; height: their world z [m];
    labels: the names shown for (K_R, K′, K″, K_W).
    """

    def __init__(self, places: tuple[float, float, float, float] = (-0.75, -0.25, 0.25, 0.75),
                 height: float = 0.6, labels: tuple[str, ...] = ("K_R", "K′", "K″", "K_W")):
        self.names = ("K_R", "K1", "K2", "K_W")
        self.places, self.height, self.labels = places, height, labels

    def nodes(self) -> list[SceneNode]:
        frames = [SceneNode(name, "frame", (0.4,), label=label)
                  for name, label in zip(self.names, self.labels, strict=True)]
        terms = [SceneNode(f"term{i}", "arrow", (0.008,), TERM_COLOR) for i in (1, 2, 3)]
        return [*frames, SceneNode("body", "box", (0.2, 0.12, 0.05), (90, 160, 220), 0.5),
                *terms, SceneNode("omega", "arrow", (0.015,), OMEGA_COLOR),
                SceneNode("lost", "arrow", (0.01,), LOST_COLOR, style="dashed")]

    def poses(self, F: EulerFrames, r: Rates) -> dict[str, np.ndarray]:
        """World poses from the frames ``F`` (K′, K″, K_W in K_R) and the rates ``r``."""
        rots = (np.eye(3), F.R_R_1, F.R_R_2, F.R_R_W)
        out = {name: homogeneous(R, y * ACROSS + (0.0, 0.0, self.height))
               for name, R, y in zip(self.names, rots, self.places, strict=True)}
        origin = out["K_W"][:3, 3]
        out["body"] = out["K_W"].copy()
        for i, term in enumerate(r.terms, start=1):
            out[f"term{i}"] = arrow_pose(origin, ARROW_SCALE * term)
        out["omega"] = arrow_pose(origin, ARROW_SCALE * r.omega)
        fading = 1.0 - r.sigma[-1] / r.sigma[0] if r.sigma[0] > 0 else 1.0
        out["lost"] = arrow_pose(origin, LOST_LENGTH * fading * r.lost)
        return out
