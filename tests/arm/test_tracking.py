"""CLIK as a time-stepped velocity law, paths and the null space (app.arm.ik.tracking, .paths,
.nullspace): LABS.md §4.3 claim 4.

References: the closed-loop error law e_dot + K e = 0 of seed 001 §3.3.2 (e^-K t),
finite differences of the paths and objectives, and fkine of the integrated joints.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.arm.dh import fkine, frames
from app.arm.ik import (
    OBJECTIVES,
    Circle,
    Hold,
    Line,
    clik_rate,
    clik_step,
    joint_limit_distance,
    manipulability_objective,
    singular_line,
    through_singularity,
)
from app.arm.jacobian import RepresentationSingularityError, jacobian
from app.arm.velocity import SingularJacobianError

DT = 1e-3


def run(robot, q0, path, t_end, **options):
    """Integrate clik_step at DT from q0 over [0, t_end]: q (k+1, n) and the k rates."""
    q, qs, rates = np.asarray(q0, float), [np.asarray(q0, float)], []
    for k in range(int(round(t_end / DT))):
        q, r = clik_step(robot, q, path, k * DT, DT, **options)
        qs.append(q)
        rates.append(r)
    return np.array(qs), rates


# -- fixed target: e(t) = e(0) exp(-K t) ------------------------------------------------


@pytest.mark.parametrize("orientation", ["abc", "zyz", "axis-angle", None])
@pytest.mark.parametrize("method", ["euler", "midpoint"])
def test_clik_error_falls_to_e_minus_one_after_one_time_constant(orientation, method, catalogue):
    """K = 5 /s, dt = 1 ms, fixed target: ||e(0.2 s)|| / ||e(0)|| = e^-1 = 0.368 +- 3 %."""
    arm = catalogue("articulated-6r")
    ready = arm.pose("ready")
    T = fkine(arm, ready)
    goal = Hold(T[:3, 3], T[:3, :3] if orientation else None)
    q0 = ready + np.radians([3.0, -2.0, 4.0, 5.0, -3.0, 2.0])
    opts = {"K": 5.0, "orientation": orientation, "method": method}
    qs, rates = run(arm, q0, goal, 0.2, **opts)
    e0 = np.linalg.norm(rates[0].e)
    e1 = np.linalg.norm(clik_rate(arm, qs[-1], goal(0.2), K=5.0, orientation=orientation).e)
    assert e0 > 0.04
    assert e1 / e0 == pytest.approx(np.exp(-1.0), rel=0.03)
    assert all(r.lam == 0.0 for r in rates)   # away from singularities: no damping


def test_clik_error_decays_exponentially_at_every_instant(catalogue):
    """ln ||e|| falls with slope -K (position task of the planar elbow)."""
    robot = catalogue("planar-2r")
    q0 = robot.pose("home")
    goal = Hold(fkine(robot, q0)[:3, 3] + [0.05, -0.03, 0.0])
    _, rates = run(robot, q0, goal, 0.6, K=5.0, orientation=None,
                   method="midpoint")
    t = np.arange(len(rates)) * DT
    slope = np.polyfit(t, np.log([r.e_pos for r in rates]), 1)[0]
    assert slope == pytest.approx(-5.0, rel=1e-3)


@pytest.mark.parametrize("orientation", ["axis-angle", "abc", None])
def test_planar_3r_task_rows_are_x_y_and_the_yaw(orientation, catalogue):
    """For a planar arm the zero rows (v_z, omega_x, omega_y) are left out: with an
    orientation the 3R's task (x, y, yaw) is square and regular, e falls as e^-Kt."""
    arm = catalogue("planar-3r")
    q_goal = arm.pose("home")
    T = fkine(arm, q_goal)
    goal = Hold(T[:3, 3], T[:3, :3] if orientation else None)
    qs, rates = run(arm, q_goal + np.radians([4.0, -3.0, 5.0]), goal, 0.2, K=5.0,
                    orientation=orientation)
    m = 2 if orientation is None else 3
    assert rates[0].e.shape == (m,) and rates[0].lam == 0.0
    e1 = np.linalg.norm(clik_rate(arm, qs[-1], goal(0.2), K=5.0, orientation=orientation).e)
    assert e1 / np.linalg.norm(rates[0].e) == pytest.approx(np.exp(-1.0), rel=0.03)
    with pytest.raises(ValueError, match="rows must be distinct"):
        clik_rate(arm, q_goal, goal(0.0), K=5.0, orientation=orientation, rows=(0, 7))


# -- path following: drift without feedback ---------------------------------------------


