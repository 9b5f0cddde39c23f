"""The Session contract (DESIGN.md): validation, isolation, pause, reset, scene, shapes."""

from __future__ import annotations

import doctest
import gc
import json
import math
import tracemalloc

import numpy as np
import pytest

import app.session
import labs
from app.lab.spec import ParamError
from app.robots import load
from app.session import Session, SessionError, lab_ids, lab_spec

FIRST_FIVE = ["euler-angles", "dh-kinematics", "reference-model", "mrac", "flexible-joint"]


def test_registry_lists_the_first_five_labs_in_lecture_order():
    assert set(FIRST_FIVE) <= set(lab_ids())
    known = [i for i in labs.ORDER if i in lab_ids()]
    assert lab_ids()[:len(known)] == known  # the landing page in lecture order


def test_unknown_lab_is_a_session_error_naming_the_labs():
    with pytest.raises(SessionError, match="euler-angles"):
        lab_spec("no-such-lab")
    with pytest.raises(SessionError):
        Session.open("no-such-lab")
    assert issubclass(SessionError, ValueError) and issubclass(ParamError, ValueError)


@pytest.mark.parametrize("lab", lab_ids())
def test_spec_and_state_are_json_and_signals_are_recorded(lab):
    s = Session.open(lab)
    spec = json.loads(json.dumps(s.spec.as_dict()))
    assert spec["id"] == lab and spec["params"] and spec["signals"]
    for p in spec["params"]:
        assert {"name", "label", "unit", "min", "max", "step", "default", "doc"} <= set(p)
    # 0.1 s: whole steps of every lab's integrator (inverse-kinematics samples at 20 ms)
    state = json.loads(json.dumps(s.run(0.1), allow_nan=False))
    assert {"t", "q", "qd"} <= set(state)
    assert abs(state["t"] - 0.1) < 1e-9
    names = s.spec.signal_names()
    assert set(names) <= set(state)
    h = s.history(names)
    assert len(h["t"]) >= 2 and all(len(h[n]) == len(h["t"]) for n in names)
    json.dumps(h, allow_nan=False)
    s.close()


def bad_values(p) -> list:
    """Values every parameter kind must reject."""
    common = [None, [1.0], {"x": 1}]
    if p.kind == "choice":
        return [*common, "definitely-not-an-option", 1.0, True]
    if p.kind == "bool":
        return [*common, "yes", 2, float("nan")]
    span = p.max - p.min
    return [*common, float("nan"), float("inf"), -float("inf"), "1.0", True,
            p.max + 0.5 * span + 1.0, p.min - 0.5 * span - 1.0]


def snapshot(s: Session) -> tuple:
    st = s.state()
    return (s.params, st["t"], json.dumps(st), len(s.history()["t"]))


@pytest.mark.parametrize("lab", lab_ids())
def test_bad_input_never_changes_the_session(lab):
    s = Session.open(lab)
    s.run(0.02)
    before = snapshot(s)
    good = {p.name: p.default for p in s.spec.params}
    for p in s.spec.params:
        for value in bad_values(p):
            with pytest.raises(ParamError) as err:
                s.set(**{p.name: value})
            assert p.name in str(err.value)
            # a good change batched with the bad one is not applied either
            other = next(q for q in s.spec.params if q.name != p.name)
            with pytest.raises(ParamError):
                s.set(**{other.name: good[other.name], p.name: value})
    with pytest.raises(ParamError, match="no_such_param"):
        s.set(no_such_param=1.0)
    for seconds in (0, -1.0, float("nan"), float("inf"), 601.0, "1", None, True):
        with pytest.raises(ParamError, match="seconds"):
            s.run(seconds)
    with pytest.raises(ParamError, match="no_such_signal"):
        s.history(["no_such_signal"])
    with pytest.raises(ParamError, match="no_such_action"):
        s.act("no_such_action")
    assert snapshot(s) == before
    s.close()


def test_open_with_params_equals_open_then_set():
    a = Session.open("dh-kinematics", robot="planar-2r", q2=45.0)
    b = Session.open("dh-kinematics")
    b.set(robot="planar-2r", q2=45.0)
    assert a.params == b.params and a.state() == b.state()
    assert a.params["a1"] == pytest.approx(0.5)  # planar-2r's own DH table was loaded
    with pytest.raises(ParamError, match="q2"):
        Session.open("dh-kinematics", q2=float("nan"))


