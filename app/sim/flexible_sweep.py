"""Sine sweep of the flexible joint on its MuJoCo plant: Θ_l/U and Θ_m/U measured (seed 001 §7.7).

At each frequency ω of a grid a copy of the plant (`FlexiblePlant` with the given
parameters, hanging at rest, q = 0) is driven open loop by the motor torque
u(t) = U sin(ω t), held over each physics step, for ``duration`` seconds; the link
angle q1 and the motor angle q2 are fitted after ``t_start`` by
`app.control.analysis.frequency_point` (a sine plus a drift, Hann-tapered: the rigid
mode of a frictionless joint drifts, its undamped spring mode rings on), giving
Θ_l/U(jω) and Θ_m/U(jω). The held input's fundamental lags the samples by half a step;
the fit takes it as U sin(ω (t - dt/2)).

Two stages: a coarse geometric grid of ``points`` frequencies over ``band``, then
``refine`` more around the strongest resonance peak of Θ_l/U and the strongest
antiresonance dip of Θ_m/U found on it (spacing a quarter of the coarse one), so the
parabola that locates each (`app.control.analysis.Sweep.peaks` / ``dips``) sits on a
fine grid. The frequencies found come from the responses alone; the band only has to
contain them.

The plant steps in C (``mujoco.rollout``, no Python per step) and the work comes in
batches of ``batch`` frequencies (`SweepJob.step`), so a lab can spread a sweep over
its display ticks: at the defaults one batch is 2 x 5000 physics steps plus 4 fits,
some 10-30 ms; the whole sweep about 50 such batches at most.

>>> from dataclasses import replace
>>> from app.robots.flexible_link import FLEX
>>> job = SweepJob(replace(FLEX, m=0.0, B_l=0.0, B_m=0.0), (5.0, 40.0), points=30)
>>> while not job.step():
...     pass
>>> round(job.resonance, 1), round(job.antiresonance, 1)   # model: 17.88, 10.95
(17.9, 10.9)
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from mujoco import rollout

from app.control.analysis import Sweep, frequency_point
from app.robots.flexible_link import FlexibleJointParams
from app.sim.flexible_plant import FlexiblePlant

__all__ = ["SweepJob"]

_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


class SweepJob:
    """A bounded sine sweep of the flexible joint, run batch by batch (module docstring).

    params:    the plant's `FlexibleJointParams`;  band: (ω_min, ω_max) [rad/s] of the
               coarse grid;  points: its size;  refine: points added around each feature;
    duration:  simulated seconds per frequency;  t_start: start of the fit [s];
    amplitude: U [N m];  batch: frequencies per `step`.
    """

    def __init__(self, params: FlexibleJointParams, band: tuple[float, float], *,
                 points: int = 40, refine: int = 9, duration: float = 5.0, t_start: float = 1.0,
                 amplitude: float = 0.1, batch: int = 2) -> None:
        lo, hi = (float(b) for b in band)
        if not 0.0 < lo < hi or not math.isfinite(hi):
            raise ValueError(f"band must be 0 < ω_min < ω_max, got {band}")
        if points < 3 or refine < 0 or batch < 1 or not 0.0 <= t_start < duration:
            raise ValueError(f"need points >= 3, refine >= 0, batch >= 1, 0 <= t_start < "
                             f"duration, got {points}, {refine}, {batch}, {t_start}, {duration}")
        if 2.0 * math.pi / lo > duration - t_start:
            raise ValueError(f"the fit window {duration - t_start} s is shorter than a period "
                             f"at ω_min = {lo} rad/s")
        self.params, self.amplitude, self.batch = params, float(amplitude), int(batch)
        self.refine, self.duration, self.t_start = int(refine), float(duration), float(t_start)
        self.coarse_step = (hi / lo) ** (1.0 / (points - 1))
        self._todo = list(np.geomspace(lo, hi, points))
        self._refined = False
        self._points: dict[float, tuple[complex, complex]] = {}
        plant = FlexiblePlant(params)
        self._model, self._data = plant.model, plant.data
        self.dt = plant.dt
        mujoco.mj_resetData(self._model, self._data)
        mujoco.mj_forward(self._model, self._data)
        self._x0 = np.empty(mujoco.mj_stateSize(self._model, _STATE))
        mujoco.mj_getState(self._model, self._data, self._x0, _STATE)
        adr = self._model.jnt_qposadr
        self._cols = (1 + adr[self._model.joint("q1").id], 1 + adr[self._model.joint("q2").id])
        self.total = points + (2 * refine if refine else 0)  # at most

    # -- running -----------------------------------------------------------------------
    @property
    def done(self) -> bool:
        return not self._todo and (self._refined or not self.refine)

    @property
    def progress(self) -> float:
        """Fraction of the (largest possible) number of frequencies simulated, 0 .. 1."""
        return 1.0 if self.done else len(self._points) / self.total

    def step(self) -> bool:
        """Simulate and fit the next batch of frequencies; True once the sweep is done."""
        if not self._todo and not self._refined:
            self._refined = True
            self._todo = self._refinement()
        if self._todo:
            omegas, self._todo = self._todo[:self.batch], self._todo[self.batch:]
            self._simulate(np.array(omegas))
        return self.done

    def _simulate(self, omegas: np.ndarray) -> None:
        n = int(round(self.duration / self.dt))
        t_in = np.arange(n) * self.dt                  # u_k held over [t_k, t_k + dt)
        t_out = t_in + self.dt                         # state after step k
        ctrl = self.amplitude * np.sin(omegas[:, None] * t_in[None, :])
        state, _ = rollout.rollout(self._model, self._data, self._x0[None], ctrl[:, :, None])
        for i, w in enumerate(omegas):
            u = self.amplitude * np.sin(w * (t_out - 0.5 * self.dt))  # the hold's fundamental
            G = [frequency_point(t_out, u, state[i, :, c], float(w), t_start=self.t_start)
                 for c in self._cols]
            self._points[float(w)] = (G[0], G[1])

    def _refinement(self) -> list[float]:
        """Frequencies around the strongest link peak and motor dip on the coarse grid."""
        if not self.refine:
            return []
        link, motor = self.link, self.motor
        around = []
        for found, mag in ((link.peaks(), link.magnitude), (motor.dips(), 1.0 / motor.magnitude)):
            if found.size:
                best = found[np.argmax(np.interp(found, link.omega, mag))]
                k = np.arange(self.refine) - (self.refine - 1) / 2
                around += list(best * self.coarse_step ** (k / ((self.refine - 1) / 2 or 1)))
        have = np.array(sorted(self._points))
        return [float(w) for w in around
                if np.min(np.abs(np.log(have / w))) > 0.1 * math.log(self.coarse_step)]

    # -- results -----------------------------------------------------------------------
    def _sweep(self, which: int) -> Sweep:
        omega = np.array(sorted(self._points))
        return Sweep(omega, np.array([self._points[w][which] for w in omega]))

    @property
    def link(self) -> Sweep:
        """Θ_l/U(jω) [rad/(N m)] at the frequencies simulated so far."""
        return self._sweep(0)

    @property
    def motor(self) -> Sweep:
        """Θ_m/U(jω) [rad/(N m)] at the frequencies simulated so far."""
        return self._sweep(1)

    @property
    def resonance(self) -> float:
        """The strongest resonance of Θ_l/U [rad/s] (nan if none)."""
        return _strongest(self.link, peaks=True)

    @property
    def antiresonance(self) -> float:
        """The strongest antiresonance of Θ_m/U [rad/s] (nan if none)."""
        return _strongest(self.motor, peaks=False)


def _strongest(sweep: Sweep, peaks: bool) -> float:
    if sweep.omega.size < 3:
        return math.nan
    found = sweep.peaks() if peaks else sweep.dips()
    if not found.size:
        return math.nan
    mag = sweep.magnitude if peaks else 1.0 / sweep.magnitude
    return float(found[np.argmax(np.interp(found, sweep.omega, mag))])
