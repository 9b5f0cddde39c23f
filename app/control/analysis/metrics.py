"""Step-response metrics of a recorded or simulated response: rise, overshoot, peak, settling.

The seeds ask for "reasonable performance" of a tuned loop (seed 001 §7.5) and
design PT1/PT2 behaviour (seed 000 §5.1-5.2) without defining the usual numbers;
the definitions here are the textbook ones (outside the seeds: Astrom & Murray,
"Feedback Systems", 2008, §5.3), for a step at t0 from y0 to the final value y_f,
with the normalised response s(t) = (y(t) - y0)/(y_f - y0):

- rise time t_r: from the first time s reaches 10 % to the first time it reaches 90 %
  (``levels`` configurable);
- overshoot M_p [%] = 100 max(0, max_t s - 1); for a PT2 step with damping d < 1,
  M_p = 100 exp(-pi d / sqrt(1 - d^2));
- peak time t_p: time (from t0) of that maximum, = pi/(omega_n sqrt(1 - d^2)) for PT2;
  nan when there is no overshoot (a monotone response has no peak);
- settling time t_s: time (from t0) after which |s - 1| stays <= band (2 % default);
  nan if the record ends outside the band; for PT2 roughly 4/(d omega_n);
- steady-state error e_ss = mean over the tail of (r - y) (seed 001 §7.5: e = theta_d - theta).

Sampled records are read with linear interpolation between samples for the
crossings and a parabola through the three samples around the peak.
y_f defaults to the last sample; with ``tail`` > 0 it is the mean over the last ``tail``
fraction of the record (for a noisy record). A maximum at the record's last sample is
no peak (the response is still rising): no overshoot.

Public API
----------
``step_metrics(t, y, *, t0=None, y0=None, y_final=None, reference=None, band=0.02,
levels=(0.1, 0.9), tail=0.0) -> StepMetrics`` (all of the below at once);
``rise_time``, ``overshoot``, ``peak_time``, ``settling_time`` (same keywords);
``steady_state_error(t, y, reference, *, tail=0.0)``; ``final_value(t, y, *, tail=0.0)``.
t: (K,) [s] strictly increasing; y: (K,) response; reference: scalar or (K,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.control.analysis._series import as_record, check_fraction

__all__ = ["StepMetrics", "step_metrics", "rise_time", "overshoot", "peak_time",
           "settling_time", "steady_state_error", "final_value"]


@dataclass(frozen=True)
class StepMetrics:
    """Metrics of one step response (times in s from t0, overshoot in %, e_ss in y's unit)."""

    y0: float
    y_final: float
    rise_time: float
    overshoot: float
    peak_time: float
    peak: float
    settling_time: float
    steady_state_error: float

    def as_dict(self) -> dict[str, float]:
        """Signal-style names: t_rise, overshoot, t_peak, t_settle, e_ss (LABS.md §4.8)."""
        return {"t_rise": self.rise_time, "overshoot": self.overshoot,
                "t_peak": self.peak_time, "t_settle": self.settling_time,
                "e_ss": self.steady_state_error, "y_final": self.y_final}


def final_value(t, y, *, tail: float = 0.0) -> float:
    """Mean of y over the last ``tail`` fraction of the record's duration (tail = 0: y[-1]).

    >>> t = np.linspace(0.0, 10.0, 101)
    >>> round(final_value(t, 2.0 - np.exp(-t)), 4)
    2.0
    """
    t, y = as_record(t, y)
    tail = check_fraction("tail", tail)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D, got shape {y.shape}")
    sel = t >= t[-1] - tail * (t[-1] - t[0])
    return float(np.mean(y[sel]))


def _normalised(t, y, t0, y0, y_final, tail):
    """(tt, s, t0, y0, y_f): samples from t0 on and s = (y - y0)/(y_f - y0)."""
    t, y = as_record(t, y)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D, got shape {y.shape}")
    t0 = float(t[0]) if t0 is None else float(t0)
    if not t[0] <= t0 < t[-1]:
        raise ValueError(f"t0 must lie in the record [{t[0]}, {t[-1]}), got {t0}")
    y0 = float(np.interp(t0, t, y)) if y0 is None else float(y0)
    yf = final_value(t, y, tail=tail) if y_final is None else float(y_final)
    step = yf - y0
    if not abs(step) > 1e-12 * max(1.0, abs(y0), abs(yf)):
        raise ValueError(f"no step to measure: y_final ({yf}) equals y0 ({y0})")
    sel = t >= t0
    return t[sel], (y[sel] - y0) / step, t0, y0, yf


def _first_crossing(t: np.ndarray, s: np.ndarray, level: float) -> float:
    """First time s reaches level (linear interpolation); nan if it never does."""
    idx = np.flatnonzero(s >= level)
    if idx.size == 0:
        return float("nan")
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - s[i - 1]) * (t[i] - t[i - 1]) / (s[i] - s[i - 1]))


def _peak(t: np.ndarray, s: np.ndarray) -> tuple[float, float]:
    """(t_peak, s_peak) of the global maximum, refined by a parabola through 3 samples."""
    i = int(np.argmax(s))
    if i == s.size - 1:  # still rising at the end of the record: no peak
        return float(t[i]), min(float(s[i]), 1.0)
    if i == 0:
        return float(t[i]), float(s[i])
    x = t[i - 1:i + 2] - t[i]
    a, b, c = np.polyfit(x, s[i - 1:i + 2], 2)
    if a >= 0:
        return float(t[i]), float(s[i])
    xv = float(np.clip(-b / (2 * a), x[0], x[2]))
    return float(t[i] + xv), float(max(s[i], c - b * b / (4 * a)))