def test_ids_are_unguessable_and_distinct():
    ids = {Session.open("euler-angles").id for _ in range(20)}
    assert len(ids) == 20 and all(len(i) >= 20 for i in ids)


def test_divergence_pauses_only_its_own_session_and_reset_recovers():
    spec = lab_spec("reference-model")
    wild = Session.open("reference-model",
                        **spec.preset("too fast for the sampling (diverges)").values)
    calm = Session.open("reference-model", robot="planar-2r")
    wild.run(1.0)
    calm.run(1.0)
    assert wild.paused and not calm.paused
    diverged = [e for e in wild.events() if e["kind"] == "diverged"]
    assert len(diverged) == 1 and "diverged" in diverged[0]["message"]
    assert not [e for e in calm.events() if e["kind"] == "diverged"]
    assert calm.state()["t"] == pytest.approx(1.0)
    t_stop = wild.state()["t"]
    assert t_stop < 1.0
    json.dumps(wild.state(), allow_nan=False)  # strict JSON even with a blown-up state
    json.dumps(wild.history(), allow_nan=False)
    assert wild.run(1.0)["t"] == t_stop  # a paused session does not move (and does not raise)
    calm.run(0.5)
    assert calm.state()["t"] == pytest.approx(1.5)
    wild.reset()
    assert not wild.paused and wild.state()["t"] == 0.0 and len(wild.history()["t"]) <= 1
    wild.set(T=0.1, d=1.0, model_error=1.0)
    state = wild.run(1.0)
    assert not wild.paused and state["t"] == pytest.approx(1.0)
    assert all(math.isfinite(x) for x in state["q"])
    seqs = [e["seq"] for e in wild.events()]
    assert seqs == sorted(seqs) and wild.events(since=seqs[-2]) == wild.events()[-1:]


def test_reset_goes_back_to_t0_with_current_params():
    s = Session.open("reference-model", robot="planar-2r", T=0.2)
    s.run(0.5)
    s.reset()
    st = s.state()
    assert st["t"] == 0.0 and s.params["T"] == 0.2 and len(s.history()["t"]) <= 1
    s.run(0.3)
    assert s.state()["t"] == pytest.approx(0.3)


def test_closed_session_raises_session_error():
    s = Session.open("euler-angles")
    s.close()
    for call in (lambda: s.state(), lambda: s.run(0.1), lambda: s.set(A=1.0), lambda: s.params,
                 lambda: s.history(), lambda: s.reset(), lambda: s.scene_nodes()):
        with pytest.raises(SessionError, match="closed"):
            call()


@pytest.mark.parametrize("lab", lab_ids())
def test_every_scene_node_has_a_finite_world_pose(lab):
    s = Session.open(lab)
    s.run(0.05)
    version, nodes = s.scene_nodes()
    poses = s.scene_poses()
    names = [n.name for n in nodes]
    assert len(set(names)) == len(names)
    assert set(poses) == set(names)
    for name, T in poses.items():
        assert T.shape == (4, 4) and np.all(np.isfinite(T)), name
        np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    json.dumps([n.as_dict() for n in nodes])


@pytest.mark.parametrize("lab", lab_ids())
def test_the_pose_array_is_the_poses_in_node_order(lab):
    s = Session.open(lab)
    s.run(0.05)
    _, nodes = s.scene_nodes()
    poses, arr = s.scene_poses(), s.scene_pose_array()
    assert arr.shape == (len(nodes), 4, 4)
    for n, T in zip(nodes, arr, strict=True):
        np.testing.assert_array_equal(T, poses[n.name])


def test_scene_version_bumps_when_the_geometry_changes():
    s = Session.open("dh-kinematics")
    v0, nodes0 = s.scene_nodes()
    s.set(q1=30.0)
    assert s.scene_nodes()[0] == v0
    s.set(a2=0.6)
    v1, _ = s.scene_nodes()
    assert v1 > v0
    s.set(robot="planar-2r")
    v2, nodes2 = s.scene_nodes()
    assert v2 > v1 and len(nodes2) < len(nodes0)
    assert s.scene_version == v2  # the cheap read the display's refresh checks


def test_docstring_examples():
    assert doctest.testmod(app.session).failed == 0


