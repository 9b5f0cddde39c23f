"""Divergence detection for a MuJoCo plant: a cheap test every call, a diagnosis when it trips.

A blow-up shows as NaN/Inf or huge numbers in qpos/qvel/qacc, as an acceleration
beyond any physical value, or as MuJoCo warnings (MuJoCo checks qpos, qvel, qacc
and ctrl for NaN/Inf/|x| > 1e10 every step, and counts each kind in
``data.warning[kind].number``). The fast path is one read of the warning counters
and three dot products (a NaN or Inf anywhere propagates into the dot product).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

__all__ = ["DivergenceGuard"]

_WARNINGS: tuple[tuple[int, str], ...] = (
    (int(mujoco.mjtWarning.mjWARN_INERTIA), "singular or indefinite mass matrix at DOF {}"),
    (int(mujoco.mjtWarning.mjWARN_CONTACTFULL), "contact buffer full"),
    (int(mujoco.mjtWarning.mjWARN_CNSTRFULL), "constraint buffer full"),
    (int(mujoco.mjtWarning.mjWARN_BADQPOS), "NaN, Inf or huge joint position at DOF {}"),
    (int(mujoco.mjtWarning.mjWARN_BADQVEL), "NaN, Inf or huge joint velocity at DOF {}"),
    (int(mujoco.mjtWarning.mjWARN_BADQACC), "NaN, Inf or huge joint acceleration at DOF {}"),
    (int(mujoco.mjtWarning.mjWARN_BADCTRL),
     "NaN, Inf or huge input at actuator {} (MuJoCo ignored all inputs that step)"),
)


class DivergenceGuard:
    """Reports NEW trouble in an MjData since the previous call (or `reset`).

    qacc_limit: |qacc| above this [rad/s^2 | m/s^2] counts as divergence.
    """

    def __init__(self, qacc_limit: float = 1e7) -> None:
        self.qacc_limit = float(qacc_limit)
        self.reset()

    def reset(self) -> None:
        """Forget warnings seen so far (call after mj_resetData or a new MjData)."""
        self._seen = [0] * int(mujoco.mjtWarning.mjNWARNING)

    def check(self, data: mujoco.MjData, qpos: np.ndarray, qvel: np.ndarray,
              qacc: np.ndarray) -> str | None:
        """None if healthy, else "simulation diverged at t = ...: <causes>". Never raises."""
        numbers = data.warning.number.tolist()
        acc2 = float(qacc @ qacc)
        state2 = float(qpos @ qpos) + float(qvel @ qvel)
        if (numbers == self._seen and acc2 <= self.qacc_limit**2
                and math.isfinite(state2)):
            return None
        problems = []
        for kind, text in _WARNINGS:
            new = numbers[kind] - self._seen[kind]
            if new > 0:
                info = int(data.warning[kind].lastinfo)
                problems.append(f"MuJoCo: {text.format(info)} ({new}x since last check)")
        self._seen = numbers
        for name, v in (("q", qpos), ("qd", qvel), ("qacc", qacc)):
            bad = np.flatnonzero(~np.isfinite(v))
            if bad.size:
                problems.append(f"{name} is not finite at joint {int(bad[0]) + 1}")
            elif name != "qacc" and not math.isfinite(float(v @ v)):
                j = int(np.argmax(np.abs(v)))
                problems.append(f"{name} = {v[j]:.3g} at joint {j + 1} is huge")
        a = np.abs(qacc)
        if np.isfinite(a).all() and a.size and a.max() > self.qacc_limit:
            j = int(np.argmax(a))
            problems.append(f"|qacc| = {a[j]:.3g} at joint {j + 1} exceeds the limit "
                            f"{self.qacc_limit:.3g} (input too large or model unstable)")
        if not problems:  # only counters that went down (a reset elsewhere): healthy
            return None
        return f"simulation diverged at t = {data.time:.4f} s: " + "; ".join(problems)
