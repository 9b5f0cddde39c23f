"""The MuJoCo plant against independent references: Pinocchio, the numpy RNE, seed 000 §4.3.

Every dynamic claim is checked on random states for every catalogue robot and for
a random DH robot with prismatic joints, a tilted base and full inertia tensors.
"""

from __future__ import annotations

import doctest
import time
from dataclasses import replace

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import app.sim.plant
from app.arm import actuators, dynamics
from app.arm.robot import Drive, Link, Robot
from app.robots import load, names
from app.robots.pinocchio_model import build_model, friction
from app.sim.plant import Plant

RTOL = 1e-8


def random_robot(seed: int = 7) -> Robot:
    """RPRRPR arm, random DH and full inertia tensors, base tilted and lifted."""
    rng = np.random.default_rng(seed)
    links = []
    for kind in "RPRRPR":
        A = rng.normal(size=(3, 3))
        links.append(Link(kind=kind, theta=rng.uniform(-3, 3), d=rng.uniform(-0.3, 0.3),
                          a=rng.uniform(-0.3, 0.3), alpha=rng.uniform(-3, 3),
                          m=rng.uniform(0.5, 3), s=0.1 * rng.normal(size=3),
                          I=0.01 * A @ A.T, fd=rng.uniform(0, 1)))
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(0.3, -0.5, 1.0)
    T[:3, 3] = (0.1, 0.2, 0.8)
    return Robot(name="random-rprrpr", links=tuple(links), T_w_0=T)


ROBOTS = [*names(), "random-rprrpr"]


def robot_named(name: str) -> Robot:
    return random_robot() if name == "random-rprrpr" else load(name)


def close(a: np.ndarray, b: np.ndarray, rtol: float = RTOL) -> bool:
    return bool(np.abs(np.asarray(a) - b).max() <= rtol * max(1.0, np.abs(b).max()))


def states(n: int, count: int = 4, seed: int = 0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)


def mj_inverse(plant: Plant, q, qd, qdd) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's inverse dynamics tau and dense M at (q, qd, qdd)."""
    plant.set_state(q, qd)
    d = plant.data
    d.qacc[:] = qdd
    mujoco.mj_inverse(plant.model, d)
    M = np.zeros((plant.n, plant.n))
    mujoco.mj_fullM(plant.model, d, M)
    return d.qfrc_inverse.copy(), M


def pin_dynamics(robot: Robot, q, qd, qdd) -> tuple[np.ndarray, np.ndarray]:
    model = build_model(robot)
    data = model.createData()
    tau = pin.rnea(model, data, q, qd, qdd) + friction(robot, qd)
    M = pin.crba(model, data, q)
    return tau, np.triu(M) + np.triu(M, 1).T


@pytest.mark.parametrize("name", ROBOTS)
def test_inverse_dynamics_and_mass_matrix_equal_pinocchio_and_numpy_rne(name):
    robot = robot_named(name)
    plant = Plant(robot, drives=False)
    for q, qd, qdd in states(robot.n):
        tau_mj, M_mj = mj_inverse(plant, q, qd, qdd)
        tau_pin, M_pin = pin_dynamics(robot, q, qd, qdd)
        assert close(tau_mj, tau_pin), (tau_mj, tau_pin)
        assert close(M_mj, M_pin)
        assert close(tau_mj, dynamics.rne(robot, q, qd, qdd))
        assert close(M_mj, dynamics.mass_matrix(robot, q))


@pytest.mark.parametrize("name", ROBOTS)
def test_frames_equal_pinocchio_dh_frames_in_the_world(name):
    robot = robot_named(name)
    plant = Plant(robot)
    model = build_model(robot)
    data = model.createData()
    for q, _, _ in states(robot.n, count=3, seed=1):
        plant.set_state(q)
        pin.framesForwardKinematics(model, data, q)
        expected = np.array([robot.T_w_0 @ data.oMf[model.getFrameId(f"K{i}")].homogeneous
                             for i in range(robot.n + 1)])
        assert np.abs(plant.frames() - expected).max() < 1e-12
        assert np.abs(plant.tcp() - expected[-1]).max() < 1e-12