def test_a_rebuild_starts_afresh_even_after_a_divergence():
    spec = lab_spec("reference-model")
    s = Session.open("reference-model",
                     **spec.preset("too fast for the sampling (diverges)").values)
    s.run(0.5)
    assert s.paused
    s.set(robot="articulated-6r", T=0.1, d=1.0, model_error=1.0)
    assert not s.paused and s.state()["t"] == 0.0 and len(s.state()["q"]) == 6
    s.run(0.2)
    assert s.state()["t"] == pytest.approx(0.2)


def test_a_preset_sets_its_whole_situation_at_t_0():
    s = Session.open("reference-model")
    s.set(payload=5.0, T=0.3)
    s.run(0.2)
    name = "underdamped PT2 d = 0.3"
    s.preset(name)
    spec = s.spec
    expected = {**spec.defaults(), **spec.preset(name).values}
    assert s.params == expected  # payload and T back at their defaults
    assert s.state()["t"] == 0.0 and s.preset_name == name and not s.preset_modified
    s.set(d=0.5)
    assert s.preset_modified
    with pytest.raises(ParamError, match="preset"):
        s.preset("no such preset")
    assert s.params["d"] == 0.5


def test_a_preset_at_a_singular_pose_reports_it_after_the_preset_event():
    s = Session.open("dh-kinematics")
    seq = s.events()[-1]["seq"] if s.events() else 0
    s.preset("wrist singularity (q5 = 0)")
    kinds = [(e["kind"], e["message"][:6]) for e in s.events(since=seq)]
    assert kinds[0] == ("info", "preset") and ("singular", "articu") in kinds[1:]
    assert s.state()["singular"] == 1.0


def test_a_change_after_a_divergence_restarts_the_run():
    s = Session.open("reference-model",
                     **lab_spec("reference-model").preset("too fast for the sampling (diverges)")
                     .values)
    s.run(0.5)
    assert s.paused
    s.set(T=0.1)  # a calmer reference model: the run starts again at t = 0
    assert not s.paused and s.state()["t"] == 0.0
    assert any("after the divergence" in e["message"] for e in s.events())
    s.run(0.3)
    assert s.state()["t"] == pytest.approx(0.3)


def test_spec_is_shaped_for_the_robot_in_use_and_kept_per_shape():
    s = Session.open("dh-kinematics")
    full = lab_spec("dh-kinematics")
    assert s.spec.full is full and s.spec is s.spec  # one shaped spec per shape
    assert {p.name for p in full.params} >= {"q6", "theta6"}
    s.set(robot="planar-2r")
    names = {p.name for p in s.spec.params}
    assert {"q1", "q2", "a2"} <= names and not names & {"q3", "q6", "theta3", "a6"}
    assert s.spec.param("q2").unit == "deg"
    lo, hi = load("planar-2r").q_limits
    assert (s.spec.param("q2").min, s.spec.param("q2").max) == pytest.approx(
        (math.degrees(lo[1]), math.degrees(hi[1])))
    assert set(s.params) == names  # what the page shows is what can be set
    s.set(robot="cylindrical-3")
    assert s.spec.param("q2").unit == "cm" and s.spec.param("q2").max == pytest.approx(80.0)
    assert s.spec.signal("dh").shape == (3, 4) and s.spec.signal("J").shape == (6, 3)


def test_a_joint_the_robot_lacks_is_refused_with_its_joints_named():
    s = Session.open("dh-kinematics", robot="planar-2r")
    before = snapshot(s)
    with pytest.raises(ParamError, match=r"q6.*planar-2r has 2 joints: q1, q2"):
        s.set(q6=10.0)
    with pytest.raises(ParamError, match="q2"):  # outside planar-2r's ±160°, fine on the 6R
        s.set(q2=170.0)
    assert snapshot(s) == before
    # a change that switches the robot is checked against the NEW robot
    s.set(robot="articulated-6r", q2=170.0, q6=10.0)
    assert s.params["q6"] == 10.0 and s.state()["q"][1] == pytest.approx(math.radians(170.0))
    with pytest.raises(ParamError, match=r"q3.*planar-2r has 2 joints"):
        s.set(robot="planar-2r", q3=10.0)
    assert s.params["q6"] == 10.0 and lab_spec("dh-kinematics").param("robot").name == "robot"
    s.set(robot="rrt", q3=50.0)  # the prismatic third joint of rrt, in cm
    assert s.state()["q"][2] == pytest.approx(0.5)


