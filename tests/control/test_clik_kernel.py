"""The compiled CLIK law equals its numpy statement (app.arm.ik.tracking) on every robot.

References: `app.arm.ik.clik_rate` (the law as written), `clik_step` (its Euler and
midpoint integration), `app.arm.jacobian.jacobian_derivative` (∂J/∂q), the paths of
`app.arm.ik.paths` and numpy's LAPACK SVD.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import app.control.clik_kernel
from app.arm.dh import fkine
from app.arm.ik import OBJECTIVES, Circle, Hold, Line, TaskSample, clik_rate, clik_step
from app.arm.ik.solutions import in_limits
from app.arm.jacobian import jacobian, jacobian_derivative
from app.arm.velocity import task_rows
from app.control.clik_kernel import (
    INFO,
    _frames,
    _jacobian_derivative,
    _reference,
    clik_sample,
    clik_steps,
    dh_arrays,
    path_array,
    svd_small,
)
from app.robots import load

ROBOTS = ["articulated-6r", "planar-2r", "planar-3r", "rrt", "cylindrical-3", "tr-robot"]
CODE = {None: -1, "joint-limit distance": 0, "manipulability": 1}


def rows_of(robot, orientation):
    """clik_rate's default task rows (app.arm.ik.tracking._rows)."""
    from app.arm.ik.tracking import _rows

    return np.array(_rows(robot, 6 if orientation else 3, orientation, None), dtype=np.int64)


def kernel(robot, q, path, t, orientation, objective, k0, K=5.0, lam_max=0.05):
    dh, kinds = dh_arrays(robot)
    qd, info = np.empty(robot.n), np.empty(INFO)
    clik_sample(dh, kinds, q, path_array(path), t, rows_of(robot, orientation),
                np.array([K, lam_max, 0.05, k0]), CODE[objective], np.array(robot.q_limits),
                np.array(task_rows(robot, "auto"), dtype=np.int64), qd, info)
    return qd, info


def random_q(robot, rng):
    lo, hi = robot.q_limits
    return rng.uniform(np.maximum(lo, -3.0), np.minimum(hi, 3.0))


