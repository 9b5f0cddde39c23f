"""Joint trajectories: seed 001 §4.3.2 example, boundary conditions, continuity, derivatives."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.arm.trajectories import (
    cubic,
    cubic_coefficients,
    lspb,
    lspb_min_time,
    lspb_min_time_duration,
    quintic,
    quintic_coefficients,
    via_points,
    via_velocities,
)

SETTINGS = settings(max_examples=80, deadline=None)
val = st.floats(-5.0, 5.0, allow_nan=False)
start = st.floats(-3.0, 3.0, allow_nan=False)
duration = st.floats(0.2, 5.0, allow_nan=False)


def finite_difference_check(f, t0: float, tf: float, breaks=(), n: int = 2001) -> None:
    """qd and qdd returned by f(t) equal finite differences of q and qd.

    Everywhere: q is C1, so the 3-point central difference of q matches qd to
    O(h * max|qdd|).  Away from breaks (more than three steps; qdd may jump
    there): the 5-point stencil, O(h^4), matches qd and qdd tightly.
    """
    t = np.linspace(t0, tf, n)
    h = t[1] - t[0]
    q, qd, qdd = f(t)
    scale = 1.0 + np.abs(qdd).max()
    np.testing.assert_allclose((q[2:] - q[:-2]) / (2 * h), qd[1:-1], atol=2 * h * scale)

    def d5(x):
        return (-x[4:] + 8 * x[3:-1] - 8 * x[1:-3] + x[:-4]) / (12 * h)

    keep = np.ones(t.size - 4, dtype=bool)
    for b in breaks:
        keep &= np.abs(t[2:-2] - b) > 3.5 * h
    np.testing.assert_allclose(d5(q)[keep], qd[2:-2][keep], atol=1e-7 * scale)
    np.testing.assert_allclose(d5(qd)[keep], qdd[2:-2][keep], atol=1e-7 * scale)


# --------------------------------------------------------------------------
# seed 001 §4.3.2 worked example: t0 = 0, tf = 1, q0 = 10, qf = -20, v0 = vf = 0
# --------------------------------------------------------------------------


def test_seed_example_cubic_coefficients_are_10_0_minus90_60():
    # the seed prints only the parameters and a plot; the coefficients follow
    # from its 4 x 4 system: a2 = 3 (qf - q0) = -90, a3 = -2 (qf - q0) = 60
    a = cubic_coefficients(10.0, 0.0, -20.0, 0.0, 0.0, 1.0)
    np.testing.assert_allclose(a, [10.0, 0.0, -90.0, 60.0], atol=1e-12)


def test_seed_example_quintic_coefficients_are_10_0_0_minus300_450_minus180():
    a = quintic_coefficients(10.0, 0.0, 0.0, -20.0, 0.0, 0.0, 0.0, 1.0)
    np.testing.assert_allclose(a, [10.0, 0.0, 0.0, -300.0, 450.0, -180.0], atol=1e-12)


def test_seed_example_cubic_jumps_to_high_acceleration_where_quintic_starts_from_zero():
    t = np.linspace(0.0, 1.0, 2001)
    _, qd3, qdd3 = cubic(10.0, 0.0, -20.0, 0.0, 0.0, 1.0, t)
    _, qd5, qdd5 = quintic(10.0, 0.0, 0.0, -20.0, 0.0, 0.0, 0.0, 1.0, t)
    assert qdd3[0] == pytest.approx(-180.0) and qdd3[-1] == pytest.approx(180.0)
    assert qdd5[0] == pytest.approx(0.0, abs=1e-12) and qdd5[-1] == pytest.approx(0.0, abs=1e-9)
    assert np.abs(qd3).max() == pytest.approx(45.0)  # 1.5 |qf - q0| / T
    assert np.abs(qd5).max() == pytest.approx(56.25)  # 1.875 |qf - q0| / T
    assert np.abs(qdd5).max() == pytest.approx(100.0 * np.sqrt(3.0), rel=1e-5)


# --------------------------------------------------------------------------
# polynomials
# --------------------------------------------------------------------------


@SETTINGS
@given(q0=val, v0=val, qf=val, vf=val, t0=start, T=duration)
def test_cubic_meets_its_boundary_conditions(q0, v0, qf, vf, t0, T):
    q, qd, _ = cubic(q0, v0, qf, vf, t0, t0 + T, [t0, t0 + T])
    np.testing.assert_allclose(q, [q0, qf], atol=1e-9)
    np.testing.assert_allclose(qd, [v0, vf], atol=1e-9)


@SETTINGS
@given(q0=val, v0=val, a0=val, qf=val, vf=val, af=val, t0=start, T=duration)
def test_quintic_meets_its_boundary_conditions(q0, v0, a0, qf, vf, af, t0, T):
    q, qd, qdd = quintic(q0, v0, a0, qf, vf, af, t0, t0 + T, [t0, t0 + T])
    np.testing.assert_allclose(q, [q0, qf], atol=1e-9)
    np.testing.assert_allclose(qd, [v0, vf], atol=1e-9)
    np.testing.assert_allclose(qdd, [a0, af], atol=1e-8)


@SETTINGS
@given(q0=val, v0=val, a0=val, qf=val, vf=val, af=val, t0=start, T=duration)
def test_absolute_time_coefficients_give_the_same_polynomial(q0, v0, a0, qf, vf, af, t0, T):
    t = np.linspace(t0, t0 + T, 7)
    c3 = cubic_coefficients(q0, v0, qf, vf, t0, t0 + T)
    np.testing.assert_allclose(np.polyval(c3[::-1], t), cubic(q0, v0, qf, vf, t0, t0 + T, t).q,
                               atol=1e-7)
    c5 = quintic_coefficients(q0, v0, a0, qf, vf, af, t0, t0 + T)
    q5 = quintic(q0, v0, a0, qf, vf, af, t0, t0 + T, t).q
    np.testing.assert_allclose(np.polyval(c5[::-1], t), q5, atol=1e-6)


def test_polynomial_derivatives_equal_finite_differences():
    finite_difference_check(lambda t: cubic(0.3, 1.0, -1.2, -0.5, 0.5, 2.0, t), 0.5, 2.0)
    finite_difference_check(
        lambda t: quintic(0.3, 1.0, -2.0, -1.2, -0.5, 3.0, 0.5, 2.0, t), 0.5, 2.0)


def test_vector_boundary_values_give_one_column_per_joint():
    q0, qf = np.array([0.0, 1.0, -2.0]), np.array([1.0, 1.0, 2.0])
    t = np.linspace(0.0, 2.0, 11)
    q, qd, qdd = cubic(q0, 0.0, qf, 0.0, 0.0, 2.0, t)
    assert q.shape == qd.shape == qdd.shape == (11, 3)
    for j in range(3):
        np.testing.assert_allclose(q[:, j], cubic(q0[j], 0.0, qf[j], 0.0, 0.0, 2.0, t).q)
    assert cubic_coefficients(q0, 0.0, qf, 0.0, 0.0, 2.0).shape == (4, 3)
    assert quintic(q0, 0, 0, qf, 0, 0, 0.0, 2.0, t).q.shape == (11, 3)
    assert np.ndim(cubic(q0[0], 0.0, qf[0], 0.0, 0.0, 2.0, 1.0).q) == 0  # scalar t
    assert cubic(q0, 0.0, qf, 0.0, 0.0, 2.0, 1.0).q.shape == (3,)


def test_trajectory_continues_with_boundary_velocity_outside_its_interval():
    q, qd, qdd = cubic(1.0, 0.5, 2.0, -1.0, 1.0, 3.0, [0.0, 4.0])
    np.testing.assert_allclose(q, [1.0 - 0.5, 2.0 - 1.0])
    np.testing.assert_allclose(qd, [0.5, -1.0])
    np.testing.assert_allclose(qdd, [0.0, 0.0])
    q, qd, _ = quintic(1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 3.0, [-5.0, 10.0])
    np.testing.assert_allclose(q, [1.0, 2.0])
    np.testing.assert_allclose(qd, [0.0, 0.0])


def test_final_time_must_follow_initial_time():
    with pytest.raises(ValueError, match="later than t0"):
        cubic(0.0, 0.0, 1.0, 0.0, 1.0, 1.0, [1.0])
    with pytest.raises(ValueError, match="later than t0"):
        lspb(0.0, 1.0, 2.0, 1.0, [1.0])


# --------------------------------------------------------------------------
# LSPB
# --------------------------------------------------------------------------


@SETTINGS
@given(q0=val, dq=st.floats(0.1, 5.0), sign=st.sampled_from([1.0, -1.0]), t0=start, T=duration,
       frac=st.floats(0.01, 1.0))
def test_lspb_meets_ends_cruises_at_v_and_is_continuous_at_blends(q0, dq, sign, t0, T, frac):
    qf = q0 + sign * dq
    v = dq / T * (1.0 + frac)  # inside the feasible band (dq/T, 2 dq/T]
    tb = T - dq / v
    eps = 1e-9
    t = t0 + np.array([0.0, tb - eps, tb + eps, T - tb - eps, T - tb + eps, T])
    q, qd, qdd = lspb(q0, qf, t0, t0 + T, t, v=v)
    np.testing.assert_allclose(q[[0, -1]], [q0, qf], atol=1e-12)
    np.testing.assert_allclose(qd[[0, -1]], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(q[1], q[2], atol=1e-7)  # continuous at the blends
    np.testing.assert_allclose(q[3], q[4], atol=1e-7)
    np.testing.assert_allclose(qd[1:5], sign * v, rtol=1e-6, atol=1e-6)  # cruise speed
    if tb > 2 * eps and T - 2 * tb > 2 * eps:
        np.testing.assert_allclose(qdd[1], sign * v / tb, rtol=1e-9)  # blend a = v / tb
        assert qdd[2] == 0.0


def test_lspb_derivatives_equal_finite_differences():
    T, dq, v = 2.0, 1.5, 1.0
    tb = T - dq / v
    finite_difference_check(lambda t: lspb(0.5, 2.0, 0.0, T, t, v=v), 0.0, T, breaks=(tb, T - tb))
    finite_difference_check(lambda t: lspb(0.5, 2.0, 0.0, T, t), 0.0, T, breaks=(T / 3, 2 * T / 3))


def test_lspb_default_blends_for_a_third_of_the_duration():
    t = np.array([0.999, 1.001, 1.5, 1.999, 2.001])
    q, qd, qdd = lspb(0.0, -3.0, 0.0, 3.0, t)
    assert qdd[0] < 0.0 and qdd[4] > 0.0  # moving down: decelerate ... brake upwards
    np.testing.assert_array_equal(qdd[1:4], 0.0)  # cruise between T/3 and 2T/3
    np.testing.assert_allclose(qd[1:4], -1.5)  # 1.5 (qf - q0) / T
    assert q[2] == pytest.approx(-1.5)  # mid-way at mid-time


def test_lspb_rejects_an_infeasible_cruise_speed_with_its_range():
    with pytest.raises(ValueError, match=r"v = 0.5 too small .* 0.5 < v <= 1"):
        lspb(0.0, 1.0, 0.0, 2.0, [0.0], v=0.5)
    with pytest.raises(ValueError, match=r"v = 1.2 too large"):
        lspb(0.0, 1.0, 0.0, 2.0, [0.0], v=1.2)
    # the upper end is the bang-bang profile and is allowed
    q, qd, _ = lspb(0.0, 1.0, 0.0, 2.0, [1.0, 2.0], v=1.0)
    np.testing.assert_allclose(q, [0.5, 1.0])
    np.testing.assert_allclose(qd, [1.0, 0.0], atol=1e-12)


def test_lspb_vector_keeps_joints_without_motion_at_rest():
    q, qd, qdd = lspb([0.0, 2.0], [1.0, 2.0], 0.0, 1.0, np.linspace(0, 1, 5), v=[1.5, 0.3])
    assert q.shape == (5, 2)
    np.testing.assert_array_equal(q[:, 1], 2.0)
    np.testing.assert_array_equal(qd[:, 1], 0.0)
    np.testing.assert_allclose(q[[0, -1], 0], [0.0, 1.0])


def test_min_time_lspb_is_bang_bang_within_the_acceleration_limit():
    a_max = 3.0
    T = lspb_min_time_duration(1.0, -2.0, a_max=a_max)
    assert T == pytest.approx(2.0 * np.sqrt(3.0 / a_max))
    t = np.linspace(0.0, T, 4001)
    q, qd, qdd = lspb_min_time(1.0, -2.0, 0.0, t, a_max=a_max)
    assert q[-1] == pytest.approx(-2.0) and qd[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.abs(qdd).max() == pytest.approx(a_max)
    # it is the fastest feasible LSPB: same as lspb at its largest cruise speed, 2 |dq| / T
    ref = lspb(1.0, -2.0, 0.0, T, t, v=2 * 3.0 / T)
    np.testing.assert_allclose(q, ref.q, atol=1e-12)
    finite_difference_check(lambda s: lspb_min_time(1.0, -2.0, 0.0, s, a_max=a_max), 0.0, T,
                            breaks=(T / 2,))


def test_min_time_lspb_cruises_at_the_speed_limit_when_bang_bang_is_too_fast():
    a_max, v_max, dq = 4.0, 1.0, 1.0  # bang-bang would peak at sqrt(a dq) = 2 > v_max
    T = lspb_min_time_duration(0.0, dq, a_max=a_max, v_max=v_max)
    assert T == pytest.approx(dq / v_max + v_max / a_max)
    q, qd, qdd = lspb_min_time(0.0, dq, 0.0, np.linspace(0.0, T, 1001), a_max=a_max, v_max=v_max)
    assert np.abs(qd).max() == pytest.approx(v_max)
    assert np.abs(qdd).max() == pytest.approx(a_max)
    assert q[-1] == pytest.approx(dq)


def test_min_time_lspb_vector_synchronises_joints_within_their_limits():
    q0, qf = np.array([0.0, 0.0, 1.0]), np.array([2.0, -0.5, 1.0])
    a_max = np.array([1.0, 2.0, 1.0])
    T = lspb_min_time_duration(q0, qf, a_max=a_max)
    assert T == pytest.approx(2.0 * np.sqrt(2.0))  # joint 0 is the slowest
    t = np.linspace(-0.5, T + 0.5, 3001)
    q, qd, qdd = lspb_min_time(q0, qf, 0.0, t, a_max=a_max)
    np.testing.assert_allclose(q[-1], qf, atol=1e-12)
    np.testing.assert_allclose(q[0], q0, atol=1e-12)
    assert np.all(np.abs(qdd) <= a_max * (1 + 1e-12))
    np.testing.assert_allclose(np.abs(qdd).max(axis=0), [1.0, 2.0, 0.0])
    with pytest.raises(ValueError, match="a_max"):
        lspb_min_time(0.0, 1.0, 0.0, t, a_max=0.0)


# --------------------------------------------------------------------------
# via points
# --------------------------------------------------------------------------


def test_heuristic_via_velocities_average_slopes_of_same_sign_else_stop():
    v = via_velocities([0.0, 2.0, 3.0, 1.0, 1.0], [0.0, 1.0, 3.0, 4.0, 5.0])
    # slopes 2, 0.5, -2, 0: mean of 2 and 0.5; sign change -> 0; zero slope -> 0
    np.testing.assert_allclose(v, [0.0, 1.25, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_via_points_pass_through_every_point_with_continuous_velocity(kind):
    qs = np.array([[0.0, 1.0], [1.0, 0.5], [3.0, 0.0], [2.0, 1.0]])
    ts = np.array([0.0, 1.0, 2.5, 3.0])
    s = via_points(qs, ts, ts, kind=kind)
    np.testing.assert_allclose(s.q, qs, atol=1e-12)
    np.testing.assert_allclose(s.qd, via_velocities(qs, ts), atol=1e-12)
    eps = 1e-8
    left = via_points(qs, ts, ts[1:-1] - eps, kind=kind)
    right = via_points(qs, ts, ts[1:-1] + eps, kind=kind)
    np.testing.assert_allclose(left.q, right.q, atol=1e-6)
    np.testing.assert_allclose(left.qd, right.qd, atol=1e-6)
    if kind == "quintic":  # accelerations at the points are zero on both sides
        np.testing.assert_allclose(left.qdd, right.qdd, atol=1e-5)
    for j in range(2):
        finite_difference_check(lambda t, j=j: tuple(x[:, j] for x in via_points(
            qs, ts, t, kind=kind)), ts[0], ts[-1], breaks=ts)


def test_via_points_segments_are_the_point_to_point_polynomials():
    qs, ts, vs = [0.0, 1.0, -1.0], [0.0, 2.0, 3.0], [0.0, -0.5, 0.2]
    t = np.linspace(2.0, 3.0, 9)
    got = via_points(qs, ts, t, vs=vs)
    ref = cubic(1.0, -0.5, -1.0, 0.2, 2.0, 3.0, t)
    np.testing.assert_allclose(got.q, ref.q, atol=1e-12)
    got5 = via_points(qs, ts, t, kind="quintic", vs=vs, accs=[0.0, 1.0, 2.0])
    ref5 = quintic(1.0, -0.5, 1.0, -1.0, 0.2, 2.0, 2.0, 3.0, t)
    np.testing.assert_allclose(got5.qdd, ref5.qdd, atol=1e-9)


def test_via_points_refuse_bad_input():
    with pytest.raises(ValueError, match="increase strictly"):
        via_points([0.0, 1.0, 2.0], [0.0, 1.0, 1.0], [0.5])
    with pytest.raises(ValueError, match="kind"):
        via_points([0.0, 1.0], [0.0, 1.0], [0.5], kind="spline")
    with pytest.raises(ValueError, match="shape"):
        via_points([0.0, 1.0], [0.0, 1.0, 2.0], [0.5])
