"""Every lab on every robot it offers: the page shows what this robot has, all of it alive.

For each (lab, robot) the shaped spec of the session (`Session.spec`) is checked
against what the session really does after a short run:
- every series of every plot has finite data in ``Session.history`` (a series of a joint
  the robot lacks would be all NaN: uPlot then draws nothing of the whole chart), every
  XY series' state picks are finite (but an action's result, `Signal.made_by`, before the
  action), every matrix panel's signal has the panel's size;
- no parameter of the shaped spec is dead: moving it to either end of its range (or
  to another option) changes some recorded signal, the state or the scene, compared
  with the same run without the change; only "view" parameters may leave the physics
  alone. (On the unshaped pages q3..q6 of dh-kinematics on planar-2r, "joint" 3..6 of
  reference-model on planar-2r and flexible-joint's FL poles under a PD were dead.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.lab.spec import Plot, XYPlot
from app.session import Session, lab_ids, lab_spec

RUN_S = {"reference-model": 1.5, "mrac": 1.5, "flexible-joint": 1.5}


def robots(lab: str) -> list[str | None]:
    spec = lab_spec(lab)
    return list(spec.param("robot").options) if "robot" in spec.defaults() else [None]


CASES = [(lab, robot) for lab in lab_ids() for robot in robots(lab)]


def opened(lab: str, robot: str | None, **changes) -> Session:
    s = Session.open(lab, **({} if robot is None else {"robot": robot}))
    if changes:
        s.set(**changes)
    s.reset()
    s.run(RUN_S.get(lab, 0.2))
    return s


@pytest.mark.parametrize("lab,robot", CASES)
def test_every_plot_series_of_the_shaped_spec_has_finite_data(lab, robot):
    s = opened(lab, robot)
    spec, state = s.spec, s.state()
    n = len(state["q"])
    h = s.history_arrays()
    assert len(h["t"]) > 5
    for plot in spec.plots:
        if isinstance(plot, Plot):
            for x in plot.series:
                data = h[x.signal] if x.index is None else h[x.signal][:, x.index]
                assert np.all(np.isfinite(data)), (plot.id, x.signal, x.index)
        else:
            assert isinstance(plot, XYPlot)
            for x in plot.series:
                for pick in (x.x, x.y):
                    if spec.signal(pick.signal).made_by:
                        continue  # an action's result: NaN until it ran (tested with it)
                    source = h[pick.signal] if pick.source == "history" else state[pick.signal]
                    values = pick.take(np.asarray(source, dtype=float))
                    assert values.size and np.all(np.isfinite(values)), (plot.id, pick)
    for signal in spec.signals:
        if signal.per_joint and signal.joint_axis == 0 and signal.record:
            assert h[signal.name].shape[1] == signal.shape[0] >= n, signal.name
    for panel in spec.panels:
        value = np.asarray(state[panel.signal], dtype=float)
        assert value.shape == spec.signal(panel.signal).shape
        if getattr(panel, "rows", ()):
            assert len(panel.rows) == value.shape[0], panel.id
        if getattr(panel, "cols", ()):
            assert len(panel.cols) == value.shape[1], panel.id


def alternatives(p, value) -> list:
    """Other values of a parameter than ``value`` (the one in force: a robot may bring its
    own): every other option, the other bool, both ends."""
    if p.kind == "choice":
        return [o for o in p.options if o != value]
    if p.kind == "bool":
        return [not value]
    if p.kind == "int":
        return [v for v in (p.min, p.max) if v != value]
    return [value + 0.9 * (end - value) for end in (p.min, p.max) if abs(end - value) > 1e-9]


def fingerprint(s: Session) -> dict:
    out = {f"h:{k}": v for k, v in s.history_arrays().items()}
    out.update((f"s:{k}", np.asarray(v, dtype=float)) for k, v in s.state().items()
               if isinstance(v, (list, float, int)) and k != "t")
    _, nodes = s.scene_nodes()
    out["nodes"] = [n.as_dict() for n in nodes]
    out["poses"] = s.scene_pose_array()
    return out


def differs(a: dict, b: dict) -> bool:
    if a.keys() != b.keys():
        return True
    for k in a:
        x, y = a[k], b[k]
        if k == "nodes":
            if x != y:
                return True
        elif np.shape(x) != np.shape(y) or not np.array_equal(x, y, equal_nan=True):
            return True
    return False


@pytest.mark.parametrize("lab,robot", CASES)
def test_no_parameter_of_the_shaped_spec_is_dead(lab, robot):
    base = opened(lab, robot)
    spec = base.spec
    reference = fingerprint(base)
    dead = []
    for p in spec.params:
        if p.name == "robot" or p.route == "view":
            continue
        alive = False
        for value in alternatives(p, base.params[p.name]):
            try:
                s = opened(lab, robot, **{p.name: value})
            except Exception as exc:  # an alternative the lab refuses is a finding too
                raise AssertionError(f"{lab}/{robot}: {p.name} = {value!r}: {exc}") from exc
            alive = alive or differs(fingerprint(s), reference)
            s.close()
            if alive:
                break
        if not alive:
            dead.append(p.name)
    assert not dead, f"{lab} on {robot}: parameters without any effect: {dead}"


@pytest.mark.parametrize("lab,robot", CASES)
def test_the_shaped_page_has_no_mixed_units_and_no_missing_joint(lab, robot):
    s = opened(lab, robot)
    spec, n = s.spec, len(s.state()["q"])
    for p in spec.params:
        assert "|" not in p.unit, (p.name, p.unit)
        if p.joint is not None:
            assert p.joint <= n
    slider_units = {p.unit for p in spec.params}
    for plot in spec.plots:
        if isinstance(plot, Plot):
            assert "|" not in plot.unit, (plot.id, plot.unit)
            # an angle is plotted in the sliders' degrees (issue 14: rad plots, deg sliders)
            for rad, deg in (("rad", "deg"), ("rad/s", "deg/s")):
                assert not (plot.unit == rad and deg in slider_units), (plot.id, plot.unit)
    for signal in spec.signals:
        assert "|" not in signal.unit and all("|" not in u for u in signal.units), signal.name
    if spec.shape is not None and spec.shape.n is not None:
        assert spec.shape.n == n
    assert math.isfinite(s.state()["t"])