def test_capsules_run_from_frame_origin_to_frame_origin():
    robot = random_robot()
    plant = Plant(robot)
    plant.set_state(np.linspace(-1, 1, robot.n))
    F = plant.frames()
    poses, lengths = plant.body_poses()
    half = 0.5 * lengths[:, None] * poses[:, :3, 2]
    assert np.abs(poses[:, :3, 3] - half - F[:-1, :3, 3]).max() < 1e-12
    assert np.abs(poses[:, :3, 3] + half - F[1:, :3, 3]).max() < 1e-12
    for R in poses[:, :3, :3]:
        assert np.abs(R.T @ R - np.eye(3)).max() < 1e-12 and np.linalg.det(R) > 0


def rv6_without_coulomb() -> Robot:
    robot = load("articulated-6r")
    return replace(robot, drive=replace(robot.drive, F_c=np.zeros(robot.n)))


def test_drive_acceleration_is_seed_eq_4_17_with_the_rv6_gear_train():
    """qdd = M*^-1 (U_s - b*), M* and b* of eq. (4.15b), by hand and via app.arm.actuators."""
    robot = rv6_without_coulomb()
    drive = robot.drive
    plant = Plant(robot)
    assert plant.input_kind == "U_s"
    S, K_M, J_A, F_v = drive.S_G, drive.K_M, drive.J_A, drive.F_v
    rng = np.random.default_rng(3)
    for q, qd, _ in states(robot.n, seed=2):
        U = rng.uniform(-0.9, 0.9, robot.n) * drive.U_max
        plant.set_state(q, qd)
        plant.step(U)  # qacc of the step belongs to its start state
        _, M = pin_dynamics(robot, q, qd, np.zeros(robot.n))
        b = pin_dynamics(robot, q, qd, np.zeros(robot.n))[0]
        T_G_inv = S.T                                  # eq. (4.11): T_G^-1 = S_G^T
        M_star = np.linalg.solve(S, M) + J_A[:, None] * T_G_inv
        M_star /= K_M[:, None]                         # eq. (4.15b)
        b_star = (np.linalg.solve(S, b) + F_v * (T_G_inv @ qd)) / K_M
        expected = np.linalg.solve(M_star, U - b_star)  # eq. (4.17)
        assert close(plant.qacc, expected), (plant.qacc, expected)
        assert close(plant.qacc, actuators.forward_model(drive, M, b, U, qd))


def test_voltage_is_clamped_to_u_max():
    robot = rv6_without_coulomb()
    plant, limited = Plant(robot), Plant(robot)
    q = robot.pose("ready")
    U = 3.0 * robot.drive.U_max
    plant.set_state(q)
    plant.step(U)
    limited.set_state(q)
    limited.step(robot.drive.U_max)
    assert close(plant.qacc, limited.qacc)


def one_axis(F_c: float) -> tuple[Robot, float]:
    """A link turning about the vertical axis (no gravity torque) behind a 50:1 gear."""
    link = Link(kind="R", a=0.5, m=2.0, s=(-0.25, 0, 0), I=np.diag([1e-3, 0.04, 0.04]))
    drive = Drive(K_M=[0.5], J_A=[1e-4], S_G=[[50.0]], F_c=[F_c])
    inertia = 0.04 + 2.0 * 0.25**2 + 50.0**2 * 1e-4  # I_zz + m l^2 + r^2 J_A
    return Robot(name="one-axis", links=(link,), drive=drive), inertia


def test_coulomb_motor_friction_holds_the_joint_below_breakaway():
    F_c = 0.05
    robot, inertia = one_axis(F_c)
    for fraction in (0.5, 0.9):
        plant = Plant(robot)
        U = fraction * F_c / 0.5                      # K_M U_s < F_c
        plant.step([U], nsteps=500)
        unopposed = 50.0 * 0.5 * U / inertia          # qdd without friction
        assert abs(plant.qd[0]) < 1e-4 * unopposed * 0.5   # creeps < 1e-4 of free motion
    for fraction in (1.5, 3.0):
        plant = Plant(robot)
        U = fraction * F_c / 0.5
        plant.step([U], nsteps=500)
        expected = 50.0 * (0.5 * U - F_c) / inertia   # S_G (K_M U_s - F_c) / (M + r^2 J_A)
        assert abs(plant.qacc[0] - expected) < 1e-3 * expected
        assert abs(plant.qd[0] - 0.5 * expected) < 1e-2 * 0.5 * expected