def test_circle_without_feedback_drifts_linearly_with_K_5_it_stays_below_0_1_mm(catalogue):
    """Seed 001 §3.3.2 on the 6R, circle rho = 0.1 m, P = 4 s, dt = 1 ms (explicit Euler):
    K = 0 accumulates the integration error (sampled once per period it is k e(P)),
    K = 5 /s keeps it bounded below 1e-4 m."""
    arm = catalogue("articulated-6r")
    q0 = arm.pose("ready")
    T = fkine(arm, q0)
    circle = Circle(T[:3, 3], 0.1, 4.0, T[:3, :3])
    per = 4000
    _, open_loop = run(arm, q0, circle, 3 * per * DT, K=0.0, orientation="abc")
    _, closed = run(arm, q0, circle, 2 * per * DT, K=5.0, orientation="abc")
    e_open = np.array([open_loop[k * per - 1].e_pos for k in (1, 2, 3)])
    np.testing.assert_allclose(e_open / e_open[0], [1, 2, 3], rtol=0.02)
    assert e_open[0] > 5e-5
    e_closed = np.array([r.e_pos for r in closed])
    assert e_closed.max() < 1e-4 and e_closed[-1] < e_open[1] / 5
    assert e_closed[2 * per - 1] == pytest.approx(e_closed[per - 1], rel=0.01)   # no growth


# -- null space: self-motion of the 6R with a position task ------------------------------


def test_null_space_moves_the_joints_while_the_tcp_stands_still(catalogue):
    """Seed 001 §3.3.1, position-only task on the 6R (3 of 6 rows), k0 = 5 /s: the joints
    move toward mid-range while ||v_TCP|| = ||J_v qd|| < 1e-9 m/s (midpoint rule)."""
    arm = catalogue("articulated-6r")
    ready = arm.pose("ready")
    goal = Hold(fkine(arm, ready)[:3, 3])
    opts = {"K": 5.0, "orientation": None, "k0": 5.0, "objective": joint_limit_distance}
    qs, rates = run(arm, ready, goal, 2.0, method="midpoint", **opts)
    assert np.degrees(np.abs(qs[-1] - ready).max()) > 2.0
    v_tcp = [np.linalg.norm(jacobian(arm, q)[:3] @ r.qd) for q, r in zip(qs, rates,
                                                                         strict=False)]
    assert max(v_tcp) < 1e-9
    assert joint_limit_distance(arm, qs[-1]).value > joint_limit_distance(arm, ready).value
    np.testing.assert_allclose(fkine(arm, qs[-1])[:3, 3], goal.p, atol=1e-10)
    # explicit Euler: the null-space part still moves nothing, the K e term corrects the
    # second-order drift of each step (||J_v qd|| ~ 1e-7 m/s)
    qs_e, rates_e = run(arm, ready, goal, 0.5, method="euler", **opts)
    for q, r in zip(qs_e, rates_e, strict=False):
        assert np.linalg.norm(jacobian(arm, q)[:3] @ r.v_null) < 1e-12
        assert np.linalg.norm(jacobian(arm, q)[:3] @ r.qd) < 1e-6
    still, _ = run(arm, ready, goal, 0.1, K=5.0, orientation=None)
    np.testing.assert_allclose(still[-1], ready, atol=1e-12)   # without k0: no self-motion


def test_planar_3r_elbow_moves_while_the_tip_stays(catalogue):
    """The redundant planar arm (3 joints, tip position in the plane): k0 > 0 moves the
    joints along the self-motion toward mid-range; the tip stays at the target."""
    arm = catalogue("planar-3r")
    q0 = np.radians([-20.0, 130.0, -110.0])
    goal = Hold(fkine(arm, q0)[:3, 3])
    qs, rates = run(arm, q0, goal, 1.0, K=5.0, orientation=None, k0=10.0,
                    objective=joint_limit_distance, method="midpoint")
    assert np.degrees(np.abs(qs[-1] - q0).max()) > 4.0
    assert all(r.e.shape == (2,) and r.lam == 0.0 for r in rates)   # the task is (x, y)
    assert max(np.linalg.norm(jacobian(arm, q)[:3] @ r.qd) for q, r in
               zip(qs, rates, strict=False)) < 1e-8
    np.testing.assert_allclose(fkine(arm, qs[-1])[:3, 3], goal.p, atol=1e-10)


