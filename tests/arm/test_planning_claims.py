"""The path-planning lab's claims (LABS.md §4.4) and presets, each against an independent
reference: the closed form of the C-obstacle, the metric's own distance, finite differences
and sampled neighbourhoods for a local minimum, re-checks at a finer resolution, connectivity
of an eroded raster, and forward kinematics for the workspace."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from app.arm.planning.arm2r import Arm2R
from app.arm.planning.cspace import cell_centres, cell_index, occupancy_grid
from app.arm.planning.geometry import Disc, segment_gap
from app.arm.planning.local import edges_free
from app.arm.planning.metric import difference, distance, unwrap_path
from app.arm.planning.potential import PotentialField, descend
from app.arm.planning.presets import DEFAULTS, PRESETS, problem_from_params
from app.arm.planning.prm import plan_prm
from app.arm.planning.scene import CollisionError, PlanningScene
from app.arm.planning.workspace import reach_annulus
from app.robots import load

DEG = np.pi / 180
ARM = Arm2R.from_robot(load("planar-2r"))                 # a1 = 0.5 m, a2 = 0.4 m, T^2
DISC = "disc on link 1 (a band in C-space)"
TRAP = "trap: potential-field local minimum"
NARROW = "narrow passage (PRM)"
WRAP = "wrap-around (torus)"


# --------------------------------------------------------------------------
# claim 1: a disc near the base is a band of theta_1 in C-space
# --------------------------------------------------------------------------

BAND = np.degrees(np.arcsin(0.05 / 0.3))                  # 9.594 deg
# link 2 points have |p|^2 = a1^2 + s^2 + 2 a1 s cos q2, smallest 0.5 |sin q2| at
# s = -0.5 cos q2 (<= a2 for these q2); it reaches the disc's near edge (0.35 m from the
# base) once 0.5 |sin q2| <= 0.35, i.e. |q2| >= 180 deg - asin(0.7)
LINK2_ONSET = 180.0 - np.degrees(np.arcsin(0.35 / 0.5))  # 135.573 deg


def test_claim1_band_half_width_is_asin_one_sixth():
    assert BAND == pytest.approx(9.594, abs=5e-4)
    assert LINK2_ONSET == pytest.approx(135.6, abs=0.05)


def test_claim1_raster_holds_the_band_for_every_theta2_with_edges_within_a_cell():
    scene = problem_from_params(PRESETS[DISC], ARM).scene
    n = 720
    h = 360.0 / n
    grid = occupancy_grid(scene, n)
    t1, t2 = np.degrees(cell_centres(n)), np.degrees(cell_centres(n))
    inside = np.abs(t1) < BAND
    assert grid[inside].all()                              # QO contains the band, all theta_2
    for j in np.flatnonzero(np.abs(t2) <= 135.0):
        rows = t1[grid[:, j]]
        assert abs(rows.min() + BAND) <= h and abs(rows.max() - BAND) <= h
        assert np.array_equal(grid[:, j], inside)          # nothing else: link 2 is clear


def test_claim1_link2_touches_the_disc_from_135_6_degrees_on():
    scene = problem_from_params(PRESETS[DISC], ARM).scene
    n = 720
    grid = occupancy_grid(scene, n)
    t1, t2 = np.degrees(cell_centres(n)), np.degrees(cell_centres(n))
    outside = np.abs(t1) > BAND + 1.0
    hit_columns = np.abs(t2[grid[outside].any(axis=0)])
    assert hit_columns.min() == pytest.approx(LINK2_ONSET, abs=360.0 / n)
    # and the distance itself: the closest approach of link 2 over theta_1 at the onset
    q = np.stack(np.meshgrid(np.radians(np.linspace(-180, 180, 7201)),
                             np.radians([LINK2_ONSET - 0.2, LINK2_ONSET + 0.2]),
                             indexing="ij"), axis=-1)
    seg = ARM.segments(q)
    disc = scene.obstacles[0]
    link2 = segment_gap(seg[..., 1, 0, :], seg[..., 1, 1, :], disc).min(axis=0)
    assert link2[0] > 0.0 and link2[1] == 0.0


def test_raster_cells_follow_the_documented_convention():
    scene = PlanningScene(ARM, (Disc((0.45, 0.35), 0.08), Disc((0.0, -0.6), 0.08)))
    n = 90
    c = cell_centres(n)
    np.testing.assert_allclose(c, -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n)
    Q = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1)
    np.testing.assert_array_equal(occupancy_grid(scene, n), scene.in_collision(Q))
    np.testing.assert_array_equal(cell_index(Q, n), np.stack(np.meshgrid(
        np.arange(n), np.arange(n), indexing="ij"), axis=-1))
    with pytest.raises(ValueError, match="n .cells per axis. must be an int"):
        occupancy_grid(scene, 1)


# --------------------------------------------------------------------------
# claim 2: wrap-around, 20 deg on the torus, 340 deg flat
# --------------------------------------------------------------------------

@pytest.mark.parametrize("metric, length", [("torus", 20.0), ("flat", 340.0)])
def test_claim2_wrap_around_path_length(metric, length):
    p = problem_from_params({**PRESETS[WRAP], "metric": metric}, ARM)
    plan = plan_prm(p.scene, p.q_s, p.q_f, **p.prm_params)
    assert plan.success
    assert np.degrees(plan.length) == pytest.approx(length, abs=1e-9)
    # the independent reference: the metric's distance between the two configurations
    assert plan.length == pytest.approx(float(distance(p.q_s, p.q_f, metric)), abs=1e-12)
    theta1 = np.degrees(unwrap_path(plan.path, metric)[:, 0])
    if metric == "torus":                                  # through +-180 deg
        assert theta1[0] == pytest.approx(170.0) and theta1[-1] == pytest.approx(190.0)
    else:                                                  # across the square, through 0
        assert theta1[-1] == pytest.approx(-170.0) and theta1.min() < 0.0 < theta1.max()


# --------------------------------------------------------------------------
# claim 3: potential field -- reaches the goal without obstacles, traps behind one
# --------------------------------------------------------------------------

def test_claim3_without_obstacles_descent_reaches_the_goal_from_any_start():
    scene = PlanningScene(ARM)
    p = problem_from_params({**DEFAULTS, "n_obs": 0}, ARM)
    rng = np.random.default_rng(2024)
    starts = rng.uniform(-np.pi, np.pi, (300, 2))
    goals = np.vstack([np.tile(p.q_f, (150, 1)), rng.uniform(-np.pi, np.pi, (150, 2))])
    off_line = np.all(np.abs(difference(goals, starts)) < np.pi - DEG, axis=1)
    worst = 0.0
    for q_s, q_f in zip(starts[off_line], goals[off_line], strict=True):
        field = PotentialField(scene, q_f, **p.field_params)
        # a goal tolerance 10x tighter than the lab's 0.5 deg: the descent converges,
        # it does not merely stop at the first entry into the 0.5 deg ball
        r = descend(field, q_s, alpha=p.alpha, goal_tol=0.05 * DEG)
        assert r.status == "goal", r.message
        worst = max(worst, float(np.degrees(distance(r.path[-1], q_f))))
    assert worst < 0.05
    assert off_line.sum() > 280


def test_claim3_trap_preset_stops_in_a_local_minimum_far_from_the_goal():
    p = problem_from_params(PRESETS[TRAP], ARM)
    field = p.field()
    r = descend(field, p.q_s, alpha=p.alpha)
    q = r.path[-1]
    assert r.status == "local_minimum", r.message
    assert r.grad_norm[-1] < 1e-4
    assert np.degrees(r.distance_to_goal) > 20.0
    assert np.degrees(r.distance_to_goal) == pytest.approx(94.8, abs=0.1)
    np.testing.assert_allclose(np.degrees(q), [25.2, -60.0], atol=0.05)
    # independent checks: finite-difference gradient ~ 0, and U rises all round
    h = 1e-6
    fd = [(field.U(q + h * e) - field.U(q - h * e)) / (2 * h) for e in np.eye(2)]
    assert np.linalg.norm(fd) < 1e-3
    ring = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    for radius in (0.05 * DEG, 0.5 * DEG, 2 * DEG):
        around = q + radius * np.stack([np.cos(ring), np.sin(ring)], axis=1)
        assert np.all(field.U(around) > field.U(q))
    assert p.scene.clearance(q) > 0.0


def test_claim3_prm_solves_the_trap_query():
    p = problem_from_params(PRESETS[TRAP], ARM)
    plan = plan_prm(p.scene, p.q_s, p.q_f, **p.prm_params)
    assert plan.success, plan.message
    assert edges_free(p.scene, plan.path[:-1], plan.path[1:], p.prm_params["res"] / 4).all()


# --------------------------------------------------------------------------
# claim 4: PRM -- free at 4x finer resolution; narrow passage needs samples
# --------------------------------------------------------------------------

@pytest.mark.parametrize("preset", [None, TRAP, NARROW])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_claim4_roadmap_edges_and_path_are_free_at_four_times_finer_resolution(preset, seed):
    params = {**(DEFAULTS if preset is None else PRESETS[preset]), "seed": seed, "N": 500}
    p = problem_from_params(params, ARM)
    plan = plan_prm(p.scene, p.q_s, p.q_f, **p.prm_params)
    rm = plan.roadmap
    fine = p.prm_params["res"] / 4
    assert not p.scene.in_collision(rm.nodes).any()
    assert edges_free(p.scene, rm.nodes[rm.edges[:, 0]], rm.nodes[rm.edges[:, 1]], fine).all()
    assert plan.success, plan.message
    assert edges_free(p.scene, plan.path[:-1], plan.path[1:], fine).all()


def _components(free: np.ndarray) -> np.ndarray:
    """Labels of 4-connected free cells on the torus (wrapping both axes); -1 on QO."""
    n = free.shape[0]
    idx = np.arange(free.size).reshape(free.shape)
    r, c = [], []
    for axis in (0, 1):
        ok = free & np.roll(free, -1, axis=axis)
        r.append(idx[ok])
        c.append(np.roll(idx, -1, axis=axis)[ok])
    r, c = np.concatenate(r), np.concatenate(c)
    graph = coo_matrix((np.ones(r.size), (r, c)), shape=(n * n, n * n))
    labels = connected_components(graph, directed=False)[1].reshape(free.shape)
    return np.where(free, labels, -1)


def _shrunk(free: np.ndarray, k: int) -> np.ndarray:
    """Q_free without the cells within k cells (Chebyshev, on the torus) of QO."""
    return ndimage.minimum_filter(free, size=2 * k + 1, mode="wrap") if k else free


def test_narrow_passage_preset_joins_two_roomy_pockets_by_a_bottleneck():
    p = problem_from_params(PRESETS[NARROW], ARM)
    n = 360                                                 # 1 deg cells
    free = ~occupancy_grid(p.scene, n)
    depth = np.zeros(free.shape, dtype=int)                 # cells to QO (Chebyshev)
    k = 0
    while (f := _shrunk(free, k)).any():
        depth[f] = k
        k += 1
    pockets = []
    for q in (p.q_s, p.q_f):                                # deepest cell within 30 deg
        i, j = cell_index(q, n)
        window = np.zeros(free.shape, dtype=bool)
        window[np.ix_(np.arange(i - 30, i + 31) % n, np.arange(j - 30, j + 31) % n)] = True
        pockets.append(np.unravel_index(np.argmax(np.where(window, depth, -1)), free.shape))
    a, b = pockets

    def joined(k: int) -> bool:
        lab = _components(_shrunk(free, k))
        return lab[a] >= 0 and lab[a] == lab[b]

    assert depth[a] >= 25 and depth[b] >= 25                # pockets about 50 deg across
    assert joined(0) and joined(17) and not joined(18)      # the way between: about 35 deg
    assert not edges_free(p.scene, p.q_s[None], p.q_f[None], DEG)[0]   # no direct line
    # the default query, by contrast, stays joined with its pockets shrunk as far
    d = problem_from_params(DEFAULTS, ARM)
    free = ~occupancy_grid(d.scene, n)
    lab = _components(_shrunk(free, 18))
    a, b = cell_index(np.array([d.q_s, d.q_f]), n)
    assert lab[tuple(a)] >= 0 and lab[tuple(a)] == lab[tuple(b)]


def test_claim4_narrow_passage_success_rate_grows_with_n():
    p = problem_from_params(PRESETS[NARROW], ARM)
    rate = {}
    for n in (50, 1000):
        kw = {**p.prm_params, "n": n}
        rate[n] = sum(plan_prm(p.scene, p.q_s, p.q_f, **{**kw, "seed": s}).success
                      for s in range(20))
    assert rate[1000] == 20
    assert rate[50] < rate[1000]
    assert rate[50] <= 10          # the passage is what makes few samples fail


# --------------------------------------------------------------------------
# claim 5: the planar-2r workspace annulus
# --------------------------------------------------------------------------

def test_claim5_workspace_annulus_under_the_160_degree_limit():
    robot = load("planar-2r")
    lo, hi = robot.q_limits
    r_min, r_max = reach_annulus(ARM.a1, ARM.a2, lo[1], hi[1])
    assert round(r_min, 3) == 0.185 and r_max == pytest.approx(0.9)
    # forward kinematics over a dense grid of the joint ranges
    q = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 9), np.linspace(lo[1], hi[1], 32001),
                             indexing="ij"), axis=-1)
    r = np.linalg.norm(ARM.joints(q)[..., 2, :], axis=-1)
    assert r.min() == pytest.approx(r_min, abs=1e-9) and r.max() == pytest.approx(r_max, abs=1e-9)
    assert reach_annulus(ARM.a1, ARM.a2) == pytest.approx((0.1, 0.9))


def test_workspace_of_a_one_sided_elbow_range():
    # q2 in [30, 100] deg: neither 0 nor 180 deg are in range
    lo, hi = np.radians([30.0, 100.0])
    q2 = np.linspace(lo, hi, 10001)
    r = np.hypot(0.5 + 0.4 * np.cos(q2), 0.4 * np.sin(q2))
    assert reach_annulus(0.5, 0.4, lo, hi) == pytest.approx((r.min(), r.max()), abs=1e-9)
    with pytest.raises(ValueError, match="q2_min <= q2_max"):
        reach_annulus(0.5, 0.4, 1.0, 0.0)


# --------------------------------------------------------------------------
# presets and the default query
# --------------------------------------------------------------------------

def test_presets_are_the_catalogue_four_and_complete():
    assert set(PRESETS) == {DISC, TRAP, NARROW, WRAP}
    for params in PRESETS.values():
        assert set(params) == set(DEFAULTS)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_has_a_free_start_and_goal(name):
    p = problem_from_params(PRESETS[name], ARM)
    assert not p.scene.in_collision(np.array([p.q_s, p.q_f])).any()


@pytest.mark.parametrize("limits", [False, True])
def test_default_query_is_free_and_solvable(limits):
    arm = Arm2R.from_robot(load("planar-2r"), limits=limits)
    p = problem_from_params(DEFAULTS, arm)
    plan = plan_prm(p.scene, p.q_s, p.q_f, **p.prm_params)
    assert plan.success, plan.message
    assert edges_free(p.scene, plan.path[:-1], plan.path[1:], p.prm_params["res"] / 4).all()


@pytest.mark.parametrize("changes, who", [({"qs1": 37.9, "qs2": 0.0}, "start q_s"),
                                          ({"qg1": 37.9, "qg2": 0.0}, "goal q_f")])
def test_a_query_in_collision_is_refused_naming_it(changes, who):
    with pytest.raises(CollisionError, match=rf"{who} = \(37.9, 0\) deg is in collision with "
                                             r"obstacle 1 \(disc at \(0.45, 0.35\) m"):
        problem_from_params({**DEFAULTS, **changes}, ARM)


@pytest.mark.parametrize("changes, message", [
    ({"n_obs": 4}, "'n_obs' must be an int in 0..3"),
    ({"shape1": "cone"}, "'shape1' must be 'disc' or 'box'"),
    ({"size1": 0.0}, "'size1' must be > 0"),
    ({"method": "rrt"}, "'method' must be 'potential' or 'PRM'"),
    ({"qs1": "north"}, "'qs1' must be a finite number"),
])
def test_bad_lab_parameters_are_refused_naming_them(changes, message):
    with pytest.raises(ValueError, match=message):
        problem_from_params({**DEFAULTS, **changes}, ARM)
    params = dict(DEFAULTS)
    del params["eps"]
    with pytest.raises(ValueError, match="parameter 'eps' is missing"):
        problem_from_params(params, ARM)


def test_box_shape_uses_size_as_half_width():
    p = problem_from_params({**DEFAULTS, "shape1": "box"}, ARM)
    assert p.scene.obstacles[0].half == (0.08, 0.08)