def stiff_damped_axis() -> Robot:
    """Reflected motor damping r^2 F_v = 7500 N m s against M = 1.9 kg m^2: dt F/M = 3.9."""
    link = Link(kind="R", a=0.5, m=2.0, s=(-0.25, 0, 0), I=np.diag([1e-3, 0.04, 0.04]))
    drive = Drive(K_M=[0.5], J_A=[0.0], S_G=[[50.0]], F_v=[3.0])
    link = replace(link, I=np.diag([1e-3, 1.775, 1.775]))
    return Robot(name="stiff", links=(link,), drive=drive)


def test_stiff_motor_damping_is_integrated_implicitly():
    """A motor geared to one joint: its reflected damping r^2 F_v is joint damping, which
    both integrators treat implicitly (MuJoCo's Euler is implicit in joint damping):
    one step is backward Euler of v' = -rate v, v1 = v0 / (1 + dt rate)."""
    robot = stiff_damped_axis()
    rate = 50.0**2 * 3.0 / (1.775 + 2.0 * 0.25**2)   # decay rate F / M [1/s]
    assert 1e-3 * rate > 2.0                           # explicit Euler would be unstable
    for integrator in ("implicitfast", "euler"):
        plant = Plant(robot, integrator=integrator)
        plant.set_state([0.0], [1.0])
        plant.step([0.0], nsteps=1)
        assert abs(plant.qd[0] - 1.0 / (1.0 + 1e-3 * rate)) < 1e-9
        plant.step([0.0], nsteps=199)
        assert abs(plant.qd[0]) < 1e-12 and plant.check() is None


def stiff_differential() -> Robot:
    """Two axes, motor 2 geared to both (a wrist differential, S_G column (50, 50)) with
    stiff viscous friction: its damping S_G F_v S_G^T couples the joints (tendon damping)."""
    link = Link(kind="R", a=0.5, m=2.0, s=(-0.25, 0, 0), I=np.diag([1e-3, 1.775, 1.775]))
    drive = Drive(K_M=[0.5, 0.5], J_A=[0.0, 0.0], S_G=[[50.0, 50.0], [0.0, 50.0]],
                  F_v=[0.0, 3.0])
    return Robot(name="differential", links=(link, link), drive=drive)


def test_implicitfast_integrates_coupled_motor_damping_where_euler_diverges():
    robot = stiff_differential()
    euler = Plant(robot, integrator="euler")
    euler.set_state([0.0, 0.0], [1.0, 1.0])
    euler.step([0.0, 0.0], nsteps=200)
    assert euler.check() is not None                   # explicit tendon damping blows up
    implicit = Plant(robot)
    implicit.set_state([0.0, 0.0], [1.0, 1.0])
    implicit.step([0.0, 0.0], nsteps=1)
    omega0 = 2.0                                       # motor 2 speed S_G^T qd / 50
    omega1 = (implicit.qd[0] + implicit.qd[1])
    assert 0.0 < omega1 < 0.5 * omega0                 # decays in one step, no sign flip
    implicit.step([0.0, 0.0], nsteps=199)
    assert abs(implicit.qd[0] + implicit.qd[1]) < 1e-4 * omega0 and implicit.check() is None


def gravity_torque(plant: Plant, q) -> np.ndarray:
    tau, _ = mj_inverse(plant, q, np.zeros(plant.n), np.zeros(plant.n))
    return tau


def vertical_two_link() -> Robot:
    """Planar 2R in the vertical plane: Rx(+90 deg) maps y_0 to world up."""
    T = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 1.0], [0, 0, 0, 1]])
    return Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]], masses=[2.0, 1.0],
                         name="vertical-2r", T_w_0=T)


