"""What the MuJoCo plants share: the state of one MjData, stepping, poses and the check.

`app.sim.plant.Plant` (a catalogue Robot) and `app.sim.flexible_plant.FlexiblePlant`
(seed 001 §8.3.3) each hold one ``mujoco.MjModel``/``MjData`` pair and offer the
same state interface, which the loop and the runtime use without knowing which
plant they drive. State accessors return COPIES (safe to keep).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from functools import partial

import mujoco
import numpy as np

from app.sim.compat import stop_profiler_clock
from app.sim.plant_guard import DivergenceGuard
from app.sim.posekernels import site_frames

__all__ = ["MjPlantBase"]

log = logging.getLogger("armlab.mujoco")


def _route_mujoco_warnings() -> None:
    """Send MuJoCo's warnings to logging instead of stderr and ./MUJOCO_LOG.TXT.

    A diverging student controller makes MuJoCo warn; by default it then prints
    and appends to a log file in the server's working directory. The divergence
    itself is reported per session by `DivergenceGuard` (warning counters), so
    here the text only needs to reach the server log. The callback is
    process-global; installing it is idempotent.
    """
    if mujoco.get_mju_user_warning() is None:
        mujoco.set_mju_user_warning(lambda msg: log.warning("MuJoCo: %s", msg.strip()))


class MjPlantBase:
    """State, stepping and divergence check of one MjModel/MjData pair.

    A subclass calls ``super().__init__(qacc_limit)``, then `_bind` with its
    compiled model (again after a recompilation), and sets ``n``.
    """

    n: int
    model: mujoco.MjModel
    data: mujoco.MjData

    def __init__(self, qacc_limit: float) -> None:
        _route_mujoco_warnings()
        stop_profiler_clock()  # MuJoCo's profiler clock off (`app.sim.compat`)
        self._guard = DivergenceGuard(qacc_limit)

    def _bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Use this model and data from now on (views into data for the hot path)."""
        self.model = model
        self.data = data
        self._qpos, self._qvel = data.qpos, data.qvel
        self._qacc, self._ctrl = data.qacc, data.ctrl

    # -- state ----------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Physics step [s]."""
        return float(self.model.opt.timestep)

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    @property
    def q(self) -> np.ndarray:
        """(n,) joint positions [rad | m] (copy)."""
        return self._qpos.copy()

    @property
    def qd(self) -> np.ndarray:
        """(n,) joint velocities [rad/s | m/s] (copy)."""
        return self._qvel.copy()

    @property
    def qacc(self) -> np.ndarray:
        """(n,) joint accelerations of the last step's start state (copy)."""
        return self._qacc.copy()

    def set_state(self, q: Sequence[float], qd: Sequence[float] | None = None) -> None:
        """Set q (n,) and qd (n,) (zeros if None); keeps t and input; recomputes qacc."""
        self._qpos[:] = np.asarray(q, dtype=float).reshape(self.n)
        self._qvel[:] = 0.0 if qd is None else np.asarray(qd, dtype=float).reshape(self.n)
        mujoco.mj_forward(self.model, self.data)

    def reset(self, q: Sequence[float] | None = None, qd: Sequence[float] | None = None) -> None:
        """t = 0, input 0, warnings cleared, state (q, qd) (zeros if None).

        Keeps the model parameters (and a payload).
        """
        mujoco.mj_resetData(self.model, self.data)
        self._guard.reset()
        self.set_state(np.zeros(self.n) if q is None else q, qd)

    def step(self, u: Sequence[float] | np.ndarray | float, nsteps: int = 1) -> None:
        """Hold input u (nu,) (a scalar for nu = 1; see ``input_kind``) for nsteps steps.

        MuJoCo clamps an input to its actuator's range (U_s to +-U_max). A NaN/Inf
        input does not raise: MuJoCo ignores it and `check` reports it.
        """
        self._ctrl[:] = u
        mujoco.mj_step(self.model, self.data, nsteps)

    def hot(self) -> tuple[Callable[[], float], Callable[[], np.ndarray],
                           Callable[[], np.ndarray], Callable[[np.ndarray, int], None]]:
        """The loop's per-sample accessors, bound to the current model and data:
        ``t()``, ``q()``, ``qd()`` (copies) and ``step(u, nsteps)``, as `t`, `q`, `qd`
        and `step` but without a property or attribute lookup per call (hot: once per
        sample at 1 kHz). Valid until `_bind` (a rebuild):
        fetch them again for every run.
        """
        model, data, ctrl, mj_step = self.model, self.data, self._ctrl, mujoco.mj_step

        def step(u: np.ndarray, nsteps: int) -> None:
            ctrl[:] = u
            mj_step(model, data, nsteps)

        return partial(getattr, data, "time"), self._qpos.copy, self._qvel.copy, step

    def live_io(self) -> tuple[Callable[[], float], np.ndarray, np.ndarray, np.ndarray,
                               Callable[[int], None]]:
        """``t()``, views of q (n,), qd (n,) and the held input u (nu,) inside the MjData,
        and ``step(nsteps)`` advancing that many steps with the input as it stands: for a
        controller that reads the state and writes its input in place
        (app.control.base.Controller.bind), so a sample makes no copies. Valid until
        `_bind` (a rebuild), like `hot`: fetch them again for every run.
        """
        return (partial(getattr, self.data, "time"), self._qpos, self._qvel, self._ctrl,
                partial(mujoco.mj_step, self.model, self.data))

    # -- poses ------------------------------------------------------------------
    def _site_poses(self, ids: np.ndarray, data: mujoco.MjData | None = None) -> np.ndarray:
        """(k, 4, 4) world poses of the sites ``ids`` (k,) at the q of ``data`` (own data)."""
        data = self.data if data is None else data
        mujoco.mj_kinematics(self.model, data)
        return site_frames(data.site_xpos, data.site_xmat, ids)

    def _body_pose(self, body_id: int) -> np.ndarray:
        """(4, 4) world pose of the body ``body_id`` at the current q."""
        mujoco.mj_kinematics(self.model, self.data)
        out = np.eye(4)
        out[:3, :3] = self.data.xmat[body_id].reshape(3, 3)
        out[:3, 3] = self.data.xpos[body_id]
        return out

    # -- divergence guard ---------------------------------------------------------
    def check(self) -> str | None:
        """None if the simulation is healthy, else a message naming the cause.

        Causes: new MuJoCo warnings since the last check (NaN/Inf/huge input, position,
        velocity or acceleration, singular mass matrix), non-finite q/qd/qacc, or
        |qacc| above the plant's qacc_limit (see `app.sim.plant_guard`). Never raises;
        cheap (the loop calls it every check period).
        """
        return self._guard.check(self.data, self._qpos, self._qvel, self._qacc)
