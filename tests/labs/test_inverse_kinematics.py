"""inverse-kinematics lab: LABS.md §4.3's claims through the Session API.

References, independent of the page's own code: the cosine theorem of seed 001 §1.4.2
evaluated here, forward kinematics (`app.arm.dh.fkine`) of every solution the page
lists, the closed-form decay e(t) = e0 e^(−Kt) of ė + K e = 0 (seed 001 §3.3.2) and
its discrete form (1 − K Δt)^k, the Jacobian of `app.arm.jacobian` for the TCP speed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.arm.dh import fkine
from app.arm.ik import decoupled_position, wrap_angle
from app.arm.jacobian import jacobian
from app.lab.spec import ParamError
from app.lab.target import target_pose
from app.robots import load
from app.session import Session

LAB = "inverse-kinematics"
ARM, ELBOW = load("articulated-6r"), load("planar-2r")


def solutions(s: Session) -> np.ndarray:
    """(k, n) the closed-form solutions the page lists (the NaN padding dropped)."""
    q = np.array(s.state()["solutions"], dtype=float)
    return q[~np.isnan(q).any(axis=1)]


def events(s: Session, kind: str) -> list[str]:
    return [e["message"] for e in s.events() if e["kind"] == kind]


# -- claim 1: the planar elbow, seed 001 §1.4.2 -------------------------------------------


def test_planar_elbow_to_0_6_0_3_has_the_cosine_theorem_solutions():
    """a1 = 0.5 m, a2 = 0.4 m, (0.6, 0.3) m: D = 0.1, θ2 = ±84.26°, up (62.96°, −84.26°),
    down (−9.83°, 84.26°); each reaches the target."""
    s = Session.open(LAB)
    s.preset("seed 001 §1.4.2: planar elbow to (0.6, 0.3) m")
    a1, a2 = (lk.a for lk in ELBOW.links)
    x, y = s.params["x"], s.params["y"]
    D = (x * x + y * y - a1 * a1 - a2 * a2) / (2 * a1 * a2)
    assert (a1, a2, x, y) == (0.5, 0.4, 0.6, 0.3) and D == pytest.approx(0.1, abs=1e-12)
    rows = []
    for s2 in (-math.sqrt(1 - D * D), math.sqrt(1 - D * D)):
        t2 = math.atan2(s2, D)
        rows.append((math.atan2(y, x) - math.atan2(a2 * math.sin(t2), a1 + a2 * math.cos(t2)), t2))
    q = solutions(s)
    np.testing.assert_allclose(q, rows, atol=1e-12)
    np.testing.assert_allclose(np.degrees(q).round(2), [[62.96, -84.26], [-9.83, 84.26]])
    assert s.state()["branches"] == "up; down"
    for qi in q:
        np.testing.assert_allclose(fkine(ELBOW, qi)[:2, 3], (0.6, 0.3), atol=1e-12)
    # the arm uses one of them; "next branch" switches to the other
    q_use = np.array(s.state()["q"])
    s.act("next_branch")
    assert {s.params["branch"]} <= {"up", "down"}
    assert np.abs(np.array(s.state()["q"]) - q_use).max() > 1.0


@pytest.mark.parametrize("x,y", [(0.95, 0.0), (0.0, -0.91), (0.05, 0.0), (0.0, 0.0)])
def test_a_target_outside_the_annulus_is_unreachable_with_a_clear_message(x, y):
    s = Session.open(LAB, robot="planar-2r")
    q_before = s.state()["q"]
    s.set(x=x, y=y)
    st = s.state()
    assert st["status"] == "unreachable" and st["n_solutions"] == 0.0
    assert st["message"].count("0.1 m <= r <= 0.9 m") == 1   # said once, not repeated
    assert any(m.startswith("unreachable") for m in events(s, "info"))
    assert st["q"] == q_before    # the arm stays where it was


def test_the_ring_inside_r_0_185_is_reachable_only_beyond_the_joint_range():
    """0.1 < r < sqrt(a1² + a2² + 2 a1 a2 cos 160°) = 0.1847 m: both solutions need
    |q2| > 160°; the page lists and flags them, and says so."""
    a1, a2 = 0.5, 0.4
    r_range = math.sqrt(a1 * a1 + a2 * a2 + 2 * a1 * a2 * math.cos(math.radians(160.0)))
    assert r_range == pytest.approx(0.185, abs=5e-4)
    s = Session.open(LAB, robot="planar-2r")
    for r in np.linspace(0.11, 0.89, 27):
        s.set(x=round(float(r), 4), y=0.0)
        st = s.state()
        expect = "outside joint range" if r < r_range else "ok"
        assert st["status"] == expect, r
        assert st["n_solutions"] == 2.0
        assert st["n_valid"] == (0.0 if r < r_range else 2.0)
    s.set(x=0.15)
    st = s.state()
    assert "q2 = " in st["message"] and "range -160..160 deg" in st["message"]
    assert any(m.startswith("outside joint range") for m in events(s, "info"))


# -- claim 2: kinematic decoupling, seed 001 §2.3.2 -----------------------------------------


def test_ready_has_8_solutions_each_reaching_T_d_2_within_the_joint_ranges():
    s = Session.open(LAB)
    s.preset("all 8 solutions (6R, ready)")
    st = s.state()
    T_d = target_pose(s.params)
    q = solutions(s)
    assert len(q) == 8 and st["n_solutions"] == 8.0
    for qi in q:
        assert np.abs(fkine(ARM, qi) - T_d).max() < 1e-9
    assert max(st["residual"]) < 1e-9
    ready = ARM.pose("ready")
    assert min(np.abs(wrap_angle(qi - ready)).max() for qi in q) < 1e-8
    valid = q[np.array(st["valid"][:8]) == 1.0]
    expected = np.radians([[20, 60, -100, -150, 50, -170], [20, 60, -100, 30, -50, 10]])
    np.testing.assert_allclose(np.sort(valid, axis=0), np.sort(expected, axis=0), atol=1e-8)
    # all 8 drawn as ghosts, the 6 outside the ranges labelled so, the one in use highlighted
    _, nodes = s.scene_nodes()
    labels = {k: v for k, v in s.scene_data().items() if k.endswith("/label")}
    assert len(labels) == 8 and sum(v.endswith("✗") for v in labels.values()) == 6
    assert sum("in use" in v for v in labels.values()) == 1
    assert {n.name.split("/")[0] for n in nodes if n.style == "highlight"} == {
        f"ghost{int(st['in_use'])}"}
    np.testing.assert_allclose(st["q"], q[int(st["in_use"])], atol=1e-12)


def test_next_branch_walks_through_all_8_solutions():
    s = Session.open(LAB)
    q = solutions(s)
    seen = set()
    for _ in range(8):
        s.act("next_branch")
        st = s.state()
        seen.add(int(st["in_use"]))
        np.testing.assert_allclose(wrap_angle(np.array(st["q"]) - q[int(st["in_use"])]), 0.0,
                                   atol=1e-12)
        assert " ".join(s.state()["branches"].split("; ")[int(st["in_use"])].split()) == \
            s.params["branch"]
    assert seen == set(range(8))


def test_theta1_is_atan2_of_y_c_x_c_not_the_seeds_printed_atan2_of_x_c_y_c():
    """Seed 001 §2.3.2 prints θ1 = atan2(x_c, y_c) (Spong's argument order); with the
    atan2(y, x) of its §2.1.4, x_c = 0.3, y_c = 0.4 must give 53.13°, not 36.87°."""
    d6 = ARM.links[5].d
    s = Session.open(LAB, x=0.3, y=0.4, z=0.7 + d6, A=0.0, B=0.0, C=0.0)  # R = I: o_c below
    np.testing.assert_allclose(s.state()["wrist_centre"], [0.3, 0.4, 0.7], atol=1e-12)
    q = solutions(s)
    front = [qi for qi, b in zip(q, s.state()["branches"].split("; "), strict=True)
             if b.startswith("front")]
    assert front and all(math.degrees(qi[0]) == pytest.approx(53.13, abs=0.005) for qi in front)
    assert math.degrees(decoupled_position(0.3, 0.4, 0.7, 0.5, 0.45, 0.45)[0, 0]) == \
        pytest.approx(53.13, abs=0.005)
    printed = front[0].copy()
    printed[0] = math.atan2(0.3, 0.4)                      # the seed's literal order
    assert math.degrees(printed[0]) == pytest.approx(36.87, abs=0.005)
    assert np.linalg.norm(fkine(ARM, printed)[:3, 3] - (0.3, 0.4, 0.7 + d6)) > 0.1


def test_theta2_is_atan2_of_s_r_not_the_seeds_printed_atan2_of_r_s():
    """Seed 001 §2.3.2 prints θ2 = atan2(r, s) − atan2(a2 + a3 c3, a3 s3) (Spong's order);
    in the atan2(y, x) order θ2 = atan2(s, r) − atan2(a3 s3, a2 + a3 c3). Wrist centre
    (0.3, 0.4, 0.7) m: r = 0.5, s = 0.2, c3 = −0.2840, θ2 = 75.05° (elbow up), −31.45°
    (down); read literally the print gives −75.05° and +31.45°, off the wrist centre."""
    d6, (d1, a2, a3) = ARM.links[5].d, (ARM.links[0].d, ARM.links[1].a, ARM.links[3].d)
    s = Session.open(LAB, x=0.3, y=0.4, z=0.7 + d6, A=0.0, B=0.0, C=0.0)
    r, h = math.hypot(0.3, 0.4), 0.7 - d1
    for qi, b in zip(solutions(s), s.state()["branches"].split("; "), strict=True):
        if not b.startswith("front"):
            continue
        c3, s3 = math.cos(qi[2]), math.sin(qi[2])
        assert c3 == pytest.approx((r * r + h * h - a2 * a2 - a3 * a3) / (2 * a2 * a3),
                                   abs=1e-12)
        modern = math.atan2(h, r) - math.atan2(a3 * s3, a2 + a3 * c3)
        printed = math.atan2(r, h) - math.atan2(a2 + a3 * c3, a3 * s3)
        assert qi[1] == pytest.approx(modern, abs=1e-12)
        assert math.degrees(qi[1]) == pytest.approx(75.05 if "up" in b else -31.45, abs=0.005)
        assert math.degrees(printed) == pytest.approx(-75.05 if "up" in b else 31.45, abs=0.005)
        wrong = qi.copy()
        wrong[1] = printed
        centre = fkine(ARM, wrong) @ [0.0, 0.0, -d6, 1.0]
        assert np.linalg.norm(centre[:3] - (0.3, 0.4, 0.7)) > 0.3


# -- claim 3: the wrist singularity, seed 000 Fig. 3.11 --------------------------------------


def test_at_theta5_0_the_solution_is_singular_and_theta4_plus_delta_theta6_minus_delta_reach_T_d():
    s = Session.open(LAB)
    s.preset("wrist singularity θ5 = 0")
    s.run(0.1)
    st = s.state()
    T_d = target_pose(s.params)
    q = np.array(st["q"])
    assert st["singular"] == 1.0 and q[4] == pytest.approx(0.0, abs=1e-12)
    assert any("wrist" in m for m in events(s, "singular"))
    family = np.array(st["family"])
    assert family.shape == (2, 6)
    for delta, row in zip(np.radians([30.0, -30.0]), family, strict=True):
        np.testing.assert_allclose(row, q + [0, 0, 0, delta, 0, -delta], atol=1e-12)
        assert np.abs(fkine(ARM, row) - T_d).max() < 1e-9
    # not any pair: turning both the same way moves the tool
    assert np.abs(fkine(ARM, q + np.radians([0, 0, 0, 30, 0, 30])) - T_d).max() > 0.1
    labels = [v for k, v in s.scene_data().items() if k.endswith("/label")]
    assert len(labels) == st["n_solutions"] + 2
    assert sum("same T_d" in v for v in labels) == 2


def test_at_the_shoulder_singularity_q1_is_kept_and_the_solutions_are_flagged():
    s = Session.open(LAB)
    s.preset("shoulder singularity")
    st = s.state()
    assert st["n_solutions"] == 4.0 and st["singular"] == 1.0
    assert all("singular: shoulder" in v for k, v in s.scene_data().items()
               if k.startswith("ghost") and k.endswith("/label"))
    np.testing.assert_allclose(st["wrist_centre"][:2], 0.0, atol=1e-12)


# -- claim 4: CLIK, seed 001 §3.3.1-3.3.2 -------------------------------------------------------


def test_clik_error_falls_to_e_minus_one_in_one_time_constant():
    """Fixed target away from singularities, K = 5 /s, Δt = 1 ms: ‖e(0.2 s)‖/‖e(0)‖ =
    e^(−1) = 0.368 ± 3 %, and ln ‖e_pos‖ falls with slope −K."""
    s = Session.open(LAB)
    s.preset("CLIK K = 5")
    assert (s.params["K"], s.params["dt"]) == (5.0, 1.0)
    s.run(0.2)
    h = s.history_arrays(["e_norm", "e_pos", "e_model", "sigma_min", "lam"])
    assert h["t"][0] == 0.0 and h["t"][-1] == pytest.approx(0.2)
    assert h["e_norm"][0] > 0.5 and h["sigma_min"].min() > 0.05 and h["lam"].max() == 0.0
    assert h["e_norm"][-1] / h["e_norm"][0] == pytest.approx(math.exp(-1.0), rel=0.03)
    # tighter: explicit Euler at Δt = 1 ms makes e_{k+1} = (1 − K Δt) e_k, 200 steps; what is
    # left is the second-order term of the nonlinear kinematics (1.4e-5 measured)
    assert h["e_norm"][-1] / h["e_norm"][0] == pytest.approx((1 - 5.0e-3) ** 200, rel=1e-4)
    np.testing.assert_allclose(h["e_model"], h["e_norm"][0] * np.exp(-5.0 * h["t"]), rtol=1e-12)
    slope = np.polyfit(h["t"], np.log(h["e_pos"]), 1)[0]
    assert slope == pytest.approx(-5.0, rel=0.01)


def test_without_feedback_the_circle_drifts_linearly_and_with_K_5_it_stays_below_0_1_mm():
    s = Session.open(LAB)
    s.preset("CLIK without feedback (K = 0): drift")
    assert (s.params["K"], s.params["path"], s.params["period"]) == (0.0, "circle", 4.0)
    s.run(12.0)
    h = s.history_arrays(["e_pos"])
    at = [h["e_pos"][np.argmin(np.abs(h["t"] - T))] for T in (4.0, 8.0, 12.0)]
    assert at[0] > 5e-5
    np.testing.assert_allclose(np.array(at) / at[0], [1.0, 2.0, 3.0], rtol=0.03)
    s.set(K=5.0)
    s.reset()
    s.run(8.0)
    e = s.history_arrays(["e_pos"])["e_pos"]
    assert e.max() < 1e-4 and e[-1] < at[1] / 5


def test_the_null_space_moves_the_joints_while_the_tcp_stays_below_1e_9_m_per_s():
    """Position-only task on the 6R, k0 = 5 /s, midpoint rule: the joints turn towards
    mid-range, ‖J_v q'‖ < 1e-9 m/s at every record (J of app.arm.jacobian), the TCP stays."""
    s = Session.open(LAB)
    s.preset("null space: elbow moves, TCP stays")
    q0 = np.array(s.state()["q"])
    w0 = s.state()["w"]
    s.run(2.0)
    h = s.history_arrays(["q", "qd", "v_tcp", "tcp"])
    assert np.degrees(np.abs(h["q"][-1] - q0).max()) > 2.0
    v = [np.linalg.norm(jacobian(ARM, q)[:3] @ qd) for q, qd in zip(h["q"], h["qd"],
                                                                    strict=True)]
    assert max(v) < 1e-9 and h["v_tcp"].max() < 1e-9
    p_d = fkine(ARM, q0)[:3, 3]
    assert max(np.linalg.norm(fkine(ARM, q)[:3, 3] - p_d) for q in h["q"]) < 1e-9
    assert s.state()["w"] > w0
    # explicit Euler: the same self-motion leaks ~1e-7 m/s into the TCP (second order)
    s.set(integrator="Euler")
    s.reset()
    s.run(1.0)
    assert 1e-8 < s.history_arrays(["v_tcp"])["v_tcp"].max() < 1e-6


def test_the_planar_3r_elbow_moves_while_its_tip_stays():
    s = Session.open(LAB)
    s.preset("planar-3r: self-motion")
    robot = load("planar-3r")
    q0 = np.array(s.state()["q"])
    tip = fkine(robot, q0)[:2, 3]
    s.run(4.0)
    q = s.history_arrays(["q"])["q"]
    assert np.degrees(np.abs(q[-1] - q0).max()) > 5.0
    assert max(np.linalg.norm(fkine(robot, qi)[:2, 3] - tip) for qi in q) < 1e-6
    assert s.state()["w"] > s.history_arrays(["w"])["w"][0]


def test_euler_clik_contracts_by_one_minus_K_dt_per_step_and_diverges_beyond_K_dt_2():
    """Discrete CLIK q_{k+1} = q_k + Δt J⁻¹ K e_k: a small error shrinks by |1 − K Δt| a
    step (seed 001 §3.3.2 discretised); K Δt > 2 makes it grow."""
    for K, dt in ((30.0, 50.0), (50.0, 50.0)):
        s = Session.open(LAB, method="CLIK", start="on target", K=K, dt=dt)
        s.set(x=round(s.params["x"] + 0.0005, 9))
        e = [s.state()["e_norm"]]
        for _ in range(5):
            s.run(dt * 1e-3)
            e.append(s.state()["e_norm"])
        ratios = np.array(e[1:]) / np.array(e[:-1])
        np.testing.assert_allclose(ratios, abs(1.0 - K * dt * 1e-3), rtol=0.02)


def test_clik_through_the_shoulder_singularity_damps_near_sigma_0():
    s = Session.open(LAB)
    s.preset("CLIK through the shoulder singularity")
    s.run(4.0)
    h = s.history_arrays(["sigma_min", "lam"])
    i = int(np.argmin(h["sigma_min"]))
    assert h["sigma_min"][i] < 1e-2 and h["t"][i] == pytest.approx(2.0, abs=0.1)
    lam_max, eps = s.params["lambda_max"], 0.05
    expect = lam_max * np.sqrt(np.clip(1 - (h["sigma_min"] / eps) ** 2, 0.0, 1.0))
    np.testing.assert_allclose(h["lam"], expect, atol=1e-12)
    assert h["lam"].max() > 0.9 * lam_max
    assert events(s, "singular")
    curve = np.array(s.state()["damping"])
    np.testing.assert_allclose(curve[:, 1], lam_max * np.sqrt(np.clip(
        1 - (curve[:, 0] / eps) ** 2, 0, 1)), atol=1e-15)


# -- the page: gizmo, actions, refusals ----------------------------------------------------------


def test_the_target_gizmo_binds_the_pose_and_a_drag_moves_the_arm():
    s = Session.open(LAB)
    _, nodes = s.scene_nodes()
    gizmo = next(n for n in nodes if n.kind == "gizmo")
    assert gizmo.binds == ("x", "y", "z", "A", "B", "C")
    np.testing.assert_allclose(s.scene_poses()[gizmo.name], ARM.T_w_0)
    q_before = np.array(s.state()["q"])
    s.set(x=0.5, y=0.1, z=0.6, A=10.0, B=20.0, C=-170.0)   # what a drag sends
    st = s.state()
    assert st["status"] == "ok" and np.abs(np.array(st["q"]) - q_before).max() > 0.01
    assert np.abs(fkine(ARM, np.array(st["q"])) - target_pose(s.params)).max() < 1e-9
    np.testing.assert_allclose(s.scene_poses()["X_d"][:3, 3], [0.5, 0.1, 0.6], atol=1e-12)
    with pytest.raises(ParamError, match=r"x: 2 m is outside the range \[-1.2, 1.2\] m"):
        s.set(x=2.0)
    assert s.params["x"] == 0.5
    planar = Session.open(LAB, robot="planar-2r")
    g = next(n for n in planar.scene_nodes()[1] if n.kind == "gizmo")
    assert g.binds == ("x", "y")
    np.testing.assert_allclose(planar.scene_poses()[g.name], ELBOW.T_w_0)
    with pytest.raises(ParamError, match="A: has no effect"):
        planar.set(A=10.0)


def test_a_position_only_task_hides_the_angles_and_the_gizmo_binds_the_position():
    s = Session.open(LAB, method="CLIK", orientation=False)
    assert not any(s.spec.has(k) for k in ("A", "B", "C")) and s.spec.has("k0")
    assert next(n for n in s.scene_nodes()[1] if n.kind == "gizmo").binds == ("x", "y", "z")
    s.set(orientation=True)
    assert s.spec.has("A") and not s.spec.has("k0")   # 6 rows on 6 joints: no null space


def test_random_reachable_targets_are_reached_and_repeat_per_session():
    a, b = Session.open(LAB), Session.open(LAB)
    for _ in range(3):
        a.act("random_target")
        b.act("random_target")
        assert a.params == b.params
        st = a.state()
        assert st["status"] == "ok" and st["n_valid"] >= 1.0
        assert all(abs(a.params[k]) <= 1.2 for k in ("x", "y", "z"))


def test_solve_in_clik_starts_again_from_home_with_a_fresh_exponential():
    s = Session.open(LAB, method="CLIK")
    s.run(1.0)
    assert s.state()["e_norm"] < 0.01
    s.act("solve")
    st = s.state()
    np.testing.assert_allclose(st["q"], ARM.pose("home"), atol=1e-12)
    s.run(0.2)
    h = s.history_arrays(["e_norm", "e_model"], since=1.0)
    assert h["e_model"][-1] == pytest.approx(h["e_model"][0] * math.exp(-1.0), rel=0.03)
    assert h["e_norm"][-1] / h["e_norm"][0] == pytest.approx(math.exp(-1.0), rel=0.03)


def test_nearest_follows_a_circle_continuously_in_the_analytic_method():
    s = Session.open(LAB, path="circle", radius=0.1, period=2.0)
    s.run(2.0)
    q = s.history_arrays(["q"])["q"]
    assert np.degrees(np.abs(np.diff(q, axis=0)).max()) < 5.0   # 20 ms samples, no jump
    assert np.degrees(np.ptp(q, axis=0).max()) > 5.0


def test_analytic_is_refused_for_a_robot_without_a_closed_form():
    s = Session.open(LAB, robot="rrt")
    assert s.params.get("method") is None and not s.spec.has("method")  # CLIK only: hidden
    with pytest.raises(ParamError, match="method: has no effect"):
        s.set(method="analytic")
    s.run(1.0)
    assert s.state()["e_pos"] < 0.01


# -- the TR robot of seed 000 App. A: a slide, then a pendulum, in the x_0-z_0 plane ----------

TR = load("tr-robot")
L_ROD, STROKE = TR.links[1].a, (TR.links[0].q_min, TR.links[0].q_max)


def test_tr_robot_solutions_are_eq_A2_inverted_and_reproduce_the_target_to_1e_9():
    """Tool at (A2) with L: x = −L cos q2, z = q1 + L sin q2; so cos q2 = −x/L, q1 = z −
    L sin q2, two signs of sin q2. The default (−0.3, 0.2) m: q2 = ±60°, q1 = 0.2 ∓ 0.52 m;
    the second lies beyond the 0.5 m stroke."""
    s = Session.open(LAB, robot="tr-robot")
    assert s.params["method"] == "analytic" and (s.params["x"], s.params["z"]) == (-0.3, 0.2)
    assert not any(s.spec.has(k) for k in ("y", "A", "B", "C", "orientation"))
    st, q = s.state(), solutions(s)
    x, z = -0.3, 0.2
    q2 = np.arccos(-x / L_ROD)
    np.testing.assert_allclose(q, [[z - L_ROD * np.sin(q2), q2], [z + L_ROD * np.sin(q2), -q2]],
                               atol=1e-12)
    for qi in q:
        np.testing.assert_allclose(fkine(TR, qi)[:3, 3], [x, 0.0, z], atol=1e-9)
    assert st["valid"][:2] == [1.0, 0.0] and st["status"] == "ok"
    np.testing.assert_allclose(st["q"], q[0], atol=1e-12)
    assert st["branches"] == "ahead; behind" and st["q"][0] < z   # tool ahead of the carriage
    s.set(branch="behind")
    assert s.state()["q"] == pytest.approx(q[1].tolist(), abs=1e-12)
    assert "outside the joint ranges" in s.state()["message"]
    with pytest.raises(ParamError, match="y: has no effect"):
        s.set(y=0.1)


def test_tr_robot_gizmo_drags_in_the_x0_z0_plane():
    """The gizmo binds (x, z); its node frame's x-y plane is K_0's x-z plane: a bound value
    pair (x, z) placed in the node's (x, y) lands on the world point T_w_0 (x, 0, z)."""
    s = Session.open(LAB, robot="tr-robot")
    gizmo = next(n for n in s.scene_nodes()[1] if n.kind == "gizmo")
    assert gizmo.binds == ("x", "z")
    node = s.scene_poses()[gizmo.name]
    np.testing.assert_allclose(node @ [-0.3, 0.2, 0.0, 1.0], TR.T_w_0 @ [-0.3, 0.0, 0.2, 1.0],
                               atol=1e-12)
    np.testing.assert_allclose(s.scene_poses()["X_d"][:3, 3], (TR.T_w_0 @ [-0.3, 0, 0.2, 1])[:3],
                               atol=1e-12)


def test_tr_robot_reach_outline_is_the_stroke_widened_by_the_rod():
    """The drawn reach: every point within 1e-9 of the closed form's reach (|x| ≤ L, z within
    the stroke ± √(L² − x²)), on its boundary (1 cm further out: no solution in range)."""
    s = Session.open(LAB, robot="tr-robot")
    outline = next(n for n in s.scene_nodes()[1] if n.name == "reach_outer")
    pts = np.array(outline.points)
    assert np.abs(pts[:, 1]).max() == 0.0 and np.abs(pts[:, 0]).max() == pytest.approx(L_ROD)
    half = np.sqrt(np.clip(L_ROD**2 - pts[:, 0] ** 2, 0.0, None))
    lo, hi = STROKE[0] - half, STROKE[1] + half
    assert np.all((np.abs(pts[:, 2] - lo) < 1e-9) | (np.abs(pts[:, 2] - hi) < 1e-9)
                  | (np.abs(np.abs(pts[:, 0]) - L_ROD) < 1e-9))
    from app.arm.ik import solve_ik
    for p in pts[::8]:
        assert solve_ik(TR, p).status == "ok", p
        out = p + 0.01 * np.array([np.sign(p[0]), 0.0, np.sign(p[2])])
        assert solve_ik(TR, out).status != "ok", out


def test_tr_robot_clik_on_its_two_rows_converges_at_e_minus_Kt():
    """CLIK on the rows (v_x, v_z) only (v_y is 0 at every q; the target is put on y = 0), from
    the horizontal rod (the hanging home has sin q2 = 0, a singular start), K = 5 /s, Δt = 1
    ms: ‖e(0.2 s)‖/‖e0‖ = e^(−1) and the discrete (1 − K Δt)^200 (3.4e-4 measured: the
    second-order term of a 0.5 m error on a 0.6 m rod)."""
    s = Session.open(LAB, robot="tr-robot")
    s.preset("TR robot: CLIK in x-z")
    assert (s.params["method"], s.params["K"], s.params["dt"]) == ("CLIK", 5.0, 1.0)
    np.testing.assert_allclose(s.state()["q"], TR.pose("horizontal"), atol=1e-12)
    s.run(0.2)
    h = s.history_arrays(["e_norm", "e_pos", "e_model", "sigma_min", "lam", "tcp"])
    assert h["e_norm"][0] == pytest.approx(0.5, abs=1e-12)   # (0, 0.6) m to (−0.3, 0.2) m
    assert h["sigma_min"].min() > 0.05 and h["lam"].max() == 0.0
    ratio = h["e_norm"][-1] / h["e_norm"][0]
    assert ratio == pytest.approx(math.exp(-1.0), rel=0.03)
    assert ratio == pytest.approx((1 - 5.0e-3) ** 200, rel=1e-3)
    np.testing.assert_allclose(h["e_norm"], h["e_pos"], rtol=1e-12)   # y stays 0
    assert np.abs(h["tcp"][:, 1]).max() < 1e-12
    slope = np.polyfit(h["t"], np.log(h["e_pos"]), 1)[0]
    assert slope == pytest.approx(-5.0, rel=0.01)
    s.run(3.8)   # e^(−20) ‖e0‖: on the "ahead" solution, inside the stroke
    np.testing.assert_allclose(s.state()["q"], solutions(s)[0], atol=1e-6)


def test_a_tr_target_beyond_the_stroke_or_the_rod_is_refused_with_a_clear_message():
    s = Session.open(LAB, robot="tr-robot")
    q0 = s.state()["q"]
    s.set(z=1.2)   # q1 = 1.2 ∓ 0.52 m: both beyond the 0.5 m stroke
    st = s.state()
    assert st["status"] == "outside joint range" and st["q"] == q0
    assert "ahead needs q1 = 0.680 m (range -0.500..0.500 m)" in st["message"]
    assert "behind needs q1 = 1.720 m" in st["message"]
    assert any("q1 = 0.680 m" in m for m in events(s, "info"))
    s.set(z=0.2, x=0.9)
    st = s.state()
    assert st["status"] == "unreachable" and st["q"] == q0
    assert "x = 0.9 m is beyond the rod" in st["message"] and "|x| <= L = 0.6 m" in st["message"]


def test_tr_robot_through_singularity_runs_to_the_stretched_rod_and_damps():
    """X_d runs across the slide to |x| = L at t = P/2 (rod ⊥ slide, J's columns parallel):
    σ_min falls below ε there and damped least squares takes over (λ from the law), the
    arm lags the unreachable last millimetre (‖e‖ < 1 mm) and is back on X_d at t = P."""
    s = Session.open(LAB, robot="tr-robot", method="CLIK", start="on target",
                     path="through singularity", period=4.0)
    s.run(4.0)
    h = s.history_arrays(["sigma_min", "lam", "tcp_d", "e_pos"])
    j = int(np.argmin(np.abs(h["t"] - 2.0)))
    assert h["tcp_d"][j] == pytest.approx([-L_ROD, 0.0, 0.2], abs=1e-12)
    i = int(np.argmin(h["sigma_min"]))
    assert h["t"][i] == pytest.approx(2.0, abs=0.1) and h["sigma_min"][i] < 0.05
    lam_max, eps = s.params["lambda_max"], 0.05
    expect = lam_max * np.sqrt(np.clip(1 - (h["sigma_min"] / eps) ** 2, 0.0, 1.0))
    np.testing.assert_allclose(h["lam"], expect, atol=1e-12)
    assert h["lam"].max() > 0.5 * lam_max
    assert 1e-4 < h["e_pos"].max() < 1e-3 and h["e_pos"][-1] < 1e-4


@pytest.mark.parametrize("module", ["labs.inverse_kinematics", "app.lab.ik_runtime",
                                    "app.lab.ik_params", "app.lab.ik_scene",
                                    "app.arm.ik.prismatic"])
def test_docstring_examples(module):
    import doctest
    import importlib

    assert doctest.testmod(importlib.import_module(module)).failed == 0