def rise_time(t, y, *, t0=None, y0=None, y_final=None, levels=(0.1, 0.9),
              tail: float = 0.0) -> float:
    """10-90 % rise time [s] (``levels`` = (lo, hi), fractions of the step).

    PT1 1 - exp(-t/T): t_r = T ln 9.

    >>> t = np.linspace(0.0, 20.0, 20001)
    >>> round(rise_time(t, 1.0 - np.exp(-t)), 4), round(float(np.log(9.0)), 4)
    (2.1972, 2.1972)
    """
    lo, hi = (float(v) for v in levels)
    if not 0.0 <= lo < hi <= 1.0:
        raise ValueError(f"levels must satisfy 0 <= lo < hi <= 1, got {levels}")
    tt, s, *_ = _normalised(t, y, t0, y0, y_final, tail)
    return _first_crossing(tt, s, hi) - _first_crossing(tt, s, lo)


def overshoot(t, y, *, t0=None, y0=None, y_final=None, tail: float = 0.0) -> float:
    """Overshoot [%] = 100 max(0, (y_peak - y_f)/(y_f - y0)); PT2: 100 exp(-pi d/sqrt(1-d^2)).

    >>> d, w = 0.5, 2.0
    >>> t = np.linspace(0.0, 20.0, 20001)
    >>> wd = w * np.sqrt(1 - d * d)
    >>> y = 1 - np.exp(-d * w * t) * (np.cos(wd * t) + d / np.sqrt(1 - d * d) * np.sin(wd * t))
    >>> round(overshoot(t, y), 3), round(float(100 * np.exp(-np.pi * d / np.sqrt(1 - d * d))), 3)
    (16.303, 16.303)
    """
    tt, s, *_ = _normalised(t, y, t0, y0, y_final, tail)
    return 100.0 * max(0.0, _peak(tt, s)[1] - 1.0)


def peak_time(t, y, *, t0=None, y0=None, y_final=None, tail: float = 0.0) -> float:
    """Time [s] from t0 to the (overshooting) peak; nan for a response without overshoot."""
    tt, s, t0, *_ = _normalised(t, y, t0, y0, y_final, tail)
    tp, sp = _peak(tt, s)
    return tp - t0 if sp > 1.0 else float("nan")


def settling_time(t, y, *, t0=None, y0=None, y_final=None, band: float = 0.02,
                  tail: float = 0.0) -> float:
    """Time [s] from t0 after which |y - y_f| <= band |y_f - y0| for good (nan: never).

    PT1 1 - exp(-t/T), 2 % band: t_s = T ln 50.

    >>> t = np.linspace(0.0, 20.0, 20001)
    >>> round(settling_time(t, 1.0 - np.exp(-t)), 4), round(float(np.log(50.0)), 4)
    (3.912, 3.912)
    """
    band = check_fraction("band", band, lo=0.0, hi=1.0)
    if band == 0.0:
        raise ValueError("band must be > 0")
    tt, s, t0, *_ = _normalised(t, y, t0, y0, y_final, tail)
    e = s - 1.0
    out = np.flatnonzero(np.abs(e) > band)
    if out.size == 0:
        return 0.0
    i = int(out[-1])
    if i == e.size - 1:
        return float("nan")
    edge = band if e[i] > 0 else -band  # the side of the band it leaves through
    tc = tt[i] + (edge - e[i]) * (tt[i + 1] - tt[i]) / (e[i + 1] - e[i])
    return float(tc - t0)


def steady_state_error(t, y, reference, *, tail: float = 0.0) -> float:
    """e_ss = mean of (r - y) over the last ``tail`` fraction (seed 001 §7.5: e = theta_d - theta).

    reference: scalar or (K,) samples of r.

    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> round(steady_state_error(t, 0.9 * (1 - np.exp(-2 * t)), 1.0), 4)
    0.1
    """
    t, y = as_record(t, y)
    r = np.broadcast_to(np.asarray(reference, dtype=float), y.shape)
    return final_value(t, r - y, tail=tail)


def step_metrics(t, y, *, t0=None, y0=None, y_final=None, reference=None, band: float = 0.02,
                 levels=(0.1, 0.9), tail: float = 0.0) -> StepMetrics:
    """All step metrics of one record (see the module docstring); e_ss nan without reference.

    >>> t = np.linspace(0.0, 20.0, 20001)
    >>> m = step_metrics(t, 1.0 - np.exp(-t), reference=1.0)
    >>> round(m.rise_time, 3), m.overshoot, m.peak_time, round(m.settling_time, 3)
    (2.197, 0.0, nan, 3.912)
    """
    kw = dict(t0=t0, y0=y0, y_final=y_final, tail=tail)
    tt, s, t0_, y0_, yf = _normalised(t, y, t0, y0, y_final, tail)
    tp, sp = _peak(tt, s)
    e_ss = float("nan") if reference is None else steady_state_error(t, y, reference, tail=tail)
    return StepMetrics(
        y0=y0_, y_final=yf,
        rise_time=rise_time(t, y, levels=levels, **kw),
        overshoot=100.0 * max(0.0, sp - 1.0),
        peak_time=tp - t0_ if sp > 1.0 else float("nan"),
        peak=y0_ + sp * (yf - y0_),
        settling_time=settling_time(t, y, band=band, **kw),
        steady_state_error=e_ss,
    )
