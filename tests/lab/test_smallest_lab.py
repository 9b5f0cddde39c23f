"""The smallest complete lab (a fixture, not a catalogue page), and the routes it relies on.

Computed torque on planar-2r (seed 001 §6.3.1): the lab is the ``SMALLEST`` block
below — a runtime of four builders and a declarative spec. Everything else (routing
a change, building before committing, shapes, history, the scene with the arm and its
payload, presets) comes from app/lab. The tests drive it through `Session` as any
page would, and check the routes against what each part of the running lab does.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

# --- SMALLEST: the whole lab -------------------------------------------------------------
from app.control.computed_torque import ComputedTorque
from app.lab.sim_runtime import ArmSimRuntime
from app.lab.spec import LabSpec, Param, ParamError, Plot, Preset, Series, Signal
from app.session import Session
from app.sim.scenario import Steps


class ComputedTorqueLab(ArmSimRuntime):
    signal_names = ("q", "e")

    def build_controller(self, params, model):
        return ComputedTorque(model, **self.gains(params))

    def gains(self, params):  # critically damped: e'' + 2w e' + w^2 e = 0, w^2 = K_p
        return {"Kp": params["Kp"], "Kd": 2.0 * math.sqrt(params["Kp"])}

    def build_scenario(self, params, model):  # a step of every joint at t = 0, and back
        return Steps([np.full(model.n, math.radians(params["step"])), np.zeros(model.n)], 2.0)

    def start_pose(self, model, scenario):
        return np.zeros(model.n)

    def sample(self, meas, ref, u):
        return meas.q, ref.q_d - meas.q


SPEC = LabSpec(
    "computed-torque", "Computed torque", "Seed 001 §6.3.1", "Cancel the dynamics, place the "
    "poles.", r"$$\ddot e + K_d\,\dot e + K_p\,e = 0$$", build=ComputedTorqueLab,
    params=(Param("robot", "Robot", "", 0, 0, 0, "planar-2r", kind="choice",
                  options=("planar-2r",), route="rebuild"),
            Param("Kp", "K_p", "1/s²", 1.0, 400.0, 1.0, 100.0, route="gains"),
            Param("payload", "m_L", "kg", 0.0, 5.0, 0.1, 0.0, route="plant"),
            Param("step", "Δq_d", "deg", -45.0, 45.0, 1.0, 20.0, route="scenario")),
    signals=(Signal("q", "rad", (6,), per_joint=True), Signal("e", "rad", (6,), per_joint=True)),
    plots=(Plot("e", "e", "deg", tuple(Series("e", i) for i in range(6)), math.degrees(1)),),
    presets=(Preset("slow", {"Kp": 4.0}, "poles at −2 1/s: e decays in about 2 s"),),
    tasks=("Raise K_p: e decays faster.", "Add a payload: the model is wrong, e stays."))
# --- end of SMALLEST ------------------------------------------------------------------------


def open_lab(**params) -> Session:
    s = Session(SPEC, SPEC.build(SPEC.defaults()))
    if params:
        s.set(**params)
    return s


def test_the_smallest_lab_is_about_forty_lines():
    source = inspect.getsource(inspect.getmodule(ComputedTorqueLab))
    block = source.split("# --- SMALLEST")[1].split("# --- end of SMALLEST")[0]
    lines = [ln for ln in block.splitlines()[1:] if ln.strip()]
    assert len(lines) <= 40, len(lines)


def test_with_an_exact_model_the_error_decays_as_the_closed_form_says():
    """e(t) = e0 (1 + w t) e^(-w t), w = sqrt(K_p): the critically damped error of
    seed 001 §6.3.1, e0 the 20° step, to the zero-order hold's accuracy (a 1 ms hold acts
    as a delay of about half a sample: ½ h max|ė| = ½ h w e0 / e, 0.2 % of e0)."""
    s = open_lab()
    s.run(1.0)
    h = s.history_arrays(["e"])
    w, e0 = 10.0, math.radians(20.0)
    expected = e0 * (1.0 + w * h["t"]) * np.exp(-w * h["t"])
    np.testing.assert_allclose(h["e"], np.repeat(expected[:, None], 2, axis=1), atol=4e-3 * e0)


def test_a_gain_change_keeps_the_controller_and_the_time():
    s = open_lab()
    s.run(0.3)
    rt = s._runtime
    controller, plant_model, t = rt.controller, rt.plant.model, s.state()["t"]
    s.set(Kp=400.0)
    assert rt.controller is controller and np.all(controller.Kp == 400.0)
    assert controller.Kd == pytest.approx(40.0) and rt.plant.model is plant_model
    assert s.state()["t"] == t


def test_a_payload_moves_the_plant_without_recompiling_it_and_the_controller_is_not_told():
    s = open_lab()
    rt = s._runtime
    plant_model, controller = rt.plant.model, rt.controller
    s.set(payload=2.0)
    assert rt.plant.model is plant_model and rt.plant.payload_mass == 2.0
    assert rt.controller is controller
    s.run(2.0)
    assert abs(s.state()["e"][1]) > 1e-3  # the model lacks the load: an error stays


def test_a_scenario_change_goes_on_in_time_and_a_rebuild_starts_at_zero():
    s = open_lab()
    s.run(0.5)
    rt = s._runtime
    scenario = rt.scenario
    s.set(step=-30.0)
    assert rt.scenario is not scenario and s.state()["t"] == pytest.approx(0.5)
    s.run(1.2)
    assert s.state()["q"][0] == pytest.approx(math.radians(-30.0), abs=0.02)  # settled there
    rt.update(rt.params, {"robot": "rebuild"})
    assert s.state()["t"] == 0.0 and len(s.history()["t"]) <= 1


def test_a_part_that_fails_to_build_changes_nothing(monkeypatch):
    """Every part is built before any is replaced: a scenario that cannot be built leaves
    the gains and the payload of the same change unapplied."""
    s = open_lab()
    rt = s._runtime

    def broken(params, model):
        raise ValueError("no such motion")

    monkeypatch.setattr(rt, "build_scenario", broken)
    with pytest.raises(ParamError, match="no such motion"):
        s.set(Kp=300.0, payload=1.0, step=10.0)
    assert s.params == SPEC.defaults()
    assert np.all(rt.controller.Kp == 100.0) and rt.plant.payload_mass == 0.0


def test_the_page_is_shaped_for_the_robot_and_a_preset_sets_its_situation():
    s = open_lab(Kp=50.0)
    assert [x.index for x in s.spec.plots[0].series] == [0, 1]
    assert s.spec.signal("q").units == ("rad", "rad")
    s.preset("slow")
    assert s.params == {**SPEC.defaults(), "Kp": 4.0} and s.state()["t"] == 0.0
