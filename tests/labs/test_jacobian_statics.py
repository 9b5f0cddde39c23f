"""jacobian-statics lab: the claims of LABS.md §4.2 through the Session API.

Independent references: the seed's closed forms for the planar elbow (det J = a1 a2 sin θ2,
θ̇2 = −r ṙ/(a1 a2 sin θ2)), Jacobians by central finite differences of the forward
kinematics (virtual work for the torques), scipy's Euler angles for the analytic Jacobian,
numpy's pseudo-inverse for the redundant arm.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import app.lab.velocity_runtime
from app.arm.dh import fkine
from app.arm.jacobian import manipulability, velocity_ellipsoid
from app.arm.rotations import vee
from app.arm.statics import force_ellipsoid, singular_directions
from app.lab.velocity_runtime import F_SCALE, JOG_DT, N_SCALE, V_SCALE, W_SCALE
from app.robots import shared
from app.session import Session, lab_spec

A1, A2 = 0.5, 0.4  # planar-2r (catalogue)
ROBOTS = lab_spec("jacobian-statics").param("robot").options


def opened(**params) -> Session:
    return Session.open("jacobian-statics", **params)


def preset(name: str) -> Session:
    s = opened()
    s.preset(name)
    return s


def fd_jacobian(robot, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """(6, n) [v; ω] per joint rate by central differences of fkine (no Jacobian code)."""
    J = np.zeros((6, robot.n))
    R = fkine(robot, q)[:3, :3]
    for i in range(robot.n):
        e = np.zeros(robot.n)
        e[i] = h
        Tp, Tm = fkine(robot, q + e), fkine(robot, q - e)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, i] = vee((Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ R.T)
    return J


def radial_q1(theta2: float) -> float:
    """q1 [deg] that puts the planar-2r TCP on x_0 at θ2 [rad]."""
    return -math.degrees(math.atan2(A2 * math.sin(theta2), A1 + A2 * math.cos(theta2)))


# -- claim 1: the planar elbow's determinant and its singularity ----------------------------
def test_planar_det_J_is_a1_a2_sin_theta2_and_J_is_the_seeds():
    s = opened()
    for q1, q2 in [(0.0, 90.0), (-45.0, 30.0), (120.0, -150.0), (10.0, 1.0), (-170.0, 160.0)]:
        state = s.set(q1=q1, q2=q2) and s.state()
        t1, t2 = math.radians(q1), math.radians(q2)
        assert state["detJ"] == pytest.approx(0.2 * math.sin(t2), abs=1e-12)
        seed = [[-A1 * math.sin(t1) - A2 * math.sin(t1 + t2), -A2 * math.sin(t1 + t2)],
                [A1 * math.cos(t1) + A2 * math.cos(t1 + t2), A2 * math.cos(t1 + t2)]]
        np.testing.assert_allclose(np.array(state["J"])[:2], seed, atol=1e-12)
        assert state["w"] == pytest.approx(abs(0.2 * math.sin(t2)), abs=1e-12)


def test_at_theta2_zero_rank_J_is_one_and_the_singular_event_fires_once():
    s = opened()
    seq = s.events()[-1]["seq"] if s.events() else 0
    s.set(q2=0.0)
    state = s.state()
    assert state["rank"] == 1.0 and state["singular"] == 1.0 and state["detJ"] == 0.0
    assert state["sigma_min"] < 1e-12
    s.set(q1=20.0)  # still stretched: no second event
    events = [e for e in s.events(since=seq) if e["kind"] == "singular"]
    assert len(events) == 1 and "rank J = 1 < 2" in events[0]["message"]
    s.set(q2=5.0)
    assert s.state()["singular"] == 0.0 and s.state()["rank"] == 2.0


def test_the_stretched_arm_preset_reports_its_singularity():
    s = preset("planar stretched arm (θ2 = 0)")
    assert s.state()["singular"] == 1.0
    assert any(e["kind"] == "singular" for e in s.events())


# -- claim 2: the radial jog and its stop ---------------------------------------------------
def test_jogging_radially_needs_the_closed_form_theta2_rate_and_2_251_at_0_1_rad():
    s = opened(mode="jog", q1=radial_q1(0.1), q2=math.degrees(0.1))
    qd2 = s.state()["qd"][1]
    assert qd2 == pytest.approx(-2.251, rel=0.01)
    r = math.sqrt(A1 ** 2 + A2 ** 2 + 2 * A1 * A2 * math.cos(0.1))
    assert r == pytest.approx(0.8989, abs=1e-4)
    assert qd2 == pytest.approx(-r * 0.05 / (A1 * A2 * math.sin(0.1)), rel=1e-9)


def test_the_jog_into_the_stretched_arm_follows_the_closed_form_and_stops_at_qd_max():
    s = preset("planar: jog into the stretched arm")
    s.run(7.0)
    h = s.history_arrays(["q", "qd", "tcp", "jogging"])
    on = h["jogging"] == 1.0
    q2, qd2, tcp, t = h["q"][on, 1], h["qd"][on, 1], h["tcp"][on], h["t"][on]
    r = np.linalg.norm(tcp, axis=1)
    r_dot = tcp[:, 0] / r * 0.05  # the radial part of v = (0.05, 0)
    np.testing.assert_allclose(qd2, -r * r_dot / (A1 * A2 * np.sin(q2)), rtol=1e-9)
    # θ̇2 where θ2 passes 0.1 rad: θ̇2 sin θ2 (smooth: −r ṙ/(a1 a2)) interpolated between
    # the 20 ms samples
    at = float(np.interp(0.1, q2[::-1], (qd2 * np.sin(q2))[::-1])) / math.sin(0.1)
    assert at == pytest.approx(-2.251, rel=0.01)
    # the TCP moves out along x_0 at 0.05 m/s (explicit Euler at 5 ms: within 0.5 mm over
    # the 5 s, the lag growing as the arm stretches)
    np.testing.assert_allclose(tcp[:, 1], 0.0, atol=1e-4)
    np.testing.assert_allclose(r, r[0] + 0.05 * t, atol=5e-4)
    # the stop: one "singularity ahead" event, where the closed-form |θ̇2| reaches q̇_max
    stops = [e for e in s.events() if e["kind"] == "singular"]
    assert len(stops) == 1 and "singularity ahead" in stops[0]["message"]
    state = s.state()
    assert state["jogging"] == 0.0 and state["qd"] == [0.0, 0.0]
    th2, r_end = state["q"][1], np.linalg.norm(state["tcp"])
    rate_end = r_end * 0.05 / (A1 * A2 * math.sin(th2))
    assert 0.97 * math.pi <= rate_end <= math.pi  # q̇_max = 180 deg/s
    theta_star = math.asin(r_end * 0.05 / (A1 * A2 * math.pi))
    assert th2 == pytest.approx(theta_star, abs=JOG_DT * math.pi / 16 + 1e-4)
    q_stop = list(state["q"])
    s.run(1.0)  # it holds
    assert s.state()["q"] == q_stop


def test_stop_jog_and_back_to_start_act_on_the_jog():
    s = preset("planar: jog into the stretched arm")
    s.run(1.0)
    s.act("stop")
    q_held = s.state()["q"]
    s.run(0.5)
    assert s.state()["q"] == q_held and s.state()["jogging"] == 0.0
    s.act("jog")
    s.run(0.5)
    assert s.state()["q"] != q_held and s.state()["jogging"] == 1.0
    s.act("back_to_start")
    state = s.state()
    assert state["t"] == 0.0 and state["jogging"] == 0.0
    np.testing.assert_allclose(state["q"], np.radians([radial_q1(math.pi / 2), 90.0]),
                               atol=1e-12)
    s.run(0.5)
    assert s.state()["q"] == state["q"]
    v = opened()  # velocity mode: the jog action does nothing but say so
    v.act("jog")
    assert "jog" in v.events()[-1]["message"] and v.run(0.2)["jogging"] == 0.0


def test_a_tool_frame_twist_is_turned_into_the_base_by_the_tool_orientation():
    s = opened(mode="jog", frame="tool", vx=0.03, vy=-0.02, q2=60.0)
    s.run(1.0)
    h = s.history_arrays(["q", "xi", "jogging"])
    for q, xi in zip(h["q"][h["jogging"] == 1.0], h["xi"][h["jogging"] == 1.0], strict=True):
        R = fkine(shared("planar-2r"), q)[:3, :3]
        np.testing.assert_allclose(xi[:3], R @ [0.03, -0.02, 0.0], atol=1e-12)


def test_the_redundant_arm_takes_the_least_norm_rates():
    s = preset("redundant planar-3r: least-norm jog")
    assert "detJ" not in [x.name for x in s.spec.signals]  # 2 x 3: no determinant
    measures = next(p for p in s.spec.plots if p.id == "measures")
    assert [x.signal for x in measures.series] == ["sigma_min", "w"]
    s.run(1.0)
    h = s.history_arrays(["q", "qd", "jogging"])
    robot = shared("planar-3r")
    for q, qd in zip(h["q"][h["jogging"] == 1.0], h["qd"][h["jogging"] == 1.0], strict=True):
        J = fd_jacobian(robot, q)[:2]
        np.testing.assert_allclose(qd, np.linalg.pinv(J) @ [0.05, 0.0], atol=1e-8)
        np.testing.assert_allclose(J @ qd, [0.05, 0.0], atol=1e-8)


# -- claim 3: statics -----------------------------------------------------------------------
def test_statics_at_0_90_gives_minus_5_and_0_and_the_tool_frame_gives_the_same():
    s = preset("planar statics q = (0°, 90°)")
    np.testing.assert_allclose(s.state()["tau"], [-5.0, 0.0], atol=1e-12)
    R = fkine(shared("planar-2r"), np.radians([0.0, 90.0]))[:3, :3]
    f_tool = R.T @ [0.0, -10.0, 0.0]  # the same force in K_W
    s.set(frame="tool", fx=float(f_tool[0]), fy=float(f_tool[1]))
    np.testing.assert_allclose(s.state()["tau"], [-5.0, 0.0], atol=1e-12)
    assert s.scene_data()["tau1"] == "τ1 = -5.00 N m"


@pytest.mark.parametrize("robot", ROBOTS)
def test_tau_is_the_virtual_work_of_the_wrench_on_every_robot(robot):
    s = opened(robot=robot, mode="statics")
    shown = {p.name for p in s.spec.params}
    wrench = {k: v for k, v in zip(("fx", "fy", "fz", "nx", "ny", "nz"),
                                   (3.0, -10.0, 7.0, 0.5, -1.5, 2.0), strict=True) if k in shown}
    rng = np.random.default_rng(5)
    lo, hi = shared(robot).q_limits
    for _ in range(3):
        q = rng.uniform(np.maximum(lo, -2.5), np.minimum(hi, 2.5))
        sliders = {f"q{i + 1}": float(q[i] * (math.degrees(1) if k == "R" else 100.0))
                   for i, k in enumerate(shared(robot).kinds)}
        s.set(**sliders, **wrench)
        state = s.state()
        F = np.array([wrench.get(k, 0.0) for k in ("fx", "fy", "fz", "nx", "ny", "nz")])
        J = fd_jacobian(shared(robot), np.array(state["q"]))
        np.testing.assert_allclose(state["tau"], J.T @ F, atol=1e-7)
        np.testing.assert_allclose(state["J"], J, atol=1e-7)
        assert state["w"] == pytest.approx(manipulability(shared(robot), state["q"]), rel=1e-9)


def test_power_balances_along_a_jog_with_a_wrench():
    s = opened(robot="articulated-6r", mode="jog", vx=0.02, vz=-0.03, wy=10.0, fx=4.0, nz=1.0)
    s.run(1.0)
    h = s.history_arrays(["xi", "wrench", "qd", "tau", "jogging"])
    on = h["jogging"] == 1.0
    assert on.sum() > 20
    power_tool = np.einsum("ij,ij->i", h["xi"][on], h["wrench"][on])
    power_joints = np.einsum("ij,ij->i", h["qd"][on], h["tau"][on])
    np.testing.assert_allclose(power_tool, power_joints, atol=1e-12)
    assert np.abs(power_tool).max() > 0.01


# -- claim 4: the analytic Jacobian ---------------------------------------------------------
def scipy_angles(R: np.ndarray, convention: str) -> np.ndarray:
    """ZYZ (φ, θ, ψ) or seed 000's (A, B, C) with R = Rz(A) Ry(−B) Rx(C), by scipy."""
    if convention == "ZYZ":
        return Rotation.from_matrix(R).as_euler("ZYZ")
    a, b, c = Rotation.from_matrix(R).as_euler("ZYX")
    return np.array([a, -b, c])