def test_manipulability_in_the_null_space_raises_w(catalogue):
    arm = catalogue("articulated-6r")
    ready = arm.pose("ready")
    goal = Hold(fkine(arm, ready)[:3, 3])
    w = OBJECTIVES["manipulability"]
    qs, _ = run(arm, ready, goal, 0.5, K=5.0, orientation=None, k0=5.0,
                objective=w, method="midpoint")
    assert w(arm, qs[-1]).value > w(arm, ready).value * 1.02
    np.testing.assert_allclose(fkine(arm, qs[-1])[:3, 3], goal.p, atol=1e-8)


@pytest.mark.parametrize("objective", [joint_limit_distance, manipulability_objective])
@pytest.mark.parametrize("name", ["articulated-6r", "planar-2r", "cylindrical-3"])
def test_objective_gradients_equal_finite_differences(objective, name, catalogue):
    robot = catalogue(name)
    rng = np.random.default_rng(3)
    lo, hi = robot.q_limits
    for q in rng.uniform(np.maximum(lo, -3), np.minimum(hi, 3), (4, robot.n)):
        g = objective(robot, q).gradient
        fd = [(objective(robot, q + e).value - objective(robot, q - e).value) / 2e-6
              for e in np.eye(robot.n) * 1e-6]
        np.testing.assert_allclose(g, fd, atol=1e-7)


# -- paths --------------------------------------------------------------------------------


@pytest.mark.parametrize("normal", [(0, 0, 1), (1, 0, 0), (0.3, -0.4, 0.8)])
def test_circle_has_radius_period_and_velocity_of_its_position(normal):
    c = Circle(np.array([0.4, 0.1, 0.6]), 0.12, 3.0, normal=np.array(normal, float))
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    for t in np.linspace(0.0, 3.0, 13):
        s = c(t)
        assert np.linalg.norm(s.p - c.centre) == pytest.approx(0.12)
        assert (s.p - c.centre) @ n == pytest.approx(0.0, abs=1e-15)
        fd = (c(t + 1e-6).p - c(t - 1e-6).p) / 2e-6
        np.testing.assert_allclose(s.v, fd, atol=1e-8)
        assert np.linalg.norm(s.v) == pytest.approx(0.12 * 2 * np.pi / 3.0)
    np.testing.assert_allclose(c(3.0).p, c(0.0).p, atol=1e-15)
    np.testing.assert_allclose(c(0.0).p, [0.4, 0.1, 0.6])


def test_line_goes_out_and_back_with_zero_speed_at_the_ends():
    a, b = np.array([0.1, 0.0, 0.2]), np.array([0.3, -0.2, 0.2])
    ln = Line(a, b, 2.0)
    np.testing.assert_allclose(ln(0.0).p, a)
    np.testing.assert_allclose(ln(1.0).p, b)
    np.testing.assert_allclose(ln(2.0).p, a, atol=1e-15)
    for t in (0.0, 1.0, 2.0):
        np.testing.assert_allclose(ln(t).v, 0.0, atol=1e-15)
    for t in np.linspace(0.05, 1.95, 9):
        np.testing.assert_allclose(ln(t).v, (ln(t + 1e-6).p - ln(t - 1e-6).p) / 2e-6, atol=1e-8)


def test_paths_refuse_bad_parameters():
    with pytest.raises(ValueError, match="period must be > 0"):
        Circle(np.zeros(3), 0.1, 0.0)
    with pytest.raises(ValueError, match="radius must be >= 0"):
        Circle(np.zeros(3), -0.1, 1.0)
    with pytest.raises(ValueError, match="finite 3-vector"):
        Line(np.zeros(2), np.ones(3), 1.0)
    with pytest.raises(ValueError, match="rotation matrix"):
        Hold(np.zeros(3), np.ones((3, 3)))


def test_through_singularity_ends_on_the_singular_configurations(catalogue):
    """Planar elbow: out to the stretched arm (r = a1 + a2); 6R with R held: the wrist
    centre crosses the axis of joint 1 at t = P/4 (shoulder singularity, seed 001 §2.3.2)."""
    planar = catalogue("planar-2r")
    ln = through_singularity(planar, planar.pose("home"), 4.0, orientation=False)
    assert np.linalg.norm(ln(2.0).p) == pytest.approx(0.9)
    arm = catalogue("articulated-6r")
    q0 = arm.pose("home")
    ln = through_singularity(arm, q0, 4.0)
    R = fkine(arm, q0)[:3, :3]
    d6 = arm.links[5].d
    oc = ln(1.0).p - d6 * R[:, 2]
    np.testing.assert_allclose(oc[:2], 0.0, atol=1e-12)
    np.testing.assert_allclose(ln.start - d6 * R[:, 2], frames(arm, q0)[4, :3, 3], atol=1e-12)
    with pytest.raises(ValueError, match="holds the orientation"):
        through_singularity(arm, q0, 4.0, orientation=False)
    tr = catalogue("tr-robot")   # joint 1 slides: across the slide to the stretched rod
    ln = through_singularity(tr, tr.pose("horizontal"), 4.0, orientation=False)
    q_end = np.array([ln.end[2], 0.0])         # x = -L: q2 = 0, q1 = z (seed 000 (A2))
    np.testing.assert_allclose(fkine(tr, q_end)[:3, 3], ln.end, atol=1e-12)
    J = jacobian(tr, q_end)[[0, 2]]
    assert abs(np.linalg.det(J)) < 1e-12 and abs(np.linalg.det(jacobian(tr, tr.pose(
        "horizontal"))[[0, 2]])) > 0.5


