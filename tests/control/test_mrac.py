"""MRAC (seed 000 §5.3) on an independent 1-DOF plant M(t) q'' + F q' = u (scipy).

The plant's inertia changes 5x during the motion, or halves at once (load
drop); the controller only knows the nominal M at the start.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from app.control.base import Measurement, Setpoint
from app.control.mrac import MRAC, SingleAxisModel

F = 0.5          # plant viscous friction [N m s/rad], known to the controller
T, D = 0.1, 0.7  # reference model (5.23): a = T^2, b = 2 D T
DT = 2e-3


def plant(M_of_t):
    def rhs(t, x, u):
        return np.array([x[1], (u[0] - F * x[1]) / M_of_t(t)])
    return rhs


def two_sines(t):
    """A persistently exciting desired motion q_d(t) [rad]."""
    w1, w2 = 2 * np.pi * 0.4, 2 * np.pi * 1.1
    q = 0.5 * np.sin(w1 * t) + 0.2 * np.sin(w2 * t)
    qd = 0.5 * w1 * np.cos(w1 * t) + 0.2 * w2 * np.cos(w2 * t)
    return Setpoint(np.array([q]), np.array([qd]), np.zeros(1))


def swelling(t):
    """M grows 1 -> 5 over 8 s (half a cosine)."""
    return 1.0 + 2.0 * (1.0 - np.cos(2 * np.pi * t / 16.0))


def run(sim, M_of_t, t_end, **kw):
    ctrl = MRAC(SingleAxisModel(1.0, F), T=T, d=D, dt=DT, **kw)
    res = sim.run_loop(plant(M_of_t), ctrl, [0.0], two_sines, t_end,
                       signals=("eps", "K_P", "K_V", "q_R"), rtol=1e-7, atol=1e-9)
    return {k: (v[:, 0] if v.ndim == 2 else v) for k, v in res.items()}


_FROZEN: dict[str, dict] = {}


def frozen_swelling(sim):
    """The frozen-gains run over the 5x swelling, computed once per module."""
    if "run" not in _FROZEN:
        _FROZEN["run"] = run(sim, swelling, 8.0, adapt=False)
    return _FROZEN["run"]


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_eps_filter_comes_from_the_lyapunov_equation():
    """eps_f = lam eps + eps' with lam = p12/p22 for A_m^T P + P A_m = -diag(1, a)."""
    ctrl = MRAC(SingleAxisModel(2.0), T=0.2, d=0.6)
    a, b = ctrl.a[0], ctrl.b[0]
    A_m = np.array([[0.0, 1.0], [-1 / a, -b / a]])
    P = solve_continuous_lyapunov(A_m.T, -np.diag([1.0, a]))
    assert np.all(np.linalg.eigvalsh(P) > 0)
    assert ctrl.lam[0] == pytest.approx(P[0, 1] / P[1, 1], rel=1e-9)
    assert ctrl.lam[0] == pytest.approx(0.6 / 0.2)


def test_start_gains_come_from_the_nominal_inertia():
    ctrl = MRAC(SingleAxisModel(2.0, F), T=T, d=D)
    assert ctrl.K_P[0] == pytest.approx(2.0 / T**2)                  # M/K_P = a
    assert (ctrl.K_V[0] + F) / ctrl.K_P[0] == pytest.approx(2 * D * T)  # (K_V + F)/K_P = b


def test_adaptation_shrinks_the_error_while_the_inertia_grows_5x(sim):
    adaptive = run(sim, swelling, 8.0)
    frozen = frozen_swelling(sim)
    assert np.all(frozen["K_P"] == frozen["K_P"][0])  # frozen means frozen
    assert rms(frozen["eps"]) > 5.0 * rms(adaptive["eps"])
    # eq. (5.25): K_P and K_V follow M, so that M/K_P ~ a and (K_V + F)/K_P ~ b
    t = adaptive["t"]
    M = swelling(t)
    assert np.corrcoef(M, adaptive["K_P"])[0, 1] > 0.9
    assert np.corrcoef(M, adaptive["K_V"])[0, 1] > 0.8
    late = t > 4.0
    alpha = M[late] / adaptive["K_P"][late]
    alpha_frozen = M[late] / frozen["K_P"][late]
    a = T**2
    assert np.median(np.abs(alpha / a - 1)) < 0.3 * np.median(np.abs(alpha_frozen / a - 1))


def test_constant_inertia_gains_converge_to_eq_5_25(sim):
    res = run(sim, lambda t: 3.0, 8.0)
    K_P, K_V = res["K_P"][-1], res["K_V"][-1]
    assert 3.0 / K_P == pytest.approx(T**2, rel=0.05)
    assert (K_V + F) / K_P == pytest.approx(2 * D * T, rel=0.1)


def test_mit_rule_also_adapts(sim):
    adaptive = run(sim, swelling, 8.0, rule="mit", gamma_P=100.0, gamma_V=10.0)
    frozen = frozen_swelling(sim)
    assert rms(frozen["eps"]) > 1.5 * rms(adaptive["eps"])
    assert adaptive["K_P"][-1] > 2.0 * adaptive["K_P"][0]


def test_load_drop_rings_then_decays(sim):
    """Seed 000 §5.3: "if the load is dropped then weakly damped oscillations appear"."""
    t_drop = 6.3
    res = run(sim, lambda t: 4.0 if t < t_drop else 2.0, 14.0)
    t, eps = res["t"], res["eps"]
    before = eps[(t > t_drop - 2.0) & (t < t_drop)]
    after = eps[(t >= t_drop) & (t < t_drop + 2.0)]
    end = eps[t > 12.0]
    assert rms(after) > 4.0 * rms(before)                 # the drop excites eps
    assert np.count_nonzero(np.diff(np.sign(after))) >= 4  # it oscillates
    assert rms(end) < 0.5 * rms(after)                      # and decays
    # the gains re-adapt down toward the lighter arm, eq. (5.25): K_P -> M/a
    K_P_drop = res["K_P"][np.searchsorted(t, t_drop)]
    assert K_P_drop > 0.8 * 4.0 / T**2
    assert res["K_P"][-1] < 0.7 * K_P_drop


def test_gain_bounds_and_live_settings():
    ctrl = MRAC(SingleAxisModel(1.0), T=T, d=D, K_P_min=50.0, K_P_max=120.0)
    ctrl.reset(Measurement(0.0, np.zeros(1), np.zeros(1)))
    for k in range(200):  # a persistent error pushes K_P up: it stops at K_P_max
        ctrl.update(Measurement(k * DT, np.array([-1.0]), np.array([0.0])),
                    Setpoint.hold(np.array([1.0])))
    assert ctrl.K_P[0] == pytest.approx(120.0)
    ctrl.set_gains(adapt=False, gamma_P=10.0, T=0.2)
    assert ctrl.a[0] == pytest.approx(0.04)
    with pytest.raises(ValueError):
        ctrl.set_gains(T=-1.0)
    assert ctrl.a[0] == pytest.approx(0.04)  # unchanged after a rejected change
    with pytest.raises(KeyError):
        ctrl.set_gains(Kp=1.0)
