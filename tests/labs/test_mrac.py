"""mrac lab: seed 000 §5.3's claims measured on the simulated arm.

The reference is the lab's own reference model response q_R (5.23) and the
TRUE inertia M*_ii of the plant (payload included), computed from the plant's
robot model, not from the controller.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.session import Session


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
