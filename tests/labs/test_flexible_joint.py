"""flexible-joint lab: seed 001 §7.7 and §8.3.3's claims measured on the MuJoCo plant.

Stability is judged from the simulated response itself (the envelope of the
error grows or decays); the decay rate of the linearised loop is measured from
the sampled error by Prony's method (a linear-prediction fit of sum c_i e^(p_i t)),
independently of the controller's pole formulas.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from app.lab.flexible_runtime import SWEEP_POINTS
from app.session import Session, lab_spec

SPEC = lab_spec("flexible-joint")
KP = SPEC.param("Kp")
KD = SPEC.param("Kd")


def envelope_ratio(s: Session, early: tuple[float, float], late: tuple[float, float]) -> float:
    """max |q1 - q_d| in the late window / in the early window (< 1: decaying)."""
    h = s.history(["q1", "q_d"])
    t, e = np.array(h["t"]), np.abs(np.array(h["q1"]) - np.array(h["q_d"]))
    def peak(w): return e[(t >= w[0]) & (t < w[1])].max()
    return peak(late) / peak(early)


@pytest.mark.parametrize("Kp,Kd", itertools.product((KP.min, KP.max), (KD.min, KD.max)))
def test_motor_pd_is_stable_over_the_whole_gain_range(Kp, Kd):
    s = Session.open("flexible-joint", controller="motor-PD", Kp=Kp, Kd=Kd, period=20.0)
    s.run(6.0)
    assert not s.paused
    slowest = max(p[0] for p in s.state()["poles"])
    assert slowest < 0.0
    # the error envelope decays (as slowly as the least damped pole says, at K_D = 0)
    assert envelope_ratio(s, (0.0, 2.0), (4.0, 6.0)) < min(0.99, 2.0 * math.exp(4.0 * slowest))


def test_motor_pd_poles_stay_left_for_every_slider_gain_and_stiffness():
    s = Session.open("flexible-joint", controller="motor-PD")
    for k in (SPEC.param("k").min, 20.0, SPEC.param("k").max):
        for Kp in np.linspace(KP.min, KP.max, 7):
            for Kd in np.linspace(KD.min, KD.max, 5):
                s.set(k=k, Kp=float(Kp), Kd=float(Kd))
                assert max(p[0] for p in s.state()["poles"]) < 0.0, (k, Kp, Kd)


@pytest.mark.parametrize("k", [10.0, 20.0, 40.0])
def test_link_pd_goes_unstable_when_the_gain_passes_the_stiffness(k):
    """Seed 001 §7.7: with motor friction and K_D = 0 the threshold is K_P = k."""
    ratios = {}
    for factor in (0.9, 1.1):
        s = Session.open("flexible-joint", controller="link-PD", k=k, Kp=factor * k, Kd=0.0,
                         B_m=0.5, B_l=0.0, period=20.0)
        s.run(4.0)
        ratios[factor] = np.inf if s.paused else envelope_ratio(s, (1.0, 2.0), (3.0, 4.0))
    assert ratios[0.9] < 0.8
    assert ratios[1.1] > 1.5  # growing, or paused by the guard (spring wound past 180°)
    assert s.state()["link_pd_limit"] == pytest.approx(k)


def test_unstable_link_pd_pauses_its_session_with_an_event():
    s = Session.open("flexible-joint", **SPEC.preset("link-PD above k (unstable)").values)
    s.run(20.0)
    assert s.paused
    assert [e for e in s.events() if e["kind"] == "diverged"]
    s.reset()
    s.set(controller="motor-PD")
    s.run(2.0)
    assert not s.paused


def prony(t: np.ndarray, e: np.ndarray, m: int = 4) -> np.ndarray:
    """Poles p_i [1/s] of e(t) = sum c_i exp(p_i t) from uniform samples (Prony)."""
    h = t[1] - t[0]
    A = np.column_stack([e[m - 1 - j:len(e) - 1 - j] for j in range(m)])
    a = np.linalg.lstsq(A, -e[m:], rcond=None)[0]
    return np.log(np.roots(np.r_[1.0, a]).astype(complex)) / h


@pytest.mark.parametrize("poles", [(-4.0, -8.0, -12.0, -16.0), (-3.0, -5.0, -7.0, -9.0),
                                   (-2.0, -6.0, -10.0, -14.0)])
def test_feedback_linearization_decays_at_the_chosen_rate(poles):
    s = Session.open("flexible-joint", controller="FL", B_m=0.0, B_l=0.0, period=20.0,
                     **{f"p{i + 1}": p for i, p in enumerate(poles)})
    s.run(2.0)
    h = s.history(["q1", "q_d"])
    t, e = np.array(h["t"]), np.array(h["q_d"]) - np.array(h["q1"])
    keep = t > 0.02
    measured = prony(t[keep], e[keep])
    assert np.all(measured.real < 0.0)
    slowest = measured[np.argmax(measured.real)]
    assert abs(slowest.imag) < 1e-6
    assert slowest.real == pytest.approx(max(poles), rel=0.05)


def test_root_locus_and_scene():
    s = Session.open("flexible-joint", controller="link-PD", Kd=0.0)
    st = s.state()
    locus, gains = np.array(st["locus"]), np.array(st["locus_Kp"])
    assert locus.shape == (len(gains), 4, 2)
    unstable = locus[:, :, 0].max(axis=1) > 0
    assert not unstable[0] and unstable[-1]  # the locus crosses into the right half plane
    poses = s.scene_poses()
    q1, q2 = st["q1"], st["q2"]
    s.set(controller="motor-PD")
    s.run(1.0)
    st = s.state()
    R_link, R_rotor = s.scene_poses()["link"][:3, :3], s.scene_poses()["rotor"][:3, :3]
    twist = math.acos(np.clip((np.trace(R_link.T @ R_rotor) - 1) / 2, -1, 1))
    assert twist > 0 and abs(st["q2"] - st["q1"]) > 1e-3
    assert set(poses) == {n.name for n in s.scene_nodes()[1]} and (q1, q2) == (0.0, 0.0)


def test_the_root_locus_is_an_xy_plot_of_continuous_branches_through_the_current_poles():
    """Seed 001 §7.7: link-PD with K_D = 0 crosses the imaginary axis at K_P = k; the page's
    XY plot draws the branches of `locus` (each continuous in K_P: the poles at every
    gain are the roots of the characteristic polynomial linearised at the set point, in
    branch order) and marks the poles of the moment, which lie on the locus when K_P is
    one of its gains."""
    s = Session.open("flexible-joint", controller="link-PD")
    plot = next(p for p in s.spec.plots if p.id == "locus")
    st = s.state()
    locus, gains = np.array(st["locus"]), np.array(st["locus_Kp"])
    lines = [x for x in plot.series if x.kind == "line"]
    marks = [x for x in plot.series if x.kind == "marker"]
    assert len(lines) == 4 == len(marks) and plot.equal
    for x in lines:  # each branch moves little from one gain to the next
        re, im = x.x.take(locus), x.y.take(locus)
        assert re.shape == gains.shape and np.max(np.hypot(np.diff(re), np.diff(im))) < 2.0
    P = s.params  # §7.7: p_l(s) p_m(s) - k^2 + k K_P, p_l with gravity's Mgl cos q_d
    p_l = [P["I"], P["B_l"], P["k"] + P["Mgl"] * math.cos(st["q_d"])]
    p_m = [P["J"], P["B_m"], P["k"]]
    for j in range(0, len(gains), 7):
        poly = np.polymul(p_l, p_m) + np.r_[0, 0, 0, 0, P["k"] * gains[j] - P["k"] ** 2]
        got = np.sort_complex(locus[j, :, 0] + 1j * locus[j, :, 1])
        np.testing.assert_allclose(got, np.sort_complex(np.roots(poly)), atol=1e-6)
    crossing = gains[np.argmax(locus[:, :, 0].max(axis=1) > 0)]
    assert gains[np.searchsorted(gains, 20.0) - 1] < 20.0 <= crossing <= 20.0 + np.diff(gains)[0]
    s.set(Kp=float(gains[3]))
    poles = np.array(s.state()["poles"])
    on_locus = locus[3, :, 0] + 1j * locus[3, :, 1]
    for b, x in enumerate(marks):
        z = x.x.take(poles)[0] + 1j * x.y.take(poles)[0]
        assert np.min(np.abs(on_locus - z)) < 1e-9, b


def test_switching_to_link_pd_brings_a_stable_gain_and_back_again():
    s = Session.open("flexible-joint", period=20.0)
    assert s.params["Kp"] == 30.0 > s.params["k"]  # the motor-PD default is above k
    s.set(controller="link-PD")
    assert s.params["Kp"] == 10.0 < s.params["k"] and s.params["Kd"] == 0.0
    s.run(20.0)
    assert not s.paused
    assert envelope_ratio(s, (1.0, 3.0), (15.0, 17.0)) < 0.8  # rings down
    s.set(controller="motor-PD")
    assert (s.params["Kp"], s.params["Kd"]) == (30.0, 1.0)
    s.set(controller="link-PD", Kp=15.0)  # a value named in the change wins
    assert s.params["Kp"] == 15.0


def test_the_page_states_the_geared_link_its_reflection_and_its_rigid_limit():
    """LABS.md §5 flexible-joint item 4: seed 001 §5.2's gear ratio r enters by the
    reflection θ_m ← θ_m/r, J_m ← r² J_m, and k → ∞ gives the rigid (r²J_m + J_l) θ'' +
    Mgl sin θ = r u (the limit itself: tests/control/test_flexible_transmission.py)."""
    text = " ".join(SPEC.text.split())
    for piece in (r"\theta_m \leftarrow \theta_m/r", r"J_m \leftarrow r^2 J_m = J",
                  r"k \to \infty", r"(r^2J_m + J_l)\ddot\theta + Mgl\sin\theta = r\,u"):
        assert piece in text, piece
    assert "§5.2" in SPEC.section


def test_the_energy_signal_is_the_plants_energy():
    s = Session.open("flexible-joint", controller="link-PD", Kp=15.0)
    s.run(1.3)
    assert s.state()["energy"] == pytest.approx(s._runtime.plant.energy(), rel=1e-12)
# -- the §5 gaps: §7.7 transfer functions and a sine sweep, §8.1-8.3 displayed, the scene ------

def test_the_transfer_functions_and_the_live_resonance_and_antiresonance():
    """Seed 001 §7.7, Mgl = 0, no friction: ω_r = sqrt(k (J + I)/(J I)) = 17.9 rad/s and
    ω_a = sqrt(k/I) = 10.9 rad/s at the defaults (LABS.md's (computed) numbers), live as k
    changes; the Bode curves are 20 log10 |k/(p_l p_m - k^2)| and |p_l/(p_l p_m - k^2)| with
    p_l = I s^2 + B_l s + k, p_m = J s^2 + B_m s + k (written out here)."""
    s = Session.open("flexible-joint", **SPEC.preset("sine sweep: no gravity, no friction").values)
    P, st = s.params, s.state()
    k, J, I = P["k"], P["J"], P["I"]
    assert st["omega_r"] == pytest.approx(math.sqrt(k * (J + I) / (J * I)), rel=1e-12)
    assert st["omega_a"] == pytest.approx(math.sqrt(k / I), rel=1e-12)
    assert round(st["omega_r"], 1) == 17.9 and round(st["omega_a"], 1) == 10.9
    s.set(k=40.0, B_m=0.3, B_l=0.1)
    st = s.state()
    assert st["omega_r"] == pytest.approx(math.sqrt(40.0 * (J + I) / (J * I)), rel=1e-12)
    w = np.array(st["bode_omega"])
    sj = 1j * w
    p_l, p_m = I * sj**2 + 0.1 * sj + 40.0, J * sj**2 + 0.3 * sj + 40.0
    den = p_l * p_m - 40.0**2
    np.testing.assert_allclose(st["bode_link_db"], 20 * np.log10(np.abs(40.0 / den)), atol=1e-9)
    np.testing.assert_allclose(st["bode_motor_db"], 20 * np.log10(np.abs(p_l / den)), atol=1e-9)
    assert w.min() < st["omega_a"] < st["omega_r"] < w.max()


def sweep(s: Session) -> dict:
    """Press "Sine sweep" and keep the session running until it is done (one batch of the
    sweep per run call: bounded, at most SWEEP_POINTS + 2 calls)."""
    s.act("sweep")
    for _ in range(SWEEP_POINTS + 2):
        st = s.run(0.02)
        if st["sweep_progress"] == 1.0:
            return st
    raise AssertionError("the sweep did not finish")


def test_a_sine_sweep_of_the_mujoco_plant_finds_both_within_2_percent():
    """Seed 001 §7.7 (LABS.md §5 flexible-joint item 2): with Mgl = 0 and no friction the
    sweep (open-loop sines on a copy of the MuJoCo plant, off the real-time loop) finds the
    resonance of Θ_l/U and the antiresonance of Θ_m/U within 2 % of the closed forms
    (measured: 0.11 % and 0.25 %), its points lie on the model's curves away from them, and
    the lab's own loop runs on undisturbed meanwhile."""
    values = SPEC.preset("sine sweep: no gravity, no friction").values
    s = Session.open("flexible-joint", **values)
    st = sweep(s)
    P = s.params
    w_r = math.sqrt(P["k"] * (P["J"] + P["I"]) / (P["J"] * P["I"]))
    w_a = math.sqrt(P["k"] / P["I"])
    assert st["sweep_resonance"] == pytest.approx(w_r, rel=0.02)
    assert st["sweep_antiresonance"] == pytest.approx(w_a, rel=0.02)
    w = np.array([x for x in st["sweep_omega"] if x is not None])
    link = np.array(st["sweep_link_db"][:w.size], dtype=float)
    motor = np.array(st["sweep_motor_db"][:w.size], dtype=float)
    sj = 1j * w
    p_l, p_m = P["I"] * sj**2 + P["k"], P["J"] * sj**2 + P["k"]
    den = p_l * p_m - P["k"] ** 2
    away = (np.abs(w / w_r - 1) > 0.15) & (np.abs(w / w_a - 1) > 0.15)
    assert away.sum() > 20
    np.testing.assert_allclose(link[away], 20 * np.log10(np.abs(P["k"] / den[away])), atol=0.3)
    np.testing.assert_allclose(motor[away], 20 * np.log10(np.abs(p_l[away] / den[away])),
                               atol=0.3)
    assert [e for e in s.events() if "sine sweep done" in e["message"]]
    plain = Session.open("flexible-joint", **values)  # the same time without a sweep
    plain.run(st["t"])
    np.testing.assert_allclose(s.history_arrays(["q1"])["q1"],
                               plain.history_arrays(["q1"])["q1"], atol=1e-12)


def test_a_changed_plant_clears_the_sweep():
    s = Session.open("flexible-joint", Mgl=0.0, B_m=0.0)
    assert all(x is None for x in s.state()["sweep_omega"])  # NaN before the action
    sweep(s)
    s.set(k=30.0)
    st = s.state()
    assert st["sweep_progress"] == 0.0 and st["sweep_resonance"] is None
    assert [e for e in s.events() if "sweep cleared" in e["message"]]


def seed_fields(P: dict) -> np.ndarray:
    """[X1 X2 X3 X4] of seed 001 §8.3.3 Step 2 (B_l = B_m = 0), written out: X1 = (0, 0, 0,
    1/J), X2 = -(1/J)(0, 0, 1, 0), X3 = (1/J)(0, k/I, 0, -k/J), X4 = (-k/(J I), 0, k/J^2, 0)."""
    k, J, I = P["k"], P["J"], P["I"]
    return np.array([[0, 0, 0, 1 / J], [0, 0, -1 / J, 0], [0, k / (J * I), 0, -k / J**2],
                     [-k / (J * I), 0, k / J**2, 0]]).T


def test_the_frobenius_matrix_its_rank_and_involutivity_are_displayed():
    """§8.1-8.3: the panel's [X1 X2 X3 X4] is the seed's Step 2 (frictionless) and what the
    bracket recursion X_k+1 = [f, X_k] gives at a state of the run (finite differences,
    app.control.flexible_geometry); det = k^2/(J^4 I^2) (1.434e8 at the page's I = 0.167; the
    catalogue's I = 0.16687 gives 1.437e8), rank 4,
    and every bracket [X_i, X_j] of the recursion's fields vanishes (involutive)."""
    from app.control.flexible_geometry import ad_fields_numeric, field_brackets
    from app.lab.flexible_runtime import flexible_params

    s = Session.open("flexible-joint", controller="FL", B_m=0.0)
    s.run(0.3)
    st, P = s.state(), s.params
    X = np.array(st["ad_matrix"])
    np.testing.assert_allclose(X, seed_fields(P), rtol=1e-12, atol=1e-12)
    x = np.array([st["q"][0], st["qd"][0], st["q"][1], st["qd"][1]])
    p = flexible_params(P)
    np.testing.assert_allclose(ad_fields_numeric(p, x), X, rtol=1e-6, atol=1e-6 * np.abs(X).max())
    det, closed, rank, bracket = st["frobenius"][0]
    k, J, I = P["k"], P["J"], P["I"]
    assert det == pytest.approx(k**2 / (J**4 * I**2), rel=1e-9) == pytest.approx(closed)
    assert f"{closed:.4g}" == "1.434e+08" and rank == 4 and bracket == 0.0
    assert np.abs(field_brackets(p, x)).max() < 1e-6 * np.abs(X).max()
    assert [pl.signal for pl in s.spec.panels] == ["ad_matrix", "frobenius"]


@pytest.mark.parametrize("controller", ["FL", "motor-PD"])
def test_the_linearising_coordinates_obey_ydot4_equals_v(controller):
    """§8.3.3: y1 = q1, y3 = -(Mgl sin q1 + k (q1 - q2))/I (B_l = 0; from the recorded angles)
    and y4' = v, the input of the chain (the FL law's v; for a PD, (u - alpha)/beta): the
    numerical derivative of the recorded y4 (a five-point stencil) against the recorded v
    delayed by half a controller sample h/2 (the zero-order hold: the held u acts, on
    average, half a sample late), relative residual < 1e-3 (measured 9e-5 for FL); without
    the delay the residual is 1e-2 after the step."""
    s = Session.open("flexible-joint", controller=controller, B_m=0.0, period=4.0)
    s.run(3.9)
    h = s.history_arrays(["y", "v", "q1", "q2"])
    t, y, v, P = h["t"], h["y"], h["v"], s.params
    np.testing.assert_allclose(y[:, 0], h["q1"], atol=0)
    y3 = -(P["Mgl"] * np.sin(h["q1"]) + P["k"] * (h["q1"] - h["q2"])) / P["I"]
    np.testing.assert_allclose(y[:, 2], y3, rtol=1e-12, atol=1e-12 * np.abs(y3).max())
    dt, f = t[1] - t[0], y[:, 3]
    dy4 = (-f[4:] + 8 * f[3:-1] - 8 * f[1:-3] + f[:-4]) / (12 * dt)
    late = (v - 0.5e-3 * np.gradient(v, t))[2:-2]
    keep = t[2:-2] > 0.02  # the stencil reaches over the step at t = 0
    scale = np.abs(v[2:-2][keep]).max()
    assert np.abs(dy4 - late)[keep].max() < 1e-3 * scale
    if controller == "FL":
        assert np.abs(dy4 - v[2:-2])[keep].max() > 5e-3 * scale


def test_the_scene_has_a_spring_that_twists_with_q2_minus_q1_and_a_motor_housing():
    """A helix polyline from the link hub to the rotor (in K_0): its ends at the link angle
    q1 and the motor angle q2, its total winding 2π·turns + (q2 - q1) (unwrapped here); the
    motor housing and stand are meshes from assets/."""
    from pathlib import Path

    from app.lab.flexible_scene import TURNS
    from app.robots.visuals import mesh_path

    s = Session.open("flexible-joint", controller="link-PD", Kp=15.0)
    s.run(0.7)
    st, (_, nodes) = s.state(), s.scene_nodes()
    q1, q2 = st["q1"], st["q2"]
    assert abs(q2 - q1) > 0.05
    byname = {n.name: n for n in nodes}
    assert byname["spring"].kind == "polyline" and byname["spring"].dynamic
    P = np.asarray(s.scene_data()["spring"])
    phi = np.unwrap(np.arctan2(P[:, 1], P[:, 0]))
    assert phi[0] == pytest.approx(q1, abs=1e-9) and phi[-1] - phi[0] == pytest.approx(
        2 * np.pi * TURNS + q2 - q1, abs=1e-9)
    K0 = s.scene_poses()["spring"]
    link_dir = s.scene_poses()["K1"][:3, 3] - K0[:3, 3]
    end = K0[:3, :3] @ np.r_[P[0, :2], 0.0]
    assert np.dot(end, link_dir) / (np.linalg.norm(end) * np.linalg.norm(link_dir)) > 0.999
    for name in ("housing", "stand"):
        assert byname[name].kind == "mesh" and Path(mesh_path(byname[name].mesh)).is_file()
