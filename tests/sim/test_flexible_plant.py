"""FlexiblePlant against seed 001 §8.3.3: the two equations, energy, linearised modes."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import app.sim.flexible_plant
from app.robots.flexible_link import FLEX
from app.sim.flexible_plant import FlexiblePlant


def seed_accelerations(p, q, qd, u) -> np.ndarray:
    """Seed 001 §8.3.3 (+ §7.7 friction) solved for (q1'', q2'')."""
    q1, q2 = q
    a1 = -(p.B_l * qd[0] + p.Mgl * np.sin(q1) + p.k * (q1 - q2)) / p.I
    a2 = (u - p.B_m * qd[1] - p.k * (q2 - q1)) / p.J
    return np.array([a1, a2])


@pytest.mark.parametrize("changes", [
    {},
    {"k": 150.0, "J": 0.02},
    {"I": 0.5, "Mgl": 12.0, "B_l": 0.3, "B_m": 0.05},
    {"Mgl": 40.0},          # m l^2 > I: realised by a point mass nearer the axis
    {"Mgl": 0.0, "k": 5.0},
])
def test_accelerations_are_the_seed_equations_on_random_states(changes):
    plant = FlexiblePlant()
    plant.set_params(**changes)
    p = plant.params
    for name, value in changes.items():
        assert getattr(p, name) == pytest.approx(value, rel=1e-12)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-4, 4, 2)
        u = rng.uniform(-5, 5)
        plant.set_state(q, qd)
        plant.step(u)                       # qacc of the step belongs to its start state
        expected = seed_accelerations(p, q, qd, u)
        assert np.abs(plant.qacc - expected).max() < 1e-10 * max(1, np.abs(expected).max())


def test_hanging_link_feels_the_restoring_gravity_torque_mgl_sin_q1():
    plant = FlexiblePlant()
    plant.set_params(k=0.0)
    plant.set_state([np.pi / 2, 0.0])       # horizontal link: full torque, pulled back down
    tip = plant.frames()[1, :3, 3] - plant.frames()[0, :3, 3]
    assert abs(tip[2]) < 1e-12                # the tip is level with the pivot
    plant.step(0.0)
    assert plant.qacc[0] == pytest.approx(-FLEX.Mgl / FLEX.I, rel=1e-12)
    plant.set_state([0.0, 0.0])
    tip = plant.frames()[1, :3, 3] - plant.frames()[0, :3, 3]
    assert tip[2] < 0 and abs(tip[0]) < 1e-12 and abs(tip[1]) < 1e-12   # hanging down


def energy(p, q, qd) -> float:
    return (0.5 * p.I * qd[0] ** 2 + 0.5 * p.J * qd[1] ** 2
            + p.Mgl * (1 - np.cos(q[0])) + 0.5 * p.k * (q[0] - q[1]) ** 2)


def energy_trace(plant: FlexiblePlant, seconds: float) -> np.ndarray:
    out = []
    for _ in range(int(round(seconds / plant.dt))):
        plant.step(0.0)
        out.append(energy(plant.params, plant.q, plant.qd))
    return np.array(out)


def test_energy_is_conserved_without_input_and_friction():
    plant = FlexiblePlant()
    plant.set_state([0.8, -0.3], [0.0, 1.0])
    E0 = energy(plant.params, plant.q, plant.qd)
    assert plant.energy() == pytest.approx(E0, rel=1e-12)
    E = energy_trace(plant, 5.0)
    # semi-implicit Euler: O(omega dt) ~ 1 % oscillation, no drift
    assert np.abs(E - E0).max() < 0.02 * E0
    assert abs(E[-1000:].mean() - E[:1000].mean()) < 2e-3 * E0
    rk4 = FlexiblePlant(integrator="rk4")
    rk4.set_state([0.8, -0.3], [0.0, 1.0])
    assert np.abs(energy_trace(rk4, 5.0) - E0).max() < 1e-6 * E0


def test_damping_dissipates_energy():
    plant = FlexiblePlant()
    plant.set_params(B_l=0.2, B_m=0.1)
    plant.set_state([0.8, -0.3], [0.0, 1.0])
    E = energy_trace(plant, 3.0)
    assert E[-1] < 0.05 * E[0]


def zero_crossing_frequency(x: np.ndarray, dt: float) -> float:
    """Angular frequency from linearly interpolated upward zero crossings [rad/s]."""
    i = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    t = (i + x[i] / (x[i] - x[i + 1])) * dt
    return 2 * np.pi * (len(t) - 1) / (t[-1] - t[0])


def test_small_oscillations_ring_at_the_linearised_natural_frequencies():
    """K v = w^2 M v with M = diag(I, J), K = [[Mgl + k, -k], [-k, k]] (linearised at 0)."""
    p = FLEX
    M = np.diag([p.I, p.J])
    K = np.array([[p.Mgl + p.k, -p.k], [-p.k, p.k]])
    w2, V = np.linalg.eig(np.linalg.solve(M, K))
    for w_sq, v in zip(w2.real, V.T.real, strict=True):
        plant = FlexiblePlant()
        plant.set_state(1e-3 * v / np.abs(v).max())
        x = []
        for _ in range(4000):
            plant.step(0.0)
            x.append(plant.q[0])
        measured = zero_crossing_frequency(np.array(x), plant.dt)
        assert measured == pytest.approx(np.sqrt(w_sq), rel=2e-3)


def test_set_params_rejects_bad_values_and_keeps_the_old_ones():
    plant = FlexiblePlant()
    before = plant.params
    with pytest.raises(ValueError, match="unknown"):
        plant.set_params(kk=1.0)
    with pytest.raises(ValueError, match="J must be > 0"):
        plant.set_params(J=0.0)
    with pytest.raises(ValueError, match="k must be finite"):
        plant.set_params(k=float("nan"))
    assert plant.params == before


def test_check_reports_nan_input_and_huge_torque_without_raising():
    plant = FlexiblePlant()
    plant.step(0.0, nsteps=5)
    assert plant.check() is None
    plant.step(float("nan"))
    assert "input at actuator 0" in plant.check()
    plant.reset()
    plant.step(1e8)
    assert "qacc" in plant.check()
    plant.reset()
    assert plant.check() is None and plant.t == 0.0


def test_docstring_examples():
    assert doctest.testmod(app.sim.flexible_plant).failed == 0