@pytest.mark.parametrize("convention", ["ZYZ", "ABC"])
def test_J_is_diag_I_B_times_Ja_and_det_B_is_the_seeds(convention):
    s = opened(robot="articulated-6r", angles=convention)
    robot, rng = shared("articulated-6r"), np.random.default_rng(11)
    lo, hi = robot.q_limits
    for _ in range(5):
        q = rng.uniform(np.maximum(lo, -1.2), np.minimum(hi, 1.2))
        s.set(**{f"q{i + 1}": float(np.degrees(q[i])) for i in range(6)})
        state = s.state()
        J, Ja, B = (np.array(state[k]) for k in ("J", "Ja", "B"))
        np.testing.assert_allclose(J[3:], B @ Ja[3:], atol=1e-10)
        np.testing.assert_allclose(J[:3], Ja[:3], atol=1e-15)
        R = fkine(robot, q)[:3, :3]
        second = scipy_angles(R, convention)[1]
        det = -math.sin(second) if convention == "ZYZ" else math.cos(second)
        assert state["detB"] == pytest.approx(det, abs=1e-9)
        # J_a: the rates of scipy's angles per joint rate, by central differences
        for i in range(6):
            e = np.zeros(6)
            e[i] = 1e-6
            rate = (scipy_angles(fkine(robot, q + e)[:3, :3], convention)
                    - scipy_angles(fkine(robot, q - e)[:3, :3], convention)) / 2e-6
            np.testing.assert_allclose(Ja[3:, i], rate, atol=1e-6)


