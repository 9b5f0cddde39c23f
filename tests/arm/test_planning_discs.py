"""disc_distance_gradients (app.arm.planning.discs) against PlanningScene.distance_gradients,
the obstacle-by-obstacle reference, and its gradient against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.discs import disc_distance_gradients
from app.arm.planning.geometry import Disc
from app.arm.planning.scene import PlanningScene

DISCS = (Disc((0.45, 0.35), 0.08), Disc((0.15, -0.26), 0.06), Disc((0.65, 0.0), 0.1))


@pytest.mark.parametrize("thickness", [0.0, 0.03])
def test_disc_distances_and_gradients_equal_the_scene_s(thickness):
    arm = Arm2R(0.5, 0.4, thickness)
    scene = PlanningScene(arm, DISCS)
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (4000, 2))
    rho, grad = disc_distance_gradients(arm, q, np.array([d.centre for d in DISCS]),
                                        np.array([d.radius for d in DISCS]))
    ref_rho, ref_grad = scene.distance_gradients(q)
    np.testing.assert_allclose(rho, ref_rho, atol=1e-12)
    np.testing.assert_allclose(grad, ref_grad, atol=1e-9)
    assert (rho == 0.0).any() and (rho > 0.0).any()      # both cases were met


def test_disc_gradient_equals_finite_differences_where_rho_is_smooth():
    arm = Arm2R(0.5, 0.4)
    centres, radii = np.array([d.centre for d in DISCS]), np.array([d.radius for d in DISCS])
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, (500, 2))
    rho, grad = disc_distance_gradients(arm, q, centres, radii)
    h = 1e-6
    up = [disc_distance_gradients(arm, q + h * e, centres, radii)[0] for e in np.eye(2)]
    down = [disc_distance_gradients(arm, q - h * e, centres, radii)[0] for e in np.eye(2)]
    fd = np.stack([(u - d) / (2 * h) for u, d in zip(up, down, strict=True)], axis=-1)
    # smooth: second differences of order h^2 (no contact, no switch of the nearest link)
    smooth = np.all([np.abs(u + d - 2 * rho) < 1e-9 for u, d in zip(up, down, strict=True)],
                    axis=0) & (rho > 1e-3)
    assert smooth.mean() > 0.5
    np.testing.assert_allclose(grad[smooth], fd[smooth], atol=1e-6)
