"""mrac lab: seed 000 §5.3's claims measured on the simulated arm.

The reference is the lab's own reference model response q_R (5.23) and the
TRUE inertia M*_ii of the plant (payload included), computed from the plant's
robot model, not from the controller.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.session import Session, lab_spec


def swing_errors(adapt: bool) -> tuple[np.ndarray, np.ndarray]:
    """(rms eps per joint after the first 2 s, M*_11 over the run) of the default swing."""
    s = Session.open("mrac", robot="articulated-6r", motion="swing", payload=5.0, adapt=adapt)
    s.run(6.0)
    assert not s.paused
    h = s.history(["eps", "M_star", "K_P"])
    t, eps = np.array(h["t"]), np.array(h["eps"])
    return np.sqrt((eps[t > 2.0] ** 2).mean(axis=0)), np.array(h["M_star"])[:, 0]


def test_adaptation_shrinks_the_error_while_the_inertia_changes():
    adaptive, M11 = swing_errors(adapt=True)
    frozen, M11_frozen = swing_errors(adapt=False)
    # the motion really moves M*_11 a lot: folded arm vs stretched arm with the load
    assert M11.max() / M11.min() > 1.6
    np.testing.assert_allclose(M11, M11_frozen, rtol=0.05)  # same motion either way
    assert frozen[0] > 3.0 * adaptive[0], (frozen, adaptive)
    assert np.all(frozen[:3] > 2.0 * adaptive[:3])


def test_frozen_gains_stay_put_and_adapted_gains_move():
    frozen = Session.open("mrac", adapt=False)
    frozen.run(2.0)
    adapted = Session.open("mrac", adapt=True)
    adapted.run(2.0)
    K_frozen = np.array(frozen.history(["K_P"])["K_P"])
    K = np.array(adapted.history(["K_P"])["K_P"])
    np.testing.assert_array_equal(K_frozen, K_frozen[:1].repeat(len(K_frozen), axis=0))
    np.testing.assert_allclose(K[0], K_frozen[0])  # same start gains M*_ii / a
    assert np.all(np.ptp(K[:, :3], axis=0) > 0.1 * K[0, :3])


def step_shapes(s: Session, joint: int, starts: list[float], period: float) -> list[tuple]:
    """Per step window, with eps taken relative to where it settles (its value at the end
    of the window: a geared arm keeps a small steady error): (first peak, opposite-sign
    peak / first peak, peak-to-peak of the last 0.5 s / first peak)."""
    h = s.history(["eps"])
    t, e = np.array(h["t"]), np.array(h["eps"])[:, joint]
    out = []
    for ts in starts:
        inside = (t >= ts) & (t < ts + period)
        x = e[inside] - e[inside][-1]
        k = int(np.argmax(np.abs(x)))
        p1 = x[k]
        tail = x[t[inside] > ts + period - 0.5]
        out.append((p1, float(np.max(-np.sign(p1) * x[k:]) / abs(p1)), np.ptp(tail) / abs(p1)))
    return out


@pytest.mark.parametrize("preset,joints", [
    ("direct drive: drop the load, watch it ring", (0, 1)),
    ("drop the load, watch it ring", (1,)),
])
def test_load_drop_makes_the_response_ring_then_it_recovers(preset, joints):
    """Seed 000 §5.3: "if the load is dropped then weakly damped oscillations appear".

    planar-2r (direct drive, M*_22 changes 5x with its 1 kg load) and articulated-6r
    (20 kg; the RV6 gears shrink the load's share of M*, most where the arm is
    stretched): gravity of the arm compensated, steps of 20° every 3 s from the stretched
    arm; the load falls at t = 4.5 s, between two steps. Before the drop a step gives an
    error that swings back little; after it the gains adapted to the heavy arm make the
    light arm ring: the next step swings back at least twice as far (relative to its
    peak) and by 40 % or more, and the oscillation still dies out within each step (no
    divergence). The swing is visible on the page's ε plot: that joint's series is
    there, in degrees, and the swing back is at least a few tenths of a degree."""
    period = 3.0
    s = Session.open("mrac")
    s.preset(preset)
    M_loaded = s.state()["M_star"]
    s.run(4.5)
    M_before = np.array(s.state()["M_star"])
    s.act("drop_load")
    assert (np.array(s.state()["M_star"]) / M_before).min() < 0.6  # the arm got much lighter
    s.run(7.5)
    assert not s.paused
    plot = next(p for p in s.spec.plots if p.id == "eps")
    for joint in joints:
        before, after, later = step_shapes(s, joint, [3.0, 6.0, 9.0], period)
        assert after[1] > max(0.4, 2.0 * before[1])           # rings after the drop
        assert all(x[2] < 0.1 for x in (before, after, later))  # and dies out in each step
        assert joint in [x.index for x in plot.series] and plot.unit == "deg"
        assert math.degrees(after[1] * abs(after[0])) > 0.3
    assert any(e["kind"] == "info" and "dropped" in e["message"] for e in s.events())
    s.reset()
    assert s.state()["t"] == 0.0
    assert s.state()["M_star"] == pytest.approx(M_loaded)  # reset brings the load back


# -- the §5 gaps: β/b, RMS(ε) with a frozen shadow, fast swing, a and b ----------------------

def test_beta_ratio_is_the_second_relation_of_5_25():
    """β(t) = (K_V + F_D*)/K_P ≈ b = 2 d T (seed 000 (5.25)), from the recorded gains and the
    model's F_D* (app.control.model); the start gains K_V0 = b K_P0 - F_D* meet it exactly,
    so with the gains frozen β/b stays 1; the adaptation moves it. (The reset takes the
    start gains for the T, d set: a session opens with the defaults' gains.)"""
    from app.control.model import RobotModel
    from app.robots import load

    F_D = RobotModel(load("articulated-6r")).friction_diag
    for adapt in (False, True):
        s = Session.open("mrac", adapt=adapt, T=0.12, d=0.9)
        s.reset()
        s.run(2.0)
        h = s.history_arrays(["K_P", "K_V", "beta_ratio", "ab"])
        b = 2 * 0.9 * 0.12
        expected = (h["K_V"] + F_D) / (h["K_P"] * b)
        np.testing.assert_allclose(h["beta_ratio"], expected, rtol=1e-12)
        np.testing.assert_allclose(h["ab"][-1], [[0.12**2, b]], rtol=1e-12)
        if adapt:
            assert np.ptp(h["beta_ratio"][:, :3], axis=0).min() > 0.05
        else:
            np.testing.assert_allclose(h["beta_ratio"], 1.0, rtol=1e-12)
    plots = {p.id for p in s.spec.plots}
    assert {"alpha_ratio", "beta_ratio"} <= plots
    assert [p.signal for p in s.spec.panels] == ["ab"]


def test_the_rms_signal_is_the_rms_of_eps_over_the_last_two_seconds():
    """RunningRMS per record (app.lab.shadow) against the batch windowed RMS of the recorded ε
    (app.control.analysis.windowed_rms, a cumulative-sum form)."""
    from app.control.analysis import windowed_rms

    s = Session.open("mrac")
    s.run(5.0)
    h = s.history_arrays(["eps", "rms"])
    np.testing.assert_allclose(h["rms"], windowed_rms(h["t"], h["eps"], 2.0), rtol=1e-9,
                               atol=1e-15)


def rms_now(**params) -> tuple[np.ndarray, np.ndarray, Session]:
    """(rms, rms_frozen) after 8 s of the swing with the frozen shadow on."""
    s = Session.open("mrac", **{"shadow": True, **params})
    s.run(8.0)
    assert not s.paused
    st = s.state()
    return np.array(st["rms"]), np.array(st["rms_frozen"]), s


def test_the_frozen_shadow_is_the_frozen_gain_loop_run_in_step_and_several_times_worse():
    """The twin is the same plant under the same MRAC with adapt off, gains at their start
    values: its ε equals a separate frozen session's, sample by sample, and the adapted
    loop's own run is untouched by it. Over the last 2 s of the default swing its RMS(ε) is
    several times the adapted one: from t = 3 s to 8 s between 3.9 and 7.0 times on joint 1,
    4.7-12 on joint 2, 3.0-13 on joint 3 (5.3, 10.5, 3.3 at t = 8 s; the window alternates
    between the moves out and back)."""
    from app.control.analysis import windowed_rms

    rms, frozen, s = rms_now()
    alone = Session.open("mrac", adapt=False)
    alone.run(8.0)
    h = alone.history_arrays(["eps"])
    np.testing.assert_allclose(frozen, windowed_rms(h["t"], h["eps"], 2.0)[-1], rtol=1e-9)
    adapted = Session.open("mrac")
    adapted.run(8.0)
    np.testing.assert_allclose(s.history_arrays(["eps"])["eps"],
                               adapted.history_arrays(["eps"])["eps"], rtol=0, atol=0)
    ratio = np.array(s.state()["rms_ratio"])
    np.testing.assert_allclose(ratio, frozen / rms, rtol=1e-12)
    assert ratio[:3] == pytest.approx([5.3, 10.5, 3.3], rel=0.05)
    h = s.history_arrays(["rms_ratio"])
    later = h["rms_ratio"][h["t"] > 3.0]
    assert later[:, :3].min() > 2.9 and later[:, 0].min() > 3.8
    assert {"rms", "rms_ratio"} <= {p.id for p in s.spec.plots}


def test_without_the_shadow_its_signals_are_neither_recorded_nor_shown():
    s = Session.open("mrac")
    s.run(0.5)
    plot = next(p for p in s.spec.plots if p.id == "rms")
    assert {x.signal for x in plot.series} == {"rms"}
    assert "rms_ratio" not in {p.id for p in s.spec.plots}
    names = {x.name for x in s.spec.signals}
    assert "rms" in names and not {"rms_frozen", "rms_ratio"} & names
    assert not {"rms_frozen", "rms_ratio"} & (set(s.state()) | set(s.history_arrays()))
    s.set(shadow=True)
    assert {"rms_frozen", "rms_ratio"} <= {x.name for x in s.spec.signals} & set(s.state())


def test_the_shadow_follows_a_load_drop_a_gain_change_and_a_reset():
    s = Session.open("mrac", shadow=True)
    s.run(1.0)
    rt = s._runtime
    s.act("drop_load")
    assert rt.twin.plant.payload_mass == 0.0 == rt.plant.payload_mass
    s.set(T=0.15)
    assert rt.twin.controller.a[0] == pytest.approx(0.15**2)
    assert not rt.twin.controller.adapt
    s.run(0.5)
    assert abs(rt.twin.plant.t - rt.plant.t) <= 0.004 + 1e-9
    s.reset()
    assert rt.twin.plant.t == 0.0 and rt.twin.plant.payload_mass == 5.0


def test_a_fast_swing_with_slow_adaptation_gains_little_over_the_frozen_gains():
    """Seed 000 §5.3: the scheme assumes "M*(t) varies slowly compared with the other time
    constants". The preset swings four times as fast (P = 0.5 s) with γ_P = 1, γ_V = 0.1:
    K_P cannot follow M*_11 (its swing within the last 2 s is under a third of M*_11's,
    relative to their means) and the frozen twin's RMS(ε) is only 1.2-2.2 times the adapted
    one (measured at t = 8 s: 2.16, 1.75, 1.18 on joints 1-3), against 3 to 10 in the
    default swing. (LABS.md expected "no better"; it is somewhat better: the slow adaptation
    still corrects the mean gain, not the swing.)"""
    values = dict(lab_spec("mrac").preset("fast swing, slow adaptation").values)
    rms, frozen, s = rms_now(**values)
    ratio = frozen / rms
    assert ratio[:3] == pytest.approx([2.16, 1.75, 1.18], rel=0.05)
    h = s.history_arrays(["K_P", "M_star"])
    late = h["t"] > 6.0
    def swing(x): return np.ptp(x[late, 0]) / x[late, 0].mean()
    assert swing(h["K_P"]) < swing(h["M_star"]) / 3