def test_the_6r_at_home_with_zyz_has_a_representation_not_a_kinematic_singularity():
    s = preset("ZYZ representation singularity")
    state = s.state()
    assert state["rank"] == 6.0 and state["singular"] == 0.0 and state["sigma_min"] > 0.2
    assert state["rep_singular"] == 1.0 and state["detB"] == pytest.approx(0.0, abs=1e-9)
    assert all(x is None for row in state["Ja"] for x in row)  # J_a does not exist
    messages = [e["message"] for e in s.events() if e["kind"] == "singular"]
    assert len(messages) == 1 and messages[0].startswith("representation singularity")
    assert "full rank" in messages[0]
    s.set(angles="ABC")  # seed 000's A, B, C are regular here: J_a exists
    assert s.state()["rep_singular"] == 0.0 and s.state()["detB"] == pytest.approx(1.0)


def test_the_tool_z_axis_parallel_to_z0_is_the_zyz_theta_0_representation_singularity():
    """LABS.md §4.2 claim 4 as printed: tool z parallel to z_0 (ZYZ θ = 0, not the 180° of
    home), J of rank 6 (σ_min by numpy's SVD of the finite-difference J), J_a absent."""
    s = opened(robot="articulated-6r", angles="ZYZ", q5=90.0)
    state, robot = s.state(), shared("articulated-6r")
    R = fkine(robot, np.array(state["q"]))[:3, :3]
    assert R[2, 2] == pytest.approx(1.0, abs=1e-12)          # z_6 = z_0: θ = 0
    J = fd_jacobian(robot, np.array(state["q"]))
    sigma = np.linalg.svd(J, compute_uv=False)
    assert np.linalg.matrix_rank(J, tol=1e-6) == 6 and sigma.min() > 0.2
    assert state["rank"] == 6.0 and state["singular"] == 0.0
    assert state["sigma_min"] == pytest.approx(sigma.min(), abs=1e-6)
    assert state["rep_singular"] == 1.0 and state["detB"] == pytest.approx(0.0, abs=1e-12)
    assert all(x is None for row in state["Ja"] for x in row)
    s.set(q5=80.0)                                            # θ = 10°: J_a exists again
    state = s.state()
    assert state["rep_singular"] == 0.0
    assert state["detB"] == pytest.approx(-math.sin(math.radians(10.0)), abs=1e-9)


