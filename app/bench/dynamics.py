"""``armlab bench dynamics``: cost of the numpy lecture dynamics vs Pinocchio, per call.

Prints one row per quantity (inverse dynamics tau, mass matrix M, bias b,
forward dynamics qdd) with the median wall time per call in microseconds of
the numpy implementation (app.arm.dynamics: RNE of seed 000 eq. (4.1)/(4.2),
Walker-Orin App. C) and of Pinocchio (rnea, crba, nonLinearEffects, aba), their
ratio, and the largest difference between the two results over the timed
states (Pinocchio plus the viscous friction F_D qd it does not model).

    armlab bench dynamics [--robot articulated-6r] [--repeat 200] [--number 20]

A figure for sizing, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from app.arm import dynamics as dyn
from app.arm.robot import Robot

# Fallback 6R arm (Puma-like DH table) when the catalogue lacks the robot.
_FALLBACK_DH = [[0, 0.5, 0, np.pi / 2], [0, 0, 0.45, 0], [np.pi / 2, 0, 0, np.pi / 2],
                [0, 0.45, 0, -np.pi / 2], [0, 0, 0, np.pi / 2], [0, 0.1, 0, 0]]


def _robot(name: str) -> Robot:
    from app.robots import load

    try:
        return load(name)
    except (KeyError, ModuleNotFoundError):
        if name != "articulated-6r":
            raise
        return Robot.from_dh(_FALLBACK_DH, masses=[12, 17, 5, 1, 0.5, 0.3], name="6r-fallback")


def _per_call_us(fn: Callable[[int], object], repeat: int, number: int, n_states: int) -> float:
    """Median over ``repeat`` samples of the mean time of ``number`` calls [us]."""
    samples = []
    for r in range(repeat):
        k0 = (r * number) % n_states
        t0 = time.perf_counter()
        for k in range(number):
            fn((k0 + k) % n_states)
        samples.append((time.perf_counter() - t0) / number)
    return 1e6 * statistics.median(samples)


def run(robot: Robot, repeat: int, number: int, seed: int = 0) -> list[dict[str, float | str]]:
    """Time numpy vs Pinocchio on random states; one dict per row of the table."""
    import pinocchio as pin

    from app.robots.pinocchio_model import build_model, friction

    model = build_model(robot)
    data = model.createData()
    rng = np.random.default_rng(seed)
    n_states = 64
    Q = rng.uniform(-np.pi, np.pi, (n_states, robot.n))
    V = rng.normal(size=(n_states, robot.n))
    A = rng.normal(size=(n_states, robot.n))

    def crba_full(k: int) -> np.ndarray:
        upper = np.triu(pin.crba(model, data, Q[k]))
        return upper + np.triu(upper, 1).T

    # (label, numpy call, Pinocchio name, Pinocchio call timed, Pinocchio result compared)
    rows = [
        ("tau = RNE(q, qd, qdd)", lambda k: dyn.rne(robot, Q[k], V[k], A[k]), "rnea",
         lambda k: pin.rnea(model, data, Q[k], V[k], A[k]),
         lambda k: pin.rnea(model, data, Q[k], V[k], A[k]) + friction(robot, V[k])),
        ("M(q) Walker-Orin", lambda k: dyn.mass_matrix(robot, Q[k]), "crba",
         lambda k: pin.crba(model, data, Q[k]), crba_full),
        ("b(q, qd)", lambda k: dyn.bias(robot, Q[k], V[k]), "nonLinearEffects",
         lambda k: pin.nonLinearEffects(model, data, Q[k], V[k]),
         lambda k: pin.nonLinearEffects(model, data, Q[k], V[k]) + friction(robot, V[k])),
        ("qdd = M^-1 (tau - b)", lambda k: dyn.forward_dynamics(robot, Q[k], V[k], A[k]), "aba",
         lambda k: pin.aba(model, data, Q[k], V[k], A[k]),
         lambda k: pin.aba(model, data, Q[k], V[k], A[k] - friction(robot, V[k]))),
    ]
    table = []
    for label, ours, pin_name, theirs, reference in rows:
        diff = max(float(np.abs(ours(k) - reference(k)).max()) for k in range(n_states))
        t_np = _per_call_us(ours, repeat, number, n_states)
        t_pin = _per_call_us(theirs, repeat, number, n_states)
        table.append({"quantity": label, "numpy_us": t_np, "pinocchio": pin_name,
                      "pinocchio_us": t_pin, "ratio": t_np / t_pin, "max_diff": diff})
    return table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="armlab bench dynamics", description=__doc__.split(
        "\n")[0])
    parser.add_argument("--robot", default="articulated-6r", help="catalogue id")
    parser.add_argument("--repeat", type=int, default=200, help="timing samples (median)")
    parser.add_argument("--number", type=int, default=20, help="calls per sample")
    args = parser.parse_args(argv)
    robot = _robot(args.robot)
    table = run(robot, max(1, args.repeat), max(1, args.number))
    print(f"dynamics cost per call, robot {robot.name} ({robot.kinds}, n = {robot.n}), "
          f"median of {args.repeat} x {args.number} calls")
    print(f"{'quantity':<24}{'numpy [us]':>12}  {'pinocchio':<18}{'[us]':>8}"
          f"{'ratio':>8}{'max |diff|':>12}")
    for row in table:
        print(f"{row['quantity']:<24}{row['numpy_us']:>12.1f}  {row['pinocchio']:<18}"
              f"{row['pinocchio_us']:>8.2f}{row['ratio']:>8.0f}{row['max_diff']:>12.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
