"""Potential field (seed 001 §4.2.1, terms from Spong et al. 2006 §5.2): gradients against
finite differences, the attractive term's shape, and what gradient descent reports."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.geometry import Box, Disc, segment_gap
from app.arm.planning.metric import distance
from app.arm.planning.potential import (
    PotentialField,
    attractive,
    attractive_gradient,
    descend,
    repulsive,
)
from app.arm.planning.scene import CollisionError, PlanningScene

RNG = np.random.default_rng(11)
DEG = np.pi / 180
OBSTACLES = (Disc((0.45, 0.35), 0.08), Box((-0.4, 0.5), (0.08, 0.08)), Disc((0.0, -0.6), 0.08))


def _fd_gradient(f, q: np.ndarray, h: float = 1e-7) -> np.ndarray:
    return np.stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(2)], axis=-1)


def test_seed_gap_4_2_1_attractive_term_is_spongs_parabolic_then_conic_and_c1():
    q_f = np.radians([120.0, -60.0])
    zeta, d_star = 2.0, np.radians(60.0)
    direction = np.array([0.6, -0.8])
    d = np.linspace(0.0, np.radians(170.0), 2001)
    q = q_f + d[:, None] * direction
    U = attractive(q, q_f, zeta, d_star)
    np.testing.assert_allclose(U[d <= d_star], 0.5 * zeta * d[d <= d_star] ** 2, atol=1e-14)
    far = d > d_star
    np.testing.assert_allclose(U[far], d_star * zeta * d[far] - 0.5 * zeta * d_star**2,
                               atol=1e-14)
    # slope along the ray: zeta d, then the constant zeta d* (C1 at d*)
    slope = np.einsum("ij,j->i", attractive_gradient(q, q_f, zeta, d_star), direction)
    np.testing.assert_allclose(slope, zeta * np.minimum(d, d_star), atol=1e-12)


@pytest.mark.parametrize("metric", ["torus", "flat"])
def test_attractive_gradient_equals_finite_differences(metric):
    q_f = np.radians([120.0, -60.0])
    q = RNG.uniform(-np.pi, np.pi, (500, 2))
    if metric == "torus":   # off the antipodal lines, where the wrapped difference jumps
        q = q[np.all(np.abs(np.mod(q - q_f + np.pi, 2 * np.pi) - np.pi) < np.pi - 1e-3, axis=1)]
    fd = _fd_gradient(lambda x: attractive(x, q_f, 1.0, np.radians(60.0), metric), q)
    np.testing.assert_allclose(attractive_gradient(q, q_f, 1.0, np.radians(60.0), metric), fd,
                               atol=1e-6)


def test_seed_gap_4_2_1_repulsive_term_is_spongs_inverse_distance_within_rho0():
    rho = np.array([0.3, 0.1, 0.05, 0.01, 0.001])
    U = repulsive(rho, eta=0.001, rho0=0.1)
    np.testing.assert_allclose(U, [0.0, 0.0, 0.5 * 0.001 * 10.0**2, 0.5 * 0.001 * 90.0**2,
                                   0.5 * 0.001 * 990.0**2])
    assert np.all(np.diff(U[1:]) > 0)


@pytest.mark.parametrize("thickness", [0.0, 0.02])
def test_total_gradient_equals_finite_differences(thickness):
    scene = PlanningScene(Arm2R(0.5, 0.4, thickness), OBSTACLES)
    q_f = np.radians([120.0, -60.0])
    field = PotentialField(scene, q_f, eta=0.001, rho0=0.3)
    q = RNG.uniform(-np.pi, np.pi, (3000, 2))
    # away from contact, the antipodal lines and the kinks where the nearest link switches
    seg = scene.arm.segments(q)
    link_gap = np.stack([np.abs(segment_gap(seg[:, 0, 0], seg[:, 0, 1], o)
                                - segment_gap(seg[:, 1, 0], seg[:, 1, 1], o))
                         for o in scene.obstacles], axis=-1)
    wrapped = np.mod(q - q_f + np.pi, 2 * np.pi) - np.pi
    keep = (np.all(scene.distances(q) > 0.02, axis=1) & np.all(link_gap > 1e-4, axis=1)
            & np.all(np.abs(wrapped) < np.pi - 1e-3, axis=1))
    q = q[keep]
    assert len(q) > 1000 and np.any(scene.distances(q) < 0.3)   # repulsion exercised
    np.testing.assert_allclose(field.gradient(q), _fd_gradient(field.U, q), rtol=1e-5,
                               atol=1e-5)


def test_potential_is_infinite_on_qo():
    scene = PlanningScene(Arm2R(0.5, 0.4), OBSTACLES)
    field = PotentialField(scene, np.radians([120.0, -60.0]))
    q = RNG.uniform(-np.pi, np.pi, (4000, 2))
    hit = scene.in_collision(q)
    assert hit.any()
    np.testing.assert_array_equal(np.isinf(field.U(q)), hit)


def test_descent_path_stays_collision_free_and_lowers_u_every_step():
    scene = PlanningScene(Arm2R(0.5, 0.4), OBSTACLES)
    field = PotentialField(scene, np.radians([120.0, -60.0]))
    r = descend(field, np.radians([-40.0, 90.0]))
    assert np.all(np.diff(r.U) < 0)
    assert np.all(scene.clearance(r.path) > 0)
    np.testing.assert_allclose(r.U, field.U(r.path))
    steps = distance(r.path[:-1], r.path[1:])
    assert np.all(steps <= DEG * (1 + 1e-9))   # no step longer than alpha


def test_descent_refuses_a_start_in_collision_naming_it():
    scene = PlanningScene(Arm2R(0.5, 0.4), OBSTACLES)
    field = PotentialField(scene, np.radians([120.0, -60.0]))
    with pytest.raises(CollisionError, match=r"start q_s = \(37\.9, 0\) deg"):
        descend(field, np.radians([37.9, 0.0]))


def test_descent_reports_max_iterations_when_stopped_early():
    field = PotentialField(PlanningScene(Arm2R(0.5, 0.4)), np.radians([120.0, -60.0]))
    r = descend(field, np.radians([0.0, 0.0]), max_iterations=10)
    assert r.status == "max_iterations" and len(r.path) == 11 and not r.success
    assert "gave up after 10 steps" in r.message


@pytest.mark.parametrize("kwargs, message", [
    ({"zeta": 0.0}, "zeta must be > 0"),
    ({"d_star": -1.0}, "d_star must be > 0"),
    ({"eta": -0.1}, "eta must be >= 0"),
    ({"rho0": 0.0}, "rho0 must be > 0"),
    ({"metric": "euclid"}, "metric must be one of"),
])
def test_bad_field_parameters_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PotentialField(PlanningScene(Arm2R(0.5, 0.4)), np.zeros(2), **kwargs)


def test_bad_step_is_refused():
    field = PotentialField(PlanningScene(Arm2R(0.5, 0.4)), np.zeros(2))
    with pytest.raises(ValueError, match="alpha must be > 0 rad"):
        descend(field, np.ones(2), alpha=0.0)
