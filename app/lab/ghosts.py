"""Several ghost arms of one robot (LABS.md S6): IK solutions, PRM samples, via points.

`GhostArms` draws up to `MAX_GHOSTS` translucent copies of an arm (capsules, no
frames), each with its own node prefix ``ghost<k>/`` and one colour (joints too); the one in use
is drawn with ``style="highlight"`` and more opaque. `GhostArms.pose_array(Q)`
poses all of them from a list of joint vectors Q (m, n) at once: the DH frames of
every ghost by one batched product per link (`batched_frames`, seed 000 eq.
(3.1)-(3.3)) and every node by one batched product F[:, src] C.

>>> from app.robots import load
>>> ghosts = GhostArms(load("planar-2r"), 3, active=1)
>>> [n.name for n in ghosts.nodes()][:3], {n.style for n in ghosts.nodes()}
(['ghost0/link1a', 'ghost0/joint1', 'ghost0/link2a'], {'', 'highlight'})
>>> ghosts.pose_array(np.zeros((3, 2))).shape
(12, 4, 4)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from app.arm.robot import Robot
from app.lab.scene import ArmScene
from app.lab.spec import SceneNode

__all__ = ["GHOST_COLORS", "MAX_GHOSTS", "GhostArms", "batched_frames"]

MAX_GHOSTS = 8
#: One colour per ghost, distinguishable on the page's white background.
GHOST_COLORS = ((30, 150, 80), (200, 90, 30), (120, 70, 190), (20, 130, 170),
                (190, 40, 120), (140, 120, 20), (60, 60, 60), (0, 100, 200))
OPACITY, HIGHLIGHT_OPACITY = 0.35, 0.7


def batched_frames(robot: Robot, Q: np.ndarray) -> np.ndarray:
    """(m, n+1, 4, 4) world DH frames T_w_i of ``robot`` at m joint vectors Q (m, n).

    T_w_i = T_w_0 A_1(q_1) ... A_i(q_i) with A_i = Rot(z, θ_i) Trans(z, d_i)
    Trans(x, a_i) Rot(x, α_i), seed 000 eq. (3.1), q_i adding to θ_i (revolute) or
    d_i (prismatic): one batched product per link for all m vectors.

    >>> from app.robots import load
    >>> from app.arm.dh import world_frames
    >>> r = load("rrt"); Q = np.array([[0.1, -0.5, 0.4], [1.0, -1.0, 0.3]])
    >>> bool(np.allclose(batched_frames(r, Q)[1], world_frames(r, Q[1]), atol=1e-12))
    True
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    m, n = Q.shape
    if n != robot.n:
        raise ValueError(f"{robot.name}: joint vectors must have {robot.n} entries, got {n}")
    F = np.empty((m, n + 1, 4, 4))
    F[:, 0] = robot.T_w_0
    A = np.zeros((m, 4, 4))
    A[:, 3, 3] = 1.0
    for i, lk in enumerate(robot.links):
        theta = lk.theta + (Q[:, i] if lk.kind == "R" else 0.0)
        d = lk.d + (Q[:, i] if lk.kind == "P" else 0.0)
        ct, st = np.cos(theta), np.sin(theta)
        ca, sa = np.cos(lk.alpha), np.sin(lk.alpha)
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = ct, -st * ca, st * sa, lk.a * ct
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st, ct * ca, -ct * sa, lk.a * st
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, d
        F[:, i + 1] = F[:, i] @ A
    return F


class GhostArms:
    """``count`` ghosts of ``robot`` (1..8); ``active``: the index drawn highlighted."""

    def __init__(self, robot: Robot, count: int, *, active: int | None = None) -> None:
        if not 1 <= count <= MAX_GHOSTS:
            raise ValueError(f"ghost arms: 1 to {MAX_GHOSTS}, got {count}")
        self.robot, self.count = robot, int(count)
        self.set_active(active)

    def set_active(self, active: int | None) -> bool:
        """Highlight ghost ``active`` (None: none); True if the drawing changed (the
        runtime then bumps its scene version)."""
        if active is not None and not 0 <= active < self.count:
            raise ValueError(f"active ghost must be in 0..{self.count - 1}, got {active}")
        if getattr(self, "active", -1) == active:
            return False
        self.active = active
        self.arms = [ArmScene(self.robot, prefix=f"ghost{k}/", frames=False, meshes=False,
                              opacity=HIGHLIGHT_OPACITY if k == active else OPACITY,
                              color=GHOST_COLORS[k]) for k in range(self.count)]
        self._src = self.arms[0]._src  # every ghost is the same drawing: one attachment
        self._C = self.arms[0]._C
        return True

    def nodes(self) -> list[SceneNode]:
        out: list[SceneNode] = []
        for k, arm in enumerate(self.arms):
            style = "highlight" if k == self.active else ""
            out += [replace(nd, style=style, color=GHOST_COLORS[k]) for nd in arm.nodes()]
        return out

    def pose_array(self, Q: np.ndarray, frames: np.ndarray | None = None) -> np.ndarray:
        """(count * N, 4, 4) world poses of every ghost's nodes, in `nodes` order, from
        ``count`` joint vectors Q (count, n); a ghost beyond len(Q) repeats the last.
        ``frames``: their `batched_frames` if the caller has them already."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if len(Q) < self.count:
            Q = np.vstack([Q, np.repeat(Q[-1:], self.count - len(Q), axis=0)])
        F = batched_frames(self.robot, Q[:self.count]) if frames is None else frames
        out = F[:, self._src] @ self._C[None]
        return out.reshape(-1, 4, 4)

    @property
    def names(self) -> list[str]:
        """The node names in `nodes` order (kept: `nodes` builds new nodes each call)."""
        if getattr(self, "_names", (None,))[0] is not self.arms:
            self._names = (self.arms, [n.name for n in self.nodes()])
        return self._names[1]
