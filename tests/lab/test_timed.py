"""TimedKinematicRuntime against closed forms: q' = -K q gives q0 e^(-K t).

Runge-Kutta 4 is checked to its order (the global error falls 16x when the step
halves), explicit Euler to its own (2x); the recording, the fractional steps, the
divergence guard, the routes and the singular event against what they promise.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

import app.lab.timed
from app.lab.spec import LabSpec, Param, ParamError, Plot, SceneNode, Series, Signal
from app.lab.timed import TimedKinematicRuntime
from app.session import Session


class Decay(TimedKinematicRuntime):
    """q' = -K q (two joints), q(0) = q0; 'growth' flips the sign (a blow-up)."""

    singular_signal = "small"

    def initial(self, params):
        return np.array([params["q0"], -0.5 * params["q0"]])

    def rate(self, x, t):
        return (1.0 if self.params["growth"] else -1.0) * self.params["K"] * x

    def outputs(self, x, t):
        return {"q": x.copy(), "norm": float(np.linalg.norm(x)),
                "small": float(np.linalg.norm(x) < 0.05)}

    def scene_nodes(self):  # a trail of q and a label: both dynamic (geometry from scene_data)
        return [SceneNode("trail", "polyline", (0.005,)), SceneNode("norm", "label")]

    def scene_poses(self):
        return {"trail": np.eye(4), "norm": np.eye(4)}

    def scene_data(self):
        q = self.history_arrays(["q"])["q"]
        return {"trail": np.column_stack((q, np.zeros(len(q)))),
                "norm": f"|q| = {np.linalg.norm(self.x):.3f} rad"}


SPEC = LabSpec(
    "decay", "Decay", "", "", "", build=Decay,
    params=(Param("K", "K", "1/s", 0.1, 50.0, 0.1, 2.0, route="gains"),
            Param("q0", "q0", "rad", -2.0, 2.0, 0.1, 1.0, route="rebuild"),
            Param("growth", "growth", "", 0, 1, 1, False, kind="bool", route="gains")),
    signals=(Signal("q", "rad", (2,)), Signal("norm", "rad"), Signal("small", "")),
    plots=(Plot("q", "q", "rad", (Series("q", 0), Series("q", 1))),))


def make(dt: float = 1e-3, method: str = "rk4", **params) -> Decay:
    rt = type("D", (Decay,), {"dt": dt, "method": method})(
        {**SPEC.defaults(), **params}, record_period=max(dt, 0.004))
    return rt


def error_at(t_end: float, dt: float, method: str, K: float = 2.0) -> float:
    rt = make(dt, method, K=K)
    rt.run(t_end)
    return abs(rt.values()["q"][0] - math.exp(-K * t_end))


def test_rk4_follows_the_exponential_to_its_order():
    assert error_at(1.0, 1e-3, "rk4") < 1e-12
    coarse, fine = error_at(1.0, 0.02, "rk4", K=5.0), error_at(1.0, 0.01, "rk4", K=5.0)
    assert coarse / fine == pytest.approx(16.0, rel=0.05)  # 4th order
    # on a linear ODE one RK4 step multiplies by R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, z = -K h
    rt = make(0.05, "rk4", K=5.0)
    rt.run(1.0)
    z = -0.25
    R = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
    assert rt.values()["q"][0] == pytest.approx(R**20, rel=1e-13)


def test_euler_follows_the_exponential_to_first_order():
    coarse, fine = error_at(1.0, 0.01, "euler"), error_at(1.0, 0.005, "euler")
    assert coarse / fine == pytest.approx(2.0, rel=0.05)
    assert coarse > 100 * error_at(1.0, 0.01, "rk4")


def test_it_records_like_the_loop_and_short_ticks_add_up_to_one_long_run():
    one = make()
    one.run(1.0)
    many = make()
    for _ in range(60):
        many.run(1.0 / 60.0)
    assert one.t == pytest.approx(1.0) and many.t == pytest.approx(one.t, abs=1e-3)
    h = one.history(["q"])
    t = np.array(h["t"])
    np.testing.assert_allclose(np.diff(t), 0.004, atol=1e-12)
    np.testing.assert_allclose(np.array(h["q"])[:, 0], np.exp(-2.0 * t), atol=1e-12)
    np.testing.assert_allclose(np.array(h["q"])[:, 1], -0.5 * np.exp(-2.0 * t), atol=1e-12)


def test_a_blow_up_pauses_with_an_event_and_a_change_restarts_it_in_a_session():
    s = Session(SPEC, SPEC.build(SPEC.defaults()))
    s.set(growth=True, K=50.0)
    s.run(1.0)
    assert s.paused and s.state()["t"] < 1.0
    assert [e for e in s.events() if e["kind"] == "diverged"]
    s.set(growth=False)  # the change after a divergence starts again at t = 0
    assert not s.paused and s.state()["t"] == 0.0
    s.run(0.5)
    assert s.state()["q"][0] == pytest.approx(math.exp(-25.0), abs=1e-9)


