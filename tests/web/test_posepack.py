"""The compiled pose packing against numpy and scipy (quaternions: tests/web/test_scene.py),
and its quaternions against the readable form (app.arm.rotations.quaternion_from_matrix)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from app.arm.rotations import quaternion_from_matrix
from app.web import posepack


def _poses(n: int, seed: int) -> np.ndarray:
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=seed).as_matrix()
    T[:, :3, 3] = np.random.default_rng(seed).normal(size=(n, 3))
    return T


def test_compiled_quaternions_are_the_readable_form_bit_for_bit():
    """posepack.wxyz (hot: every 3D frame) is rotations.quaternion_from_matrix compiled:
    random rotations, half turns (w = 0), and ties between pivots (quarter turns)."""
    rng = np.random.default_rng(7)
    axes = rng.normal(size=(200, 3))
    half = Rotation.from_rotvec(np.pi * axes / np.linalg.norm(axes, axis=1)[:, None])
    quarter = Rotation.from_euler("xyz", rng.integers(-2, 3, size=(200, 3)) * np.pi / 2)
    for R in (Rotation.random(2000, random_state=3).as_matrix(), half.as_matrix(),
              quarter.as_matrix(), np.eye(3)[None]):
        R = np.ascontiguousarray(R)
        np.testing.assert_array_equal(posepack.wxyz(R),
                                      np.array([quaternion_from_matrix(M) for M in R]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pack_is_positions_quaternions_and_lifted_labels_gathered(seed):
    rng = np.random.default_rng(seed)
    T = _poses(9, seed)
    inst = rng.integers(0, 9, size=12)
    cap = rng.uniform(-0.5, 0.5, size=12)
    labels = np.array([0, 4, 8])
    m = inst.size
    gather = rng.permutation(7 * m + 3 * labels.size)[:50]
    out = posepack.pack(T, inst, cap, labels, 0.02, gather)
    pos = T[inst, :3, 3] + cap[:, None] * T[inst, :3, 2]
    quat = Rotation.from_matrix(T[inst, :3, :3]).as_quat()[:, [3, 0, 1, 2]]
    quat *= np.where(quat[:, :1] < 0.0, -1.0, 1.0)  # w >= 0, as the packer gives it
    flat = np.concatenate((pos.ravel(), quat.ravel(), (T[labels, :3, 3] + 0.02).ravel()))
    assert out.dtype == np.float32 and out.shape == gather.shape
    np.testing.assert_allclose(out, flat[gather].astype(np.float32), rtol=0, atol=2e-7)


def test_pack_refuses_indices_outside_its_arrays():
    T = _poses(3, 0)
    ok = dict(inst=np.array([0, 2]), cap=np.zeros(2), labels=np.array([1]),
              gather=np.arange(17))
    posepack.pack(T, ok["inst"], ok["cap"], ok["labels"], 0.0, ok["gather"])
    for bad in (dict(inst=np.array([0, 3])), dict(cap=np.zeros(3)),
                dict(labels=np.array([-1])), dict(gather=np.array([17]))):
        args = {**ok, **bad}
        with pytest.raises(ValueError, match="pack:"):
            posepack.pack(T, args["inst"], args["cap"], args["labels"], 0.0, args["gather"])


def test_moved_and_merge_are_the_per_entry_max_difference_and_copy():
    rng = np.random.default_rng(5)
    starts = np.array([0, 3, 3, 10, 14])  # entry 1 is empty; the last runs to the end
    last = rng.normal(size=20).astype(np.float32)
    data = last.copy()
    data[4] += 1e-3   # entry 2
    data[19] -= 1e-3  # entry 4
    data[0] += 1e-9   # entry 0: below tol
    ref = [k for k in range(5)
           if np.abs(data - last)[starts[k]:(list(starts[1:]) + [20])[k]].max(initial=0) > 1e-7]
    assert posepack.moved(data, last, starts, 1e-7).tolist() == ref == [2, 4]
    out = posepack.merge(last, data, starts, np.array([4]))
    want = last.copy()
    want[14:] = data[14:]
    np.testing.assert_array_equal(out, want)
    with pytest.raises(ValueError, match="merge:"):
        posepack.merge(last, data, starts, np.array([5]))
    with pytest.raises(ValueError, match="moved:"):
        posepack.moved(data, last[:5], starts, 1e-7)
