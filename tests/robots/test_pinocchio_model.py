"""The numpy lecture dynamics (seed 000 eq. 4.1/4.2, App. C) against Pinocchio.

Every catalogue robot (`app.robots.names()`, so new entries join automatically)
and random DH robots with random inertial parameters, revolute and prismatic
joints, random base mounting and friction: RNE == pin.rnea, Walker-Orin
M == pin.crba, b == pin.nonLinearEffects, G == pin.computeGeneralizedGravity,
each to 1e-9 relative on 100 random states. Pinocchio has no viscous joint
friction, so F_D qd is added to its torques.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from app.arm import dynamics as dyn
from app.arm.robot import Link, Robot
from app.robots import load, names
from app.robots.pinocchio_model import build_model, friction

N_STATES = 100
RTOL = 1e-9


def random_robot(seed: int, kinds: str) -> Robot:
    """A DH chain with random geometry, inertia (positive definite), friction and mounting."""
    rng = np.random.default_rng(seed)
    links = []
    for kind in kinds:
        A = rng.normal(size=(3, 3))
        links.append(Link(
            kind=kind, theta=rng.uniform(-np.pi, np.pi), d=rng.uniform(-0.5, 0.5),
            a=rng.uniform(-0.5, 0.5), alpha=rng.uniform(-np.pi, np.pi),
            m=rng.uniform(0.2, 5.0), s=rng.normal(scale=0.2, size=3),
            I=0.05 * (A @ A.T) + 0.01 * np.eye(3), fd=rng.uniform(0.0, 2.0),
            q_min=-1.0 if kind == "P" else -np.pi, q_max=1.0 if kind == "P" else np.pi))
    T_w_0 = np.eye(4)
    T_w_0[:3, :3] = pin.rpy.rpyToMatrix(*rng.uniform(-np.pi, np.pi, size=3))
    T_w_0[:3, 3] = rng.normal(size=3)
    return Robot(name=f"random-{kinds}", links=tuple(links), T_w_0=T_w_0)


RANDOM = {f"random-{k}": (i, k) for i, k in enumerate(["R", "P", "RP", "PRR", "RRPRPR", "RRRRRR"])}


def get_robot(name: str) -> Robot:
    if name in RANDOM:
        return random_robot(*RANDOM[name])
    try:
        return load(name)
    except ModuleNotFoundError as exc:  # the catalogue lands module by module
        pytest.skip(f"catalogue robot {name!r} not written yet ({exc.name})")


ROBOTS = [*names(), *RANDOM]


def states(robot: Robot, seed: int = 7):
    rng = np.random.default_rng(seed)
    lo, hi = robot.q_limits
    for _ in range(N_STATES):
        q = rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))
        yield q, rng.normal(scale=2.0, size=robot.n), rng.normal(scale=5.0, size=robot.n)


def assert_rel(actual: np.ndarray, ref: np.ndarray, what: str) -> None:
    scale = max(1.0, float(np.abs(ref).max()))
    err = float(np.abs(actual - ref).max())
    assert err <= RTOL * scale, f"{what}: max error {err:.3e} vs scale {scale:.3e}"


@pytest.fixture(params=ROBOTS)
def robot_and_model(request):
    robot = get_robot(request.param)
    model = build_model(robot)
    return robot, model, model.createData()


def test_rne_equals_pinocchio_rnea_plus_friction(robot_and_model):
    robot, model, data = robot_and_model
    for q, qd, qdd in states(robot):
        ref = pin.rnea(model, data, q, qd, qdd) + friction(robot, qd)
        assert_rel(dyn.rne(robot, q, qd, qdd), ref, "rne")


def test_walker_orin_mass_matrix_equals_pinocchio_crba(robot_and_model):
    robot, model, data = robot_and_model
    for q, _, _ in states(robot):
        upper = np.triu(pin.crba(model, data, q))
        assert_rel(dyn.mass_matrix(robot, q), upper + np.triu(upper, 1).T, "M")


def test_bias_equals_pinocchio_nonlinear_effects_plus_friction(robot_and_model):
    robot, model, data = robot_and_model
    for q, qd, _ in states(robot):
        ref = pin.nonLinearEffects(model, data, q, qd) + friction(robot, qd)
        assert_rel(dyn.bias(robot, q, qd), ref, "b")


def test_gravity_equals_pinocchio_generalized_gravity(robot_and_model):
    robot, model, data = robot_and_model
    for q, _, _ in states(robot):
        assert_rel(dyn.gravity(robot, q), pin.computeGeneralizedGravity(model, data, q), "G")


def test_external_wrench_on_tool_maps_through_the_jacobian_transpose(robot_and_model):
    """f_ext, n_ext act ON the tool at K_n (K_0 coordinates): tau = -J^T [f_ext; n_ext]."""
    robot, model, data = robot_and_model
    frame = model.getFrameId(f"K{robot.n}")
    rng = np.random.default_rng(3)
    for q, qd, qdd in list(states(robot))[:20]:
        f_ext, n_ext = rng.normal(scale=20.0, size=3), rng.normal(scale=5.0, size=3)
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        tau_wrench = dyn.rne(robot, q, qd, qdd, f_ext=f_ext, n_ext=n_ext) - dyn.rne(
            robot, q, qd, qdd)
        assert_rel(tau_wrench, -J.T @ np.concatenate([f_ext, n_ext]), "J^T wrench")


def test_energies_equal_pinocchio_kinetic_and_potential_energy(robot_and_model):
    robot, model, data = robot_and_model
    for q, qd, _ in list(states(robot))[:30]:
        assert_rel(np.array(dyn.kinetic_energy(robot, q, qd)),
                   np.array(pin.computeKineticEnergy(model, data, q, qd)), "K")
        assert_rel(np.array(dyn.potential_energy(robot, q)),
                   np.array(pin.computePotentialEnergy(model, data, q)), "P")


def test_builder_friction_matches_the_lecture_friction_term(robot_and_model):
    robot, _, _ = robot_and_model
    qd = np.linspace(-1.0, 2.0, robot.n)
    np.testing.assert_allclose(friction(robot, qd), [lk.fd * v for lk, v in
                                                    zip(robot.links, qd, strict=True)])
    np.testing.assert_allclose(dyn.friction(robot, qd), friction(robot, qd))
