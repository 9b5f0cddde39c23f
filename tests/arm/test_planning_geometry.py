"""Segment-obstacle distances (seed 001 §4.1.2) against brute-force sampling and symmetry."""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.planning.geometry import (
    Box,
    Disc,
    closest_point_on_segment,
    point_in_obstacle,
    segment_box_distance,
    segment_disc_distance,
    segment_distance,
    segment_gap,
)

RNG = np.random.default_rng(20240601)


def _point_distance(p: np.ndarray, obstacle) -> np.ndarray:
    """Distance of points (..., 2) to an obstacle, from the point formulas alone."""
    if isinstance(obstacle, Disc):
        return np.maximum(np.linalg.norm(p - np.array(obstacle.centre), axis=-1)
                          - obstacle.radius, 0.0)
    c, s = np.cos(obstacle.angle), np.sin(obstacle.angle)
    local = (p - np.array(obstacle.centre)) @ np.array([[c, -s], [s, c]])
    return np.linalg.norm(np.maximum(np.abs(local) - np.array(obstacle.half), 0.0), axis=-1)


def _brute(a: np.ndarray, b: np.ndarray, obstacle, samples: int = 10001) -> np.ndarray:
    """min over densely sampled segment points: an upper bound within |b - a| / samples."""
    t = np.linspace(0.0, 1.0, samples)[:, None, None]
    pts = a[None] + t * (b - a)[None]
    return _point_distance(pts, obstacle).min(axis=0)


def _random_obstacles() -> list:
    return [Disc((0.3, -0.1), 0.12), Disc((-0.5, 0.4), 0.05),
            Box((0.2, 0.3), (0.15, 0.05)), Box((-0.3, -0.4), (0.1, 0.2), 0.7),
            Box((0.0, 0.0), (0.08, 0.08), -np.pi / 4)]


@pytest.mark.parametrize("obstacle", _random_obstacles(), ids=repr)
def test_segment_distance_equals_brute_force_sampling(obstacle):
    a = RNG.uniform(-1.0, 1.0, (150, 2))
    b = RNG.uniform(-1.0, 1.0, (150, 2))
    d = segment_distance(a, b, obstacle)
    ref = _brute(a, b, obstacle)
    step = np.linalg.norm(b - a, axis=-1) / 10000
    assert np.all(d.distance <= ref + 1e-12)
    assert np.all(ref - d.distance <= step + 1e-12)
    assert np.any(d.distance == 0.0) and np.any(d.distance > 0.0)   # both cases exercised


@pytest.mark.parametrize("obstacle", _random_obstacles(), ids=repr)
def test_closest_points_realise_the_distance(obstacle):
    a = RNG.uniform(-1.0, 1.0, (500, 2))
    b = RNG.uniform(-1.0, 1.0, (500, 2))
    d = segment_distance(a, b, obstacle)
    np.testing.assert_allclose(np.linalg.norm(d.on_segment - d.on_obstacle, axis=-1),
                               d.distance, atol=1e-12)
    # on_segment lies on [a, b]; on_obstacle in the (closed) obstacle
    np.testing.assert_allclose(closest_point_on_segment(a, b, d.on_segment), d.on_segment,
                               atol=1e-12)
    assert np.all(_point_distance(d.on_obstacle, obstacle) <= 1e-12)


@pytest.mark.parametrize("obstacle", _random_obstacles(), ids=repr)
def test_fast_gap_equals_segment_distance(obstacle):
    a = RNG.uniform(-1.0, 1.0, (2000, 2))
    b = RNG.uniform(-1.0, 1.0, (2000, 2))
    np.testing.assert_allclose(segment_gap(a, b, obstacle),
                               segment_distance(a, b, obstacle).distance, atol=1e-13)


def test_turning_the_whole_picture_keeps_box_distances():
    a = RNG.uniform(-1.0, 1.0, (400, 2))
    b = RNG.uniform(-1.0, 1.0, (400, 2))
    box = Box((0.25, -0.1), (0.2, 0.07), 0.3)
    phi = 1.1
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    turned = Box(tuple(R @ np.array(box.centre)), box.half, box.angle + phi)
    np.testing.assert_allclose(segment_box_distance(a @ R.T, b @ R.T, turned).distance,
                               segment_box_distance(a, b, box).distance, atol=1e-12)


def test_axis_aligned_box_distances_by_hand():
    box = Box((0.0, 0.0), (0.1, 0.2))
    a = np.array([[0.3, -1.0], [0.3, 0.5], [-0.5, 0.0], [0.05, 0.1]])
    b = np.array([[0.3, 1.0], [0.5, 0.6], [0.5, 0.0], [0.06, 0.12]])
    # parallel to the right side; beyond the upper-right corner; through; inside
    expected = [0.2, np.hypot(0.2, 0.3), 0.0, 0.0]
    np.testing.assert_allclose(segment_box_distance(a, b, box).distance, expected, atol=1e-12)


def test_disc_distance_of_a_zero_length_segment_is_the_point_distance():
    disc = Disc((0.3, 0.0), 0.05)
    p = np.array([[0.0, 0.0], [0.3, 0.2], [0.31, 0.0]])
    np.testing.assert_allclose(segment_disc_distance(p, p, disc).distance, [0.25, 0.15, 0.0],
                               atol=1e-12)


def test_point_in_obstacle_agrees_with_zero_distance():
    p = RNG.uniform(-1.0, 1.0, (5000, 2))
    for obstacle in _random_obstacles():
        inside = point_in_obstacle(p, obstacle)
        np.testing.assert_array_equal(inside, _point_distance(p, obstacle) == 0.0)
        assert inside.any()


@pytest.mark.parametrize("make, message", [
    (lambda: Disc((0.0, 0.0), 0.0), "disc radius must be > 0"),
    (lambda: Disc((0.0, np.nan), 0.1), "disc centre must be a finite point"),
    (lambda: Box((0.0, 0.0), (0.1, -0.1)), "box half-widths must be > 0"),
    (lambda: Box((0.0, 0.0, 0.0), (0.1, 0.1)), "box centre must be a finite point"),
])
def test_bad_obstacles_are_refused_with_a_message(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_unknown_obstacle_type_is_refused():
    with pytest.raises(TypeError, match="Disc or a Box"):
        segment_distance([0, 0], [1, 0], "wall")
