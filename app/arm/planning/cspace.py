"""The C-space raster of the 2R arm: QO as an occupancy image of the torus (seed 001 §4.1.2).

Seed 001 §4.1.2 draws QO for a planar RR arm as a shaded region of the square
theta_1 x theta_2 whose opposite edges are glued (the torus T^2 of §4.1.1).
This module samples that square on a regular n x n grid.

Cell convention (used by every function here):

- the range is [-pi, pi) on both axes, the cell size h = 2 pi / n;
- cell (i, j) is the square [-pi + i h, -pi + (i + 1) h) x [-pi + j h, -pi + (j + 1) h);
  axis 0 (row index i) is theta_1, axis 1 (column index j) is theta_2;
- a cell is occupied when the configuration at its centre,
  (-pi + (i + 1/2) h, -pi + (j + 1/2) h), lies in QO (point sampling: a
  C-obstacle thinner than a cell can fall between centres);
- to draw it with theta_1 to the right and theta_2 up, show ``grid.T`` with
  the origin at the lower left.

Angles in rad. The 360 x 360 raster of one disc costs a few tens of ms
(numpy on all 129 600 configurations at once).

A disc near the base covers a band of theta_1 for every theta_2 (claim 1 of
the path-planning lab; a 36 x 36 raster, 10 deg cells, centres at +-5 deg):

>>> from app.arm.planning.arm2r import Arm2R
>>> from app.arm.planning.geometry import Disc
>>> from app.arm.planning.scene import PlanningScene
>>> grid = occupancy_grid(PlanningScene(Arm2R(0.5, 0.4), (Disc((0.3, 0.0), 0.05),)), 36)
>>> grid.shape, np.degrees(cell_centres(36)[grid[:, 0]]).tolist()
((36, 36), [-5.0, 5.0])
"""

from __future__ import annotations

import numpy as np

from app.arm.planning.scene import PlanningScene

__all__ = ["cell_size", "cell_centres", "grid_configurations", "cell_index", "occupancy_grid"]

MAX_CELLS = 2048  # per axis
CHUNK = 65_536   # configurations per numpy call (bounds the memory of a large raster)


def _check_n(n: int) -> int:
    if not isinstance(n, int | np.integer) or not 2 <= n <= MAX_CELLS:
        raise ValueError(f"n (cells per axis) must be an int in 2..{MAX_CELLS}, got {n!r}")
    return int(n)


def cell_size(n: int) -> float:
    """h = 2 pi / n [rad], the resolution of an n x n raster."""
    return 2.0 * np.pi / _check_n(n)


def cell_centres(n: int) -> np.ndarray:
    """(n,) -pi + (k + 1/2) h [rad], the cell centres along one axis.

    >>> np.degrees(cell_centres(4)).tolist()
    [-135.0, -45.0, 45.0, 135.0]
    """
    h = cell_size(n)
    return -np.pi + (np.arange(n) + 0.5) * h


def grid_configurations(n: int) -> np.ndarray:
    """(n, n, 2) the configuration at each cell centre, [i, j] = (theta_1,i, theta_2,j) [rad]."""
    c = cell_centres(n)
    t1, t2 = np.meshgrid(c, c, indexing="ij")
    return np.stack([t1, t2], axis=-1)


def cell_index(q: np.ndarray, n: int) -> np.ndarray:
    """(..., 2) int cell (i, j) holding configurations q (..., 2) [rad] (wrapped first).

    >>> cell_index(np.radians([[0.0, -180.0], [179.9, 180.0]]), 360).tolist()
    [[180, 0], [359, 0]]
    """
    h = cell_size(n)
    q = np.asarray(q, dtype=float)
    k = np.floor(np.mod(q + np.pi, 2.0 * np.pi) / h).astype(int)
    return np.minimum(k, n - 1)


def occupancy_grid(scene: PlanningScene, n: int = 360) -> np.ndarray:
    """(n, n) bool raster of QO (seed 001 §4.1.2): [i, j] True when the centre of cell (i, j)
    is in collision.

    ``n`` cells per axis (resolution 2 pi / n); rows are theta_1, columns theta_2
    (see the module's cell convention).
    """
    Q = grid_configurations(_check_n(n))
    rows = max(1, CHUNK // n)
    return np.concatenate([scene.in_collision(Q[i:i + rows]) for i in range(0, n, rows)])
