"""PRM (seed 001 §4.2.2) mechanics: metrics, the straight-line local planner, the roadmap's
neighbours and components, enhancement, the query and smoothing."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.geometry import Disc
from app.arm.planning.local import edge_steps, edges_free, smooth_path
from app.arm.planning.metric import (
    densify,
    difference,
    distance,
    pairwise_distances,
    path_length,
    unwrap_path,
    wrap,
)
from app.arm.planning.prm import build_roadmap, enhance, plan_prm, query
from app.arm.planning.scene import CollisionError, PlanningScene
from app.arm.trajectories import via_points

DEG = np.pi / 180
RNG = np.random.default_rng(3)
SCENE = PlanningScene(Arm2R(0.5, 0.4), (Disc((0.45, 0.35), 0.08), Disc((-0.4, 0.5), 0.08),
                                        Disc((0.0, -0.6), 0.08)))


def test_torus_distance_is_the_shortest_over_all_2pi_shifts():
    qa = RNG.uniform(-np.pi, np.pi, (300, 2))
    qb = RNG.uniform(-np.pi, np.pi, (300, 2))
    shifts = 2 * np.pi * np.array([[i, j] for i in (-1, 0, 1) for j in (-1, 0, 1)])
    brute = np.linalg.norm(qb[:, None] + shifts[None] - qa[:, None], axis=-1).min(axis=1)
    np.testing.assert_allclose(distance(qa, qb, "torus"), brute, atol=1e-12)
    np.testing.assert_allclose(distance(qa, qb, "flat"), np.linalg.norm(qb - qa, axis=1))
    np.testing.assert_allclose(pairwise_distances(qa[:5])[1, 3], distance(qa[1], qa[3]))


def test_unwrapped_and_densified_paths_keep_the_metric_steps():
    path = wrap(np.cumsum(RNG.uniform(-0.6, 0.6, (30, 2)), axis=0))
    cont = unwrap_path(path)
    np.testing.assert_allclose(wrap(cont), path, atol=1e-12)
    np.testing.assert_allclose(np.diff(cont, axis=0), difference(path[:-1], path[1:]),
                               atol=1e-12)
    dense = densify(path, DEG)
    assert np.all(np.abs(difference(dense[:-1], dense[1:])) <= DEG + 1e-12)
    assert path_length(dense) == pytest.approx(path_length(path), rel=1e-12)


def test_edge_check_resolution_bounds_every_joint_step():
    qa = RNG.uniform(-np.pi, np.pi, (50, 2))
    qb = RNG.uniform(-np.pi, np.pi, (50, 2))
    n = edge_steps(qa, qb, 2 * DEG)
    biggest = np.abs(difference(qa, qb)).max(axis=1)
    assert np.all(biggest / n <= 2 * DEG + 1e-12) and np.all(biggest / (n - 1) > 2 * DEG)


def test_accepted_edges_are_free_along_their_whole_length():
    qa = RNG.uniform(-np.pi, np.pi, (80, 2))
    qb = qa + RNG.uniform(-0.8, 0.8, (80, 2))
    ok = edges_free(SCENE, qa, qb, DEG)
    assert ok.any() and not ok.all()
    for a, b, good in zip(qa, qb, ok, strict=True):
        delta = difference(a, b)
        n = int(np.ceil(np.abs(delta).max() / DEG - 1e-9))
        pts = a + np.linspace(0, 1, n + 1)[:, None] * delta
        rho = SCENE.clearance(pts)
        # the rule, written out per edge: every checked point free, and the clearances at
        # the ends of each interval exceed the arm's largest travel a1|d1| + a2|d1 + d2|
        d = delta / n
        travel = 0.5 * abs(d[0]) + 0.4 * abs(d[0] + d[1])
        assert good == bool(np.all(rho > 0) and np.all(rho[:-1] + rho[1:] > travel))
        if good:   # and then the continuous line is free: sample it 50 times finer
            fine = a + np.linspace(0, 1, 50 * n + 1)[:, None] * delta
            assert not SCENE.in_collision(fine).any()


def test_a_finer_resolution_gets_through_tighter_places():
    qa = RNG.uniform(-np.pi, np.pi, (400, 2))
    qb = qa + RNG.uniform(-0.8, 0.8, (400, 2))
    coarse, fine = edges_free(SCENE, qa, qb, 4 * DEG), edges_free(SCENE, qa, qb, DEG / 4)
    assert fine.sum() > coarse.sum()


def test_roadmap_nodes_are_free_and_edges_are_k_nearest_within_eps():
    rm = build_roadmap(SCENE, n=200, k=6, eps=40 * DEG, seed=4)
    assert rm.nodes.shape == (200, 2) and not SCENE.in_collision(rm.nodes).any()
    assert np.all(rm.edges[:, 0] < rm.edges[:, 1])
    assert len(np.unique(rm.edges, axis=0)) == len(rm.edges)
    np.testing.assert_allclose(rm.lengths, distance(rm.nodes[rm.edges[:, 0]],
                                                    rm.nodes[rm.edges[:, 1]]))
    assert rm.lengths.max() <= 40 * DEG
    # each edge joins nodes of which one is among the other's 6 nearest
    D = pairwise_distances(rm.nodes)
    np.fill_diagonal(D, np.inf)
    rank = np.argsort(np.argsort(D, axis=1), axis=1)
    i, j = rm.edges.T
    assert np.all((rank[i, j] < 6) | (rank[j, i] < 6))
    assert rm.degrees().sum() == 2 * len(rm.edges)


def test_same_seed_same_roadmap_other_seed_other_roadmap():
    a = build_roadmap(SCENE, n=100, seed=9)
    b = build_roadmap(SCENE, n=100, seed=9)
    c = build_roadmap(SCENE, n=100, seed=10)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.edges, b.edges)
    assert not np.array_equal(a.nodes, c.nodes)


def test_components_are_the_graph_components():
    rm = build_roadmap(SCENE, n=60, k=3, eps=30 * DEG, seed=2)
    labels = rm.components()
    assert rm.n_components > 1                        # sparse enough to fall apart
    for i, j in rm.edges:
        assert labels[i] == labels[j]
    # independent count: union-find over the edges
    parent = list(range(len(rm.nodes)))

    def root(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for i, j in rm.edges:
        parent[root(i)] = root(j)
    assert len({root(x) for x in range(len(rm.nodes))}) == rm.n_components


def test_enhancement_adds_connected_free_nodes_and_never_adds_components():
    rm = build_roadmap(SCENE, n=80, k=4, eps=35 * DEG, seed=5)
    more = enhance(SCENE, rm, 300, np.random.default_rng(0))
    assert len(rm.nodes) < len(more.nodes) <= len(rm.nodes) + 300
    np.testing.assert_array_equal(more.nodes[:len(rm.nodes)], rm.nodes)
    assert more.n_components <= rm.n_components
    assert not SCENE.in_collision(more.nodes).any()
    assert edges_free(SCENE, more.nodes[more.edges[:, 0]], more.nodes[more.edges[:, 1]],
                      DEG / 4).all()
    # every new node reaches an old one
    n_old = len(rm.nodes)
    _, lab = connected_components(_adjacency(more), directed=False)
    assert set(lab[n_old:]) <= set(lab[:n_old])


def _adjacency(rm) -> np.ndarray:
    A = np.zeros((len(rm.nodes),) * 2)
    A[rm.edges[:, 0], rm.edges[:, 1]] = 1.0
    return A


def test_query_path_joins_start_and_goal_through_roadmap_edges():
    rm = build_roadmap(SCENE, n=300, seed=1)
    q_s, q_f = np.radians([-60.0, 90.0]), np.radians([120.0, -60.0])
    plan = query(SCENE, rm, q_s, q_f)
    assert plan.success
    np.testing.assert_allclose(plan.path[0], q_s)
    np.testing.assert_allclose(plan.path[-1], q_f)
    # interior points are roadmap nodes joined by roadmap edges
    idx = [int(np.flatnonzero(np.all(rm.nodes == p, axis=1))[0]) for p in plan.path[1:-1]]
    edges = {tuple(e) for e in rm.edges.tolist()}
    assert all((min(a, b), max(a, b)) in edges for a, b in zip(idx[:-1], idx[1:], strict=True))
    assert plan.length == pytest.approx(path_length(plan.path))


def test_smoothing_keeps_the_ends_is_free_and_never_longer():
    rm = build_roadmap(SCENE, n=300, seed=1)
    q_s, q_f = np.radians([-60.0, 90.0]), np.radians([120.0, -60.0])
    rough = query(SCENE, rm, q_s, q_f)
    smooth = query(SCENE, rm, q_s, q_f, smooth=True)
    assert smooth.length <= rough.length and len(smooth.path) <= len(rough.path)
    np.testing.assert_array_equal(smooth.path[[0, -1]], rough.path[[0, -1]])
    assert edges_free(SCENE, smooth.path[:-1], smooth.path[1:], DEG / 4).all()
    again = smooth_path(SCENE, smooth.path, DEG)
    np.testing.assert_array_equal(again, smooth.path)     # nothing left to cut


def test_query_without_a_path_says_why():
    band = PlanningScene(Arm2R(0.5, 0.4), (Disc((0.3, 0.0), 0.05), Disc((-0.3, 0.0), 0.05)))
    # two bands (theta_1 near 0 and near 180 deg) split the torus: no path can exist
    plan = plan_prm(band, np.radians([90.0, 0.0]), np.radians([-90.0, 0.0]), n=300)
    assert not plan.success and plan.path.shape == (0, 2) and np.isinf(plan.length)
    assert "different components" in plan.message


def test_start_or_goal_in_collision_is_refused_before_sampling():
    with pytest.raises(CollisionError, match="goal q_f"):
        plan_prm(SCENE, np.radians([-60.0, 90.0]), np.radians([37.9, 0.0]))
    with pytest.raises(CollisionError, match="start q_s"):
        plan_prm(SCENE, np.radians([37.9, 0.0]), np.radians([-60.0, 90.0]))


@pytest.mark.parametrize("kwargs, message", [
    ({"n": -1}, "n must be an int"),
    ({"k": 0}, "k must be an int"),
    ({"eps": 0.0}, "eps .* must be > 0 rad"),
    ({"res": -1.0}, "res .* must be > 0 rad"),
    ({"metric": "manhattan"}, "metric must be one of"),
    ({"n": 2.5}, "n must be an int"),
])
def test_bad_prm_parameters_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        build_roadmap(SCENE, **kwargs)


def test_a_planned_path_handed_to_via_points_stays_on_its_checked_segments():
    plan = plan_prm(SCENE, np.radians([-60.0, 90.0]), np.radians([120.0, -60.0]))
    qs = unwrap_path(plan.path)                      # continuous angles through +-180 deg
    ts = np.arange(len(qs)) * 1.0                    # t_f = 1 s per segment
    t = np.linspace(0.0, ts[-1], 200 * len(qs))
    q, _, _ = via_points(qs, ts, t, vs=np.zeros_like(qs))
    assert not SCENE.in_collision(wrap(q)).any()
    # each sample lies on the straight segment between its two via points
    seg = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(qs) - 2)
    a, b = qs[seg], qs[seg + 1]
    s = np.einsum("ij,ij->i", q - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)
    np.testing.assert_allclose(q, a + s[:, None] * (b - a), atol=1e-9)