def test_a_parameter_without_effect_now_is_hidden_and_refused_until_its_choice_is_made():
    s = Session.open("flexible-joint")
    assert not {"p1", "p2", "p3", "p4"} & {p.name for p in s.spec.params}
    with pytest.raises(ParamError, match="p1: has no effect"):
        s.set(p1=-3.0)
    s.set(controller="FL", p1=-3.0)
    assert s.params["p1"] == -3.0 and "Kp" not in s.params
    with pytest.raises(ParamError, match="Kp: has no effect"):
        s.set(Kp=50.0)


def test_a_change_is_checked_against_the_choices_its_choice_implies():
    """A robot without a closed form brings the method CLIK (``implies``): a parameter
    CLIK shows (k0 on the redundant planar-3r) may come with it in one change."""
    s = Session.open("inverse-kinematics")
    assert not s.spec.has("k0")                       # analytic: the CLIK sliders hidden
    s.set(robot="planar-3r", k0=5.0)
    assert s.params["k0"] == 5.0 and s.spec.has("k0") and "method" not in s.params
    s.preset("planar-3r: self-motion")                # a preset is such a change too
    assert s.params["robot"] == "planar-3r"


def test_what_a_preset_says_while_it_is_applied_reaches_the_events():
    """The new run's events while the preset's values go in (an unreachable target, a
    singular configuration) follow the preset's line in the session's log; its restart
    notices do not."""
    s = Session.open("inverse-kinematics")
    seq = s.events()[-1]["seq"] if s.events() else 0
    s.preset("unreachable target")
    messages = [e["message"] for e in s.events(since=seq)]
    assert any(m.startswith("unreachable") for m in messages)
    assert messages[0] == "preset 'unreachable target': t = 0"
    assert not any(m.endswith("restarted, t = 0") for m in messages)
    e = Session.open("euler-angles")
    e.preset("gimbal lock (B = 90°)")
    assert [x["kind"] for x in e.events()][-2:] == ["info", "singular"]


def test_history_is_the_whole_run_since_reset_in_bounded_memory():
    s = Session.open("reference-model", robot="planar-2r")
    s.run(90.0)
    h = s.history_arrays(["q"])
    t = h["t"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(90.0, abs=0.005)
    rec = s._runtime.recorder
    assert len(t) <= rec.capacity + rec.archive_capacity
    recent = t[t > 90.0 - 19.0]  # the last 20 s at the record period
    np.testing.assert_allclose(np.diff(recent), rec.period, atol=1e-9)
    assert np.all(np.diff(t) > 0)
    # the CSV's units: one per element, for the robot in use
    assert s.units(["q", "U_s"]) == {"q": ["rad", "rad"], "U_s": ["N m", "N m"]}
    s.reset()
    assert len(s.history()["t"]) <= 1


def test_an_idle_session_does_not_grow_with_the_length_of_its_run():
    """tracemalloc: a reference-model session after 30 s and after 300 s of running holds
    the same memory (the ring and the archive are preallocated, the archive halves)."""
    s = Session.open("reference-model")
    s.run(30.0)
    gc.collect()
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        for _ in range(5):
            s.run(60.0)
        gc.collect()
        grown = tracemalloc.get_traced_memory()[0] - base
    finally:
        tracemalloc.stop()
    assert grown < 50_000, f"{grown} bytes more after 300 s"


def test_scene_data_gives_the_geometry_of_exactly_the_dynamic_nodes():
    """A polyline / point cloud without fixed points gets (M, 3) points (M >= 2 for a
    polyline), a label without text a string; a lab without dynamic nodes gives {}."""
    for lab in FIRST_FIVE:
        s = Session.open(lab)
        s.run(0.1)
        _, nodes = s.scene_nodes()
        dynamic = {n.name: n for n in nodes if n.dynamic}
        data = s.scene_data()
        assert set(data) == set(dynamic), lab
        for name, value in data.items():
            if dynamic[name].kind == "label":
                assert isinstance(value, str)
            else:
                pts = np.asarray(value, dtype=float)
                assert pts.ndim == 2 and pts.shape[1] == 3 and np.all(np.isfinite(pts))
                assert dynamic[name].kind != "polyline" or len(pts) >= 2, (lab, name)