def test_payload_adds_m_g_l_to_the_holding_torque():
    robot = vertical_two_link()
    plant = Plant(robot)
    q = np.zeros(2)                                  # both links horizontal
    base = gravity_torque(plant, q)
    m, offset = 3.0, (0.2, 0.0, 0.0)                 # 0.2 m beyond K_2 along x_2
    plant.set_payload(m, offset)
    lever = np.array([1.0 + 0.5 + 0.2, 0.5 + 0.2])
    assert np.abs(gravity_torque(plant, q) - base - m * 9.81 * lever).max() < 1e-10
    plant.set_payload(0.0)
    assert np.abs(gravity_torque(plant, q) - base).max() < 1e-12
    q = np.array([0.4, -1.1])                        # lever arms shrink with cos
    base = gravity_torque(plant, q)
    plant.set_payload(m)
    c1, c12 = np.cos(0.4), np.cos(0.4 - 1.1)
    lever = np.array([1.0 * c1 + 0.7 * c12, 0.7 * c12])
    assert np.abs(gravity_torque(plant, q) - base - m * 9.81 * lever).max() < 1e-10
    plant.set_state([0.3, 0.2], [1.0, -1.0])
    plant.step(np.zeros(2), nsteps=20)
    t, qs, qds = plant.t, plant.q, plant.qd
    plant.set_payload(0.5 * m)                             # a run-time change keeps the state
    assert plant.t == t and np.array_equal(plant.q, qs) and np.array_equal(plant.qd, qds)


def test_payload_plant_equals_pinocchio_of_robot_with_payload():
    robot = load("articulated-6r")
    plant = Plant(robot, drives=False, payload_mass=1.5, payload_offset=(0.0, 0.05, 0.1))
    loaded = robot.with_payload(1.5, (0.0, 0.05, 0.1))
    for q, qd, qdd in states(robot.n, count=3, seed=4):
        tau_mj, M_mj = mj_inverse(plant, q, qd, qdd)
        tau_pin, M_pin = pin_dynamics(loaded, q, qd, qdd)
        assert close(tau_mj, tau_pin) and close(M_mj, M_pin)
    assert plant.payload_mass == 1.5
    with pytest.raises(ValueError, match="payload mass"):
        plant.set_payload(-1.0)


def test_rebuild_keeps_time_state_payload_and_input_and_uses_new_parameters():
    robot = load("articulated-6r")
    plant = Plant(robot, payload_mass=2.0)
    plant.set_state(robot.pose("ready"))
    U = np.full(robot.n, 0.5)
    plant.step(U, nsteps=50)
    t, q, qd = plant.t, plant.q, plant.qd
    longer = robot.with_link(1, a=0.55)
    plant.rebuild(longer)
    assert plant.robot is longer and plant.t == t and plant.payload_mass == 2.0
    assert np.array_equal(plant.q, q) and np.array_equal(plant.qd, qd)
    assert np.array_equal(plant.u, U)
    rigid = Plant(robot, drives=False, payload_mass=2.0)
    rigid.rebuild(longer)                            # the new parameters are in force
    tau_mj, M_mj = mj_inverse(rigid, q, qd, np.ones(robot.n))
    tau_pin, M_pin = pin_dynamics(longer.with_payload(2.0), q, qd, np.ones(robot.n))
    assert close(tau_mj, tau_pin) and close(M_mj, M_pin)
    plant.rebuild(replace(longer, drive=None))       # input is tau now: not kept
    assert plant.input_kind == "tau" and np.array_equal(plant.u, np.zeros(robot.n))
    assert np.array_equal(plant.q, q)
    plant.rebuild(load("planar-2r"))                 # other dimensions: zero state
    assert plant.n == 2 and np.array_equal(plant.q, np.zeros(2)) and plant.t == t


def test_check_reports_nan_input_and_huge_torque_without_raising():
    robot = load("planar-2r")
    plant = Plant(robot, drives=False)
    plant.step(np.zeros(2), nsteps=10)
    assert plant.check() is None
    plant.step([np.nan, 0.0])
    msg = plant.check()
    assert msg is not None and "input at actuator 0" in msg and "diverged at t" in msg
    assert plant.check() is None                     # reported once, state untouched
    plant.reset()
    plant.step([1e9, 0.0])
    msg = plant.check()
    assert msg is not None and "qacc" in msg and "joint" in msg
    plant.reset()
    plant.set_state([np.inf, 0.0])
    assert "q is not finite at joint 1" in plant.check()