@pytest.mark.parametrize("name", ["6R wrist singularity q5 = 0",
                                  "6R shoulder singularity (wrist centre on z_0)"])
def test_the_6r_singular_presets_lose_one_tool_direction(name):
    s = preset(name)
    state = s.state()
    assert state["singular"] == 1.0 and state["rank"] == 5.0 and state["sigma_min"] < 1e-9
    J, robot = np.array(state["J"]), shared("articulated-6r")
    u = singular_directions(robot, state["q"]).u_min
    np.testing.assert_allclose(J.T @ u, 0.0, atol=1e-9)  # no joint rate makes u_min
    if "shoulder" in name:
        T = fkine(robot, state["q"])
        centre = T[:3, 3] - robot.links[-1].d * T[:3, 2]
        np.testing.assert_allclose(centre[:2], 0.0, atol=1e-12)


# -- the page: hiding, prismatic units, scene ---------------------------------------------
def test_each_mode_and_robot_shows_only_what_acts():
    shown = {p.name for p in opened().spec.params}
    assert shown == {"robot", "mode", "q1", "q2", "qd1", "qd2", "angles", "ellipsoid"}
    jog = {p.name for p in opened(mode="jog").spec.params}
    assert {"vx", "vy", "frame", "fx", "fy", "nz", "qd_max"} <= jog
    assert not {"vz", "wx", "wy", "wz", "fz", "nx", "ny", "qd1"} & jog
    tr = {p.name for p in opened(robot="tr-robot", mode="jog").spec.params}
    assert {"vx", "vz"} <= tr and "vy" not in tr
    tr_tool = {p.name for p in opened(robot="tr-robot", mode="jog", frame="tool").spec.params}
    assert {"vx", "vy"} <= tr_tool and "vz" not in tr_tool
    six = {p.name for p in opened(robot="articulated-6r", mode="statics").spec.params}
    assert {"fx", "fy", "fz", "nx", "ny", "nz", "frame"} <= six and "qd_max" not in six


