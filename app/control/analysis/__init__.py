"""Response metrics and experiments on recorded or simulated responses (LABS.md §2 S7; numpy).

One concept per module, everything importable from here:

- `metrics`: step metrics — rise time (10-90 %), overshoot [%], peak time, settling
  time (2 % band, configurable), steady-state error (`step_metrics` for all at once).
- `rms`: RMS over a sliding window — `windowed_rms` (batch, a record) and `RunningRMS`
  (O(1) per sample, a runtime's live signal).
- `ziegler_nichols`: seed 001 §7.5 — the step-response experiment (steepest tangent:
  R, L) and the ultimate-gain experiment (K_P sweep through ``simulate(K) -> (t, y)``
  until sustained oscillation: K_u, T_u), with the seed's two tables.
- `frequency`: sine sweep — amplitude ratio and phase by a least-squares fit of the
  steady part of ``simulate(omega) -> (t, u, y)`` records; resonance peaks and
  antiresonance dips (seed 001 §7.7).

>>> import numpy as np
>>> t = np.linspace(0.0, 20.0, 20001)
>>> round(step_metrics(t, 1.0 - np.exp(-t)).rise_time, 3)
2.197
"""

from app.control.analysis.frequency import (
    Sweep,
    antiresonance_dips,
    frequency_point,
    resonance_peaks,
    sine_phasor,
    sine_sweep,
    sweep_from_records,
    tf_response,
)
from app.control.analysis.metrics import (
    StepMetrics,
    final_value,
    overshoot,
    peak_time,
    rise_time,
    settling_time,
    steady_state_error,
    step_metrics,
)
from app.control.analysis.rms import RunningRMS, windowed_rms
from app.control.analysis.ziegler_nichols import (
    Oscillation,
    StepTangent,
    UltimateGain,
    ZNGains,
    oscillation,
    ultimate_gain_experiment,
    zn_step_experiment,
    zn_step_gains,
    zn_ultimate_gains,
)

__all__ = [
    "StepMetrics", "step_metrics", "rise_time", "overshoot", "peak_time", "settling_time",
    "steady_state_error", "final_value",
    "windowed_rms", "RunningRMS",
    "ZNGains", "StepTangent", "Oscillation", "UltimateGain", "zn_step_gains",
    "zn_ultimate_gains", "zn_step_experiment", "oscillation", "ultimate_gain_experiment",
    "Sweep", "sine_phasor", "frequency_point", "sine_sweep", "sweep_from_records",
    "resonance_peaks", "antiresonance_dips", "tf_response",
]