@pytest.mark.parametrize("name", ROBOTS)
def test_the_jacobian_derivative_equals_app_arm(name):
    robot = load(name)
    dh, kinds = dh_arrays(robot)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = random_q(robot, rng)
        np.testing.assert_allclose(_jacobian_derivative(_frames(dh, kinds, q), kinds),
                                   jacobian_derivative(robot, q), atol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("orientation", [None, "axis-angle"])
@pytest.mark.parametrize("objective", [None, "joint-limit distance", "manipulability"])
def test_the_law_equals_clik_rate(name, orientation, objective):
    """qd, σ_min, λ, ‖e_p‖, the angle of R_d Rᵀ and ‖J_v qd‖ as app.arm.ik.clik_rate gives
    them, at random q, targets and reference velocities, with and without the null space."""
    robot = load(name)
    rng = np.random.default_rng(2)
    for _ in range(6):
        q = random_q(robot, rng)
        T = fkine(robot, random_q(robot, rng))
        circle = Circle(T[:3, 3], 0.1, 3.0, T[:3, :3])
        t = rng.uniform(0.0, 3.0)
        k0 = 2.0 if objective else 0.0
        ref = clik_rate(robot, q, circle(t), K=5.0, orientation=orientation, k0=k0,
                        objective=OBJECTIVES[objective] if objective else None)
        qd, info = kernel(robot, q, circle, t, orientation, objective, k0)
        np.testing.assert_allclose(qd, ref.qd, atol=1e-9 * max(1.0, np.abs(ref.qd).max()))
        assert info[3] == pytest.approx(ref.sigma_min, abs=1e-12)
        assert info[4] == pytest.approx(ref.lam, abs=1e-12)
        assert info[0] == pytest.approx(ref.e_pos, abs=1e-12)
        assert info[1] == pytest.approx(ref.e_rot, abs=1e-12)
        assert info[2] == pytest.approx(np.linalg.norm(ref.e), abs=1e-12)
        assert info[6] == pytest.approx(np.linalg.norm(jacobian(robot, q)[:3] @ ref.qd),
                                        abs=1e-9)
        assert info[7] == pytest.approx(np.linalg.norm(ref.v_null), abs=1e-9)
        if objective:
            assert info[5] == pytest.approx(OBJECTIVES[objective](robot, q).value, abs=1e-12)
        np.testing.assert_allclose(info[8:11], fkine(robot, q)[:3, 3], atol=1e-12)
        np.testing.assert_allclose(info[11:14], circle(t).p, atol=1e-12)
        assert info[14] == float(in_limits(robot, q))


def test_damping_near_the_shoulder_singularity_equals_clik_rate():
    """σ_min < ε: λ² = λ_max² (1 − (σ/ε)²) and the damped rates, as app.arm.ik."""
    robot = load("articulated-6r")
    q = robot.pose("shoulder") + np.radians([0, 0.5, 0, 0, 0, 0])
    T = fkine(robot, robot.pose("ready"))
    goal = Hold(T[:3, 3], T[:3, :3])
    ref = clik_rate(robot, q, goal(0.0), K=5.0, orientation="axis-angle", lambda_max=0.1)
    qd, info = kernel(robot, q, goal, 0.0, "axis-angle", None, 0.0, lam_max=0.1)
    assert 0.0 < ref.lam < 0.1 and info[4] == pytest.approx(ref.lam, abs=1e-12)
    np.testing.assert_allclose(qd, ref.qd, atol=1e-9)


@pytest.mark.parametrize("path", [
    Hold(np.array([0.3, 0.1, 0.5])),
    Circle(np.array([0.4, 0.1, 0.6]), 0.12, 3.0, normal=np.array([0.3, -0.4, 0.8])),
    Line(np.array([0.1, 0.0, 0.2]), np.array([0.3, -0.2, 0.2]), 2.0)])
def test_the_reference_equals_the_path(path):
    a = path_array(path)
    for t in np.linspace(0.0, 3.0, 11):
        x = _reference(a, t)
        np.testing.assert_allclose(x[:3], path(t).p, atol=1e-14)
        np.testing.assert_allclose(x[3:6], path(t).v, atol=1e-14)
        np.testing.assert_allclose(x[6:], 0.0)
    with pytest.raises(ValueError, match="Hold, Circle or Line"):
        path_array(TaskSample(0.0, np.zeros(3), np.zeros(3)))


@pytest.mark.parametrize("method", ["euler", "midpoint"])
@pytest.mark.parametrize("name,orientation,k0", [("articulated-6r", "axis-angle", 0.0),
                                                  ("articulated-6r", None, 5.0),
                                                  ("planar-3r", None, 5.0)])
def test_clik_steps_integrate_like_clik_step(method, name, orientation, k0):
    """k steps in one call follow app.arm.ik.clik_step step for step along a circle, and
    leave the law at the end in qd and info."""
    robot = load(name)
    q0 = robot.pose("home")
    T = fkine(robot, q0)
    circle = Circle(T[:3, 3] + [0.02, 0.0, 0.0], 0.05, 2.0, T[:3, :3])
    opts = {"K": 5.0, "orientation": orientation, "k0": k0,
            "objective": OBJECTIVES["joint-limit distance"] if k0 else None}
    q = q0.copy()
    for k in range(40):
        q, _ = clik_step(robot, q, circle, k * 1e-3, 1e-3, method=method, **opts)
    dh, kinds = dh_arrays(robot)
    qd, info = np.empty(robot.n), np.empty(INFO)
    gains = np.array([5.0, 0.05, 0.05, k0])
    args = (rows_of(robot, orientation), gains, 0, np.array(robot.q_limits),
            np.array(task_rows(robot, "auto"), dtype=np.int64))
    x = q0.copy()
    for chunk in range(10):   # 10 calls of 4 steps, qd handed on
        x = clik_steps(dh, kinds, x, path_array(circle), chunk * 4e-3, 1e-3, 4,
                       method == "midpoint", *args[:2], args[2], args[3], args[4], qd,
                       chunk > 0, info)
    np.testing.assert_allclose(x, q, atol=1e-12)
    end = clik_rate(robot, q, circle(0.04), **opts)
    np.testing.assert_allclose(qd, end.qd, atol=1e-9)
    assert info[0] == pytest.approx(end.e_pos, abs=1e-12)


def test_small_svd_equals_lapack():
    rng = np.random.default_rng(0)
    for shape in [(6, 6), (3, 6), (2, 3), (3, 2), (6, 3), (1, 3), (3, 3)]:
        for trial in range(60):
            A = rng.normal(size=shape)
            if trial % 3 == 0:            # rank deficient
                A[-1] = 0.7 * A[0]
            U, s, Vt = svd_small(A)
            ref = np.linalg.svd(A, compute_uv=False)
            np.testing.assert_allclose(s, ref, atol=1e-13 * ref[0])
            np.testing.assert_allclose(U @ np.diag(s) @ Vt, A, atol=1e-13)
            np.testing.assert_allclose(Vt @ Vt.T, np.eye(len(s)), atol=1e-12)
            np.testing.assert_allclose(U.T @ U, np.eye(len(s)), atol=1e-12)


def test_bad_shapes_are_refused():
    robot_dh = np.zeros((2, 4))
    with pytest.raises(ValueError, match="path \\(21,\\)"):
        clik_sample(robot_dh, np.zeros(2, np.int64), np.zeros(2), np.zeros(5), 0.0,
                    np.array([0, 1]), np.zeros(4), -1, np.zeros((2, 2)), np.array([0, 1]),
                    np.empty(2), np.empty(INFO))
    with pytest.raises(ValueError, match="task rows"):
        clik_sample(robot_dh, np.zeros(2, np.int64), np.zeros(2), np.zeros(21), 0.0,
                    np.array([0, 7]), np.zeros(4), -1, np.zeros((2, 2)), np.array([0, 1]),
                    np.empty(2), np.empty(INFO))


def test_docstring_examples():
    assert doctest.testmod(app.control.clik_kernel).failed == 0
