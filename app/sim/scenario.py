"""Set-point scenarios: what the desired motion q_d(t) does during a lab run.

A scenario answers ``setpoint(t) -> Setpoint`` (q_d, qd_d, qdd_d) at each
controller sample. The loop asks with non-decreasing t between resets, so
scenarios may keep a little state (the current segment). They repeat forever,
because a lab page runs for as long as the student watches.

- `Hold`: a constant q_d.
- `Steps`: q_d jumps through a list of targets, one every ``period`` seconds
  (the step responses of seed 000 §5.1, (5.5)).
- `QuinticMoves`: rest-to-rest quintic moves through a list of points with a
  dwell at each (seed 001 §4.3.2, boundary velocity and acceleration zero), so
  qd_d and qdd_d are smooth and feed-forward is meaningful.
- `ViaPath`: once through a planner's via points at given times, at rest at each
  (seed 001 §4.3.1-4.3.2, the cubic of `app.arm.trajectories.via_points` with zero
  via velocities), then holding the last; the one scenario that does not repeat.

``trigger(t)`` jumps to the next target now (a lab's "step" button).

The returned `Setpoint` is owned by the scenario and valid until the next
call (its arrays are reused, the loop allocates nothing per sample).

>>> import numpy as np
>>> sc = Steps([[0.0], [1.0]], period=2.0)
>>> [float(sc.setpoint(t).q_d[0]) for t in (0.0, 1.9, 2.0, 4.5)]
[0.0, 0.0, 1.0, 0.0]
>>> mv = QuinticMoves([[0.0], [1.0]], move_time=1.0, dwell=0.5)
>>> round(float(mv.setpoint(0.5).q_d[0]), 12), round(float(mv.setpoint(1.2).q_d[0]), 12)
(0.5, 1.0)
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from bisect import bisect_right
from collections.abc import Sequence

import numpy as np
from numba import njit

from app.arm.trajectories import cubic_coefficients, quintic_coefficients
from app.control.base import Setpoint

__all__ = ["Hold", "QuinticMoves", "Scenario", "Steps", "ViaPath", "back_and_forth"]


def _points(points: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    arr = np.array(points, dtype=float)
    if arr.ndim != 2 or len(arr) < 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"points must be a finite (m, n) array with m >= 1, got {arr.shape}")
    return arr


class Scenario(ABC):
    """A repeating desired motion for n joints."""

    n: int

    @abstractmethod
    def setpoint(self, t: float) -> Setpoint:
        """The set point at time t [s] (t non-decreasing between resets)."""

    def reset(self) -> None:
        """Back to the start (t = 0); stateless scenarios have nothing to forget."""
        return None

    def trigger(self, t: float) -> None:
        """Jump to the next target at time t (default: nothing to jump to)."""
        return None

    @property
    def start(self) -> np.ndarray:
        """(n,) q_d at t = 0, where a lab places the arm before it starts."""
        self.reset()
        q0 = self.setpoint(0.0).q_d.copy()
        self.reset()
        return q0


class Hold(Scenario):
    """q_d = const, qd_d = qdd_d = 0."""

    def __init__(self, q_d: Sequence[float] | np.ndarray) -> None:
        self._sp = Setpoint.hold(np.array(q_d, dtype=float).reshape(-1))
        self.n = self._sp.q_d.size

    def setpoint(self, t: float) -> Setpoint:
        return self._sp


class Steps(Scenario):
    """q_d jumps to ``targets[k mod m]`` at t = k * period (k = 0, 1, ...).

    targets: (m, n) joint vectors [rad or m]; period [s] > 0. The first target
    holds from t = 0: start the arm elsewhere to see a step at t = 0.
    """

    def __init__(self, targets: Sequence[Sequence[float]] | np.ndarray, period: float) -> None:
        pts = _points(targets)
        if not period > 0.0:
            raise ValueError(f"period must be > 0, got {period}")
        self.n = pts.shape[1]
        self.period = float(period)
        self._sps = [Setpoint.hold(p) for p in pts]
        self.reset()

    def reset(self) -> None:
        self._k = 0
        self._next = self.period

    def setpoint(self, t: float) -> Setpoint:
        while t >= self._next - 1e-12:
            self._k += 1
            self._next += self.period
        return self._sps[self._k % len(self._sps)]

    def trigger(self, t: float) -> None:
        self._k += 1
        self._next = t + self.period


class QuinticMoves(Scenario):
    """Rest-to-rest quintic moves through ``points`` in a cycle, dwelling at each.

    Segment j moves from points[j] to points[j+1 mod m] in ``move_time`` [s]
    with q(tau) = q_j + (q_{j+1} - q_j) s(tau), s the quintic of seed 001 §4.3.2
    with zero boundary velocity and acceleration (s = 10 tau^3 - 15 tau^4 +
    6 tau^5 in normalised time), then holds for ``dwell`` [s]. With a single
    point it holds there.
    """

    def __init__(
        self,
        points: Sequence[Sequence[float]] | np.ndarray,
        move_time: float,
        dwell: float = 0.0,
    ) -> None:
        pts = _points(points)
        if not move_time > 0.0 or not dwell >= 0.0:
            raise ValueError(f"need move_time > 0 and dwell >= 0, got {move_time}, {dwell}")
        self.n = pts.shape[1]
        self.move_time = float(move_time)
        self.dwell = float(dwell)
        self._pts = pts
        self._delta = np.roll(pts, -1, axis=0) - pts
        # The unit move 0 -> 1 over move_time: coefficients of s(t), t in [0, move_time].
        c = quintic_coefficients(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, self.move_time)
        self._c = np.array(c, dtype=float)  # (6,), for `_quintic_into`
        self._holds = [Setpoint.hold(p) for p in pts]
        self._out = np.zeros((3, self.n))  # rows q_d, qd_d, qdd_d of the moving set-point
        self._moving = Setpoint(*self._out)
        self.reset()

    def reset(self) -> None:
        self._j = 0
        self._t0 = 0.0

    def _scaling(self, tau: float) -> tuple[float, float, float]:
        """s, ds/dt, d2s/dt2 of the unit quintic at local time tau [s] (Horner)."""
        c0, c1, c2, c3, c4, c5 = self._c.tolist()
        s = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
        sd = c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
        sdd = 2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5))
        return s, sd, sdd

    def setpoint(self, t: float) -> Setpoint:
        m = len(self._pts)
        if m == 1:
            return self._holds[0]
        seg = self.move_time + self.dwell
        while t >= self._t0 + seg - 1e-12:
            self._t0 += seg
            self._j = (self._j + 1) % m
        tau = t - self._t0
        if tau >= self.move_time:
            return self._holds[(self._j + 1) % m]
        # q_d = q_j + (q_j+1 - q_j) s, qd_d = (q_j+1 - q_j) s', qdd_d likewise (`_scaling`)
        _quintic_into(self._c, self._pts[self._j], self._delta[self._j], max(tau, 0.0),
                      self._out)
        return self._moving

    def trigger(self, t: float) -> None:
        """Start the next move now (from wherever the current segment ends)."""
        m = len(self._pts)
        if m > 1:
            self._j = (self._j + 1) % m
            self._t0 = t


class ViaPath(Scenario):
    """A path's via points once, at rest at each (seed 001 §4.3.1: a path becomes a
    trajectory through its snap-shots q_s, q_1, ..., q_f and their times).

    qs (m, n), m >= 2: the via points as continuous joint values (a torus path through
    +-180 deg unwrapped, `app.arm.planning.unwrap_path`); ts (m,) strictly increasing
    times [s]. q_d holds qs[0] until ts[0], runs segment i on [ts[i], ts[i+1]] as the
    cubic from (qs[i], 0) to (qs[i+1], 0) (seed 001 §4.3.2; `via_points` with ``vs=0``),
    which stays on the straight line between the two vias that the planner checked,
    and holds qs[-1] from ts[-1] on.

    >>> sc = ViaPath([[0.0], [1.0], [3.0]], [0.0, 1.0, 2.0])
    >>> [round(float(sc.setpoint(t).q_d[0]), 9) for t in (-1.0, 0.5, 1.0, 1.5, 9.0)]
    [0.0, 0.5, 1.0, 2.0, 3.0]
    >>> float(sc.setpoint(0.5).qd_d[0]), sc.duration
    (1.5, 2.0)
    """

    def __init__(self, qs: Sequence[Sequence[float]] | np.ndarray,
                 ts: Sequence[float] | np.ndarray) -> None:
        pts = _points(qs)
        times = np.asarray(ts, dtype=float).reshape(-1)
        if len(pts) < 2 or times.shape != (len(pts),) or not np.all(np.isfinite(times)) \
                or np.any(np.diff(times) <= 0.0):
            raise ValueError(f"via path: need m >= 2 points and m strictly increasing times, "
                             f"got {pts.shape} and {times.shape}")
        self.n = pts.shape[1]
        self._ts = times.tolist()
        zero = np.zeros(self.n)
        # per segment, per joint (a0, a1, a2, a3) in the segment's own time tau = t - ts[i],
        # as plain floats: at 1 kHz a few float operations beat numpy calls on 2-vectors
        self._coef = [cubic_coefficients(pts[i], zero, pts[i + 1], zero, 0.0,
                                         self._ts[i + 1] - self._ts[i]).T.tolist()
                      for i in range(len(pts) - 1)]
        self._first, self._last = Setpoint.hold(pts[0]), Setpoint.hold(pts[-1])
        self._moving = Setpoint(np.zeros(self.n), np.zeros(self.n), np.zeros(self.n))

    @property
    def duration(self) -> float:
        """ts[-1] - ts[0] [s]: how long the motion takes."""
        return self._ts[-1] - self._ts[0]

    def setpoint(self, t: float) -> Setpoint:
        ts = self._ts
        if t <= ts[0]:
            return self._first
        if t >= ts[-1]:
            return self._last
        i = bisect_right(ts, t) - 1
        tau = t - ts[i]
        q, qd, qdd = self._moving
        for j, (a0, a1, a2, a3) in enumerate(self._coef[i]):
            q[j] = a0 + tau * (a1 + tau * (a2 + tau * a3))
            qd[j] = a1 + tau * (2.0 * a2 + 3.0 * tau * a3)
            qdd[j] = 2.0 * a2 + 6.0 * tau * a3
        return self._moving


def back_and_forth(kind: str, a: np.ndarray, b: np.ndarray, period: float,
                   move_share: float = 0.5) -> Scenario:
    """Between two joint vectors a, b (n,), forever: ``kind`` "steps" jumps to b at t = 0
    and back to a one ``period`` [s] later (`Steps`); "quintic" moves a -> b in
    ``move_share`` of the period, dwells the rest, and back (`QuinticMoves`).

    >>> [float(back_and_forth("steps", [0.0], [1.0], 2.0).setpoint(t).q_d[0]) for t in (0, 2)]
    [1.0, 0.0]
    """
    if kind == "steps":
        return Steps([b, a], period=period)
    if kind != "quintic":
        raise ValueError(f"kind must be 'steps' or 'quintic', got {kind!r}")
    return QuinticMoves([a, b], move_time=move_share * period, dwell=(1 - move_share) * period)


@njit(cache=True)
def _quintic_into(c: np.ndarray, p: np.ndarray, d: np.ndarray, tau: float,
                  out: np.ndarray) -> None:
    """out (3, n) = (p + d s, d s', d s'') at local time tau [s] of the unit quintic with
    coefficients c (6,): `QuinticMoves._scaling`'s arithmetic, in one compiled call (at
    1 kHz four numpy calls on 6-vectors cost more than the set-point's arithmetic)."""
    n = p.shape[0]
    if c.shape[0] != 6 or d.shape[0] != n or out.shape[0] != 3 or out.shape[1] != n:
        raise ValueError("_quintic_into: c must be (6,), p, d (n,), out (3, n)")
    c0, c1, c2, c3, c4, c5 = c[0], c[1], c[2], c[3], c[4], c[5]
    s = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
    sd = c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
    sdd = 2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5))
    for i in range(n):
        out[0, i] = d[i] * s + p[i]
        out[1, i] = d[i] * sd
        out[2, i] = d[i] * sdd
