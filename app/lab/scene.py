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

A catalogue robot as catalogued is drawn with its meshes instead of the
capsules and joint spheres (`app.robots.visuals`: parts ``<prefix>part<k>``,
each rigid in its DH frame); a robot edited live, or an arm built with
``meshes=False`` (the translucent ghosts), keeps the capsules.

`ArmScene.nodes()` is the static list (it changes only when the DH
parameters change); `ArmScene.pose_array(F)` maps world frames F = T_w_i
(n+1, 4, 4) to a world pose per node in that order with one batched product
(every node is rigid in one DH frame), `ArmScene.poses(F)` by name.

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

from app.arm.dh import link_transform
from app.arm.robot import Robot
from app.lab.spec import SceneNode
from app.robots.visuals import visuals
from app.sim.posekernels import attach

__all__ = ["ArmScene", "arrow_pose", "ellipsoid_pose", "semi_axes_pose"]

LINK_COLOR = (70, 130, 200)
JOINT_COLOR = (230, 160, 40)


def arm_scale(robot: Robot) -> float:
    """A length scale of the arm [m]: sum of |d_i| + |a_i|, at least 0.2 m."""
    return max(sum(abs(lk.d) + abs(lk.a) for lk in robot.links), 0.2)


def ellipsoid_pose(center: np.ndarray, axes: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(4, 4) pose of an ellipsoid node: rotation block = axes (3, 3 columns) * lengths (3,)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(axes, dtype=float) * np.asarray(lengths, dtype=float)[None, :]
    T[:3, 3] = center
    return T


def semi_axes_pose(center: np.ndarray, dirs: np.ndarray, lengths: np.ndarray,
                   floor: float = 1e-3) -> np.ndarray:
    """(4, 4) ellipsoid pose from k <= 3 unit semi-axis directions ``dirs`` (3, k) and
    lengths (k,) [m]: the missing axes complete a right-handed basis with length
    ``floor`` (a flat disc or needle stays visible), every length at least ``floor``.

    >>> T = semi_axes_pose(np.zeros(3), np.array([[1.0], [0.0], [0.0]]), np.array([0.5]))
    >>> np.round(np.linalg.norm(T[:3, :3], axis=0), 6).tolist()
    [0.5, 0.001, 0.001]
    """
    k = dirs.shape[1]
    axes = np.zeros((3, 3))
    axes[:, :k] = dirs
    semi = np.full(3, floor)
    semi[:k] = np.maximum(lengths, floor)
    if k < 3:
        a = axes[:, 0]
        b = axes[:, 1] if k > 1 else np.cross(a, [1.0, 0.0, 0.0] if abs(a[2]) > 0.9
                                               else [0.0, 0.0, 1.0])
        b = b / np.linalg.norm(b)
        axes[:, 1], axes[:, 2] = b, np.cross(a, b)
    return ellipsoid_pose(center, axes, semi)


def arrow_pose(tail: np.ndarray | tuple, vector: np.ndarray | tuple) -> np.ndarray:
    """(4, 4) pose of an arrow node: origin at ``tail`` (3,) [m], z column = ``vector`` (3,)
    (its norm is the arrow's length [m]), x and y unit vectors completing a right-handed
    frame (a zero vector leaves z zero: nothing to draw).

    >>> T = arrow_pose((1.0, 0.0, 0.0), (0.0, 0.0, 2.0))
    >>> T[:3, 2].tolist(), T[:3, 3].tolist(), round(float(np.linalg.det(T[:3, :3])), 12)
    ([0.0, 0.0, 2.0], [1.0, 0.0, 0.0], 2.0)
    >>> T = arrow_pose((0.0, 0.0, 0.0), (3.0, 4.0, 0.0))
    >>> round(float(np.linalg.norm(T[:3, 2])), 12), np.round(T[:3, :2].T @ T[:3, 2], 12).tolist()
    (5.0, [0.0, 0.0])
    """
    v = np.asarray(vector, dtype=float).reshape(3)
    T = np.eye(4)
    T[:3, 3] = np.asarray(tail, dtype=float).reshape(3)
    length = float(np.linalg.norm(v))
    if length == 0.0:
        T[:3, 2] = 0.0
        return T
    z = v / length
    a = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = a - (a @ z) * z
    x /= np.linalg.norm(x)
    T[:3, 0] = x
    T[:3, 1] = np.cross(z, x)
    T[:3, 2] = v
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
        meshes: bool = True,
    ) -> None:
        self.robot = robot
        # the catalogue's mesh parts (assets/), or capsules for an edited robot / a ghost
        self.visuals = visuals(robot) if meshes else ()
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
        self._names = [n.name for n in self.nodes()]
        self._src, self._C = self._attachments()

    def nodes(self) -> list[SceneNode]:
        """The static node list (names, kinds, sizes, colours)."""
        p, r, op = self.prefix, self.radius, self.opacity
        out: list[SceneNode] = []
        for k, v in enumerate(self.visuals):
            out.append(SceneNode(f"{p}part{k}", "mesh", (1.0,), v.color, op, mesh=v.mesh))
        for i, (d_len, a_len, _) in enumerate(() if self.visuals else self._segments, start=1):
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

    def _attachments(self) -> tuple[np.ndarray, np.ndarray]:
        """Per node (in `nodes` order): the DH frame it is rigid in, and its pose there.

        Every part of the drawing moves rigidly with one DH frame, so a node's
        world pose is F[src] C (src (N,), C (N, 4, 4) constant):
        - d segment of a revolute link i: K_{i-1} itself (C = I), turned half
          about x when d_i < 0 so that it still runs towards the corner;
        - d segment (ram) of a prismatic link i: rigid in K_i (a prismatic A_i
          only translates along z_{i-1}): axes of K_{i-1} = R_A^T, origin at
          the corner o_i - a_i x_i less the ram length along z_{i-1};
        - a segment of link i: in K_i, from the corner (-a_i, 0, 0) along sgn x_i,
          axes (x', y', z') = (y_i, sgn z_i, sgn x_i);
        - joint sphere i: K_{i-1}; frames K_j: K_j; TCP: K_n.
        """
        src: list[int] = []
        C: list[np.ndarray] = []
        flip = np.diag([1.0, -1.0, -1.0, 1.0])
        for v in self.visuals:  # a mesh part is authored in its frame's coordinates
            src.append(v.frame)
            C.append(np.eye(4))
        segments = () if self.visuals else self._segments
        for i, (lk, (d_len, a_len, prismatic)) in enumerate(
                zip(self.robot.links, segments, strict=False)):
            if d_len is not None:
                if prismatic:
                    R_A = link_transform(lk, 0.0)[:3, :3]  # q moves only the origin
                    ram = np.eye(4)
                    ram[:3, :3] = R_A.T
                    ram[:3, 3] = (-lk.a, 0.0, 0.0) - d_len * R_A.T[:, 2]
                    src.append(i + 1)
                    C.append(ram)
                else:
                    src.append(i)
                    C.append(flip if lk.d < 0.0 else np.eye(4))
            if a_len is not None:
                sgn = 1.0 if lk.a >= 0.0 else -1.0
                seg = np.zeros((4, 4))
                seg[1, 0] = 1.0                 # x' = y_i
                seg[2, 1] = sgn                 # y' = sgn z_i
                seg[0, 2] = sgn                 # z' = sgn x_i
                seg[:, 3] = (-lk.a, 0.0, 0.0, 1.0)
                src.append(i + 1)
                C.append(seg)
            src.append(i)
            C.append(np.eye(4))
        if self.draw_frames:
            src += list(range(self.robot.n + 1)) + [self.robot.n]
            C += [np.eye(4)] * (self.robot.n + 2)
        return np.asarray(src, dtype=np.intp), np.asarray(C)

    def pose_array(self, F: np.ndarray) -> np.ndarray:
        """(N, 4, 4) world pose of every node, in `nodes` order, from the world DH
        frames F (n+1, 4, 4): one batched product F[src] C (see `_attachments`)."""
        return attach(np.ascontiguousarray(F, dtype=float), self._src, self._C)

    def poses(self, F: np.ndarray) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every node by name, from the world DH frames F (n+1, 4, 4)."""
        return dict(zip(self._names, self.pose_array(F), strict=True))
