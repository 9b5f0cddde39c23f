"""The path-planning page (LABS.md §4.4) through the Session API, each claim against an
independent reference: the closed form of a disc's C-obstacle, the torus metric's closed
form, finite differences and a ring of samples for a local minimum, clearances recomputed
from the seed's forward kinematics (seed 001 §1.4.1) with a point-segment distance written
here, forward kinematics of the catalogue robot (app.arm.dh) for the workspace and the
scene, and `app.arm.trajectories.via_points` for the executed trajectory."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.arm.dh import fkine
from app.arm.planning import Disc, PlanningScene, PotentialField
from app.arm.trajectories import via_points
from app.lab.planning_runtime import ARM
from app.lab.spec import ParamError
from app.robots import load
from app.session import Session

LAB = "path-planning"
DISC = "disc on link 1 (a band in C-space)"
TRAP = "trap: potential-field local minimum"
NARROW = "narrow passage (PRM)"
WRAP = "wrap-around (torus)"
BAND = math.degrees(math.asin(0.05 / 0.3))              # 9.594 deg, closed form
A1, A2 = 0.5, 0.4                                        # planar-2r's links [m]


def opened(preset: str | None = None, **changes) -> Session:
    """A session with the preset and changes applied and its plan in (a headless run
    settles the planner first)."""
    s = Session.open(LAB)
    if preset is not None:
        s.preset(preset)
    if changes:
        s.set(**changes)
    s.run(0.02)
    return s


def grid_of(state: dict) -> tuple[np.ndarray, np.ndarray]:
    """The page's QO image back as cells [theta_1, theta_2], and the cell centres [deg]."""
    image = np.asarray(state["qo_grid"])
    n = image.shape[0]
    return image[::-1].T.astype(bool), -180.0 + (np.arange(n) + 0.5) * 360.0 / n


def discs(params: dict) -> list[tuple[np.ndarray, float]]:
    return [(np.array([params[f"ox{i}"], params[f"oy{i}"]]), params[f"size{i}"])
            for i in range(1, params["n_obs"] + 1)]


def clearance(q: np.ndarray, obstacles) -> np.ndarray:
    """(...,) closest distance [m] of the arm's segments to disc obstacles, from the planar
    elbow's forward kinematics (seed 001 §1.4.1) and a point-segment distance."""
    q = np.asarray(q, dtype=float)
    elbow = A1 * np.stack([np.cos(q[..., 0]), np.sin(q[..., 0])], axis=-1)
    tip = elbow + A2 * np.stack([np.cos(q[..., 0] + q[..., 1]),
                                 np.sin(q[..., 0] + q[..., 1])], axis=-1)
    out = np.full(q.shape[:-1], np.inf)
    for c, r in obstacles:
        for a, b in ((np.zeros_like(elbow), elbow), (elbow, tip)):
            ab = b - a
            t = np.clip(np.sum((c - a) * ab, -1) / np.sum(ab * ab, -1), 0.0, 1.0)
            d = np.linalg.norm(a + t[..., None] * ab - c, axis=-1) - r
            out = np.minimum(out, d)
    return out


