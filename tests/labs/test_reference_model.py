"""reference-model lab: seed 000 §5.1's claims measured on the simulated arm.

References are computed here, independently of the controller: the closed-form
step responses of the PT2 (5.5) and the PT1 (5.7), and their rise times.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.arm.dh import world_frames
from app.robots import load
from app.session import Session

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
    assert nodes[-1].name == "payload"
    tip = s.scene_pose_array()[-1]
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
    assert set(plots) == {"q1", "q2", "e", "U_s"}
    assert [x.index for x in plots["e"].series] == [0, 1] == [x.index for x in plots["U_s"].series]
    assert plots["U_s"].unit == "N m" and plots["q1"].unit == plots["e"].unit == "deg"
    h = s.history_arrays(["e", "U_s"])
    assert h["e"].shape[1] == 2 and np.all(np.isfinite(h["U_s"]))
    assert plots["e"].scale == pytest.approx(180.0 / math.pi)
