"""reference-model lab: seed 000 §5.1's claims measured on the simulated arm.

References are computed here, independently of the controller: the closed-form
step responses of the PT2 (5.5) and the PT1 (5.7), and their rise times.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from app.arm.dh import world_frames
from app.robots import load
from app.session import Session, lab_spec

STEP_DEG = 10.0


def pt2_step(t: np.ndarray, T: float, d: float) -> np.ndarray:
    """Unit step response of 1 / (1 + 2 d T s + T^2 s^2), seed 000 (5.5), d <= 1."""
    w = 1.0 / T
    if d == 1.0:
        return 1.0 - (1.0 + w * t) * np.exp(-w * t)
    wd = w * math.sqrt(1.0 - d * d)
    return 1.0 - np.exp(-d * w * t) * (np.cos(wd * t) + d * w / wd * np.sin(wd * t))


def rise_time(t: np.ndarray, y: np.ndarray) -> float:
    """10 % -> 90 % rise time of a unit step response y(t), linearly interpolated."""
    def crossing(level: float) -> float:
        k = int(np.argmax(y >= level))
        return float(t[k - 1] + (level - y[k - 1]) * (t[k] - t[k - 1]) / (y[k] - y[k - 1]))
    return crossing(0.9) - crossing(0.1)


def step_response(robot: str, **params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, q, q_ref) of a STEP_DEG step on every joint at t = 0, 1.5 s recorded."""
    s = Session.open("reference-model", robot=robot, trajectory="steps", amplitude=STEP_DEG,
                     period=4.0, **params)
    s.run(1.5)
    h = s.history(["q", "q_ref"])
    assert not s.paused
    return np.array(h["t"]), np.array(h["q"]), np.array(h["q_ref"])


@pytest.mark.parametrize("robot,d", [("articulated-6r", 1.0), ("planar-2r", 1.0),
                                     ("planar-2r", 0.5)])
def test_pt2_reference_is_followed_with_exact_model(robot, d):
    """Within 1 % of the step. (articulated-6r with d < 1 is not exact: where a joint
    reverses, its motor's Coulomb friction sticks (seed 000 eq. 4.7, M_R) and the
    sign(Omega) term of b* cannot cancel it, about 0.2 V / (M*_11 / T^2) = 0.035 rad.)"""
    t, q, _ = step_response(robot, kind="PT2", T=0.1, d=d)
    D = math.radians(STEP_DEG)
    expected = q[0] + D * pt2_step(t, 0.1, d)[:, None]
    worst = np.abs(q - expected).max() / D
    assert worst < 0.01, f"{robot}: |q - PT2| = {100 * worst:.2f} % of the step"


@pytest.mark.parametrize("robot", ["articulated-6r", "planar-2r"])
def test_rise_time_scales_with_T_as_the_pt2_predicts(robot):
    D = math.radians(STEP_DEG)
    measured = {}
    for T in (0.08, 0.16):
        t, q, _ = step_response(robot, kind="PT2", T=T, d=1.0)
        y = (q[:, 1] - q[0, 1]) / D
        measured[T] = rise_time(t, y)
        tt = np.linspace(0.0, 1.5, 150001)
        assert measured[T] == pytest.approx(rise_time(tt, pt2_step(tt, T, 1.0)), rel=0.02)
    assert measured[0.16] / measured[0.08] == pytest.approx(2.0, rel=0.02)


@pytest.mark.parametrize("robot", ["articulated-6r", "planar-2r"])
def test_pt1_reference_gives_no_overshoot(robot):
    t, q, _ = step_response(robot, kind="PT1", T=0.1)
    D = math.radians(STEP_DEG)
    y = (q - q[0]) / D
    assert y.max() < 1.002
    assert y[-1].min() > 0.99  # and it does get there
    # a PT2 with d = 0.5 on the same arm does overshoot (the check can fail)
    t2, q2, _ = step_response(robot, kind="PT2", T=0.1, d=0.5)
    assert ((q2 - q2[0]) / D).max() > 1.1


def steady_error(robot: str, payload: float) -> np.ndarray:
    """|q_d - q| after settling at the first step's target, per joint [rad]."""
    s = Session.open("reference-model", robot=robot, amplitude=STEP_DEG, period=4.0,
                     payload=payload)
    st = s.run(1.5)
    return np.abs(np.array(st["q_d"]) - np.array(st["q"]))


@pytest.mark.parametrize("robot,joint,payloads", [("articulated-6r", 1, (0.0, 2.0, 5.0, 10.0)),
                                                  ("planar-2r", 1, (0.0, 0.2, 0.5, 1.0))])
