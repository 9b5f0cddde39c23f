"""euler-angles lab: its signals are the app.arm.rotations functions, and the seed's claims hold."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.arm import rotations as rot
from app.lab.rotation_view import ARROW_SCALE, LOST_LENGTH
from app.session import Session

MAPS = {"abc": (rot.euler_abc, rot.abc_from_matrix, rot.abc_frames),
        "zyz": (rot.euler_zyz, rot.zyz_from_matrix, rot.zyz_frames),
        "rpy": (rot.rpy, rot.rpy_from_matrix, rot.rpy_frames)}

angle = st.floats(-180.0, 180.0, allow_nan=False).map(lambda x: round(x, 3))
SESSION = Session.open("euler-angles")


@settings(max_examples=60, deadline=None)
@given(convention=st.sampled_from(sorted(MAPS)), A=angle, B=angle, C=angle)
def test_signals_equal_the_rotation_functions(convention, A, B, C):
    state = SESSION.set(convention=convention, A=A, B=B, C=C) and SESSION.state()
    forward, inverse, frames = MAPS[convention]
    a = [math.radians(x) for x in (A, B, C)]
    R = forward(*a)
    np.testing.assert_allclose(state["R"], R, atol=1e-12)
    np.testing.assert_allclose(state["angles"], np.degrees(list(inverse(R))), atol=1e-9)
    np.testing.assert_allclose(state["angles_alt"], np.degrees(list(inverse(R, branch=-1))),
                               atol=1e-9)
    assert state["singular"] == float(inverse(R).singular)
    F = frames(*a)
    np.testing.assert_allclose(state["R_R_1"], F.R_R_1, atol=1e-12)
    np.testing.assert_allclose(state["R_R_2"], F.R_R_2, atol=1e-12)
    # both recovered triples rebuild R (the inverse map is a right inverse)
    for key in ("angles", "angles_alt"):
        np.testing.assert_allclose(forward(*np.radians(state[key])), R, atol=1e-9)


def test_seed000_B_has_the_opposite_sign_of_the_common_convention():
    """Seed 000 (2.12) R = Rz(A) Ry(-B) Rx(C): equals seed 001 RPY with theta = -B."""
    s = Session.open("euler-angles", convention="abc", A=30.0, B=20.0, C=10.0)
    R_abc = np.array(s.state()["R"])
    s.set(convention="rpy", B=-20.0)
    np.testing.assert_allclose(s.state()["R"], R_abc, atol=1e-12)
    s.set(B=20.0)
    assert np.abs(np.array(s.state()["R"]) - R_abc).max() > 0.1
    # the first column is l = (cA cB, sA cB, sB), eq. (2.13)
    A, B = math.radians(30.0), math.radians(20.0)
    np.testing.assert_allclose(R_abc[:, 0], [math.cos(A) * math.cos(B),
                                             math.sin(A) * math.cos(B), math.sin(B)], atol=1e-12)


@pytest.mark.parametrize("convention,B", [("abc", 90.0), ("abc", -90.0), ("rpy", 90.0),
                                          ("zyz", 0.0), ("zyz", 180.0)])
def test_entering_a_singular_configuration_emits_one_singular_event(convention, B):
    s = Session.open("euler-angles", convention=convention, B=45.0)
    seq = s.events()[-1]["seq"] if s.events() else 0
    s.set(B=B)
    events = [e for e in s.events(since=seq) if e["kind"] == "singular"]
    assert len(events) == 1 and s.state()["singular"] == 1.0
    s.set(A=10.0)  # still singular: no new event
    assert len([e for e in s.events(since=seq) if e["kind"] == "singular"]) == 1
    s.set(B=45.0)
    assert s.state()["singular"] == 0.0


def test_intermediate_frames_follow_the_three_turns():
    s = Session.open("euler-angles", convention="abc", A=40.0, B=25.0, C=-15.0)
    st_ = s.state()
    R1, R2, R = (np.array(st_[k]) for k in ("R_R_1", "R_R_2", "R"))
    np.testing.assert_allclose(R1[:, 2], [0, 0, 1], atol=1e-12)      # K' keeps z_R
    np.testing.assert_allclose(R2[:, 1], R1[:, 1], atol=1e-12)       # K'' turned about y'
    np.testing.assert_allclose(R2[:, 0], R[:, 0], atol=1e-12)        # x'' = x_W
    poses = s.scene_poses()
    np.testing.assert_allclose(poses["K_W"][:3, :3], R, atol=1e-12)
    np.testing.assert_allclose(poses["K1"][:3, :3], R1, atol=1e-12)


# -- angle-axis (seed 001 §2.1.4) ------------------------------------------------------------

BETA_111 = math.degrees(math.atan2(math.sqrt(2.0), 1.0))  # beta of k = (1, 1, 1)/sqrt(3)


def rodrigues(k, theta):
    """Seed 001 §2.1.4: R = k k^T + cos(theta) (I - k k^T) + sin(theta) S(k), typed here."""
    k = np.asarray(k, dtype=float) / np.linalg.norm(k)
    S = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.outer(k, k) + math.cos(theta) * (np.eye(3) - np.outer(k, k)) + math.sin(theta) * S


def test_axis_111_by_120_degrees_permutes_the_axes_exactly():
    """k = (1, 1, 1)/sqrt(3), theta = 120 deg: R = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]."""
    s = Session.open("euler-angles", convention="axis-angle", A=45.0, B=BETA_111, C=120.0)
    st_ = s.state()
    cyclic = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    np.testing.assert_allclose(st_["R"], cyclic, atol=1e-15)
    np.testing.assert_allclose(np.array(st_["R_R_2"])[:, 2], np.ones(3) / math.sqrt(3), atol=1e-15)
    np.testing.assert_allclose(st_["angles"], [45.0, BETA_111, 120.0], atol=1e-12)
    assert st_["singular"] == 0.0
    s.preset("axis (1, 1, 1)/√3, θ = 120°")
    np.testing.assert_allclose(s.state()["R"], cyclic, atol=1e-15)


@settings(max_examples=60, deadline=None)
@given(alpha=angle, beta=st.floats(1.0, 179.0), theta=st.floats(-179.0, 179.0))
def test_axis_angle_is_rodrigues_and_the_inverse_reads_trace_and_skew_part(alpha, beta, theta):
    """R = Rbar Rz(theta) Rbar^-1 equals Rodrigues' formula; back from R:
    cos(theta) = (tr R - 1)/2, S(k) = (R - R^T)/(2 sin theta) (seed 001 §2.1.4)."""
    if abs(theta) < 1.0:
        return
    state = SESSION.set(convention="axis-angle", A=alpha, B=beta, C=theta) and SESSION.state()
    a, b = math.radians(alpha), math.radians(beta)
    k = [math.cos(a) * math.sin(b), math.sin(a) * math.sin(b), math.cos(b)]
    R = rodrigues(k, math.radians(theta))
    np.testing.assert_allclose(state["R"], R, atol=1e-12)
    th = math.acos((np.trace(R) - 1.0) / 2.0)
    S = (R - R.T) / (2.0 * math.sin(th))
    kk = np.array([S[2, 1], S[0, 2], S[1, 0]])
    expect = [math.atan2(kk[1], kk[0]), math.atan2(math.hypot(kk[0], kk[1]), kk[2]), th]
    wrapped = (np.array(state["angles"]) - np.degrees(expect) + 180.0) % 360.0 - 180.0
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-6)
    for key in ("angles", "angles_alt"):  # both solutions, (k, theta) and (-k, -theta)
        x, y, z = np.radians(state[key])
        kx = [math.cos(x) * math.sin(y), math.sin(x) * math.sin(y), math.cos(y)]
        np.testing.assert_allclose(rodrigues(kx, z), R, atol=1e-9)
    assert state["singular"] == 0.0


@pytest.mark.parametrize("theta,beta,words", [(0.0, 30.0, "axis k is undefined"),
                                              (180.0, 30.0, "sign of the axis"),
                                              (60.0, 0.0, "α is undefined")])
def test_angle_axis_singular_cases_emit_their_event(theta, beta, words):
    s = Session.open("euler-angles", convention="axis-angle", B=60.0, C=45.0)
    assert s.state()["singular"] == 0.0
    seq = s.events()[-1]["seq"] if s.events() else 0
    s.set(B=beta, C=theta)
    events = [e for e in s.events(since=seq) if e["kind"] == "singular"]
    assert len(events) == 1 and words in events[0]["message"]
    assert s.state()["singular"] == 1.0
    R = np.array(s.state()["R"])
    for key in ("angles", "angles_alt"):  # the rule's choice still rebuilds R
        x, y, z = np.radians(s.state()[key])
        kx = [math.cos(x) * math.sin(y), math.sin(x) * math.sin(y), math.cos(y)]
        np.testing.assert_allclose(rodrigues(kx, z), R, atol=1e-9)


# -- angle rates and omega (seed 001 §3.1.4, §3.2.5) -----------------------------------------

CONVENTIONS = ["abc", "zyz", "rpy", "axis-angle"]
rate = st.floats(-90.0, 90.0).map(lambda x: round(x, 3))
inner = st.floats(-179.0, 179.0).map(lambda x: round(x, 3))  # room for the differences


def spin_by_differences(s, convention, angles, rates, h=1e-6):
    """vee(R_dot R^T) with R_dot by a central difference of the page's own R [rad/s]."""
    def R_at(sign):
        s.set(convention=convention, **{k: a + sign * h * r for k, a, r in
                                        zip("ABC", angles, rates, strict=True)})
        return np.array(s.state()["R"])
    R_dot = (R_at(1.0) - R_at(-1.0)) / (2.0 * h)  # sliders in deg, rates in deg/s
    s.set(**dict(zip("ABC", angles, strict=True)))
    S = R_dot @ np.array(s.state()["R"]).T
    return np.array([S[2, 1], S[0, 2], S[1, 0]]), S