@pytest.mark.parametrize("name", ["rrt", "cylindrical-3"])
def test_singular_line_takes_the_tool_point_through_the_axis_of_joint_1(name, catalogue):
    """An arm whose joint 1 turns about z_0: at t = P/4 the tool point is on z_0, where
    column 1 of J, z_0 x (p - o_0), vanishes (finite differences of fkine about q1)."""
    robot = catalogue(name)
    T = fkine(robot, robot.pose("home"))
    ln = singular_line(robot, T, 4.0, orientation=False)
    on_axis = ln(1.0).p
    np.testing.assert_allclose(on_axis[:2], 0.0, atol=1e-12)
    assert on_axis[2] == pytest.approx(T[2, 3])
    np.testing.assert_allclose(ln(2.0).p, [-T[0, 3], -T[1, 3], T[2, 3]], atol=1e-12)
    assert ln.R is None and singular_line(robot, T, 4.0).R is not None
    # a configuration with its tool point on z_0: turning joint 1 does not move it
    q = robot.pose("home").copy()
    for _ in range(50):   # pull the tool onto the axis by Newton steps on (x, y)
        J = jacobian(robot, q)[:2]
        q = q - np.linalg.lstsq(J, fkine(robot, q)[:2, 3], rcond=None)[0]
    assert np.linalg.norm(fkine(robot, q)[:2, 3]) < 1e-10
    e1 = np.eye(robot.n)[0] * 1e-6
    dp = (fkine(robot, q + e1)[:3, 3] - fkine(robot, q - e1)[:3, 3]) / 2e-6
    np.testing.assert_allclose(dp, 0.0, atol=1e-9)


def test_clik_through_the_shoulder_singularity_stays_bounded_with_damping(catalogue):
    """Near sigma_min -> 0 the damped law keeps qd bounded (lambda > 0 there)."""
    arm = catalogue("articulated-6r")
    q0 = arm.pose("home")
    path = through_singularity(arm, q0, 8.0)
    qs, rates = run(arm, q0, path, 4.0, K=5.0, orientation="axis-angle",
                    lambda_max=0.1, sigma_threshold=0.05)
    assert max(r.lam for r in rates) > 0.0
    assert max(np.abs(r.qd).max() for r in rates) < 20.0
    assert min(r.sigma_min for r in rates) < 0.05


def test_clik_reports_representation_singularity_and_refuses_bad_options(catalogue):
    arm = catalogue("articulated-6r")
    home = arm.pose("home")        # tool pointing down: ZYZ theta = pi
    goal = Hold(fkine(arm, home)[:3, 3], fkine(arm, home)[:3, :3])
    with pytest.raises(RepresentationSingularityError, match="axis-angle"):
        clik_rate(arm, home, goal(0.0), K=5.0, orientation="zyz")
    assert np.all(np.isfinite(clik_rate(arm, home, goal(0.0), K=5.0, orientation="abc").qd))
    with pytest.raises(ValueError, match="orientation must be"):
        clik_rate(arm, home, goal(0.0), K=5.0, orientation="quaternion")
    with pytest.raises(ValueError, match="K must be >= 0"):
        clik_rate(arm, home, goal(0.0), K=-1.0)
    with pytest.raises(ValueError, match="dt must be > 0"):
        clik_step(arm, home, goal, 0.0, 0.0, K=1.0)
    with pytest.raises(ValueError, match="method must be"):
        clik_step(arm, home, goal, 0.0, 1e-3, K=1.0, method="rk4")
    stretched = arm.pose("stretched")
    with pytest.raises(SingularJacobianError):
        clik_rate(arm, stretched, Hold(fkine(arm, stretched)[:3, 3])(0.0), K=1.0,
                  orientation=None, lambda_max=0.0)