def test_routes_a_gain_goes_on_from_the_state_a_rebuild_starts_again():
    s = Session(SPEC, SPEC.build(SPEC.defaults()))
    s.run(0.5)
    q_half = math.exp(-1.0)
    s.set(K=4.0)
    assert s.state()["t"] == pytest.approx(0.5)
    s.run(0.5)
    assert s.state()["q"][0] == pytest.approx(q_half * math.exp(-2.0), rel=1e-10)
    s.set(q0=-1.0)
    assert s.state()["t"] == 0.0 and s.state()["q"] == [-1.0, 0.5]
    with pytest.raises(ParamError, match="K"):
        s.set(K=0.0)


def test_entering_a_singular_region_emits_one_event():
    s = Session(SPEC, SPEC.build(SPEC.defaults()))
    s.run(3.0)  # |q| = 1.118 e^(-2t) < 0.05 from t = 1.55 s
    singular = [e for e in s.events() if e["kind"] == "singular"]
    assert len(singular) == 1 and singular[0]["t"] == pytest.approx(
        math.log(1.118034 / 0.05) / 2.0, abs=0.005)


def test_dynamic_nodes_take_their_geometry_from_scene_data():
    s = Session(SPEC, SPEC.build(SPEC.defaults()))
    _, nodes = s.scene_nodes()
    assert all(n.dynamic for n in nodes)
    s.run(0.5)
    data = s.scene_data()
    trail = data["trail"]
    assert trail.shape == (len(s.history()["t"]), 3)
    np.testing.assert_allclose(trail[-1, :2], s.state()["q"], atol=1e-12)
    assert data["norm"] == f"|q| = {math.hypot(*s.state()['q']):.3f} rad"
    trail[:] = 0.0  # a copy: the lab's own data is not the caller's
    assert s.scene_data()["trail"].any()


class Still(Decay):
    """Decay that stands still while K is 0.1 (its lowest gain): rate calls are counted."""

    calls = 0

    def rate(self, x, t):
        Still.calls += 1
        return 0.0 * x if self.params["K"] == 0.1 else super().rate(x, t)

    def moving(self):
        return self.params["K"] != 0.1


def test_a_still_state_is_recorded_without_integrating_and_moves_again_on_change():
    s = Session(SPEC, Still({**SPEC.defaults(), "K": 0.1}))
    Still.calls = 0
    for _ in range(30):
        s.run(1.0 / 60.0)
    h = s.history_arrays(["q"])
    assert Still.calls == 0 and s.state()["t"] == pytest.approx(0.5, abs=1e-3)
    np.testing.assert_allclose(np.diff(h["t"]), 0.004, atol=1e-12)  # every record instant
    np.testing.assert_array_equal(h["q"], np.tile([1.0, -0.5], (len(h["t"]), 1)))
    t_still = s.state()["t"]
    s.set(K=2.0)
    s.run(0.5)
    assert Still.calls > 0
    assert s.state()["q"][0] == pytest.approx(math.exp(-2.0 * (s.state()["t"] - t_still)),
                                              rel=1e-9)
def test_midpoint_follows_the_exponential_to_second_order():
    """One midpoint step of q' = -K q multiplies by 1 + z + z²/2 (z = -K h): the global
    error falls 4x when the step halves."""
    coarse, fine = error_at(1.0, 0.01, "midpoint", K=5.0), error_at(1.0, 0.005, "midpoint", K=5.0)
    assert coarse / fine == pytest.approx(4.0, rel=0.05)
    rt = make(0.05, "midpoint", K=5.0)
    rt.run(1.0)
    assert rt.values()["q"][0] == pytest.approx((1 - 0.25 + 0.25**2 / 2) ** 20, rel=1e-13)


class Stepped(Decay):
    """Δt from a parameter (ms), and all steps up to a record in one call."""

    calls = 0

    def step_size(self, params):
        return params["dt_ms"] * 1e-3

    def steps(self, x, t, k):
        type(self).calls += 1
        return x * (1.0 - self.params["K"] * self.dt) ** k   # k Euler steps at once


def test_the_step_comes_from_the_params_and_the_record_period_fits_it():
    for dt_ms, period in ((1.0, 0.004), (3.0, 0.003), (50.0, 0.05), (2.0, 0.004)):
        rt = Stepped({**SPEC.defaults(), "dt_ms": dt_ms})
        assert rt.dt == pytest.approx(dt_ms * 1e-3) and rt.record_period == pytest.approx(period)
        Stepped.calls = 0
        rt.run(0.3)
        assert Stepped.calls == round(0.3 / period)       # one call per record interval
        assert rt.values()["q"][0] == pytest.approx((1 - 2.0 * rt.dt) ** round(0.3 / rt.dt),
                                                    rel=1e-12)
        t = np.array(rt.history(["q"])["t"])
        np.testing.assert_allclose(np.diff(t), period, atol=1e-12)
        # a change of the step (a rebuild) starts again at t = 0 with the new step
        rt.params["dt_ms"] = 5.0
        rt.restart()
        assert rt.t == 0.0 and rt.dt == pytest.approx(0.005)


def test_docstring_examples():
    assert doctest.testmod(app.lab.timed).failed == 0
