"""The control loop against independent references: exact ZOH discretisation, sampling, guard.

The plant is a real MuJoCo `Plant`: one prismatic joint of mass m on a
horizontal axis, so m q'' = u exactly. A sampled PD at period h on it is a
linear discrete-time system whose exact zero-order-hold solution
(x[k+1] = Phi x[k] + Gamma u[k], seed 001 §7.5's u(t) = u[k] on [kh, (k+1)h))
is computed here in closed form and compared with what the loop produces.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import app.sim.loop
import app.sim.scenario
from app.arm.robot import Robot
from app.arm.rotations import homogeneous, rot_y
from app.arm.trajectories import quintic
from app.control.base import Setpoint
from app.control.model import RobotModel
from app.control.pid import PD
from app.sim.loop import Loop, sample_steps
from app.sim.plant import Plant
from app.sim.scenario import Hold, QuinticMoves, Steps

MASS = 2.0  # [kg]


def slider() -> Robot:
    """One prismatic joint along z_0, mounted horizontally (z_0 = world x): m q'' = u."""
    T_w_0 = homogeneous(rot_y(np.pi / 2), [0.0, 0.0, 0.5])
    return Robot.from_dh([[0.0, 0.0, 0.0, 0.0]], kinds="P", masses=[MASS], name="slider",
                         T_w_0=T_w_0)


def pd_loop(h: float, Kp: float, Kd: float, *, q_d: float = 0.1, **options) -> tuple:
    robot = slider()
    plant = Plant(robot, integrator="rk4", floor=False)  # RK4 is exact for constant u
    pd = PD(RobotModel(robot), Kp=Kp, Kd=Kd, dt=h)
    records: list[tuple] = []
    loop = Loop(plant, pd, Hold([q_d]), record_period=h,
                on_record=lambda t, m, r, u: records.append((t, m.q.copy(), m.qd.copy(),
                                                             u.copy())), **options)
    return plant, loop, records


def zoh_reference(h: float, Kp: float, Kd: float, q_d: float, samples: int) -> np.ndarray:
    """Exact sampled (q[k], qd[k], u[k]) of m q'' = u with u[k] = Kp (q_d - q[k]) - Kd qd[k]."""
    Phi = np.array([[1.0, h], [0.0, 1.0]])
    Gamma = np.array([h * h / (2 * MASS), h / MASS])
    x = np.zeros(2)
    out = []
    for _ in range(samples):
        u = Kp * (q_d - x[0]) - Kd * x[1]
        out.append((x[0], x[1], u))
        x = Phi @ x + Gamma * u
    return np.array(out)


def test_sampled_pd_matches_the_exact_zero_order_hold_solution():
    h, Kp, Kd = 0.01, 400.0, 30.0  # controller at 100 Hz, physics at 1 kHz
    plant, loop, records = pd_loop(h, Kp, Kd)
    assert loop.steps_per_sample == 10
    loop.run(1.0)
    ref = zoh_reference(h, Kp, Kd, 0.1, len(records))
    got = np.array([(q[0], qd[0], u[0]) for _, q, qd, u in records])
    assert len(records) == 100
    np.testing.assert_allclose(got, ref, atol=1e-9, rtol=1e-9)
    # The ZOH response differs visibly from the continuous PD (the sampling matters here):
    # the continuous loop would have poles s^2 + Kd/m s + Kp/m = 0; its q at 0.1 s:
    w = np.roots([1.0, Kd / MASS, Kp / MASS])
    A = np.array([[1, 1], [w[0], w[1]]])
    c = np.linalg.solve(A, [-0.1, 0.0])
    q_cont = 0.1 + (c[0] * np.exp(w[0] * 0.1) + c[1] * np.exp(w[1] * 0.1)).real
    assert abs(got[10, 0] - q_cont) > 1e-3


def test_time_advances_in_whole_samples_with_the_rest_carried_over():
    h = 0.005
    plant, loop, records = pd_loop(h, 200.0, 20.0)
    times = []
    for _ in range(40):  # 1 ms requests against a 5 ms controller
        loop.run(0.001)
        times.append(plant.t)
    times = np.array(times)
    np.testing.assert_allclose(times / h, np.round(times / h), atol=1e-9)
    assert abs(times[-1] - 0.040) < 1e-9
    assert len(records) == 8


def test_samples_happen_at_whole_controller_periods():
    plant, loop, records = pd_loop(0.002, 100.0, 10.0)
    loop.run(0.1)
    t = np.array([r[0] for r in records])
    np.testing.assert_allclose(t, 0.002 * np.arange(len(t)), atol=1e-12)


def test_many_short_runs_add_up_to_one_long_run():
    a_plant, a_loop, a_rec = pd_loop(0.001, 300.0, 20.0)
    b_plant, b_loop, b_rec = pd_loop(0.001, 300.0, 20.0)
    a_loop.run(0.5)
    for _ in range(30):  # a 60 Hz display loop: 1/60 s is not a whole number of samples
        b_loop.run(1.0 / 60.0)
    assert abs(a_plant.t - b_plant.t) < 1e-9
    np.testing.assert_allclose(a_plant.q, b_plant.q, atol=1e-12)


def test_record_period_decimates_the_history():
    plant, loop, records = pd_loop(0.001, 300.0, 20.0)
    loop.record_every = 4
    loop.run(1.0)
    assert len(records) == 250


def test_quantised_measurement_is_a_multiple_of_the_resolution():
    quantum = 1e-3
    plant, loop, records = pd_loop(0.001, 300.0, 50.0, q_quantum=quantum, q_d=0.01234)
    loop.run(2.0)
    q_meas = np.array([r[1][0] for r in records])
    np.testing.assert_allclose(q_meas / quantum, np.round(q_meas / quantum), atol=1e-9)
    # the true position settles within half a count of the target (the PD sees only counts)
    assert abs(plant.q[0] - 0.01234) < quantum


def test_measurement_noise_is_reproducible_and_only_in_the_measurement():
    runs = []
    for _ in range(2):
        plant, loop, records = pd_loop(0.001, 300.0, 20.0, q_noise=1e-3, seed=3)
        loop.run(0.2)
        runs.append(np.array([r[1][0] for r in records]))
    np.testing.assert_array_equal(runs[0], runs[1])
    quiet_plant, quiet_loop, quiet = pd_loop(0.001, 300.0, 20.0)
    quiet_loop.run(0.2)
    diff = runs[0] - np.array([r[1][0] for r in quiet])
    assert 0.5e-3 < diff.std() < 2e-3


def test_absurd_gains_diverge_and_stop_the_loop_with_a_reason():
    # Kp h^2 / m > 4: the sampled loop has a pole outside the unit circle.
    plant, loop, records = pd_loop(0.01, 1e6, 0.0)
    reason = loop.run(5.0)
    assert reason is not None and loop.diverged == reason
    t_stop = plant.t
    assert t_stop < 5.0
    assert loop.run(1.0) == reason and plant.t == t_stop  # stays stopped
    plant.reset([0.0])
    loop.controller.set_gains(Kp=100.0, Kd=20.0)
    loop.reset()
    assert loop.diverged is None and loop.run(0.5) is None


def test_controller_period_must_be_a_whole_number_of_physics_steps():
    assert sample_steps(0.003, 0.001) == 3
    with pytest.raises(ValueError, match="whole multiple"):
        sample_steps(0.0015, 0.001)


def test_quintic_moves_equal_the_seed_quintic():
    """QuinticMoves is the rest-to-rest quintic of seed 001 §4.3.2 (app.arm.trajectories)."""
    q0, q1 = np.array([0.1, -0.2]), np.array([0.5, 0.3])
    sc = QuinticMoves([q0, q1], move_time=0.8, dwell=0.2)
    ts = np.linspace(0.0, 1.95, 40)
    got = np.array([[*sc.setpoint(t).q_d, *sc.setpoint(t).qd_d, *sc.setpoint(t).qdd_d]
                    for t in ts])
    for k, t in enumerate(ts):
        if t < 0.8:
            ref = quintic(q0, 0, 0, q1, 0, 0, 0.0, 0.8, t)
        elif t < 1.0:
            ref = (q1, np.zeros(2), np.zeros(2))
        else:
            ref = quintic(q1, 0, 0, q0, 0, 0, 1.0, 1.8, t)
        np.testing.assert_allclose(got[k], np.concatenate(ref), atol=1e-9)
    # the compiled set-point is `_scaling`'s arithmetic exactly
    s, sd, sdd = sc._scaling(0.3)
    sc.reset()
    np.testing.assert_array_equal(np.concatenate(sc.setpoint(0.3)),
                                  np.concatenate((q0 + (q1 - q0) * s, (q1 - q0) * sd,
                                                  (q1 - q0) * sdd)))


def test_steps_cycle_and_trigger_jumps_to_the_next_target():
    sc = Steps([[1.0], [2.0], [3.0]], period=1.0)
    assert [sc.setpoint(t).q_d[0] for t in (0.0, 1.0, 2.5, 3.2)] == [1.0, 2.0, 3.0, 1.0]
    sc.trigger(3.3)
    assert sc.setpoint(3.4).q_d[0] == 2.0 and sc.setpoint(4.29).q_d[0] == 2.0
    assert sc.setpoint(4.31).q_d[0] == 3.0
    assert isinstance(sc.setpoint(5.0), Setpoint)


@pytest.mark.parametrize("module", [app.sim.loop, app.sim.scenario])
def test_docstring_examples(module):
    assert doctest.testmod(module).failed == 0


class _UpdateOnly:
    """The plant without `live_io`: the loop then makes a Measurement and calls `update`."""

    def __init__(self, plant: Plant) -> None:
        self._plant = plant

    def __getattr__(self, name: str):
        if name == "live_io":
            raise AttributeError(name)
        return getattr(self._plant, name)


_BOUND_CONTROLLERS = {  # the controllers offering Controller.bind, as the labs set them
    "PT2": ("reference_model", {"kind": "PT2"}), "PT1": ("reference_model", {"kind": "PT1"}),
    "MRAC": ("mrac", {}), "MRAC-mit": ("mrac", {"rule": "mit"}),
    "MRAC-mu-gravity": ("mrac", {"mu": 2.0, "gravity": True}),
    "MRAC-frozen": ("mrac", {"adapt": False}),
}


def _bound_run(robot_name: str, kind: str, bound: bool) -> tuple:
    from app.control.mrac import MRAC
    from app.control.reference_model import ReferenceModelController
    from app.robots import load

    robot = load(robot_name)
    plant = Plant(robot)
    q0 = robot.pose("ready") if "ready" in robot.poses else np.zeros(robot.n)
    plant.reset(q0)
    family, kw = _BOUND_CONTROLLERS[kind]
    make = ReferenceModelController if family == "reference_model" else MRAC
    controller = make(RobotModel(robot), T=0.05, d=0.8, **kw)
    targets = np.array([q0 + 0.3, q0 - 0.2])
    records: list[tuple] = []

    def record(t, meas, ref, u):
        records.append((t, meas.q.copy(), meas.qd.copy(), u.copy(),
                        *(np.copy(v) for v in controller.signals().values())))

    loop = Loop(plant if bound else _UpdateOnly(plant), controller, Steps(targets, 0.3),
                on_record=record, record_period=0.002)
    if bound:  # the controller does offer the bound path
        assert controller.bind(*plant.live_io()[1:4]) is not None
    for _ in range(24):  # real-time ticks of 1/30 s: runs with a fraction carried over
        assert loop.run(1.0 / 30.0) is None
    return records, plant.q, plant.qd, loop.u, controller.signals()


@pytest.mark.parametrize("robot_name, kind", [("articulated-6r", "PT2"),
                                               ("articulated-6r", "PT1"),
                                               ("planar-2r", "PT2"),
                                               ("articulated-6r", "MRAC"),
                                               ("articulated-6r", "MRAC-mit"),
                                               ("planar-2r", "MRAC-mu-gravity"),
                                               ("planar-2r", "MRAC-frozen")])
def test_a_bound_controller_runs_exactly_the_samples_of_update(robot_name, kind):
    """`Controller.bind` (the compiled law, state read and input written in place)
    against `update` (the law in numpy) with a Measurement: the same records (with every
    signal), state, held input and signals, bit for bit (the drive plant with Coulomb
    friction, PT2 and PT1, MRAC's two rules; a torque plant)."""
    bound = _bound_run(robot_name, kind, bound=True)
    update = _bound_run(robot_name, kind, bound=False)
    assert len(bound[0]) == len(update[0]) == 400
    for a, b in zip(bound[0], update[0], strict=True):
        assert a[0] == b[0]
        for x, y in zip(a[1:], b[1:], strict=True):
            np.testing.assert_array_equal(x, y)
    for x, y in zip(bound[1:4], update[1:4], strict=True):
        np.testing.assert_array_equal(x, y)
    assert bound[4].keys() == update[4].keys()
    for name in bound[4]:
        np.testing.assert_array_equal(bound[4][name], update[4][name])
    assert np.ptp([r[1] for r in bound[0]], axis=0).max() > 0.2  # the arm did move


def test_a_bound_controller_that_outputs_nan_stops_the_loop_holding_no_input():
    from app.control.reference_model import ReferenceModelController
    from app.robots import load

    robot = load("planar-2r")
    plant = Plant(robot)
    loop = Loop(plant, ReferenceModelController(RobotModel(robot)),
                Hold([np.nan, 0.0]))
    reason = loop.run(0.1)
    assert reason is not None and "controller output diverged" in reason
    assert plant.t == 0.0                                  # stopped before any step
    assert np.all(np.isnan(loop.u))                         # the output it reported
    np.testing.assert_array_equal(plant.data.ctrl, 0.0)     # not left in the plant