def sampled_along(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    """Points on the straight lines a -> b (E, 2) [rad], no joint moving more than step."""
    n = np.maximum(np.ceil(np.abs(b - a).max(axis=1) / step), 1).astype(int)
    return np.concatenate([a[e] + np.linspace(0, 1, n[e] + 1)[:, None] * (b[e] - a[e])
                           for e in range(len(a))])


# -- claim 1: a disc near the base is a band of theta_1 ---------------------------------

def test_claim1_the_disc_on_link_1_is_the_band_asin_r_over_c_for_every_theta2():
    s = opened(DISC)
    occupied, c = grid_of(s.state())
    h = c[1] - c[0]                                      # 2 deg cells
    assert occupied[np.abs(c) < BAND].all()              # the band, at every theta_2
    for j in np.flatnonzero(np.abs(c) <= 135.0):         # link 2 is clear there
        rows = c[occupied[:, j]]
        assert abs(rows.min() + BAND) <= h and abs(rows.max() - BAND) <= h
        assert np.array_equal(occupied[:, j], np.abs(c) < BAND)
    beyond = np.abs(c[occupied[np.abs(c) > BAND + h].any(axis=0)])
    # link 2 reaches the disc's near edge (0.35 m) once 0.5 |sin q2| <= 0.35
    assert abs(beyond.min() - (180.0 - math.degrees(math.asin(0.7)))) <= h
    s.close()


# -- claim 2: the torus ------------------------------------------------------------------

@pytest.mark.parametrize("metric, length", [("torus", 20.0), ("flat", 340.0)])
def test_claim2_wrap_around_is_20_degrees_on_the_torus_and_340_flat(metric, length):
    s = opened(WRAP, metric=metric)
    st = s.state()
    q_s, q_f = np.radians([170.0, 0.0]), np.radians([-170.0, 0.0])
    wrapped = (q_f - q_s + np.pi) % (2 * np.pi) - np.pi  # closed form of the torus step
    expected = np.linalg.norm(wrapped if metric == "torus" else q_f - q_s)
    assert math.degrees(expected) == pytest.approx(length)
    assert st["success"] == 1.0 and math.degrees(st["path_length"]) == pytest.approx(length)
    theta1 = np.degrees(np.asarray(st["vias"])[:, 0])
    assert theta1[0] == pytest.approx(170.0)
    assert theta1[-1] == pytest.approx(190.0 if metric == "torus" else -170.0)
    s.close()


# -- claim 3: the potential field --------------------------------------------------------

def test_claim3_without_obstacles_the_descent_reaches_the_goal_from_any_start():
    s = opened(method="potential", n_obs=0)
    rng = np.random.default_rng(7)
    worst, tried = 0.0, 0
    q_f = np.radians([s.params["qg1"], s.params["qg2"]])
    while tried < 12:
        q_s = rng.uniform(-180.0, 180.0, 2).round(1)
        step = (np.radians(q_s) - q_f + np.pi) % (2 * np.pi) - np.pi
        if np.abs(step).max() > np.pi - np.radians(1.0):
            continue                                      # on the antipodal line: excluded
        s.set(qs1=float(q_s[0]), qs2=float(q_s[1]))
        st = s.run(0.02)
        path = np.asarray(st["path"])
        end = path[-1]
        d = np.linalg.norm((end - q_f + np.pi) % (2 * np.pi) - np.pi)
        assert st["success"] == 1.0 and math.degrees(d) < 0.5, q_s
        # 0.5 deg is the descent's goal tolerance: the figure that can fail is the way there,
        # a descent of U_att = ½ζd² (d strictly falling) in steps no longer than α
        dist = np.linalg.norm((path - q_f + np.pi) % (2 * np.pi) - np.pi, axis=1)
        assert np.all(np.diff(dist) < 0.0) and dist[0] > math.radians(1.0), q_s
        steps = np.linalg.norm((np.diff(path, axis=0) + np.pi) % (2 * np.pi) - np.pi, axis=1)
        assert steps.max() <= math.radians(s.params["alpha"]) + 1e-12
        worst, tried = max(worst, math.degrees(d)), tried + 1
    assert worst < 0.5
    s.close()


def test_claim3_the_trap_stops_in_a_local_minimum_and_prm_solves_the_same_query():
    s = opened(TRAP)
    st = s.state()
    end = np.asarray(st["path"])[-1]
    q_f = np.radians([s.params["qg1"], s.params["qg2"]])
    assert st["success"] == 0.0
    assert np.asarray(st["profile"])[-1, 3] < 1e-4       # |grad U| at the end
    assert math.degrees(np.linalg.norm(end - q_f)) > 20.0
    assert any("local minimum" in e["message"] for e in s.events())
    # independent: a central finite difference of U, and U rising all round the end point
    scene = PlanningScene(ARM, tuple(Disc(tuple(c), r) for c, r in discs(s.params)))
    field = PotentialField(scene, q_f, zeta=1.0, d_star=math.radians(60.0), eta=0.001, rho0=0.1)
    h = 1e-6
    fd = [(field.U(end + h * e) - field.U(end - h * e)) / (2 * h) for e in np.eye(2)]
    assert np.linalg.norm(fd) < 1e-3
    ring = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    around = end + math.radians(0.5) * np.stack([np.cos(ring), np.sin(ring)], axis=1)
    assert np.all(field.U(around) > field.U(end))
    s.set(method="PRM")
    st = s.run(0.02)
    assert st["success"] == 1.0
    path = np.asarray(st["path"])
    a, b = path[:-1], path[:-1] + (path[1:] - path[:-1] + np.pi) % (2 * np.pi) - np.pi
    assert clearance(sampled_along(a, b, math.radians(0.25)), discs(s.params)).min() > 0.0
    s.close()


# -- claim 4: PRM ------------------------------------------------------------------------

@pytest.mark.parametrize("preset", [None, NARROW])
def test_claim4_roadmap_edges_and_path_are_free_at_four_times_finer_resolution(preset):
    s = opened(preset)
    st, obstacles = s.state(), discs(s.params)
    step = math.radians(s.params["res"]) / 4
    nodes, edges = np.asarray(st["roadmap"]), np.asarray(st["roadmap_edges"])
    assert len(nodes) == s.params["N"] and len(edges) > len(nodes)
    assert clearance(nodes, obstacles).min() > 0.0
    assert clearance(sampled_along(edges[:, 0], edges[:, 1], step), obstacles).min() > 0.0
    vias = np.asarray(st["vias"])                        # the path, unwrapped
    assert st["success"] == 1.0
    assert clearance(sampled_along(vias[:-1], vias[1:], step), obstacles).min() > 0.0
    s.close()


def test_claim4_narrow_passage_success_is_certain_at_1000_samples_and_not_at_50():
    s = opened(NARROW)
    rate = {}
    for n in (50, 1000):
        rate[n] = 0
        for seed in range(20):
            s.set(N=n, seed=seed)
            rate[n] += int(s.run(0.02)["success"])
    assert rate[1000] == 20 and rate[50] < rate[1000]
    s.close()


def test_resample_draws_a_new_roadmap_and_plan_puts_the_arm_back_at_the_start():
    s = opened()
    before = np.asarray(s.state()["roadmap"])
    s.act("resample")
    st = s.run(0.02)
    assert s.params["seed"] == 2 and st["success"] == 1.0
    assert not np.array_equal(np.asarray(st["roadmap"]), before)
    s.act("execute")
    s.run(3.0)
    s.act("plan")
    st = s.run(0.02)
    np.testing.assert_allclose(st["q"], np.radians([s.params["qs1"], s.params["qs2"]]),
                               atol=1e-9)
    assert st["t"] == pytest.approx(0.02) and st["success"] == 1.0
    s.close()


# -- the workspace -----------------------------------------------------------------------

def test_the_reach_is_the_annulus_0_185_to_0_9_m_under_the_limit_and_0_1_without():
    s = opened()
    r_limit, r_max, r_torus = s.state()["annulus"]
    robot = load("planar-2r")
    lo, hi = robot.q_limits
    q2 = np.linspace(lo[1], hi[1], 4001)
    r = [np.linalg.norm(fkine(robot, [0.3, x])[:3, 3]) for x in q2]
    assert r_limit == pytest.approx(min(r), abs=1e-9) and round(r_limit, 3) == 0.185
    assert r_max == pytest.approx(max(r), abs=1e-9) == pytest.approx(0.9)
    assert r_torus == pytest.approx(np.linalg.norm(fkine(robot, [0.0, math.pi])[:3, 3]))
    s.close()


# -- execution on the plant --------------------------------------------------------------

@pytest.mark.parametrize("preset, tf, bound", [(None, 1.0, 0.02), (NARROW, 1.0, 0.02),
                                               (None, 0.2, 0.2)])
def test_executing_the_path_tracks_it_within_a_bound_and_never_touches_an_obstacle(
        preset, tf, bound):
    s = opened(preset, tf=tf)
    st = s.state()
    vias = np.asarray(st["vias"])
    assert st["T_exec"] == pytest.approx(tf * (len(vias) - 1))
    s.act("execute")
    s.run(st["T_exec"] + 0.5)
    h = s.history_arrays(["q", "q_d", "e", "rho"])
    ts = tf * np.arange(len(vias))
    q_ref, _, _ = via_points(vias, ts, h["t"], vs=0.0)   # the time parametrisation
    np.testing.assert_allclose(h["q_d"], q_ref, atol=1e-9)
    assert np.degrees(np.abs(h["e"])).max() < bound      # [deg] tracking error
    np.testing.assert_allclose(h["e"], h["q_d"] - h["q"], atol=1e-12)
    executed = clearance(h["q"], discs(s.params))
    assert executed.min() > 0.0 and h["rho"].min() > 0.0
    np.testing.assert_allclose(h["rho"], executed, atol=1e-9)
    np.testing.assert_allclose(h["q"][-1], vias[-1], atol=math.radians(0.01))
    s.close()


def test_executing_the_trap_descent_leaves_the_arm_in_the_local_minimum():
    s = opened(TRAP)
    st = s.state()
    s.act("execute")
    st = s.run(st["T_exec"] + 1.0)
    q_f = np.radians([s.params["qg1"], s.params["qg2"]])
    assert st["grad_norm"] < 1e-3 and st["rho"] > 0.0
    assert math.degrees(np.linalg.norm(np.asarray(st["q"]) - q_f)) > 20.0
    s.close()


def test_nothing_is_executed_while_planning_or_without_a_path():
    s = opened(NARROW, N=20, eps=5.0)                    # too few samples, too short edges
    assert s.state()["success"] == 0.0
    s.act("execute")
    assert "nothing to execute: PRM: no path" in s.events()[-1]["message"]
    s.set(N=2000, k=30, eps=180.0, res=0.25)             # the page's slowest plan
    assert s.state()["planning"] == 1.0                  # the set did not wait for it
    s.act("execute")
    assert s.events()[-1]["message"] == "nothing to execute: still planning"
    s.advance_realtime(0.05)                             # the real-time tick does not wait
    assert s.run(0.02)["planning"] == 0.0                # a headless run does
    s.close()


# -- refusals --------------------------------------------------------------------------

@pytest.mark.parametrize("changes, who", [({"qs1": 37.9, "qs2": 0.0}, "start q_s"),
                                          ({"qg1": 37.9, "qg2": 0.0}, "goal q_f"),
                                          ({"ox1": 0.35, "oy1": -0.45}, "start q_s")])
def test_a_start_or_goal_in_collision_is_refused_naming_it_and_nothing_changes(changes, who):
    s = opened()
    before = (s.params, s.state(), len(s.events()))
    with pytest.raises(ParamError, match=rf"{who} = .* deg is in collision with obstacle 1"):
        s.set(**changes)
    assert (s.params, s.state(), len(s.events())) == before
    s.close()


# -- the scene ---------------------------------------------------------------------------

def test_the_scene_draws_start_goal_obstacle_and_the_tcp_path_at_their_places():
    s = opened()
    robot, poses = load("planar-2r"), s.scene_poses()
    _, nodes = s.scene_nodes()
    kinds = {n.name: n for n in nodes}
    for ghost, (a, b) in (("ghost0", ("qs1", "qs2")), ("ghost1", ("qg1", "qg2"))):
        q = np.radians([s.params[a], s.params[b]])
        tcp = robot.T_w_0 @ fkine(robot, q)              # end of link 2a
        link2 = poses[f"{ghost}/link2a"]
        end = link2[:3, 3] + link2[:3, 2] * kinds[f"{ghost}/link2a"].size[0]
        np.testing.assert_allclose(end, tcp[:3, 3], atol=1e-12)
    centre = robot.T_w_0 @ [s.params["ox1"], s.params["oy1"], 0.0, 1.0]
    np.testing.assert_allclose(poses["obstacle1"][:3, 3], centre[:3], atol=1e-12)
    assert kinds["obstacle1"].kind == "sphere" and kinds["obstacle1"].size == (0.08,)
    dense = np.radians(np.asarray(s.state()["path_pts"]))
    tcp_path = s.scene_data()["tcp_path"]
    for i in (0, len(dense) // 2, len(dense) - 1):
        np.testing.assert_allclose(tcp_path[i], (robot.T_w_0 @ fkine(robot, dense[i]))[:3, 3],
                                   atol=1e-12)
    version = s.scene_version
    s.set(ox1=0.5)                                       # a move is a pose
    assert s.scene_version == version
    s.set(shape1="box")                                  # a new shape is a new node
    assert s.scene_version > version and s.scene_nodes()[1][len(nodes) - 5].kind == "box"
    s.close()


# -- the session and HTTP smoke checks the first labs have ------------------------------

def test_the_first_labs_session_checks_pass_on_this_page():
    from tests.test_session import test_bad_input_never_changes_the_session as bad_input
    from tests.test_session import test_every_scene_node_has_a_finite_world_pose as finite_poses
    from tests.test_session import (
        test_spec_and_state_are_json_and_signals_are_recorded as json_and_recorded,
    )
    from tests.test_session import test_the_pose_array_is_the_poses_in_node_order as pose_order
    for check in (json_and_recorded, bad_input, finite_poses, pose_order):
        check(LAB)


def test_over_http_a_collision_is_a_422_naming_it_and_the_plan_arrives_in_the_state():
    from fastapi.testclient import TestClient

    from app.web.client import SessionTokens
    from app.web.main import create_app
    from app.web.settings import Settings

    with TestClient(create_app(Settings(workers=1, max_sessions=4))) as api:
        api.auth = SessionTokens()
        sid = api.post("/api/sessions", json={"lab": LAB}).json()["id"]
        r = api.patch(f"/api/sessions/{sid}/params", json={"qs1": 37.9, "qs2": 0.0})
        assert r.status_code == 422 and "start q_s = (37.9, 0) deg" in r.json()["detail"]
        for _ in range(200):                              # the plan comes in while it runs
            state = api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.05}).json()
            if state["planning"] == 0.0:
                break
        assert state["success"] == 1.0 and len(state["path"]) >= 2
        assert api.post(f"/api/sessions/{sid}/act", json={"name": "execute"}).status_code == 200
        state = api.post(f"/api/sessions/{sid}/run", json={"seconds": 10.0}).json()
        assert np.allclose(state["q"], np.asarray(state["vias"])[-1], atol=1e-3)
        api.delete(f"/api/sessions/{sid}")