@settings(max_examples=40, deadline=None)
@given(convention=st.sampled_from(CONVENTIONS), A=inner, B=inner, C=inner, Ad=rate, Bd=rate,
       Cd=rate)
def test_omega_is_the_spin_of_R(convention, A, B, C, Ad, Bd, Cd):
    """vee(R_dot R^T) = B(alpha) alpha_dot to 1e-7 rad/s, R_dot differentiated from the page's
    own R; the page's S = R_dot R^T is skew with vee(S) = omega."""
    s = SESSION
    s.set(convention=convention, A=A, B=B, C=C, A_dot=Ad, B_dot=Bd, C_dot=Cd)
    omega_fd, S_fd = spin_by_differences(s, convention, (A, B, C), (Ad, Bd, Cd))
    st_ = s.state()
    omega, Bm = np.array(st_["omega"]), np.array(st_["B"])
    np.testing.assert_allclose(omega, omega_fd, atol=1e-7)
    np.testing.assert_allclose(Bm @ np.radians([Ad, Bd, Cd]), omega, atol=1e-12)
    np.testing.assert_allclose(st_["S"], S_fd, atol=1e-7)
    S = np.array(st_["S"])
    np.testing.assert_allclose(S, -S.T, atol=1e-12)
    np.testing.assert_allclose([S[2, 1], S[0, 2], S[1, 0]], omega, atol=1e-12)
    np.testing.assert_allclose(st_["qd"], np.radians([Ad, Bd, Cd]), atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(convention=st.sampled_from(CONVENTIONS), A=angle, B=angle, C=angle)
def test_det_B_is_the_closed_form_of_each_convention(convention, A, B, C):
    """det B = -sin(theta) (ZYZ, seed 001 §3.2.5), cos(B) (seed 000 A, B, C), -cos(theta)
    (RPY), -2 sin(beta) (1 - cos(theta)) (angle-axis, derived)."""
    st_ = SESSION.set(convention=convention, A=A, B=B, C=C) and SESSION.state()
    a, b, c = np.radians([A, B, C])
    expect = {"zyz": -math.sin(b), "abc": math.cos(b), "rpy": -math.cos(b),
              "axis-angle": -2.0 * math.sin(b) * (1.0 - math.cos(c))}[convention]
    assert st_["det_B"] == pytest.approx(expect, abs=1e-12)
    assert st_["det_B"] == pytest.approx(np.linalg.det(np.array(st_["B"])), abs=1e-12)


def test_the_columns_of_B_are_the_axes_of_the_three_turns():
    """Seed 000 A, B, C: omega = A_dot z_R + B_dot (-y') + C_dot x'' (x'' = x_W)."""
    s = Session.open("euler-angles", A=40.0, B=25.0, C=-15.0)
    st_ = s.state()
    Bm, R1, R = (np.array(st_[k]) for k in ("B", "R_R_1", "R"))
    np.testing.assert_allclose(Bm[:, 0], [0.0, 0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(Bm[:, 1], -R1[:, 1], atol=1e-15)
    np.testing.assert_allclose(Bm[:, 2], R[:, 0], atol=1e-15)
    poses = s.scene_poses()  # the thin arrows at K_W: each turn's share of omega
    rates = np.radians([s.params[k] for k in ("A_dot", "B_dot", "C_dot")])
    shares = [poses[f"term{i + 1}"][:3, 2] for i in range(3)]
    np.testing.assert_allclose(sum(shares), poses["omega"][:3, 2], atol=1e-12)
    for i in range(3):
        np.testing.assert_allclose(shares[i] / ARROW_SCALE, Bm[:, i] * rates[i], atol=1e-12)


@pytest.mark.parametrize("convention,B,lost_axis", [("abc", 90.0, 0), ("abc", -90.0, 0),
                                                    ("zyz", 0.0, 0), ("zyz", 180.0, 0)])
def test_gimbal_lock_is_a_rate_singularity_with_a_direction_no_rates_make(convention, B,
                                                                         lost_axis):
    """det B = 0: the turning axes lie in a plane; its normal (x' here) is the 'lost' arrow,
    omega stays perpendicular to it for every rate, and the dashed arrow has its full length."""
    s = Session.open("euler-angles", convention=convention, A=35.0, B=B, C=-20.0)
    st_ = s.state()
    lost, R1 = np.array(st_["lost"]), np.array(st_["R_R_1"])
    assert st_["det_B"] == pytest.approx(0.0, abs=1e-15) and st_["singular"] == 1.0
    assert abs(lost @ R1[:, lost_axis]) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(lost @ np.array(st_["B"]), 0.0, atol=1e-12)
    rng = np.random.default_rng(3)
    for rates in rng.uniform(-90.0, 90.0, size=(5, 3)):
        s.set(A_dot=rates[0], B_dot=rates[1], C_dot=rates[2])
        assert abs(np.array(s.state()["omega"]) @ lost) < 1e-12
    arrow = s.scene_poses()["lost"][:3, 2]
    np.testing.assert_allclose(arrow, LOST_LENGTH * lost, atol=1e-12)
    dashed = {n.name: n.style for n in s.scene_nodes()[1]}
    assert dashed["lost"] == "dashed"


def test_the_dashed_arrow_grows_as_B_approaches_gimbal_lock():
    lengths = []
    for B in (0.0, 45.0, 80.0, 89.0, 90.0):
        s = Session.open("euler-angles", B=B)
        lengths.append(float(np.linalg.norm(s.scene_poses()["lost"][:3, 2])))
        assert s.state()["det_B"] == pytest.approx(math.cos(math.radians(B)), abs=1e-12)
    assert lengths[0] == pytest.approx(0.0, abs=1e-12) and lengths[-1] == pytest.approx(LOST_LENGTH)
    assert all(x < y for x, y in zip(lengths, lengths[1:], strict=False))


def test_at_zero_angle_the_axis_rates_make_no_omega():
    """Angle-axis at theta = 0: omega = theta_dot k + sin(theta) k_dot + (1 - cos theta) k x k_dot
    (seed 001 §3.1.4) = theta_dot k: alpha_dot and beta_dot do nothing (det B = 0)."""
    s = Session.open("euler-angles", convention="axis-angle", A=30.0, B=60.0, C=0.0,
                     A_dot=40.0, B_dot=-25.0, C_dot=0.0)
    np.testing.assert_allclose(s.state()["omega"], 0.0, atol=1e-15)
    s.set(C_dot=30.0)
    k = [math.cos(math.radians(30)) * math.sin(math.radians(60)),
         math.sin(math.radians(30)) * math.sin(math.radians(60)), math.cos(math.radians(60))]
    np.testing.assert_allclose(s.state()["omega"], math.radians(30.0) * np.array(k), atol=1e-15)


def test_seed000_misprinted_factors_and_product_are_corrected_on_the_page():
    """Seed 000 §2.5 prints R_y twice and the product as 1A 2A 0A; the page's R is the
    printed (2.12) matrix, Rz(A) Ry(-B) Rx(C), not the printed product (LABS.md §6)."""
    A, B, C = np.radians([30.0, 20.0, 10.0])
    s = Session.open("euler-angles", convention="abc", A=30.0, B=20.0, C=10.0)
    R = np.array(s.state()["R"])
    cA, sA, cB, sB, cC, sC = (math.cos(A), math.sin(A), math.cos(B), math.sin(B), math.cos(C),
                              math.sin(C))
    printed_2_12 = np.array([[cA * cB, -sA * cC - cA * sB * sC, sA * sC - cA * sB * cC],
                             [sA * cB, cA * cC - sA * sB * sC, -cA * sC - sA * sB * cC],
                             [sB, cB * sC, cB * cC]])
    np.testing.assert_allclose(R, printed_2_12, atol=1e-15)
    A0 = np.array([[cA, -sA, 0.0], [sA, cA, 0.0], [0.0, 0.0, 1.0]])   # printed 0_0 A
    A1 = np.array([[cB, 0.0, -sB], [0.0, 1.0, 0.0], [sB, 0.0, cB]])   # printed 1_1 A = 2_2 A
    assert np.abs(A1 @ A1 @ A0 - R).max() > 0.1                        # printed product
    text = s.spec.text
    assert "$R_y$ twice" in text and "R_x(C)" in text and "{}^1A\\,{}^2A\\,{}^0A" in text
