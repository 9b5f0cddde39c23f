"""Print docs/claims-kinematics.md: every LABS.md §4.1-4.4 claim, the test that checks it and
the figure measured, through the Session API with the tests' own set-ups and references.

    PYTHONPATH=. python docs/claims_kinematics.py > docs/claims-kinematics.md

The helpers (independent references: Rodrigues turns, finite-difference Jacobians, scipy's
Euler angles, the planar elbow's clearance) are the tests' own, imported from tests/labs.
"""

from __future__ import annotations

import math

import numpy as np

from app.arm.dh import fkine
from app.arm.jacobian import jacobian
from app.lab.target import target_pose
from app.robots import load, shared
from app.session import Session
from tests.labs import test_frames as tf
from tests.labs import test_jacobian_statics as tj
from tests.labs import test_path_planning as tp

ROWS: list[tuple[str, str, str, str, str]] = []
d = math.radians


def row(claim: str, test: str, measured: str, reference: str, tol: str) -> None:
    ROWS.append((claim, f"`{test}`", measured, reference, tol))


def g(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def frames() -> None:
    s = tf.preset("five rotations")
    st = s.state()
    th, ph, al, be, de = (d(a) for a in (30.0, 45.0, 60.0, -20.0, 10.0))
    seed = tf.rot_x(de) @ tf.rot_z(al) @ tf.rot_x(th) @ tf.rot_z(ph) @ tf.rot_y(be)
    R = np.array(st["R"])
    test = "test_five_turns_multiply_in_the_seeds_order_and_give_its_first_row"
    row("1 R of the five turns = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β)", test,
        f"max dev. {g(np.abs(R - seed).max())} (seed product); "
        f"{g(np.abs(R - tf.turned_body(tf.page_steps(s.params))).max())} (Rodrigues turns)",
        "0", "1e-12")
    row("1 first row at the default angles", test, "(" + ", ".join(f"{x:.5f}" for x in R[0])
        + ")", "(−0.0180, −0.8839, 0.4674)", "5e-5")
    s = tf.preset("order matters (y 30°, z 45°)")
    gap = s.state()["order_gap"]
    s.set(axis1="y", angle1=25.0, axis2="z", angle2=-65.0, about2="fixed")
    fixed = np.array(s.state()["R"])
    s.set(axis1="z", angle1=-65.0, axis2="y", angle2=25.0, about2="current")
    test = "test_order_matters_and_a_fixed_second_axis_reverses_the_order"
    row("2 ‖Ry(30°) Rz(45°) − Rz(45°) Ry(30°)‖_F", test, f"{gap:.6f}", "0.5575", "5e-5")
    row("2 φ about y0 then θ about fixed z0 = θ about z0 then φ about current y1", test,
        f"max dev. {g(np.abs(fixed - np.array(s.state()['R'])).max())}", "0", "1e-12")
    s = Session.open("frames", steps=5)
    st = s.state()
    T, Ti, R = (np.array(st[k]) for k in ("T", "T_inv", "R"))
    p = T[:3, 3]
    test = "test_the_inverse_is_the_seeds_and_vectors_map_by_their_4th_component"
    row("3 T⁻¹ = [Aᵀ, −Aᵀp; 0, 1], T T⁻¹ = I (defaults, n = 5)", test,
        f"‖T T⁻¹ − I‖_max {g(np.abs(T @ Ti - np.eye(4)).max())}, "
        f"‖T⁻¹[:3,3] + Aᵀp‖ {g(np.abs(Ti[:3, 3] + R.T @ p).max())}", "0",
        "1e-12 (and 30 random cases)")
    st = tf.preset("free vs position vector").state()
    test = "test_a_pure_translation_moves_the_point_but_not_the_free_vector"
    row("3 pure translation: a keeps its coordinates, P shifts by p", test,
        f"a⁰ = {st['a0']}, P⁰ = {[round(x, 12) for x in st['P0']]}",
        "a⁰ = (0, 0.2, 0), P⁰ = (0.5, 0.2, 0.3)", "1e-15")
    s = tf.preset("angular velocity of five turns")
    s.run(1.0)
    st, rate = s.state(), d(30.0)
    seq = tf.page_steps(s.params, advance=rate * st["t"])
    omega = tf.vee(tf.rotation_rate(seq, rate) @ tf.turned_body(seq).T)
    S = np.array(st["S"])
    test = "test_animated_turns_add_relative_rates_and_the_history_moves_accordingly"
    row("4 vee(Ṙ Rᵀ) = Σ R_0,k−1 ω_k−1,k (5 turns at 30°/s, t = 1 s)", test,
        f"ω = ({', '.join(f'{x:.5f}' for x in st['omega'])}) rad/s; |ω − ω_FD| "
        f"{g(np.abs(np.array(st['omega']) - omega).max())}, |Σ − ω_FD| "
        f"{g(np.abs(np.array(st['omega_sum']) - omega).max())}", "5-point FD of the turned body",
        "1e-7")
    row("4 Ṙ Rᵀ is skew", test, f"max |S + Sᵀ| {g(np.abs(S + S.T).max())}", "0", "1e-9")


def jacobian_statics() -> None:
    s = tj.opened()
    dev = 0.0
    for q1, q2 in [(0.0, 90.0), (-45.0, 30.0), (120.0, -150.0), (10.0, 1.0), (-170.0, 160.0)]:
        s.set(q1=q1, q2=q2)
        dev = max(dev, abs(s.state()["detJ"] - 0.2 * math.sin(d(q2))))
    row("1 det J = a1 a2 sin θ2 = 0.2 sin θ2 m² (5 poses)",
        "test_planar_det_J_is_a1_a2_sin_theta2_and_J_is_the_seeds", f"max dev. {g(dev)} m²",
        "0.2 sin θ2", "1e-12")
    s.set(q1=-45.0, q2=0.0)
    st = s.state()
    n_ev = sum(e["kind"] == "singular" for e in s.events())
    row("1 θ2 = 0: rank J = 1, singular event",
        "test_at_theta2_zero_rank_J_is_one_and_the_singular_event_fires_once",
        f"rank {st['rank']:.0f}, σ_min {g(st['sigma_min'])}, {n_ev} event", "rank 1, 1 event",
        "exact")
    s = tj.opened(mode="jog", q1=tj.radial_q1(0.1), q2=math.degrees(0.1))
    row("2 θ̇2 at θ2 = 0.1 rad, ṙ = 0.05 m/s",
        "test_jogging_radially_needs_the_closed_form_theta2_rate_and_2_251_at_0_1_rad",
        f"{s.state()['qd'][1]:.4f} rad/s", "−2.251 rad/s", "±1 %")
    s = tj.preset("planar: jog into the stretched arm")
    s.run(7.0)
    h = s.history_arrays(["q", "qd", "tcp", "jogging"])
    on = h["jogging"] == 1.0
    q2, qd2, tcp = h["q"][on, 1], h["qd"][on, 1], h["tcp"][on]
    r = np.linalg.norm(tcp, axis=1)
    closed = -r * (tcp[:, 0] / r * 0.05) / (0.2 * np.sin(q2))
    at = float(np.interp(0.1, q2[::-1], (qd2 * np.sin(q2))[::-1])) / math.sin(0.1)
    st = s.state()
    rate_end = np.linalg.norm(st["tcp"]) * 0.05 / (0.2 * math.sin(st["q"][1]))
    test = "test_the_jog_into_the_stretched_arm_follows_the_closed_form_and_stops_at_qd_max"
    row("2 jog from θ2 = 90°: θ̇2 along the run = −r ṙ/(a1 a2 sin θ2)", test,
        f"max rel. dev. {g(np.abs(qd2 / closed - 1).max())}; θ̇2 at 0.1 rad {at:.4f} rad/s",
        "closed form; −2.251", "1e-9; ±1 %")
    stops = [e["message"] for e in s.events() if e["kind"] == "singular"]
    row("2 the jog stops at q̇_max with \"singularity ahead\"", test,
        f"{len(stops)} event at t = {h['t'][on][-1]:.2f} s, θ2 = {math.degrees(st['q'][1]):.3f}°,"
        f" |θ̇2| closed form there {math.degrees(rate_end):.1f}°/s", "q̇_max = 180°/s",
        "[0.97, 1] q̇_max")
    s = tj.preset("planar statics q = (0°, 90°)")
    tau = s.state()["tau"]
    R = fkine(shared("planar-2r"), np.radians([0.0, 90.0]))[:3, :3]
    f_tool = R.T @ [0.0, -10.0, 0.0]
    s.set(frame="tool", fx=float(f_tool[0]), fy=float(f_tool[1]))
    test = "test_statics_at_0_90_gives_minus_5_and_0_and_the_tool_frame_gives_the_same"
    row("3 τ = J_0ᵀ F at q = (0°, 90°), f = (0, −10, 0) N; same via (3.7) in K_W", test,
        f"τ = ({tau[0]:.12g}, {tau[1]:.3g}) N m; K_W: ({s.state()['tau'][0]:.12g}, "
        f"{s.state()['tau'][1]:.3g})", "(−5.0, 0.0) N m", "1e-12")
    s = tj.opened(robot="articulated-6r", mode="jog", vx=0.02, vz=-0.03, wy=10.0, fx=4.0,
                  nz=1.0)
    s.run(1.0)
    h = s.history_arrays(["xi", "wrench", "qd", "tau", "jogging"])
    on = h["jogging"] == 1.0
    gap = np.abs(np.einsum("ij,ij->i", h["xi"][on], h["wrench"][on])
                 - np.einsum("ij,ij->i", h["qd"][on], h["tau"][on])).max()
    row("3 power duality ξᵀF = q̇ᵀτ (6R jog with a wrench, 1 s)",
        "test_power_balances_along_a_jog_with_a_wrench", f"max |ξᵀF − q̇ᵀτ| {g(gap)} W "
        f"({on.sum()} samples)", "0", "1e-12")
    robot, rng = shared("articulated-6r"), np.random.default_rng(11)
    lo, hi = robot.q_limits
    for conv in ("ZYZ", "ABC"):
        s = tj.opened(robot="articulated-6r", angles=conv)
        dJ = dB = 0.0
        for _ in range(5):
            q = rng.uniform(np.maximum(lo, -1.2), np.minimum(hi, 1.2))
            s.set(**{f"q{i + 1}": float(np.degrees(q[i])) for i in range(6)})
            st = s.state()
            J, Ja, B = (np.array(st[k]) for k in ("J", "Ja", "B"))
            dJ = max(dJ, np.abs(J[3:] - B @ Ja[3:]).max())
            second = tj.scipy_angles(fkine(robot, q)[:3, :3], conv)[1]
            det = -math.sin(second) if conv == "ZYZ" else math.cos(second)
            dB = max(dB, abs(st["detB"] - det))
        row(f"4 J = diag(I, B) J_a and det B = {'−sin θ' if conv == 'ZYZ' else 'cos B'} ({conv},"
            " 5 poses)", "test_J_is_diag_I_B_times_Ja_and_det_B_is_the_seeds",
            f"max dev. {g(dJ)}; det B {g(dB)}", "scipy angles", "1e-10; 1e-9")
    s = tj.opened(robot="articulated-6r", angles="ZYZ", q5=90.0)
    st = s.state()
    row("4 tool z ∥ z_0 (ZYZ θ = 0): rank 6, J_a does not exist",
        "test_the_tool_z_axis_parallel_to_z0_is_the_zyz_theta_0_representation_singularity",
        f"rank {st['rank']:.0f}, σ_min {st['sigma_min']:.4f}, det B {g(st['detB'])}, "
        f"rep_singular {st['rep_singular']:.0f}", "rank 6, det B = 0", "σ_min > 0.2; 1e-12")


IK, ARM = "inverse-kinematics", load("articulated-6r")


def inverse_kinematics() -> None:
    s = Session.open(IK)
    s.preset("seed 001 §1.4.2: planar elbow to (0.6, 0.3) m")
    q = np.array(s.state()["solutions"], dtype=float)
    q = np.degrees(q[~np.isnan(q).any(axis=1)])
    test = "test_planar_elbow_to_0_6_0_3_has_the_cosine_theorem_solutions"
    row("1 planar elbow to (0.6, 0.3) m: up, down", test,
        f"{s.state()['branches']}: ({q[0, 0]:.4f}°, {q[0, 1]:.4f}°), ({q[1, 0]:.4f}°, "
        f"{q[1, 1]:.4f}°)", "D = 0.1: (62.96°, −84.26°), (−9.83°, 84.26°)",
        "1e-12 rad vs cosine theorem")
    s = Session.open(IK, robot="planar-2r")
    s.set(x=0.95, y=0.0)
    un = s.state()["message"]
    s.set(x=0.15)
    out = s.state()
    r_lim = math.sqrt(0.41 + 0.4 * math.cos(d(160.0)))
    row("1 r > 0.9 m unreachable; 0.1 < r < 0.185 m outside |q2| ≤ 160°",
        "test_a_target_outside_the_annulus_is_unreachable_with_a_clear_message; "
        "test_the_ring_inside_r_0_185_is_reachable_only_beyond_the_joint_range",
        f"r = 0.95: \"{un}\"; r = 0.15: {out['status']}, {out['n_solutions']:.0f} solutions, "
        f"{out['n_valid']:.0f} valid", f"limit ring r = {r_lim:.4f} m", "status exact")
    s = Session.open(IK)
    s.preset("all 8 solutions (6R, ready)")
    st, T_d = s.state(), target_pose(s.params)
    q = np.array(st["solutions"], dtype=float)
    q = q[~np.isnan(q).any(axis=1)]
    res = max(np.abs(fkine(ARM, qi) - T_d).max() for qi in q)
    valid = np.degrees(q[np.array(st["valid"][:8]) == 1.0]).round(6)
    row("2 T_d = T_0_6(ready): 8 solutions reach T_d, 2 within limits",
        "test_ready_has_8_solutions_each_reaching_T_d_2_within_the_joint_ranges",
        f"{len(q)} solutions, max |fkine − T_d| {g(res)}; valid: "
        + "; ".join(str(tuple(float(x) + 0.0 for x in v)) for v in valid),
        "ready (20, 60, −100, 30, −50, 10)° and (20, 60, −100, −150, 50, −170)°", "1e-9")
    d6 = ARM.links[5].d
    s = Session.open(IK, x=0.3, y=0.4, z=0.7 + d6, A=0.0, B=0.0, C=0.0)
    q = np.array(s.state()["solutions"], dtype=float)
    front = [qi for qi, b in zip(q, s.state()["branches"].split("; "), strict=True)
             if b == "front up noflip"][0]
    row("2 typo: θ1 = atan2(y_c, x_c), θ2 = atan2(s, r) − atan2(a3 s3, a2 + a3 c3)",
        "test_theta1_is_atan2_of_y_c_x_c_not_the_seeds_printed_atan2_of_x_c_y_c; "
        "test_theta2_is_atan2_of_s_r_not_the_seeds_printed_atan2_of_r_s",
        f"o_c = (0.3, 0.4, 0.7) m: θ1 = {math.degrees(front[0]):.3f}°, θ2 (up) = "
        f"{math.degrees(front[1]):.3f}°", "53.13°, 75.05° (printed order: 36.87°, −75.05°)",
        "0.005°")
    s = Session.open(IK)
    s.preset("wrist singularity θ5 = 0")
    s.run(0.1)
    st, T_d = s.state(), target_pose(s.params)
    dev = max(np.abs(fkine(ARM, np.array(r)) - T_d).max() for r in st["family"])
    row("3 θ5 = 0: singular, (θ4 + δ, θ6 − δ), δ = ±30°, reach T_d",
        "test_at_theta5_0_the_solution_is_singular_and_theta4_plus_delta_theta6_minus_delta_"
        "reach_T_d", f"singular {st['singular']:.0f}, max |fkine − T_d| {g(dev)}", "0", "1e-9")
    s = Session.open(IK)
    s.preset("CLIK K = 5")
    s.run(0.2)
    h = s.history_arrays(["e_norm", "e_pos"])
    ratio = h["e_norm"][-1] / h["e_norm"][0]
    slope = np.polyfit(h["t"], np.log(h["e_pos"]), 1)[0]
    row("4 CLIK K = 5 /s, Δt = 1 ms: ‖e(0.2 s)‖/‖e(0)‖",
        "test_clik_error_falls_to_e_minus_one_in_one_time_constant",
        f"{ratio:.6f} (‖e0‖ = {h['e_norm'][0]:.3f}); slope of ln ‖e_pos‖ {slope:.3f} /s",
        f"e⁻¹ = 0.3679; discrete (1 − K Δt)²⁰⁰ = {0.995 ** 200:.6f}; −5 /s",
        "±3 %; 1e-4 rel.; ±1 %")
    s = Session.open(IK)
    s.preset("CLIK without feedback (K = 0): drift")
    s.run(12.0)
    h = s.history_arrays(["e_pos"])
    at = [h["e_pos"][np.argmin(np.abs(h["t"] - T))] for T in (4.0, 8.0, 12.0)]
    s.set(K=5.0)
    s.reset()
    s.run(8.0)
    e5 = s.history_arrays(["e_pos"])["e_pos"].max()
    row("4 circle: K = 0 drifts linearly, K = 5 stays below 1e-4 m",
        "test_without_feedback_the_circle_drifts_linearly_and_with_K_5_it_stays_below_0_1_mm",
        f"K = 0: e_pos(4, 8, 12 s) = {', '.join(g(x, 3) for x in at)} m (ratios "
        f"{', '.join(f'{x / at[0]:.3f}' for x in at)}); K = 5: max {g(e5, 3)} m",
        "ratios 1 : 2 : 3; < 1e-4 m", "±3 %")
    s = Session.open(IK)
    s.preset("null space: elbow moves, TCP stays")
    q0 = np.array(s.state()["q"])
    s.run(2.0)
    h = s.history_arrays(["q", "qd"])
    v = max(np.linalg.norm(jacobian(ARM, q)[:3] @ qd) for q, qd in zip(h["q"], h["qd"],
                                                                      strict=True))
    row("4 null space (position task, k0 = 5 /s): joints move, ‖v_TCP‖ < 1e-9 m/s",
        "test_the_null_space_moves_the_joints_while_the_tcp_stays_below_1e_9_m_per_s",
        f"max ‖J_v q̇‖ {g(v, 3)} m/s; joints moved up to "
        f"{np.degrees(np.abs(h['q'][-1] - q0).max()):.1f}° in 2 s", "0", "1e-9 m/s")


def path_planning() -> None:
    s = tp.opened(tp.DISC)
    occupied, c = tp.grid_of(s.state())
    h = c[1] - c[0]
    edges = [(c[occupied[:, j]].min(), c[occupied[:, j]].max())
             for j in np.flatnonzero(np.abs(c) <= 135.0)]
    dev = max(max(abs(lo + tp.BAND), abs(hi - tp.BAND)) for lo, hi in edges)
    beyond = np.abs(c[occupied[np.abs(c) > tp.BAND + h].any(axis=0)]).min()
    s.close()
    row("1 disc r = 0.05 m at (0.3, 0) m: band |θ1| < asin(1/6), link 2 from |θ2| ≥ 135.6°",
        "test_claim1_the_disc_on_link_1_is_the_band_asin_r_over_c_for_every_theta2",
        f"band edges off by ≤ {dev:.3f}° (cell {h:g}°); link 2 from |θ2| = {beyond:.1f}° "
        "(cell centre)", f"±{tp.BAND:.3f}°; {180 - math.degrees(math.asin(0.7)):.2f}°",
        "one cell")
    for metric in ("torus", "flat"):
        s = tp.opened(tp.WRAP, metric=metric)
        L = math.degrees(s.state()["path_length"])
        s.close()
        row(f"2 (170°, 0°) → (−170°, 0°), metric {metric}",
            "test_claim2_wrap_around_is_20_degrees_on_the_torus_and_340_flat",
            f"{L:.6f}°", "20°" if metric == "torus" else "340°", "1e-6 rel.")
    s = tp.opened(method="potential", n_obs=0)
    rng, worst, tried, monotone = np.random.default_rng(7), 0.0, 0, True
    q_f = np.radians([s.params["qg1"], s.params["qg2"]])
    while tried < 12:
        q_s = rng.uniform(-180.0, 180.0, 2).round(1)
        if np.abs((np.radians(q_s) - q_f + np.pi) % (2 * np.pi) - np.pi).max() > np.pi - d(1):
            continue
        s.set(qs1=float(q_s[0]), qs2=float(q_s[1]))
        path = np.asarray(s.run(0.02)["path"])
        end = path[-1]
        dist = np.linalg.norm((path - q_f + np.pi) % (2 * np.pi) - np.pi, axis=1)
        monotone &= bool(np.all(np.diff(dist) < 0.0))
        worst = max(worst, math.degrees(np.linalg.norm((end - q_f + np.pi) % (2 * np.pi) - np.pi)))
        tried += 1
    s.close()
    row("3 no obstacle: descent ends at q_f (12 random starts)",
        "test_claim3_without_obstacles_the_descent_reaches_the_goal_from_any_start",
        f"worst ‖q − q_f‖ {worst:.3f}° (0.5° is the descent's goal tolerance); d(q, q_f) "
        f"{'strictly falling on every path' if monotone else 'NOT monotone'}", "0",
        "< 0.5°")
    s = tp.opened(tp.TRAP)
    st = s.state()
    end = np.asarray(st["path"])[-1]
    grad = np.asarray(st["profile"])[-1, 3]
    dist = math.degrees(np.linalg.norm(end - q_f))
    s.set(method="PRM")
    st = s.run(0.02)
    path = np.asarray(st["path"])
    a, b = path[:-1], path[:-1] + (path[1:] - path[:-1] + np.pi) % (2 * np.pi) - np.pi
    clear = tp.clearance(tp.sampled_along(a, b, d(0.25)), tp.discs(s.params)).min()
    s.close()
    row("3 trap: local minimum, PRM solves the same query",
        "test_claim3_the_trap_stops_in_a_local_minimum_and_prm_solves_the_same_query",
        f"‖∇U‖ {g(grad, 3)} at {dist:.1f}° from q_f; PRM success {st['success']:.0f}, "
        f"min clearance {clear * 1e3:.1f} mm", "‖∇U‖ ≈ 0, > 20°", "‖∇U‖ < 1e-4; clearance > 0")
    for preset in (None, tp.NARROW):
        s = tp.opened(preset)
        st, obst = s.state(), tp.discs(s.params)
        step = d(s.params["res"]) / 4
        edges = np.asarray(st["roadmap_edges"])
        ce = tp.clearance(tp.sampled_along(edges[:, 0], edges[:, 1], step), obst).min()
        vias = np.asarray(st["vias"])
        cp = tp.clearance(tp.sampled_along(vias[:-1], vias[1:], step), obst).min()
        s.close()
        row(f"4 PRM ({preset or 'default'}): edges and path free at res/4",
            "test_claim4_roadmap_edges_and_path_are_free_at_four_times_finer_resolution",
            f"{len(edges)} edges: min clearance {ce * 1e3:.2f} mm; path {cp * 1e3:.2f} mm",
            "> 0", "exact")
    s = tp.opened(tp.NARROW)
    rate = {50: 0, 1000: 0}
    for n in rate:
        for k in range(20):
            s.set(N=n, seed=k)
            rate[n] += int(s.run(0.02)["success"])
    s.close()
    row("4 narrow passage, 20 seeds: success at N = 1000 and N = 50",
        "test_claim4_narrow_passage_success_is_certain_at_1000_samples_and_not_at_50",
        f"{rate[1000]}/20 at N = 1000, {rate[50]}/20 at N = 50", "20/20; fewer at 50", "exact")
    s = tp.opened()
    r_limit, r_max, r_torus = s.state()["annulus"]
    s.close()
    row("also: reachable annulus under |q2| ≤ 160° (without the limit)",
        "test_the_reach_is_the_annulus_0_185_to_0_9_m_under_the_limit_and_0_1_without",
        f"{r_limit:.4f} m ≤ r ≤ {r_max:.4f} m ({r_torus:.4f} m)", "0.185 ≤ r ≤ 0.9 (0.1)",
        "1e-9 vs sampled fkine")


LABS = (("frames", "4.1", frames), ("jacobian-statics", "4.2", jacobian_statics),
        ("inverse-kinematics", "4.3", inverse_kinematics), ("path-planning", "4.4", path_planning))
HEAD = """# Claims of the four kinematics labs (LABS.md §4.1-4.4)

Each LABS.md claim, the test that checks it through the Session API against an independent
reference, and the figure measured (this table is printed by the same set-ups and references
as the tests). Reproduce:

    PYTHONPATH=. python docs/claims_kinematics.py > docs/claims-kinematics.md
    python -m pytest -q tests/labs/test_frames.py tests/labs/test_jacobian_statics.py \\
        tests/labs/test_inverse_kinematics.py tests/labs/test_path_planning.py
"""

TAIL = """
## Notes

- Every number LABS.md §4.1-4.4 marks *(computed)* was recomputed from the seeds' formulas
  and holds: 0.5575, (−0.0180, −0.8839, 0.4674), r = 0.8989 m and θ̇2 = −2.251 rad/s,
  D = 0.1 and ±84.26°, (62.96°, −84.26°), (−9.83°, 84.26°), 53.13° vs 36.87°, 9.594°,
  135.6°, 0.185 m. Seed typos pinned (LABS.md §6, 001 §2.3.2): θ1 and θ2 in Spong's atan2
  order; the page uses atan2(y, x) and the tests show the printed order misses the target.
- §4.2 claim 4 speaks of the tool z axis *parallel* to z_0 (θ = 0); the page's preset is
  home, where it is antiparallel (θ = 180°): both have det B = 0, both are tested.
- §4.4 claim 3: 0.5° is the descent's own goal tolerance, so the worst distance sits just
  under it by construction; the test also checks that d(q, q_f) falls at every step.
- §4.3 lists `tr-robot` among the robots for CLIK; the page offers planar-3r instead and
  not tr-robot (its task is the x-z plane: y row of J identically zero, and the gizmo
  binds x, y); not added here.
"""


def main() -> None:
    print(HEAD)
    for lab, section, measure in LABS:
        ROWS.clear()
        measure()
        print(f"\n## `{lab}` (LABS.md §{section})\n")
        print("| claim | test | measured | reference | tolerance |")
        print("|---|---|---|---|---|")
        for r in ROWS:
            print("| " + " | ".join(x.replace("|", "\\|") for x in r) + " |")
    print(TAIL, end="")


if __name__ == "__main__":
    main()
