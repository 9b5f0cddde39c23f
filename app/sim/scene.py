"""What the 3D view draws of an arm: link capsules, joint spheres, DH frames, TCP.

The geometry follows the DH construction itself (seed 000 §3.3, eq. (3.1)):
link i runs from the origin of K_{i-1} along z_{i-1} by d_i (capsule
``<prefix>link<i>d``), then along x_i by a_i to the origin of K_i (capsule
``<prefix>link<i>a``). A zero-length segment is not drawn. For a prismatic
joint the d segment is a ram of fixed length that slides along z_{i-1} and
ends where the a segment starts. Joint i is a sphere on its axis z_{i-1} at
the origin of K_{i-1} (``<prefix>joint<i>``); frames ``<prefix>K0`` ..
``<prefix>K<n>`` are axes triads labelled K_0 .. K_n, and ``<prefix>tcp`` is
the tool frame at K_n.

`ArmScene.nodes()` is the static list (it changes only when the DH
parameters change); `ArmScene.poses(F)` maps world frames F = T_w_i (n+1,
4, 4) to a world pose per node, cheaply (display rate only).

>>> from app.arm.robot import Robot
>>> from app.arm.dh import world_frames
>>> arm = ArmScene(Robot.from_dh([[0, 0.3, 0.5, 0]], name="one"))
>>> [n.name for n in arm.nodes()]
['link1d', 'link1a', 'joint1', 'K0', 'K1', 'tcp']
>>> P = arm.poses(world_frames(arm.robot, [0.0]))
>>> P["link1a"][:3, 3].tolist(), P["link1a"][:3, 2].tolist()  # starts at (0, 0, d), runs along x_1
([0.0, 0.0, 0.3], [1.0, 0.0, 0.0])
"""

from __future__ import annotations

import numpy as np

from app.arm.robot import Robot
from app.sim.spec import SceneNode

__all__ = ["ArmScene", "ellipsoid_pose", "pose_from"]

LINK_COLOR = (70, 130, 200)
JOINT_COLOR = (230, 160, 40)


def arm_scale(robot: Robot) -> float:
    """A length scale of the arm [m]: sum of |d_i| + |a_i|, at least 0.2 m."""
    return max(sum(abs(lk.d) + abs(lk.a) for lk in robot.links), 0.2)