def test_state_accessors_are_copies():
    plant = Plant(load("planar-2r"))
    q = plant.q
    q[:] = 1.0
    assert np.array_equal(plant.q, np.zeros(2))


def test_docstring_examples():
    assert doctest.testmod(app.sim.plant).failed == 0


def test_hot_accessors_step_exactly_as_the_plant_and_follow_a_rebuild():
    robot = load("articulated-6r")
    a, b = Plant(robot), Plant(robot)
    u = np.array([2.0, -1.0, 3.0, 0.5, -0.5, 1.0])
    now, q, qd, step = b.hot()
    for _ in range(5):
        a.step(u, 3)
        step(u, 3)
    assert now() == a.t == b.t
    np.testing.assert_array_equal(q(), a.q)
    np.testing.assert_array_equal(qd(), a.qd)
    snapshot = q()
    step(u, 1)
    assert not np.array_equal(snapshot, q()), "q() is a copy, not a view"
    b.rebuild(robot.with_payload(2.0))  # a new MjModel/MjData: fetch the accessors again
    now, q, qd, step = b.hot()
    t0 = now()
    step(u, 2)
    assert now() == pytest.approx(t0 + 2 * b.dt) and b.t == now()


def test_mujoco_profiler_clock_is_off_and_the_physics_unchanged():
    """A plant clears MuJoCo's timer callback (no clock reads per step); with the
    bindings' clock back in place the same steps give the same state, bit for bit."""
    from app.sim import compat as mj_base

    robot = load("articulated-6r")
    u = np.array([2.0, -1.5, 1.0, 0.5, -0.5, 0.3])

    def run() -> tuple[np.ndarray, float]:
        plant = Plant(robot)
        plant.reset(robot.pose("ready"))
        plant.step(u, nsteps=300)
        return np.r_[plant.q, plant.qd], plant.data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration

    off, off_duration = run()
    assert off_duration == 0.0                   # the profiler read no clock
    mujoco.set_mjcb_time(time.perf_counter)      # a clock, as the bindings would have one
    try:
        callback = mj_base._mjcb_time()
        assert callback is not None and callback.value is not None
        plant = Plant(robot)                     # ... which a new plant clears again
        assert callback.value is None
        mujoco.set_mjcb_time(time.perf_counter)
        data = mujoco.MjData(plant.model)
        data.qpos[:] = robot.pose("ready")
        data.ctrl[:] = u
        mujoco.mj_step(plant.model, data, 300)
        assert data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration > 0.0
        np.testing.assert_array_equal(np.r_[data.qpos, data.qvel], off)
    finally:
        mj_base.stop_profiler_clock()


def test_forced_public_mujoco_keeps_its_profiler_clock_and_the_same_physics(monkeypatch):
    """ARMLAB_COMPAT=public: no ctypes on libmujoco; the bindings' clock stays and is read
    (the profiler times a step), the state after the same steps is the same, bit for bit."""
    from app.sim import compat

    robot = load("articulated-6r")
    u = np.array([2.0, -1.5, 1.0, 0.5, -0.5, 0.3])

    def run() -> tuple[np.ndarray, float]:
        plant = Plant(robot)
        plant.reset(robot.pose("ready"))
        plant.step(u, nsteps=300)
        return np.r_[plant.q, plant.qd], plant.data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration

    fast, _ = run()
    monkeypatch.setenv("ARMLAB_COMPAT", "public")
    mujoco.set_mjcb_time(time.perf_counter)
    try:
        assert compat.check() is False and compat.stop_profiler_clock() is False
        public, duration = run()
        assert compat._mjcb_time().value is not None  # the clock is still there
        assert duration > 0.0  # ... and the profiler read it
        np.testing.assert_array_equal(public, fast)
    finally:
        monkeypatch.delenv("ARMLAB_COMPAT")
        assert compat.stop_profiler_clock() is True
