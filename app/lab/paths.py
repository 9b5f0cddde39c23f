"""Paths a lab draws and measures: a TCP trail, the TCP image of a joint-space line, progress.

Seed 000 §5.1 lists as an advantage of the model-based controller: "For all joint
motions the same dynamic can be chosen. This improves the tracking quality of a
path." A move from q_a to q_b (n,) where every joint follows the same linear
reference model keeps every joint at the same fraction of its way,

    s_i(t) = (q_i(t) - q_a,i) / (q_b,i - q_a,i),

so the arm stays on the joint-space straight line q_a + s (q_b - q_a) and the tool
centre point on that line's image under forward kinematics. With different T_i the
fractions part: `progress_spread` (max - min of the s_i of the moving joints) measures
how far, and the TCP trail leaves the line's image (`line_image`).

`Trail` keeps the last points of a moving point (a TCP trail) for a polyline node.

>>> s = progress(np.array([0.5, 1.0, 3.0]), np.zeros(3), np.array([1.0, 2.0, 0.0]))
>>> s.tolist(), progress_spread(s, np.array([1.0, 2.0, 0.0]) != 0)
([0.5, 0.5, 0.0], 0.0)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from app.arm.dh import world_frames
from app.arm.robot import Robot

__all__ = ["Trail", "line_image", "progress", "progress_spread"]


def progress(q: np.ndarray, q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """(n,) s_i = (q_i - q_a,i)/(q_b,i - q_a,i): the fraction of its way joint i has come
    (0 for a joint that does not move, q_a,i = q_b,i)."""
    delta = q_b - q_a
    moving = delta != 0.0
    return np.where(moving, (q - q_a) / np.where(moving, delta, 1.0), 0.0)


def progress_spread(s: np.ndarray, moving: np.ndarray) -> float:
    """max - min of the progress ``s`` (n,) over the ``moving`` joints (n,) bool; 0 if fewer
    than two move (one joint alone is always on its line)."""
    x = s[moving]
    return float(x.max() - x.min()) if x.size > 1 else 0.0


def line_image(robot: Robot, q_a: np.ndarray, q_b: np.ndarray, samples: int = 41) -> np.ndarray:
    """(samples, 3) world TCP positions [m] along the joint-space straight line from q_a to
    q_b (n,): the origin of K_n at q_a + s (q_b - q_a), s = 0 .. 1 (seed 000 §3 kinematics).

    >>> from app.robots import load
    >>> r = load("planar-2r")
    >>> P = line_image(r, np.zeros(2), np.array([np.pi / 2, 0.0]), 3)
    >>> np.allclose(np.linalg.norm(P - world_frames(r, [0.0, 0.0])[0, :3, 3], axis=1), 0.9)
    True
    """
    s = np.linspace(0.0, 1.0, samples)
    return np.array([world_frames(robot, q_a + si * (q_b - q_a))[-1, :3, 3] for si in s])


class Trail:
    """The last ``length`` points (3,) of a moving point, one kept every ``every`` adds.

    >>> tr = Trail(length=3, every=2)
    >>> for x in range(8):
    ...     tr.add(np.array([x, 0.0, 0.0]))
    >>> tr.points()[:, 0].tolist()
    [2.0, 4.0, 6.0]
    """

    def __init__(self, length: int, every: int = 1) -> None:
        if length < 2 or every < 1:
            raise ValueError(f"a trail needs length >= 2 and every >= 1, got {length}, {every}")
        self.length, self.every = int(length), int(every)
        self.clear()

    def clear(self) -> None:
        """Forget every point."""
        self._buf = np.zeros((self.length, 3))
        self._count = 0   # points kept so far (all time)
        self._calls = 0

    def add(self, p: np.ndarray) -> None:
        """Offer a point; every ``every``-th is kept."""
        self.offer(lambda: p)

    def offer(self, point: Callable[[], np.ndarray]) -> None:
        """`add` the point ``point()``, called only when it is kept (a TCP pose costs a
        forward-kinematics pass: offered at every record, computed at every ``every``-th)."""
        self._calls += 1
        if (self._calls - 1) % self.every:
            return
        self._buf[self._count % self.length] = point()
        self._count += 1

    def points(self) -> np.ndarray:
        """(M, 3) the kept points, oldest first (M <= length); a copy."""
        if self._count <= self.length:
            return self._buf[:self._count].copy()
        k = self._count % self.length
        return np.concatenate((self._buf[k:], self._buf[:k]))
