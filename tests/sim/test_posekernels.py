"""The compiled pose kernels against numpy's own gather and batched product."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from app.sim.posekernels import attach, site_frames


def _frames(n: int, seed: int) -> np.ndarray:
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=seed).as_matrix()
    T[:, :3, 3] = np.random.default_rng(seed).normal(size=(n, 3))
    return T


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_attach_is_the_gathered_batched_product(seed):
    rng = np.random.default_rng(seed)
    F, C = _frames(7, seed), _frames(20, seed + 10)
    src = rng.integers(0, 7, size=20)
    np.testing.assert_allclose(attach(F, src, C), np.matmul(F[src], C), rtol=0, atol=1e-14)


def test_site_frames_are_the_homogeneous_site_poses():
    T = _frames(6, 3)
    xpos, xmat = T[:, :3, 3].copy(), T[:, :3, :3].reshape(6, 9).copy()
    ids = np.array([5, 0, 2, 2])
    np.testing.assert_array_equal(site_frames(xpos, xmat, ids), T[ids])


def test_indices_outside_the_arrays_are_refused():
    F = _frames(3, 0)
    with pytest.raises(ValueError, match="attach:"):
        attach(F, np.array([3]), F[:1].copy())
    with pytest.raises(ValueError, match="attach:"):
        attach(F, np.array([0, 1]), F[:1].copy())
    with pytest.raises(ValueError, match="site_frames:"):
        site_frames(F[:, :3, 3].copy(), F[:, :3, :3].reshape(3, 9).copy(), np.array([3]))