def pose_from(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(4, 4) homogeneous pose from a (3, 3) rotation and a (3,) position."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def ellipsoid_pose(center: np.ndarray, axes: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(4, 4) pose of an ellipsoid node: rotation block = axes (3, 3 columns) * lengths (3,)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(axes, dtype=float) * np.asarray(lengths, dtype=float)[None, :]
    T[:3, 3] = center
    return T


class ArmScene:
    """Scene nodes and poses of one arm drawing (the plant's arm or a ghost).

    robot:   the arm whose DH parameters shape the drawing.
    prefix:  node-name prefix ("" for the arm, "ghost/" for a reference ghost).
    opacity: 1 solid, ~0.3 for a ghost.
    frames:  draw the DH frames K_0..K_n and the TCP frame.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        prefix: str = "",
        opacity: float = 1.0,
        frames: bool = True,
        color: tuple[int, int, int] = LINK_COLOR,
    ) -> None:
        self.robot = robot
        self.prefix = prefix
        self.opacity = float(opacity)
        self.draw_frames = frames
        self.color = color
        self.scale = arm_scale(robot)
        self.radius = float(np.clip(0.025 * self.scale, 0.008, 0.05))
        # Per link: (d segment length or None, a segment length or None, prismatic?).
        self._segments: list[tuple[float | None, float | None, bool]] = []
        for lk in robot.links:
            if lk.kind == "P":
                ram = max(abs(lk.d + lk.q_min), abs(lk.d + lk.q_max), 0.05 * self.scale)
                d_len: float | None = ram
            else:
                d_len = abs(lk.d) if abs(lk.d) > 1e-6 else None
            a_len = abs(lk.a) if abs(lk.a) > 1e-6 else None
            self._segments.append((d_len, a_len, lk.kind == "P"))
        links = robot.links
        self._a = np.array([lk.a for lk in links])
        self._sgn = np.where(self._a >= 0.0, 1.0, -1.0)
        self._prismatic = np.array([lk.kind == "P" for lk in links])
        self._flip = np.array([lk.kind == "R" and lk.d < 0.0 for lk in links])
        self._d_len = np.array([seg[0] or 0.0 for seg in self._segments])
        self._any_ram, self._any_flip = bool(self._prismatic.any()), bool(self._flip.any())
        p = prefix
        self._d_idx = [i for i, seg in enumerate(self._segments) if seg[0] is not None]
        self._a_idx = [i for i, seg in enumerate(self._segments) if seg[1] is not None]
        self._d_names = [f"{p}link{i + 1}d" for i in self._d_idx]
        self._a_names = [f"{p}link{i + 1}a" for i in self._a_idx]
        self._joint_names = [f"{p}joint{i + 1}" for i in range(robot.n)]
        self._frame_names = [f"{p}K{i}" for i in range(robot.n + 1)]
        self._tcp_name = f"{p}tcp"

    def nodes(self) -> list[SceneNode]:
        """The static node list (names, kinds, sizes, colours)."""
        p, r, op = self.prefix, self.radius, self.opacity
        out: list[SceneNode] = []
        for i, (d_len, a_len, _) in enumerate(self._segments, start=1):
            if d_len is not None:
                out.append(SceneNode(f"{p}link{i}d", "capsule", (d_len, r), self.color, op))
            if a_len is not None:
                out.append(SceneNode(f"{p}link{i}a", "capsule", (a_len, r), self.color, op))
            out.append(SceneNode(f"{p}joint{i}", "sphere", (1.6 * r,), JOINT_COLOR, op))
        if self.draw_frames:
            size = 0.12 * self.scale
            for i in range(self.robot.n + 1):
                out.append(SceneNode(f"{p}K{i}", "frame", (size,), opacity=op, label=f"K{i}"))
            out.append(SceneNode(f"{p}tcp", "frame", (1.5 * size,), opacity=op, label="TCP"))
        return out

    def poses(self, F: np.ndarray) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every node from the world DH frames F (n+1, 4, 4).

        Vectorised over the links (display rate only).
        """
        F = np.asarray(F, dtype=float)
        prev, cur = F[:-1], F[1:]
        corner = cur[:, :3, 3] - self._a[:, None] * cur[:, :3, 0]  # o_{i-1} + d_i z_{i-1}
        D = prev.copy()  # d segments run along z_{i-1} from o_{i-1} (a ram ends at the corner)
        if self._any_ram:
            ram = self._prismatic
            D[ram, :3, 3] = corner[ram] - self._d_len[ram, None] * prev[ram, :3, 2]
        if self._any_flip:
            D[self._flip, :3, 1:3] *= -1.0  # d_i < 0: the segment runs along -z_{i-1}
        A = np.empty_like(prev)  # a segments: (x', y', z') = (y_i, sgn z_i, sgn x_i)
        A[:, :3, 0] = cur[:, :3, 1]
        A[:, :3, 1] = self._sgn[:, None] * cur[:, :3, 2]
        A[:, :3, 2] = self._sgn[:, None] * cur[:, :3, 0]
        A[:, :3, 3] = corner
        A[:, 3] = (0.0, 0.0, 0.0, 1.0)
        out = dict(zip(self._d_names, D[self._d_idx], strict=True))
        out.update(zip(self._a_names, A[self._a_idx], strict=True))
        out.update(zip(self._joint_names, prev.copy(), strict=True))
        if self.draw_frames:
            out.update(zip(self._frame_names, F.copy(), strict=True))
            out[self._tcp_name] = F[-1].copy()
        return out