def test_unknown_payload_leaves_a_steady_state_error_growing_with_the_payload(
        robot, joint, payloads):
    errors = [steady_error(robot, m)[joint] for m in payloads]
    assert errors[0] < 1e-4  # exact model: no error
    assert errors[1] > 20 * errors[0] + 1e-3
    assert all(b > 1.5 * a for a, b in zip(errors[1:], errors[2:], strict=False))


def test_model_error_changes_the_plant_not_the_controller():
    """A heavier plant than the model (M / M~ = 1.5) no longer follows q_ref exactly."""
    D = math.radians(STEP_DEG)
    t, q, q_ref = step_response("planar-2r", kind="PT2", T=0.1, d=1.0, model_error=1.5)
    assert np.abs(q - q_ref).max() / D > 0.03
    # the controller's reference response is the same with and without the plant error
    np.testing.assert_allclose(q_ref, step_response("planar-2r", kind="PT2", T=0.1)[2],
                               atol=1e-12)


def test_step_action_and_ghost_follow_q_ref():
    s = Session.open("reference-model", robot="planar-2r", period=10.0)
    s.run(1.0)
    q_d_before = s.state()["q_d"]
    s.act("step")
    s.run(0.1)
    assert s.state()["q_d"] != q_d_before
    assert any(e["kind"] == "info" and "step" in e["message"] for e in s.events())
    # the ghost is the nominal arm at q_ref, K_1's origin where forward kinematics puts it
    poses = s.scene_poses()
    robot = load("planar-2r")
    F = world_frames(robot, s.state()["q_ref"])
    np.testing.assert_allclose(poses["ghost/joint2"][:3, 3], F[1][:3, 3], atol=1e-12)
    np.testing.assert_allclose(poses["ghost/joint2"][:3, :3], F[1][:3, :3], atol=1e-12)


def test_a_payload_is_drawn_at_the_flange():
    s = Session.open("reference-model", robot="articulated-6r")
    _, nodes = s.scene_nodes()
    assert "payload" not in [n.name for n in nodes]
    s.set(payload=5.0)
    s.run(0.2)
    _, nodes = s.scene_nodes()
    names = [n.name for n in nodes]
    tip = s.scene_pose_array()[names.index("payload")]
    K6 = world_frames(load("articulated-6r"), s.state()["q"])[-1]
    np.testing.assert_allclose(tip[:3, 3], K6[:3, 3], atol=1e-9)


def test_slower_controller_sampling_degrades_the_tracking():
    """The zero-order hold (seed 001 §7.5) costs accuracy as the period h grows."""
    D = math.radians(STEP_DEG)
    worst = {}
    for h in ("1", "20"):
        t, q, _ = step_response("planar-2r", kind="PT2", T=0.1, d=1.0, h=h)
        worst[h] = np.abs(q - (q[0] + D * pt2_step(t, 0.1, 1.0)[:, None])).max() / D
        np.testing.assert_allclose(np.diff(t), max(0.004, int(h) * 1e-3), atol=1e-9)
    assert worst["20"] > 3 * worst["1"]


def test_planar_2r_pages_show_two_joints_with_data_and_torques_in_newton_metres():
    """No "Joint 3" plot and no series of a joint the arm lacks (they were drawn as NaN,
    which blanked the e and U_s charts); U_s is the joint torque, plotted in N m; the
    angle plots are in the sliders' degrees."""
    s = Session.open("reference-model", robot="planar-2r")
    s.run(0.5)
    plots = {p.id: p for p in s.spec.plots}
    assert set(plots) == {"q1", "q2", "e", "U_s", "path"}
    assert [(x.x.index, x.y.index) for x in plots["path"].series] == [((0,), (1,)), ((0,), (0,))]
    assert [x.index for x in plots["e"].series] == [0, 1] == [x.index for x in plots["U_s"].series]
    assert plots["U_s"].unit == "N m" and plots["q1"].unit == plots["e"].unit == "deg"
    h = s.history_arrays(["e", "U_s"])
    assert h["e"].shape[1] == 2 and np.all(np.isfinite(h["U_s"]))
    assert plots["e"].scale == pytest.approx(180.0 / math.pi)


# -- the §5 gaps: per-joint T_i, d_i; the general model; path tracking; Fig. 5.2/5.3 ----------

def test_per_joint_time_constants_give_each_joint_its_own_pt2():
    """(5.9)/(5.10) are diagonal: with "per joint" each joint answers like its own
    1/(1 + 2 d_i T_i s + T_i^2 s^2); the shared T, d are hidden then (and the T_i while the
    switch is off), and a hidden slider is refused."""
    s = Session.open("reference-model", robot="planar-2r")
    shown = {p.name for p in s.spec.params}
    assert {"T", "d"} <= shown and not {"T1", "d1", "T2"} & shown
    with pytest.raises(ValueError):
        s.set(T1=0.05)
    t, q, _ = step_response("planar-2r", kind="PT2", per_joint=True, T1=0.05, T2=0.2, d1=0.6,
                            d2=1.0)
    D = math.radians(STEP_DEG)
    for i, (T, d) in enumerate(((0.05, 0.6), (0.2, 1.0))):
        assert np.abs(q[:, i] - q[0, i] - D * pt2_step(t, T, d)).max() / D < 0.01, i
    s.set(per_joint=True)
    shown = {p.name for p in s.spec.params}
    assert {"T1", "T2", "d1", "d2"} <= shown and not {"T", "d", "T3"} & shown


