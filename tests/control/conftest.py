"""Independent plants for the controller tests: scipy solve_ivp between samples, ZOH input.

With --import-mode=importlib test modules cannot import each other, so the
helpers reach the tests through the ``sim`` fixture (``sim.rigid_rhs``,
``sim.drive_rhs``, ``sim.run_loop``).

The rigid arm uses app.arm.dynamics (numpy RNE / Walker-Orin, seed 000 eq. 4.5),
not the Pinocchio model the controllers compute with. The drive plant is written
from seed 000 eq. (4.13) directly,

    M(q) qdd + b(q, qd) = S_G [K_M U_s - M_R(Omega) - J_A Omega'],  Omega = S_G^T qd,

solved as (M + S_G J_A S_G^T) qdd = S_G (K_M U_s - M_R) - b (no M*, b*, no inverses).
"""

from __future__ import annotations

from collections.abc import Callable
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from app.arm.dynamics import bias, forward_dynamics, mass_matrix
from app.arm.robot import Robot
from app.control.base import Controller, Measurement, Setpoint

Rhs = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def rigid_rhs(robot: Robot) -> Rhs:
    """x' for x = (q, qd) under joint torques u: qdd = M^-1 (u - b) (seed 000 eq. 4.5)."""
    n = robot.n

    def f(t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        q, qd = x[:n], x[n:]
        return np.concatenate([qd, forward_dynamics(robot, q, qd, u)])

    return f


def drive_rhs(robot: Robot) -> Rhs:
    """x' for x = (q, qd) under servo voltages U_s, from seed 000 eq. (4.13)."""
    n, dr = robot.n, robot.drive
    S, KM, JA = dr.S_G, dr.K_M, dr.J_A

    def f(t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        q, qd = x[:n], x[n:]
        Omega = S.T @ qd
        M_R = dr.F_v * Omega + dr.F_c * np.sign(Omega)
        lhs = mass_matrix(robot, q) + S @ np.diag(JA) @ S.T
        rhs = S @ (KM * u - M_R) - bias(robot, q, qd)
        return np.concatenate([qd, np.linalg.solve(lhs, rhs)])

    return f


def run_loop(
    rhs: Rhs,
    controller: Controller,
    q0: np.ndarray,
    setpoint: Callable[[float], Setpoint],
    t_end: float,
    *,
    qd0: np.ndarray | None = None,
    measure: Callable[[float, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
    signals: tuple[str, ...] = (),
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> dict[str, np.ndarray]:
    """Sampled loop: at t_k measure, u_k = controller.update, hold u_k over [t_k, t_k + h).

    Returns arrays t (K,), q (K, n), qd (K, n), u (K, m) at the samples and the
    requested controller signals (K, ...). ``measure`` may alter what the
    controller sees (e.g. a sensor step).
    """
    h = controller.dt
    q0 = np.asarray(q0, dtype=float)
    n = q0.size
    x = np.concatenate([q0, np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)])
    steps = int(round(t_end / h))
    out = {"t": [], "q": [], "qd": [], "u": []} | {s: [] for s in signals}
    controller.reset(Measurement(0.0, x[:n].copy(), x[n:].copy()))
    for k in range(steps + 1):
        t = k * h
        q, qd = x[:n].copy(), x[n:].copy()
        mq, mqd = (q, qd) if measure is None else measure(t, q, qd)
        u = np.array(controller.update(Measurement(t, mq, mqd), setpoint(t)), dtype=float)
        sig = controller.signals()
        out["t"].append(t)
        out["q"].append(q)
        out["qd"].append(qd)
        out["u"].append(u)
        for s in signals:
            out[s].append(np.array(sig[s], dtype=float))
        if k == steps:
            break
        sol = solve_ivp(rhs, (t, t + h), x, args=(u,), rtol=rtol, atol=atol, method="RK45")
        x = sol.y[:, -1]
    return {k: np.array(v) for k, v in out.items()}


@pytest.fixture
def sim() -> SimpleNamespace:
    """The helpers above: rigid_rhs(robot), drive_rhs(robot), run_loop(...)."""
    return SimpleNamespace(rigid_rhs=rigid_rhs, drive_rhs=drive_rhs, run_loop=run_loop)
