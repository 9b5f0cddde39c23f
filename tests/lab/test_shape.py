"""LabSpec.shaped: a spec written for the largest robot, cut to the robot in use.

The references are the robots themselves (joint count, kinds, limits) and the rule
each shaped part states; a spec built here declares six joints and is shaped for
each catalogue robot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.lab.spec import (
    LabSpec,
    MatrixPanel,
    Param,
    Pick,
    Plot,
    Series,
    Shape,
    Signal,
    XYPlot,
    XYSeries,
    prismatic_unit,
)
from app.robots import load, names

DEG = math.degrees(1.0)
SIX = LabSpec(
    "six", "Six", "", "", "",
    params=(*(Param(f"q{i}", f"q{i}", "deg", -270, 270, 1, 0.0, joint=i, per_joint="position")
              for i in range(1, 7)),
            Param("qd3", "q̇3", "deg/s", -90, 90, 1, 0.0, joint=3, per_joint="rate"),
            Param("joint", "joint", "", 0, 6, 1, 5, kind="int", per_joint="index"),
            Param("gain", "K", "", 0, 1, 0.1, 0.5)),
    signals=(Signal("q", "rad", (6,), per_joint=True),
             Signal("tau", "N m", (6,), per_joint=True),
             Signal("U", "V", (6,), per_joint=True),
             Signal("J", "", (6, 6), per_joint=True, joint_axis=1),
             Signal("F", "m", (7, 4, 4), per_joint=True)),
    plots=(Plot("q", "q", "deg", tuple(Series("q", i) for i in range(6)), DEG),
           Plot("tau", "τ", "N m", tuple(Series("tau", i) for i in range(6))),
           Plot("q5", "joint 5", "rad", (Series("q", 4),)),
           XYPlot("path", "q2 vs q1", "q1", "rad", "q2", "rad",
                  (XYSeries(Pick("q", (0,)), Pick("q", (1,))),
                   XYSeries(Pick("q", (3,)), Pick("q", (4,)))))),
    panels=(MatrixPanel("J", "J", "J", ("v_x", "v_y", "v_z", "w_x", "w_y", "w_z"),
                        tuple(f"q{i}" for i in range(1, 7))),))


@pytest.mark.parametrize("name", [n for n in names() if n != "flexible-link"])
def test_a_spec_shaped_for_a_robot_has_exactly_its_joints_in_their_units(name):
    robot = load(name)
    n, kinds = robot.n, robot.kinds
    lo, hi = robot.q_limits
    s = SIX.shaped(Shape.of(robot, units={"U": "N m"}))
    assert [p.name for p in s.params if p.joint] == [f"q{i}" for i in range(1, n + 1)] + (
        ["qd3"] if n >= 3 else [])
    for i in range(n):
        p = s.param(f"q{i + 1}")
        k = DEG if kinds[i] == "R" else 100.0
        assert p.unit == ("deg" if kinds[i] == "R" else "cm")
        assert (p.min, p.max) == pytest.approx((lo[i] * k, hi[i] * k), abs=1e-6)
        assert p.min <= p.default <= p.max
    if n >= 3:
        assert s.param("qd3").unit == ("deg/s" if kinds[2] == "R" else "cm/s")
    assert s.param("joint").max == n and s.param("joint").default == min(5, n)
    q, tau, U = (s.signal(x) for x in ("q", "tau", "U"))
    assert q.shape == (n,) and q.units == tuple("rad" if k == "R" else "m" for k in kinds)
    assert tau.units == tuple("N m" if k == "R" else "N" for k in kinds)
    assert U.unit == "N m"  # the robot's own unit (no drive: τ)
    assert s.signal("J").shape == (6, n) and s.signal("F").shape == (n + 1, 4, 4)
    # plots: no series of a joint the robot lacks; one unit per plot
    shown = [(p.id, p.unit, [x.index for x in p.series]) for p in s.plots if isinstance(p, Plot)]
    for pid, unit, idx in shown:
        assert all(i < n for i in idx) and "|" not in unit, (pid, unit)
    revolute = [i for i in range(n) if kinds[i] == "R"]
    prismatic = [i for i in range(n) if kinds[i] == "P"]
    q_plots = {unit: idx for pid, unit, idx in shown if pid.startswith("q") and pid != "q5"}
    assert q_plots.get("deg", []) == revolute and q_plots.get("cm", []) == prismatic
    assert ("q5" in [p.id for p in s.plots]) == (n >= 5)
    xy = next(p for p in s.plots if p.id == "path")
    assert len(xy.series) == (2 if n >= 5 else 1)
    J = s.panels[0]
    assert J.cols == tuple(f"q{i}" for i in range(1, n + 1)) and len(J.rows) == 6


def test_hidden_parameters_leave_the_page_and_a_shaped_spec_is_kept_per_shape():
    shape = Shape(hidden=frozenset({"gain"}))
    s = SIX.shaped(shape)
    assert not s.has("gain") and s.has("q6") and s.full is SIX and s.shape == shape
    assert SIX.shaped(Shape(hidden=frozenset({"gain"}))) is s
    assert SIX.shaped(Shape()) is not s


def test_hidden_signals_leave_the_page_with_their_series_and_panels():
    """A signal without meaning now (det J of a non-square Jacobian) is named in the hidden
    set: it goes from the signals, from every time and XY plot, and its panel goes."""
    s = SIX.shaped(Shape(hidden=frozenset({"tau", "J"})))
    names = [x.name for x in s.signals]
    assert "tau" not in names and "J" not in names and "q" in names
    assert "tau" not in [p.id for p in s.plots] and not s.panels
    s = SIX.shaped(Shape(hidden=frozenset({"q"})))
    assert [p.id for p in s.plots] == ["tau"]  # the q plots and the q-q XY plot went


def test_an_implied_value_is_checked_when_the_spec_is_built():
    with pytest.raises(ValueError, match="implies a bad value"):
        LabSpec("bad", "", "", "", "", (
            Param("mode", "mode", "", 0, 0, 0, "a", kind="choice", options=("a", "b"),
                  implies={"b": {"gain": 5.0}}),
            Param("gain", "K", "", 0, 1, 0.1, 0.5)), ())


@pytest.mark.parametrize("unit,expected", [("rad", "m"), ("rad/s", "m/s"), ("N m", "N"),
                                           ("N m/rad", "N/m"), ("kg m²", "kg"), ("V", "V"),
                                           ("deg", "cm"), ("V s²/rad", "V s²/m")])
def test_the_prismatic_unit_of_a_revolute_one(unit, expected):
    assert prismatic_unit(unit) == expected


def test_units_per_element_follow_the_signal():
    dh = Signal("dh", "", (2, 4), col_units=("rad", "m", "m", "rad"))
    assert dh.element_units() == ["rad", "m", "m", "rad"] * 2
    q = Signal("q", "rad", (3,), units=("rad", "rad", "m"))
    assert q.element_units() == ["rad", "rad", "m"]
    assert Signal("w", "1/s").element_units() == ["1/s"]
    assert np.prod(Signal("T", "m", (4, 4)).shape) == len(Signal("T", "m", (4, 4)).element_units())