def quintic(t: np.ndarray, D: float, tf: float, k: int) -> np.ndarray:
    """k-th derivative of the scenario's first move q0 -> q0 + D (rest to rest in tf, seed 001
    §4.3.2: s = 10 x^3 - 15 x^4 + 6 x^5), written out here; 0 after the move."""
    x = np.clip(t / tf, 0.0, 1.0)
    s = [10 * x**3 - 15 * x**4 + 6 * x**5, 30 * x**2 - 60 * x**3 + 30 * x**4,
         60 * x - 180 * x**2 + 120 * x**3, 60 - 360 * x + 360 * x**2][k]
    return np.where(t < tf, D * s / tf**k, D * (k == 0))


def quintic_run(robot: str, kind: str, **params) -> tuple[np.ndarray, np.ndarray]:
    """(t, q_d - q) over the first quintic move and its dwell (P = 4 s: a 2 s move)."""
    s = Session.open("reference-model", robot=robot, kind=kind, trajectory="quintic",
                     period=4.0, **params)
    s.run(3.9)
    assert not s.paused
    h = s.history_arrays(["q", "q_d"])
    return h["t"], h["q_d"] - h["q"]


def test_general_model_b2_one_b1_a1_tracks_a_quintic_at_the_integration_floor():
    """Seed 000 (5.2)/(5.3) with B2 = I, B1 = A1 (b1/a1 = b2 = 1), B0 = A0: q_ref = q_d and
    e'' + A1 e' + A0 e = 0 ((5.16)), so e = q_d - q stays at the integration floor, < 1e-4
    rad on a 20° move in 2 s at T = 0.1 s. The floor is MuJoCo's semi-implicit Euler
    (positions advanced with the new velocity, h^2/2 q'' too far per step h): in the
    sampled loop it drives the error dynamics as e'' + A1 e' + A0 e = -(h/2) A1 q_d''
    (derived from the discrete loop), integrated here with scipy; they agree to 0.2 %."""
    from scipy.integrate import solve_ivp

    t, e = quintic_run("planar-2r", "general")
    D, tf, h, T, d = math.radians(20.0), 2.0, 1e-3, 0.1, 1.0
    A0, A1 = 1 / T**2, 2 * d / T
    floor = solve_ivp(lambda x, y: [y[1], -h / 2 * A1 * quintic(np.array([x]), D, tf, 2)[0]
                                    - A1 * y[1] - A0 * y[0]],
                      (0.0, t[-1]), [0.0, 0.0], t_eval=t, max_step=1e-3, rtol=1e-10,
                      atol=1e-14).y[0]
    assert 2e-5 < np.abs(e).max() < 1e-4
    np.testing.assert_allclose(e, np.repeat(floor[:, None], 2, 1),
                               atol=2e-3 * np.abs(floor).max())


def test_the_pt2_with_the_same_T_d_lags_a_quintic_by_about_2dT_qd():
    """The PT2 (5.5) behind the same quintic: at mid-move (q_d'' = 0) the lag is
    2 d T q_d' + (b^3 - 2 a b) q_d''' + ... (a = T^2, b = 2 d T: the series of
    1 - 1/(1 + b s + a s^2), exact for a polynomial q_d once the transient has gone),
    7 % below its leading term 2 d T q_d' here, and 1000 times the general model's error."""
    t, e = quintic_run("planar-2r", "PT2")
    D, tf, T, d = math.radians(20.0), 2.0, 0.1, 1.0
    a, b = T * T, 2 * d * T
    g = [1.0, -b]
    for _ in range(4):
        g.append(-b * g[-1] - a * g[-2])
    k = int(np.argmin(np.abs(t - tf / 2)))
    tk = t[k:k + 1]
    series = sum(-g[j] * quintic(tk, D, tf, j)[0] for j in range(1, 4))
    series += -g[4] * (-360 + 720 * 0.5) * D / tf**4 - g[5] * 720 * D / tf**5
    lag = e[k]
    np.testing.assert_allclose(lag, series, rtol=2e-3)
    leading = 2 * d * T * quintic(tk, D, tf, 1)[0]
    assert lag == pytest.approx([0.93 * leading] * 2, rel=0.02)
    _, e_general = quintic_run("planar-2r", "general")
    assert np.abs(lag).min() > 1000 * np.abs(e_general).max()


