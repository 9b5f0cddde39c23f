"""mrac lab: seed 000 §5.3's claims measured on the simulated arm.

The reference is the lab's own reference model response q_R (5.23) and the
TRUE inertia M*_ii of the plant (payload included), computed from the plant's
robot model, not from the controller.
"""

from __future__ import annotations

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
    """Per step window: (first peak of eps, opposite-sign peak / first peak, |eps| at the end)."""
    h = s.history(["eps"])
    t, e = np.array(h["t"]), np.array(h["eps"])[:, joint]
    out = []
    for ts in starts:
        x = e[(t >= ts) & (t < ts + period)]
        k = int(np.argmax(np.abs(x)))
        p1 = x[k]
        out.append((p1, float(np.max(-np.sign(p1) * x[k:]) / abs(p1)), abs(x[-1])))
    return out


def test_load_drop_makes_the_response_ring_then_it_recovers():
    """Seed 000 §5.3: "if the load is dropped then weakly damped oscillations appear".

    Direct-drive planar-2r (M*_22 changes 5x with a 1 kg load), gravity of the arm
    compensated, steps every 3 s; the load falls at t = 4.5 s, between two steps.
    Before the drop a step gives a one-sided error; after it the gains adapted to
    the heavy arm make the light arm ring (an opposite-sign swing), and the error
    still decays within each step (no divergence)."""
    period = 3.0
    s = Session.open("mrac", robot="planar-2r", payload=1.0, gravity=True, motion="steps",
                     period=period, amplitude=20.0)
    M_loaded = s.state()["M_star"]
    s.run(4.5)
    s.act("drop_load")
    s.run(7.5)
    assert not s.paused
    before, *after = step_shapes(s, 1, [3.0, 6.0, 9.0], period)
    assert before[1] < 0.1                       # no swing back before the drop
    assert all(a[1] > 0.3 for a in after)        # rings after it
    assert all(a[2] < 0.1 * abs(a[0]) for a in after)  # and recovers within each step
    assert any(e["kind"] == "info" and "dropped" in e["message"] for e in s.events())
    assert s.state()["M_star"][1] < 0.5 * M_loaded[1]
    s.reset()
    assert s.state()["t"] == 0.0
    assert s.state()["M_star"] == pytest.approx(M_loaded)  # reset brings the load back