def test_a_prismatic_rate_slider_is_in_cm_per_second():
    s = opened(robot="cylindrical-3", qd1=0.0, qd2=10.0)
    assert s.spec.param("qd2").unit == "cm/s"
    state = s.state()
    np.testing.assert_allclose(state["qd"], [0.0, 0.1, 0.0], atol=1e-15)
    np.testing.assert_allclose(state["xi"], np.array(state["J"])[:, 1] * 0.1, atol=1e-15)
    units = {p.id: p.unit for p in s.spec.plots if hasattr(p, "unit")}
    assert units["qd"] == "deg/s" and units["qd_cm/s"] == "cm/s"


def test_the_scene_draws_twist_axes_wrench_ellipsoids_and_the_lost_direction():
    s = opened(q1=30.0, q2=60.0, qd1=20.0, qd2=-15.0)
    robot = shared("planar-2r")
    Rw, state, poses = robot.T_w_0[:3, :3], s.state(), s.scene_poses()
    q = np.array(state["q"])
    tcp = (robot.T_w_0 @ fkine(robot, q))[:3, 3]
    np.testing.assert_allclose(poses["v"][:3, 3], tcp, atol=1e-12)
    np.testing.assert_allclose(poses["v"][:3, 2], V_SCALE * Rw @ state["xi"][:3], atol=1e-12)
    # the planar elbow turns at ω_z = q̇1 + q̇2 (seed 001 §3.1.4: relative rates add)
    np.testing.assert_allclose(state["xi"][3:], [0.0, 0.0, math.radians(20.0 - 15.0)],
                               atol=1e-12)
    np.testing.assert_allclose(poses["w"][:3, 3], tcp, atol=1e-12)
    np.testing.assert_allclose(poses["w"][:3, 2], W_SCALE * Rw @ state["xi"][3:], atol=1e-12)
    z0 = Rw @ [0.0, 0.0, 1.0]
    np.testing.assert_allclose(poses["axis1"][:3, 2], z0 * math.radians(20.0) * 0.15, atol=1e-12)
    np.testing.assert_allclose(poses["axis2"][:3, 2], z0 * math.radians(-15.0) * 0.15, atol=1e-12)
    lengths, _ = velocity_ellipsoid(robot, q)
    semi = np.sort(np.linalg.norm(poses["ellipsoid"][:3, :3], axis=0))[::-1]
    np.testing.assert_allclose(semi[:2], 0.25 * lengths, atol=1e-12)
    assert np.linalg.norm(poses["lost_v"][:3, 2]) == 0.0  # far from a singularity
    assert s.scene_data()["tau1"] == "q̇1 = 20.0 °/s"
    s.set(mode="statics", ellipsoid="force", nz=2.0)
    poses = s.scene_poses()
    np.testing.assert_allclose(poses["f"][:3, 2], F_SCALE * Rw @ [0.0, -10.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(poses["n"][:3, 2], N_SCALE * Rw @ [0.0, 0.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(poses["n"][:3, 3], tcp, atol=1e-12)
    f_lengths, _ = force_ellipsoid(robot, q)
    semi = np.sort(np.linalg.norm(poses["ellipsoid"][:3, :3], axis=0))
    np.testing.assert_allclose(semi[1:], np.minimum(0.1 * f_lengths, 0.6), atol=1e-12)
    s.set(q2=2.0)  # near the stretched arm: the lost direction along the arm, dashed
    poses, state = s.scene_poses(), s.state()
    u = singular_directions(robot, state["q"]).u_min
    lost = poses["lost_v"][:3, 2]
    assert np.linalg.norm(lost) == pytest.approx(0.25)
    assert abs(abs(lost @ (Rw @ u)) - 0.25) < 1e-12
    v0 = s.scene_version
    s.set(ellipsoid="none")
    assert s.scene_version > v0 and "ellipsoid" not in [n.name for n in s.scene_nodes()[1]]


def test_the_trail_is_the_tcp_history_in_the_world():
    s = preset("planar: jog into the stretched arm")
    s.run(2.0)
    robot = shared("planar-2r")
    trail = s.scene_data()["trail"]
    tcp = s.history_arrays(["tcp"])["tcp"]
    np.testing.assert_allclose(trail, tcp @ robot.T_w_0[:3, :3].T + robot.T_w_0[:3, 3],
                               atol=1e-12)


def test_docstring_examples():
    assert doctest.testmod(app.lab.velocity_runtime).failed == 0
