"""frames lab: the claims of LABS.md §4.1 through the Session API, against independent maths.

The independent reference for a sequence of turns is the body itself turned about axes in
space: a turn by θ about the current axis e of the frame reached so far is the rotation
about the spatial axis R e, a turn about a fixed axis the rotation about e, each by
Rodrigues' formula — no multiplication rule involved. Angular velocities are checked
against a five-point finite difference of that construction in time.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import app.lab.frames_runtime
from app.arm.rotations import rot_x, rot_y, rot_z, vee
from app.lab.frames_runtime import CURRENT, FIXED
from app.lab.spec import ParamError
from app.session import Session, lab_spec

E = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]),
     "z": np.array([0.0, 0.0, 1.0])}
FIVE = ("δ", "α", "θ", "φ", "β")
d = math.radians


def rodrigues(k: np.ndarray, theta: float) -> np.ndarray:
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * K + (1.0 - math.cos(theta)) * K @ K


def turned_body(steps: list[tuple[str, float, str]]) -> np.ndarray:
    """Orientation of a body turned by each (axis, angle [rad], about) in space."""
    R = np.eye(3)
    for axis, angle, about in steps:
        k = R @ E[axis] if about == "current" else E[axis]
        R = rodrigues(k, angle) @ R
    return R


def page_steps(params: dict, advance: float = 0.0) -> list[tuple[str, float, str]]:
    return [(params[f"axis{k}"], d(params[f"angle{k}"]) + advance, params[f"about{k}"])
            for k in range(1, params["steps"] + 1)]


def preset(name: str) -> Session:
    s = Session.open("frames")
    s.preset(name)
    return s


def test_five_turns_multiply_in_the_seeds_order_and_give_its_first_row():
    s = preset("five rotations")
    state = s.state()
    th, ph, al, be, de = (d(a) for a in (30.0, 45.0, 60.0, -20.0, 10.0))
    seed = rot_x(de) @ rot_z(al) @ rot_x(th) @ rot_z(ph) @ rot_y(be)
    assert state["formula"] == "R = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β)"
    np.testing.assert_allclose(state["R"], seed, atol=1e-12)
    np.testing.assert_allclose(state["R"][0], [-0.0180, -0.8839, 0.4674], atol=5e-5)
    np.testing.assert_allclose(state["R"], turned_body(page_steps(s.params)), atol=1e-12)


@pytest.mark.parametrize("name,formula,product", [
    ("two rotations (seed 001 §2.1.3)", "R = Rx(θ) Rz(φ)", lambda a: rot_x(a[0]) @ rot_z(a[1])),
    ("three rotations", "R = Rz(α) Rx(θ) Rz(φ)",
     lambda a: rot_z(a[2]) @ rot_x(a[0]) @ rot_z(a[1])),
    ("four rotations", "R = Rz(α) Rx(θ) Rz(φ) Ry(β)",
     lambda a: rot_z(a[2]) @ rot_x(a[0]) @ rot_z(a[1]) @ rot_y(a[3]))])
def test_each_example_of_the_seed_has_its_formula_and_product(name, formula, product):
    state = preset(name).state()
    assert state["formula"] == formula
    np.testing.assert_allclose(state["R"], product([d(a) for a in (30, 45, 60, -20, 10)]),
                               atol=1e-12)


SESSION = Session.open("frames")
step = st.tuples(st.sampled_from("xyz"), st.floats(-180.0, 180.0).map(lambda a: round(a, 2)),
                 st.sampled_from(("current", "fixed")))


@settings(max_examples=50, deadline=None)
@given(steps=st.lists(step, min_size=1, max_size=5))
def test_any_sequence_is_the_body_turned_about_axes_in_space(steps):
    values = {"steps": len(steps)}
    for k, (axis, angle, about) in enumerate(steps, 1):
        values.update({f"axis{k}": axis, f"angle{k}": angle, f"about{k}": about})
    SESSION.set(**values)
    state = SESSION.state()
    np.testing.assert_allclose(state["R"], turned_body(page_steps(SESSION.params)), atol=1e-12)
    R = np.array(state["R"])
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


def test_the_variant_about_x1_is_the_seeds_R5_for_any_angles():
    """R̃_5 = R_4^0 R_5 with R_5 = (R_4^1)^-1 R_x,δ R_4^1, R_4^1 = R_z,φ (R_2^0)^-1 R_z,α R_2^0
    R_y,β (seed 001 §2.1.3): equal to R_5 since x_1 = x_0."""
    s = preset("five rotations, δ about x_1 (R̃_5)")
    for angles in ((30.0, 45.0, 60.0, -20.0, 10.0), (-70.0, 120.0, 15.0, 80.0, -35.0)):
        s.set(**{f"angle{k}": a for k, a in enumerate(angles, 1)})
        th, ph, al, be, de = (d(a) for a in angles)
        R40 = rot_z(al) @ rot_x(th) @ rot_z(ph) @ rot_y(be)
        R20 = rot_x(th) @ rot_z(ph)
        R41 = rot_z(ph) @ R20.T @ rot_z(al) @ R20 @ rot_y(be)
        np.testing.assert_allclose(s.state()["R"], R40 @ R41.T @ rot_x(de) @ R41, atol=1e-12)


def test_order_matters_and_a_fixed_second_axis_reverses_the_order():
    s = preset("order matters (y 30°, z 45°)")
    state = s.state()
    assert state["order_gap"] == pytest.approx(0.5575, abs=5e-5)
    np.testing.assert_allclose(state["R"], rot_y(d(30)) @ rot_z(d(45)), atol=1e-12)
    np.testing.assert_allclose(state["R_rev"], rot_z(d(45)) @ rot_y(d(30)), atol=1e-12)
    # φ about y_0, then θ about the fixed z_0 == θ about z_0, then φ about the current y_1
    phi, theta = 25.0, -65.0
    s.set(axis1="y", angle1=phi, axis2="z", angle2=theta, about2="fixed")
    fixed = np.array(s.state()["R"])
    s.set(axis1="z", angle1=theta, axis2="y", angle2=phi, about2="current")
    np.testing.assert_allclose(s.state()["R"], fixed, atol=1e-12)
    np.testing.assert_allclose(fixed, rot_z(d(theta)) @ rot_y(d(phi)), atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(p=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
       P=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
       a=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3), n=st.integers(1, 5))
def test_the_inverse_is_the_seeds_and_vectors_map_by_their_4th_component(p, P, a, n):
    SESSION.set(steps=n, px=p[0], py=p[1], pz=p[2], Px=P[0], Py=P[1], Pz=P[2],
                ax=a[0], ay=a[1], az=a[2], **{f"axis{k}": "xyzxy"[k - 1] for k in range(1, n + 1)})
    state = SESSION.state()
    T, T_inv, R = (np.array(state[k]) for k in ("T", "T_inv", "R"))
    np.testing.assert_allclose(T_inv, np.linalg.inv(T), atol=1e-12)
    np.testing.assert_allclose(T @ T_inv, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(T_inv[:3, :3], R.T, atol=1e-15)
    np.testing.assert_allclose(T_inv[:3, 3], -R.T @ p, atol=1e-12)
    np.testing.assert_allclose(state["P0"], R @ P + np.array(p), atol=1e-12)   # (2.7)
    np.testing.assert_allclose(state["a0"], R @ a, atol=1e-12)                 # (2.6)
    frames, Pa = np.array(state["frames"]), np.array(state["Pa"])
    assert frames.shape == (n + 1, 4, 4) and Pa.shape == (n + 1, 8)
    for F, row in zip(frames, Pa, strict=True):
        np.testing.assert_allclose(F @ row[:4], [*state["P0"], 1.0], atol=1e-12)
        np.testing.assert_allclose(F @ row[4:], [*state["a0"], 0.0], atol=1e-12)
        # a free vector's coordinates depend on the orientation of the frame only
        np.testing.assert_allclose(row[4:7], F[:3, :3].T @ state["a0"], atol=1e-12)


def test_a_pure_translation_moves_the_point_but_not_the_free_vector():
    state = preset("free vs position vector").state()
    p, P, a = np.array([0.4, 0.2, 0.3]), np.array([0.1, 0.0, 0.0]), np.array([0.0, 0.2, 0.0])
    np.testing.assert_array_equal(state["T"], [[1, 0, 0, 0.4], [0, 1, 0, 0.2], [0, 0, 1, 0.3],
                                               [0, 0, 0, 1]])
    np.testing.assert_allclose(state["a0"], a, atol=1e-15)
    np.testing.assert_allclose(state["P0"], P + p, atol=1e-15)
    Pa = np.array(state["Pa"])
    np.testing.assert_allclose(Pa[:, 4:], [[*a, 0.0]] * 2, atol=1e-15)   # same in K_0 and K_1
    np.testing.assert_allclose(Pa[0, :4], [*(P + p), 1.0], atol=1e-15)
    np.testing.assert_allclose(Pa[1, :4], [*P, 1.0], atol=1e-15)


def test_frames_compound_by_products_of_homogeneous_matrices():
    s = preset("seed 000 Fig. 2.5 compound")
    state = s.state()
    F, T = np.array(state["frames"]), np.array(state["T"])
    np.testing.assert_allclose(F[0], np.eye(4), atol=1e-15)
    np.testing.assert_allclose(F[-1], T, atol=1e-15)
    rel = [np.linalg.inv(F[k - 1]) @ F[k] for k in range(1, len(F))]
    np.testing.assert_allclose(np.linalg.multi_dot(rel), T, atol=1e-12)       # (2.10b)
    np.testing.assert_allclose(F[2] @ np.array(state["T_last"]), T, atol=1e-12)  # (2.9)
    np.testing.assert_allclose(rel[1] @ rel[2], np.linalg.inv(F[1]) @ T, atol=1e-12)
    for k, Fk in enumerate(F):  # K_k at k/n of o_n, turned by the first k steps
        np.testing.assert_allclose(Fk[:3, 3], k / 3 * np.array([0.6, 0.2, 0.3]), atol=1e-15)
        np.testing.assert_allclose(Fk[:3, :3], turned_body(page_steps(s.params)[:k]), atol=1e-12)


def rotation_rate(steps: list[tuple[str, float, str]], rate: float) -> np.ndarray:
    """Ṙ of the turned body with every angle moving at ``rate``: five-point difference."""
    h = 1e-3

    def at(dt):
        return turned_body([(ax, a + rate * dt, ab) for ax, a, ab in steps])
    return (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h)


@settings(max_examples=30, deadline=None)
@given(steps=st.lists(step, min_size=1, max_size=5), rate=st.floats(-90.0, 90.0))
def test_omega_from_the_spin_matrix_is_the_sum_of_relative_angular_velocities(steps, rate):
    values = {"steps": len(steps), "rate": round(rate, 1)}
    for k, (axis, angle, about) in enumerate(steps, 1):
        values.update({f"axis{k}": axis, f"angle{k}": angle, f"about{k}": about})
    SESSION.set(**values)
    state = SESSION.state()
    sequence = page_steps(SESSION.params)
    R_dot = rotation_rate(sequence, d(values["rate"]))
    omega = vee(R_dot @ turned_body(sequence).T)
    np.testing.assert_allclose(state["omega"], omega, atol=1e-7)
    np.testing.assert_allclose(state["omega_sum"], omega, atol=1e-7)
    S = np.array(state["S"])
    assert np.abs(S + S.T).max() < 1e-9


def test_animated_turns_add_relative_rates_and_the_history_moves_accordingly():
    s = preset("angular velocity of five turns")
    s.run(1.0)
    state, rate = s.state(), d(30.0)
    sequence = page_steps(s.params, advance=rate * state["t"])
    omega = vee(rotation_rate(sequence, rate) @ turned_body(sequence).T)
    np.testing.assert_allclose(state["omega"], omega, atol=1e-7)
    np.testing.assert_allclose(state["omega_sum"], omega, atol=1e-12)
    # R_0_{k-1} is the product LEFT of factor k, not the orientation after k-1 steps
    after = [turned_body(sequence[:k]) for k in range(5)]
    naive = sum(after[k] @ E[ax] * rate for k, (ax, _, _) in enumerate(sequence))
    assert np.abs(naive - omega).max() > 0.1
    h = s.history_arrays(["q", "R", "omega"])
    t, q = h["t"], h["q"]
    np.testing.assert_allclose(np.unwrap(q, axis=0) - np.unwrap(q, axis=0)[0],
                               np.outer(t, np.full(5, rate)), atol=1e-12)
    dt = t[2:] - t[:-2]
    R_dot = (h["R"][2:] - h["R"][:-2]) / dt[:, None, None]
    omega_fd = np.array([vee(Rd @ R.T) for Rd, R in zip(R_dot, h["R"][1:-1], strict=True)])
    np.testing.assert_allclose(omega_fd, h["omega"][1:-1], atol=5e-3)  # 20 ms samples


def test_the_unused_steps_are_hidden_and_refused_until_n_uses_them():
    s = Session.open("frames")
    names = [p.name for p in s.spec.params]
    assert "angle2" in names and "angle3" not in names and "about5" not in names
    with pytest.raises(ParamError, match="angle4.*no effect"):
        s.set(angle4=5.0)
    s.set(steps=4, angle4=5.0)
    assert s.params["angle4"] == 5.0 and "axis5" not in s.params
    assert len(s.state()["q"]) == 4 and np.shape(s.state()["frames"]) == (5, 4, 4)
    assert s.spec.param("angle4").label == "β" and lab_spec("frames").param("angle5").label == "δ"


def test_the_scene_draws_the_steps_the_body_and_both_kinds_of_vector():
    s = preset("five rotations")
    s.set(rate=20.0)
    s.run(0.3)
    state, poses = s.state(), s.scene_poses()
    _, nodes = s.scene_nodes()
    colour = {n.name: n.color for n in nodes}
    assert [colour[f"axis{k}"] for k in range(1, 6)] == [CURRENT, CURRENT, FIXED, CURRENT, FIXED]
    F = np.array(state["frames"])
    for k in range(5):  # step k+1 turns K_k about its axis, drawn at K_k's origin
        axis = poses[f"axis{k + 1}"][:3, 2] / np.linalg.norm(poses[f"axis{k + 1}"][:3, 2])
        np.testing.assert_allclose(axis, state["axes"][k], atol=1e-12)
        np.testing.assert_allclose(poses[f"axis{k + 1}"][:3, 3], F[k][:3, 3], atol=1e-15)
    for k in range(6):
        np.testing.assert_allclose(poses[f"K{k}"], F[k], atol=1e-15)
    np.testing.assert_allclose(poses["body"], state["T"], atol=1e-15)
    np.testing.assert_allclose(poses["P"][:3, 3], state["P0"], atol=1e-15)
    for tail, name in ((np.array(state["T"])[:3, 3], "a_at_o"), (state["P0"], "a_at_P")):
        np.testing.assert_allclose(poses[name][:3, 3], tail, atol=1e-15)
        np.testing.assert_allclose(poses[name][:3, 2], state["a0"], atol=1e-15)
    np.testing.assert_allclose(poses["u_P"][:3, 3], 0.0)
    np.testing.assert_allclose(poses["u_P"][:3, 2], state["P0"], atol=1e-15)
    np.testing.assert_allclose(poses["omega"][:3, 2], 0.1 * np.array(state["omega"]), atol=1e-12)
    assert s.scene_data()["formula"] == state["formula"]
    v0 = s.scene_version
    s.set(about2="fixed")  # a current axis becomes a fixed one: new colours
    assert s.scene_version > v0 and {n.name: n.color for n in s.scene_nodes()[1]}["axis2"] == FIXED


def test_a_still_page_costs_no_integration_and_an_animated_one_advances_exactly():
    s = Session.open("frames", steps=3)
    s.run(2.0)
    h = s.history_arrays(["q"])
    assert np.ptp(h["q"], axis=0).max() == 0.0 and h["t"][-1] == pytest.approx(2.0)
    s.set(rate=-45.0)
    s.run(1.0)
    assert s.state()["t"] == pytest.approx(3.0)
    np.testing.assert_allclose(s.state()["q"], np.radians([30.0 - 45.0, 45.0 - 45.0, 60.0 - 45.0]),
                               atol=1e-12)


def test_docstring_examples():
    assert doctest.testmod(app.lab.frames_runtime).failed == 0
