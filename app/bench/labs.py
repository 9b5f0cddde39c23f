"""``armlab bench labs``: how fast each lab's loop runs, and what a live session costs.

For every lab (and both robots of the arm labs; mrac also with its frozen-gain twin,
shadow=True; the moving situation of a kinematic lab that can stand still: frames
animated, jacobian-statics jogging), one row:
- sim/wall:  simulated seconds per wall second of ``Session.run`` headless at the
             lab's physics step (1 kHz), best of ``--repeat`` runs of ``--seconds``;
- sim/cpu:   the same per CPU second of this process (less sensitive to a busy machine);
- us/step:   wall time per 1 ms physics step;
- rt ms/s:   CPU milliseconds one REAL-TIME session costs per simulated second: 60
             ``advance_realtime(1/60)`` ticks, each followed by what a display frame
             reads (``state()``, ``scene_poses()``, ``history(since=...)``), best of
             ``--repeat`` such seconds after one of warm-up;
- sessions/core: 1000 / (rt ms/s), real-time sessions one core could hold.
A first row gives the floor: a bare MuJoCo plant + Pinocchio computed-torque loop
on articulated-6r (no recording, no scenario, no session).

    armlab bench labs [--lab reference-model ...] [--seconds 4] [--repeat 3]

Figures for sizing a server, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

ROWS: list[tuple[str, dict]] = [
    ("frames", {}),
    ("frames", {"steps": 5, "rate": 30.0}),
    ("euler-angles", {}),
    ("dh-kinematics", {}),
    ("jacobian-statics", {}),
    ("jacobian-statics", {"robot": "articulated-6r"}),
    ("jacobian-statics", {"robot": "articulated-6r", "mode": "jog"}),
    ("inverse-kinematics", {"robot": "articulated-6r"}),
    ("inverse-kinematics", {"robot": "articulated-6r", "method": "CLIK"}),
    ("inverse-kinematics", {"robot": "articulated-6r", "method": "CLIK", "path": "circle",
                            "integrator": "midpoint"}),
    ("path-planning", {}),
    ("reference-model", {"robot": "articulated-6r"}),
    ("reference-model", {"robot": "planar-2r"}),
    ("mrac", {"robot": "articulated-6r"}),
    ("mrac", {"robot": "articulated-6r", "shadow": True}),  # with the frozen-gain twin
    ("mrac", {"robot": "planar-2r"}),
    ("flexible-joint", {}),
]


def _bare_computed_torque(seconds: float, repeat: int) -> tuple[float, float]:
    """(sim/wall, sim/cpu) of plant.step + ComputedTorque.update on articulated-6r, 1 kHz."""
    from app.control.base import Measurement, Setpoint
    from app.control.computed_torque import ComputedTorque
    from app.control.model import RobotModel
    from app.robots import load
    from app.sim.plant import Plant

    robot = load("articulated-6r")
    plant = Plant(robot)
    q0 = robot.pose("ready")
    ct = ComputedTorque(RobotModel(robot), Kp=400.0, Kd=40.0)
    ref = Setpoint.hold(q0 + 0.1)
    steps = int(round(seconds / plant.dt))
    best_wall = best_cpu = np.inf
    for _ in range(repeat):
        plant.reset(q0)
        w0, c0 = time.perf_counter(), time.process_time()
        for _ in range(steps):
            u = ct.update(Measurement(plant.t, plant.q, plant.qd), ref)
            plant.step(u)
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return seconds / best_wall, seconds / best_cpu


def _headless(lab: str, params: dict, seconds: float, repeat: int) -> tuple[float, float]:
    from app.session import Session

    s = Session.open(lab, **params)
    s.run(0.2)  # warm up (first-call costs, caches)
    best_wall = best_cpu = np.inf
    for _ in range(repeat):
        s.reset()
        w0, c0 = time.perf_counter(), time.process_time()
        s.run(seconds)
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    paused = s.paused
    s.close()
    if paused:
        raise RuntimeError(f"{lab} {params} diverged during the benchmark")
    return seconds / best_wall, seconds / best_cpu


def _realtime(lab: str, params: dict, repeat: int, ticks: int = 60, fps: float = 60.0) -> float:
    """CPU ms per simulated second of a real-time session with a display at ``fps``: best of
    ``repeat`` rounds of ``ticks`` display frames, after one round of warm-up (a first
    frame's reads pay for first-call costs, which a live session pays once)."""
    from app.session import Session

    s = Session.open(lab, **params)
    s.run(0.2)
    t_shown = s.state()["t"]

    def one_round() -> float:
        nonlocal t_shown
        c0 = time.process_time()
        for _ in range(ticks):
            s.advance_realtime(1.0 / fps)
            s.state()
            s.scene_poses()
            s.history(since=t_shown)
            t_shown = s.state()["t"]
        return time.process_time() - c0

    one_round()
    cpu = min(one_round() for _ in range(repeat))
    s.close()
    return 1e3 * cpu / (ticks / fps)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="armlab bench labs", description=__doc__.split("\n")[0])
    parser.add_argument("--lab", action="append", default=None,
                        help="lab id (repeatable); all first-wave labs if omitted")
    parser.add_argument("--seconds", type=float, default=4.0, help="simulated s per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (best kept)")
    args, _ = parser.parse_known_args(argv or [])
    rows = [r for r in ROWS if args.lab is None or r[0] in args.lab]

    print("armlab bench labs: physics 1 kHz, headless Session.run, best of "
          f"{args.repeat} x {args.seconds:g} s")
    head = (f"{'lab':18s} {'robot':15s} {'sim/wall':>9s} {'sim/cpu':>8s} {'us/step':>8s} "
            f"{'rt ms/s':>8s} {'sess/core':>9s}")
    print(head)
    print("-" * len(head))
    wall, cpu = _bare_computed_torque(args.seconds, args.repeat)
    print(f"{'(bare MuJoCo+CT)':18s} {'articulated-6r':15s} {wall:8.1f}x {cpu:7.1f}x "
          f"{1e3 / wall:8.1f} {'':>8s} {'':>9s}")
    for lab, params in rows:
        wall, cpu = _headless(lab, params, args.seconds, args.repeat)
        rt = _realtime(lab, params, args.repeat)
        robot = params.get("robot", "-")
        extra = " ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in params.items() if k != "robot")
        print(f"{lab:18s} {robot:15s} {wall:8.1f}x {cpu:7.1f}x {1e3 / wall:8.1f} "
              f"{rt:8.1f} {1e3 / rt:9.1f}" + (f"  ({extra})" if extra else ""))
    print("sim/wall >= 50x is the target for reference-model on articulated-6r; "
          "rt ms/s: CPU per simulated second of one live session at 60 fps.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
