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


def test_the_energy_signal_is_the_plants_energy():
    s = Session.open("flexible-joint", controller="link-PD", Kp=15.0)
    s.run(1.3)
    assert s.state()["energy"] == pytest.approx(s._runtime.plant.energy(), rel=1e-12)
