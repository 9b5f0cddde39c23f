"""The fixed-step control loop: plant physics, a sampled controller, recording.

The plant integrates at its own fixed step ``plant.dt`` (1 ms by default).
The controller is sampled every ``controller.dt`` seconds, an integer
multiple of the physics step, and its output is held constant until the next
sample (zero-order hold, seed 001 §7.5: u(t) = u[k] for kh <= t < (k+1)h).
So between two samples the loop calls ``plant.step(u, nsteps=k)`` once.

At each sample the controller sees only a `Measurement` of what a real
controller has (t, q, qd), optionally with encoder quantisation and Gaussian
noise, and the `Setpoint` of the scenario. It never sees the plant's model.

Every ``record_period`` (rounded to whole samples) the loop calls
``on_record(t, meas, ref, u)`` with the sample's values, all at the same
instant t, before the plant moves on. The arrays are valid during the call: a hook
copies what it keeps (the recorder copies into its rows).

Divergence: a non-finite controller output is caught at every record (one
dot product; MuJoCo ignores a NaN input and counts a warning, so the plant
check covers the samples in between), the plant's own check (``plant.check()``:
NaN state, runaway acceleration, simulator warnings; costlier than a sample's
arithmetic, so not every sample) every ``check_period`` (20 ms) and at the end of
every `run`. Either stops the loop; `diverged` then holds the reason until `reset`.

Hot: the per-sample body runs at 1 kHz per session. It allocates only the
`Measurement`: no dicts, no signal copies (the recorder copies into its
preallocated rows). `run` goes through the samples in chunks that end at a plant
check, so the check cadence is written once and the per-sample body carries no
check counter. Two bodies, because the fast one leaves out the very objects the
general one is made of: `_update_samples` (any controller, any plant, noisy
measurement: a Measurement and ``update`` per sample) and `_bound_samples` (ideal
measurement, a plant offering ``live_io()`` (the MuJoCo plants: views of q, qd and
the held input) and a controller offering ``bind`` (app.control.base.Controller.bind):
the compiled law reads q, qd where the plant keeps them and writes its input in
place, so a sample makes neither the Measurement nor an input array; the real-time
loop of the model-based labs runs this one). The samples are the same either way,
bit for bit: tests/sim/test_loop.py runs both bodies over whole closed-loop runs
(readable ``update`` against compiled ``bind``) and compares every record.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from app.control.base import Controller, Measurement, Setpoint
from app.sim.scenario import Scenario

__all__ = ["Loop", "PlantLike", "sample_steps"]


class PlantLike(Protocol):
    """What the loop needs of a plant (app.sim.plant.Plant, FlexiblePlant)."""

    dt: float
    nu: int  # number of inputs (the flexible joint has one motor for two angles)

    @property
    def t(self) -> float: ...

    @property
    def q(self) -> np.ndarray: ...

    @property
    def qd(self) -> np.ndarray: ...

    def step(self, u: np.ndarray, nsteps: int = 1) -> None: ...

    def check(self) -> str | None: ...

    # optional: hot() -> (t(), q(), qd(), step(u, nsteps)) bound accessors (MjPlantBase.hot)
    # optional: live_io() -> (t(), q, qd, u views, step(nsteps)) for a bound controller


RecordHook = Callable[[float, Measurement, Setpoint, np.ndarray], None]


def sample_steps(controller_dt: float, plant_dt: float) -> int:
    """Physics steps per controller sample: controller_dt / plant_dt, a whole number >= 1.

    >>> sample_steps(0.005, 0.001)
    5
    """
    k = controller_dt / plant_dt
    steps = int(round(k))
    if steps < 1 or abs(k - steps) > 1e-6 * k:
        raise ValueError(f"controller period {controller_dt} s must be a whole multiple "
                         f"of the physics step {plant_dt} s")
    return steps


class Loop:
    """Runs plant + controller + scenario in fixed steps.

    plant:         the simulated arm (input u: U_s [V] or tau [N m]).
    controller:    sampled every ``controller.dt`` [s], zero-order hold.
    scenario:      the desired motion.
    on_record:     ``(t, meas, ref, u) -> None`` called every record period.
    record_period: [s], rounded to a whole number of samples (>= 1).
    check_period:  [s] between plant checks, rounded likewise.
    guard:         optional ``() -> str | None`` run with every plant check: a lab's own
                   divergence test on the physics (e.g. a spring wound past half a turn).
    q_quantum:     encoder resolution [rad or m]; 0 = ideal.
    q_noise, qd_noise: standard deviation of white measurement noise; 0 = none.
    seed:          seed of the noise generator (runs are reproducible).
    """

    def __init__(
        self,
        plant: PlantLike,
        controller: Controller,
        scenario: Scenario,
        *,
        on_record: RecordHook | None = None,
        record_period: float = 0.004,
        check_period: float = 0.02,
        guard: Callable[[], str | None] | None = None,
        q_quantum: float = 0.0,
        q_noise: float = 0.0,
        qd_noise: float = 0.0,
        seed: int = 0,
    ) -> None:
        self.plant = plant
        self.controller = controller
        self.scenario = scenario
        self.on_record = on_record
        self.steps_per_sample = sample_steps(controller.dt, plant.dt)
        self.sample_period = self.steps_per_sample * plant.dt
        self.record_every = max(1, int(round(record_period / self.sample_period)))
        self.check_every = max(1, int(round(check_period / self.sample_period)))
        self.guard = guard
        self.q_quantum = float(q_quantum)
        self.q_noise = float(q_noise)
        self.qd_noise = float(qd_noise)
        self._seed = seed
        self.u = np.zeros(getattr(plant, "nu", len(plant.q)))  # inputs may be fewer than q
        self.diverged: str | None = None
        self.reset()

    # -- measurement ---------------------------------------------------------
    def measure(self) -> Measurement:
        """What the controller reads now: t, q, qd (quantised / noisy if configured)."""
        p = self.plant
        q, qd = p.q, p.qd
        if self.q_quantum > 0.0:
            q = np.round(q / self.q_quantum) * self.q_quantum
        if self.q_noise > 0.0:
            q = q + self.q_noise * self._rng.standard_normal(q.shape)
        if self.qd_noise > 0.0:
            qd = qd + self.qd_noise * self._rng.standard_normal(qd.shape)
        return Measurement(p.t, q, qd)

    def reset(self) -> None:
        """Controller and scenario back to t = 0 at the plant's current state.

        The caller resets the plant first (the loop does not own its initial state).
        """
        self._rng = np.random.default_rng(self._seed)
        self.scenario.reset()
        self.controller.reset(self.measure())
        self.u = np.zeros_like(self.u)  # a fresh array: u may be the controller's own
        self.diverged = None
        self._to_record = 0
        self._to_check = self.check_every
        self._carry = 0.0

    # -- running -------------------------------------------------------------
    def run(self, seconds: float) -> str | None:
        """Advance by ``seconds`` of simulated time; returns the divergence reason or None.

        Time advances in whole controller samples; a fraction of a sample is
        carried over to the next call, so many short calls (a real-time
        display loop) add up to the same simulated time as one long call.
        """
        if self.diverged is not None:
            return self.diverged
        total = seconds / self.sample_period + self._carry
        samples = int(total + 1e-9)
        self._carry = max(total - samples, 0.0)
        plain = self.q_quantum == 0.0 and self.q_noise == 0.0 and self.qd_noise == 0.0
        run_samples = self._bound_samples() if plain else None
        if run_samples is None:
            run_samples = self._update_samples(plain)
        # the samples go in chunks that end where the plant is checked, so the per-sample
        # bodies carry no check counter and the check is written once, here
        to_record, to_check, reason = self._to_record, self._to_check, None
        with np.errstate(over="ignore", invalid="ignore"):  # a blow-up is reported, not warned
            while samples > 0:
                chunk = min(samples, to_check)
                to_record, reason = run_samples(chunk, to_record)
                if reason is not None:
                    break
                samples -= chunk
                to_check -= chunk
                if to_check == 0:
                    to_check = self.check_every
                    reason = self._check()
                    if reason is not None:
                        break
        self._to_record, self._to_check = to_record, to_check
        if reason is None:
            reason = self._check()
        self.diverged = reason
        return reason

    def _update_samples(self, plain: bool) -> Callable[[int, int], tuple[int, str | None]]:
        """``run_samples(count, to_record) -> (to_record, reason)`` for any controller and
        plant: per sample a Measurement, ``update`` and the plant stepped with its output.

        ``to_record`` counts the samples to the next record; ``reason`` is why a record
        found the output diverged (the sample is then not stepped), else None.
        """
        plant = self.plant
        # bound methods, looked up once per run (the bodies run at 1 kHz); a MuJoCo
        # plant hands out accessors without a lookup per call (`MjPlantBase.hot`)
        hot = getattr(plant, "hot", None)
        now, get_q, get_qd, step = hot() if hot is not None else (
            lambda: plant.t, lambda: plant.q, lambda: plant.qd, plant.step)
        update, setpoint, measure = self.controller.update, self.scenario.setpoint, self.measure
        k, on_record, record_every = self.steps_per_sample, self.on_record, self.record_every

        def run_samples(count: int, to_record: int) -> tuple[int, str | None]:
            u = self.u
            for _ in range(count):
                t = now()
                meas = Measurement(t, get_q(), get_qd()) if plain else measure()
                ref = setpoint(t)
                u = update(meas, ref)
                if to_record == 0:
                    to_record = record_every
                    if not u.dot(u) < 1e300:  # NaN, inf or absurd: one dot product
                        self.u = u
                        return to_record, _diverged(t, u)
                    if on_record is not None:
                        on_record(t, meas, ref, u)
                to_record -= 1
                step(u, k)
            self.u = u  # the input held now (the last sample's)
            return to_record, None
        return run_samples

    def _bound_samples(self) -> Callable[[int, int], tuple[int, str | None]] | None:
        """`_update_samples` with the controller bound to the plant's state and input
        (`Controller.bind`), or None if the plant or the controller offers no such path.

        The same samples (tests/sim/test_loop.py: identical records and state), without a
        Measurement, an input array and its copy into the plant per sample; a record gets
        the live q, qd and u as they are at the sample. A diverged output is not left in
        the plant: it holds no input (zeros), the loop reports the output.
        """
        live = getattr(self.plant, "live_io", None)
        if live is None:
            return None
        now, q, qd, u, hold = live()
        sample = self.controller.bind(q, qd, u)
        if sample is None:
            return None
        setpoint = self.scenario.setpoint
        k, on_record, record_every = self.steps_per_sample, self.on_record, self.record_every

        def run_samples(count: int, to_record: int) -> tuple[int, str | None]:
            for _ in range(count):
                t = now()
                ref = setpoint(t)
                sample(t, ref)
                if to_record == 0:
                    to_record = record_every
                    if not u.dot(u) < 1e300:
                        self.u = u.copy()
                        u[:] = 0.0
                        return to_record, _diverged(t, self.u)
                    if on_record is not None:  # the live arrays: the hook copies what it keeps
                        on_record(t, Measurement(t, q, qd), ref, u)
                to_record -= 1
                hold(k)
            self.u = u.copy()
            return to_record, None
        return run_samples

    def _check(self) -> str | None:
        reason = self.plant.check()
        if reason is None and self.guard is not None:
            reason = self.guard()
        return reason


def _diverged(t: float, u: np.ndarray) -> str:
    """Why the loop stops for a controller output u that is NaN, inf or absurd (the loop
    tests u.u < 1e300 at every record; MuJoCo would ignore a NaN input and flag it, so
    the plant check covers the samples between two records)."""
    return (f"controller output diverged at t = {t:.4f} s (NaN, inf or |u| > 1e150): "
            f"u = {np.array2string(u, precision=3)}")
