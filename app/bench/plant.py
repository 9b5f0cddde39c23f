"""``armlab bench plant``: the MuJoCo plant's build/rebuild time and raw step cost.

For each robot (all catalogue robots by default) one row with the median wall
time of:
- build:    ``Plant(robot)`` (MjSpec, compile, exact inertia, mj_setConst) [ms]
- rebuild:  ``plant.rebuild(robot with link 2 a + 1 cm)`` (a DH slider moved) [ms]
- step:     ``plant.step(u)`` one physics step per call, input held [us]
- batch:    ``plant.step(u, nsteps=k)`` per physics step (the loop's ZOH call) [us]
- mj_step:  bare ``mujoco.mj_step`` (the floor under the Python wrapper) [us]
- read:     ``plant.q`` + ``plant.qd`` (what a controller sample reads) [us]
- check:    ``plant.check()`` healthy fast path [us]
- payload:  ``plant.set_payload(m)`` [us]
- rt x:     real-time factor of step + read at 1 kHz, no controller (1e3 us / cost)
and one row for the seed 001 §8.3.3 flexible-joint plant. The arm holds a random
input of the size a controller would send (30 % of U_max, or 1 N m per joint).

    armlab bench plant [--robot articulated-6r ...] [--repeat 30] [--number 200]

A figure for sizing, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from itertools import cycle

import mujoco
import numpy as np

from app.arm.robot import Robot


def _median(fn: Callable[[], object], repeat: int, number: int) -> float:
    """Median over ``repeat`` samples of the mean wall time of ``number`` calls [s]."""
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return statistics.median(samples)


def _stepping(plant, u, repeat: int, number: int, batch: int) -> dict[str, float]:
    """Per-step costs [us]; the state is restored before every sample."""
    q0, qd0 = plant.q, plant.qd

    def restored(fn: Callable[[], object]) -> Callable[[], object]:
        def sample() -> None:
            plant.set_state(q0, qd0)
            for _ in range(number):
                fn()
        return sample

    def per_step(fn: Callable[[], object], steps_per_call: int) -> float:
        return 1e6 * _median(restored(fn), repeat, 1) / (number * steps_per_call)

    step = per_step(lambda: plant.step(u), 1)
    batched = per_step(lambda: plant.step(u, batch), batch)
    model, data = plant.model, plant.data
    raw = per_step(lambda: mujoco.mj_step(model, data), 1)
    read = 1e6 * _median(lambda: (plant.q, plant.qd), repeat, number)
    check = 1e6 * _median(plant.check, repeat, number)
    return dict(step=step, batch=batched, mj_step=raw, read=read, check=check,
                rt=1e3 / (step + read))


def _arm_row(name: str, repeat: int, number: int, batch: int,
             rng: np.random.Generator) -> dict[str, float | str]:
    from app.robots import load
    from app.sim.plant import Plant

    robot: Robot = load(name)
    few = max(3, repeat // 3)
    build = 1e3 * _median(lambda: Plant(robot), few, 1)
    plant = Plant(robot)
    j = min(1, robot.n - 1)
    moved = cycle([robot.with_link(j, a=robot.links[j].a + 0.01 * k) for k in (1, 2)])
    rebuild = 1e3 * _median(lambda: plant.rebuild(next(moved)), few, 1)
    plant.rebuild(robot)
    plant.set_state(robot.pose("home") if "home" in robot.poses else np.zeros(robot.n))
    if plant.input_kind == "U_s":
        u = 0.3 * robot.drive.U_max * rng.uniform(-1, 1, robot.n)
    else:
        u = rng.uniform(-1, 1, robot.n)
    row: dict[str, float | str] = dict(robot=name, input=plant.input_kind,
                                       build=build, rebuild=rebuild)
    row.update(_stepping(plant, u, repeat, number, batch))
    masses = cycle([0.0, 0.5, 1.0])
    row["payload"] = 1e6 * _median(lambda: plant.set_payload(next(masses)), repeat, 20)
    return row


def _flexible_row(repeat: int, number: int, batch: int) -> dict[str, float | str]:
    from app.sim.flexible_plant import FlexiblePlant

    build = 1e3 * _median(FlexiblePlant, max(3, repeat // 3), 1)
    flex = FlexiblePlant()
    flex.set_state([0.5, 0.0])
    row: dict[str, float | str] = dict(robot="flexible joint (§8.3.3)", input="tau",
                                       build=build, rebuild=float("nan"))
    row.update(_stepping(flex, 0.3, repeat, number, batch))
    ks = cycle([20.0, 21.0, 22.0])
    row["payload"] = 1e6 * _median(lambda: flex.set_params(k=next(ks)), repeat, 20)
    return row


def run(names: list[str], repeat: int, number: int, batch: int) -> list[dict[str, float | str]]:
    """Time every robot in ``names`` and the flexible-joint plant; one dict per row."""
    rng = np.random.default_rng(0)
    rows = [_arm_row(name, repeat, number, batch, rng) for name in names]
    rows.append(_flexible_row(repeat, number, batch))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="armlab bench plant", description=__doc__.split("\n")[0])
    parser.add_argument("--robot", action="append", default=None,
                        help="catalogue id (repeatable); all robots if omitted")
    parser.add_argument("--repeat", type=int, default=30, help="timing samples (median)")
    parser.add_argument("--number", type=int, default=200, help="calls per sample")
    parser.add_argument("--batch", type=int, default=5, help="nsteps of the batched call")
    args = parser.parse_args(argv)
    from app.robots import names

    rows = run(args.robot or names(), args.repeat, args.number, args.batch)
    print(f"MuJoCo {mujoco.__version__} plant, dt = 1 ms, integrator implicitfast "
          f"(median of {args.repeat} samples)")
    head = (f"{'robot':<24} {'input':>5} {'build':>8} {'rebuild':>8} {'step':>7} "
            f"{'batch':>7} {'mj_step':>7} {'read':>6} {'check':>6} {'payload':>8} {'rt x':>6}")
    print(head)
    print(f"{'':<24} {'':>5} {'[ms]':>8} {'[ms]':>8} {'[us]':>7} {'[us]':>7} {'[us]':>7} "
          f"{'[us]':>6} {'[us]':>6} {'[us]':>8} {'':>6}")
    for r in rows:
        print(f"{r['robot']:<24} {r['input']:>5} {r['build']:8.2f} {r['rebuild']:8.2f} "
              f"{r['step']:7.2f} {r['batch']:7.2f} {r['mj_step']:7.2f} {r['read']:6.2f} "
              f"{r['check']:6.2f} {r['payload']:8.1f} {r['rt']:6.0f}")
    print("payload column: set_payload for arms, set_params(k=...) for the flexible joint; "
          "rt x: step + read at 1 kHz without a controller")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