def test_exact_tracking_on_the_geared_arm_holds_once_the_motors_turn():
    """articulated-6r, the same move on every joint: the base joint tracks at the floor
    (< 1e-4 rad, as planar-2r) throughout; a joint whose motor speed Omega is zero at the
    start can stick there, held by its motor's Coulomb friction (M_R of (4.7)) that b*'s
    sign(Omega) term cannot cancel while Omega = 0 (its sign is then that of a speed at
    the rounding level: the wrist joints always, the elbow too on this plant): up to
    about 12 mrad in the first 0.6 s — still five times less than the PT2's 61 mrad lag
    at mid-move — and below 0.2 mrad on every joint from 1 s on."""
    t, e = quintic_run("articulated-6r", "general")
    _, e_pt2 = quintic_run("articulated-6r", "PT2")
    moving = t < 2.0
    assert np.abs(e[moving, 0]).max() < 1e-4
    stuck = np.abs(e)
    assert 5e-3 < stuck.max() < 0.2 * np.abs(e_pt2[np.argmin(np.abs(t - 1.0))]).min()
    assert t[np.unravel_index(np.argmax(stuck), stuck.shape)[0]] < 0.6
    assert stuck[(t > 1.0) & moving].max() < 2e-4


def segment_distance(P: np.ndarray, L: np.ndarray) -> np.ndarray:
    """(M,) distance of each point P (M, 3) to the polyline L (K, 3)."""
    A, AB = L[:-1], np.diff(L, axis=0)
    x = np.clip(np.einsum("mkj,kj->mk", P[:, None] - A, AB) / np.einsum("kj,kj->k", AB, AB),
                0.0, 1.0)
    return np.linalg.norm(P[:, None] - (A + x[..., None] * AB), axis=2).min(axis=1)


@pytest.mark.parametrize("robot,own", [("articulated-6r", {"T1": 0.05, "T3": 0.3}),
                                       ("planar-2r", {"T1": 0.05, "T2": 0.3})])
def test_the_same_dynamics_for_all_joints_keeps_the_arm_on_the_joint_space_line(robot, own):
    """Seed 000 §5.1: "For all joint motions the same dynamic can be chosen. This improves
    the tracking quality of a path." With shared T, d the normalised step responses
    s_i = (q_i - q_0,i)/Δq_i of all joints coincide (spread < 1e-3: the joint-space
    straight line) and the TCP trail lies on that line's image (within 0.5 mm, forward
    kinematics of app.arm here); with different T_i they part (spread > 0.5) and the trail
    leaves the image by centimetres."""
    robot_model = load(robot)
    for per_joint, values in ((False, {}), (True, own)):
        s = Session.open("reference-model", robot=robot, per_joint=per_joint, **values)
        s.run(3.0)
        h = s.history_arrays(["s", "q", "spread"])
        q0 = h["q"][0]
        D = np.radians(STEP_DEG * 2)  # default amplitude 20°, every joint
        s_ref = (h["q"] - q0) / D
        np.testing.assert_allclose(h["s"], s_ref, atol=1e-12)
        spread = np.ptp(s_ref, axis=1).max()
        assert h["spread"].max() == pytest.approx(spread, abs=1e-12)
        line = np.array([world_frames(robot_model, q0 + x * D * np.ones(q0.size))[-1][:3, 3]
                         for x in np.linspace(0.0, 1.0, 201)])
        _, nodes = s.scene_nodes()
        assert {"tcp_trail", "tcp_path"} <= {n.name for n in nodes if n.dynamic}
        trail = np.asarray(s.scene_data()["tcp_trail"])
        off = segment_distance(trail, line).max()
        if per_joint:
            assert spread > 0.5 and off > 0.03, (spread, off)
        else:
            assert spread < 1e-3 and off < 5e-4, (spread, off)
            assert segment_distance(np.asarray(s.scene_data()["tcp_path"]), line).max() < 1e-9


def test_the_page_shows_figures_5_2_and_5_3_and_points_to_cascade():
    """The structure of the model-based controller is a figure served from static/ (an SVG,
    offline: nothing fetched), and the missing I-term points to the cascade lab (named: it
    is still to be built, and a link would open "No such lab")."""
    import xml.etree.ElementTree as ET
    from pathlib import Path

    import labs

    text = lab_spec("reference-model").text
    src = re.search(r"!\[[^\]]*\]\((/static/[^)]+\.svg)\)", text).group(1)
    path = Path(labs.__file__).resolve().parents[1] / src.lstrip("/")
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg")
    body = path.read_text()
    assert "Fig. 5.2" in body and "(5.11)" in body and "(5.14)" in body
    assert not re.search(r"(href|src)=\"https?:", body)
    assert "*cascade* lab (§5.2" in text and "cascade" in labs.ORDER  # named, linked once built
