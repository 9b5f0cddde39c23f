"""Ziegler-Nichols experiments and tables (seed 001 §7.5, "Tuning of the gains ...").

Step-response method: record y after an input step u = U (t >= t0) from rest; at
the point of steepest slope draw the tangent; R is its slope per unit input and L
(the lag, not the inductance) where it crosses the initial level y0:

    R = max_t y'(t) / U,   L = t* - t0 - (y(t*) - y0) / y'(t*),

then (seed 001 §7.5)  PID: K = 6/(5 R L), T_i = 2 L, T_d = L/2;
                      PI:  K = 9/(10 R L), T_i = 3 L, T_d = 0.

Ultimate-gain method: with pure proportional feedback u = K_test (theta_d - theta)
increase K_test until further increase would lead to instability; record that
critical K_u and the period T_u of the oscillation there, then

    PID: K = 3 K_u/5, T_i = T_u/2, T_d = T_u/8;   PI: K = 9 K_u/20, T_i = 5 T_u/6, T_d = 0.

(The seed's tables are Astrom & Hagglund's, "PID Controllers", 1995, §4.3, including
PI T_i = 3 L where Ziegler and Nichols' paper prints L/0.3.) Here the gain is swept
through a user callback ``simulate(K) -> (t, y)``: geometrically up until the
oscillation grows, then by bisection to the K where its logarithmic growth rate
sigma crosses 0 (sustained oscillation). sigma and the period are read from the
successive extrema of the record's later part (a straight-line fit of the log of the
half-cycle amplitudes). Gains are (K, T_i, T_d) of seed 001 §7.5's u = K (e + 1/T_i int e
+ T_d e'), the form `app.control.pid.PID` takes: ``PID(1, **gains.as_pid())``.

Public API
----------
``zn_step_experiment(t, y, *, U=1.0, t0=0.0, y0=None) -> StepTangent`` (R, L, t_star,
y_star, slope; ``tangent(t)`` for a plot; ``gains(kind)``; ``as_dict()`` R_slope, L_lag);
``zn_step_gains(R, L, kind="PID") -> ZNGains``; ``zn_ultimate_gains(K_u, T_u, kind="PID")``;
``oscillation(t, y, *, t_start=None) -> Oscillation`` (growth_rate [1/s], period [s]);
``ultimate_gain_experiment(simulate, K_start, *, factor=1.5, K_max=1e6, rel_tol=1e-3,
t_start=None, max_runs=80) -> UltimateGain`` (K_u, T_u, omega_u, runs; ``gains(kind)``;
``as_dict()``).
``ZNGains``: K, Ti [s], Td [s]; ``as_pid()`` -> dict(K, Ti, Td); ``parallel()`` -> (Kp, Ki, Kd).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.control.analysis._series import as_record, check_positive

__all__ = ["ZNGains", "StepTangent", "Oscillation", "UltimateGain", "zn_step_gains",
           "zn_ultimate_gains", "zn_step_experiment", "oscillation", "ultimate_gain_experiment"]

KINDS = ("PID", "PI")


@dataclass(frozen=True)
class ZNGains:
    """PID gains in seed 001 §7.5's form: K [u/y], T_i [s] (inf: no I), T_d [s]."""

    K: float
    Ti: float
    Td: float
    kind: str

    def as_pid(self) -> dict[str, float]:
        """Keywords for `app.control.pid.PID` / ``set_gains``: K, Ti, Td."""
        return {"K": self.K, "Ti": self.Ti, "Td": self.Td}

    def parallel(self) -> tuple[float, float, float]:
        """(K_p, K_i, K_d) = (K, K/T_i, K T_d) of u = K_p e + K_i int e + K_d e'."""
        return self.K, self.K / self.Ti, self.K * self.Td


def _kind(kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    return kind


def zn_step_gains(R: float, L: float, kind: str = "PID") -> ZNGains:
    """Seed 001 §7.5 step-response table: PID K = 6/(5RL), T_i = 2L, T_d = L/2; PI 9/(10RL), 3L.

    R: steepest slope per unit input [y/(u s)]; L: lag [s] > 0.

    >>> g = zn_step_gains(0.835, 0.0684)
    >>> round(g.K, 1), round(g.Ti, 4), round(g.Td, 4)
    (21.0, 0.1368, 0.0342)
    """
    R, L = float(R), check_positive("L", L)
    if not (np.isfinite(R) and R != 0.0):
        raise ValueError(f"R must be finite and nonzero, got {R}")
    if _kind(kind) == "PID":
        return ZNGains(6.0 / (5.0 * R * L), 2.0 * L, L / 2.0, kind)
    return ZNGains(9.0 / (10.0 * R * L), 3.0 * L, 0.0, kind)


def zn_ultimate_gains(K_u: float, T_u: float, kind: str = "PID") -> ZNGains:
    """Seed 001 §7.5 ultimate-gain table: PID 3K_u/5, T_u/2, T_u/8; PI 9K_u/20, 5T_u/6.

    >>> g = zn_ultimate_gains(10.0, 2 * np.pi / np.sqrt(10.0))
    >>> round(g.K, 3), round(g.Ti, 4), round(g.Td, 4)
    (6.0, 0.9935, 0.2484)
    >>> round(zn_ultimate_gains(10.0, 1.987, "PI").Ti, 4)
    1.6558
    """
    K_u, T_u = check_positive("K_u", K_u), check_positive("T_u", T_u)
    if _kind(kind) == "PID":
        return ZNGains(3.0 * K_u / 5.0, T_u / 2.0, T_u / 8.0, kind)
    return ZNGains(9.0 * K_u / 20.0, 5.0 * T_u / 6.0, 0.0, kind)


@dataclass(frozen=True)
class StepTangent:
    """Tangent at the steepest point of a step response (seed 001 §7.5).

    R: slope per unit input [y/(u s)]; L: lag [s]; t_star [s], y_star: the tangent
    point; slope: y'(t_star) [y/s]; U: input step; t0 [s], y0: step time, initial level.
    """

    R: float
    L: float
    t_star: float
    y_star: float
    slope: float
    U: float
    t0: float
    y0: float

    def tangent(self, t) -> np.ndarray:
        """Values of the tangent line at times t (for drawing it over the record)."""
        return self.y_star + self.slope * (np.asarray(t, dtype=float) - self.t_star)

    def gains(self, kind: str = "PID") -> ZNGains:
        """The seed's step-response table applied to (R, L)."""
        return zn_step_gains(self.R, self.L, kind)

    def as_dict(self) -> dict[str, float]:
        """Signal-style names of LABS.md §4.8: R_slope, L_lag."""
        return {"R_slope": self.R, "L_lag": self.L}


def zn_step_experiment(t, y, *, U: float = 1.0, t0: float = 0.0,
                       y0: float | None = None) -> StepTangent:
    """R and L from a recorded step response (input U applied at t0, y at rest before).

    The slope is the sampled y' (second-order differences, np.gradient); the steepest
    sample in the direction of the response's change is the tangent point.
    t: (K,) [s]; y: (K,).

    FOPDT y = 1 - exp(-(t - L)/T) (t >= L): R = 1/T, L = L.

    >>> t = np.linspace(0.0, 10.0, 100001)
    >>> y = np.where(t > 0.5, 1.0 - np.exp(-(t - 0.5) / 2.0), 0.0)
    >>> st = zn_step_experiment(t, y)
    >>> round(st.R, 3), round(st.L, 4)
    (0.5, 0.5)
    """
    t, y = as_record(t, y, min_len=3)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D, got shape {y.shape}")
    U = float(U)
    if not (np.isfinite(U) and U != 0.0):
        raise ValueError(f"U must be finite and nonzero, got {U}")
    if not t[0] <= t0 < t[-1]:
        raise ValueError(f"t0 must lie in the record [{t[0]}, {t[-1]}), got {t0}")
    y0 = float(np.interp(t0, t, y)) if y0 is None else float(y0)
    sel = t >= t0
    ts, ys = t[sel], y[sel]
    if ts.size < 3:
        raise ValueError("need at least 3 samples after t0")
    direction = np.sign(ys[-1] - y0)
    if direction == 0:
        raise ValueError("the response does not move: no step response to read")
    dy = np.gradient(ys, ts)
    i = int(np.argmax(direction * dy))
    slope = float(dy[i])
    L = float(ts[i] - t0 - (ys[i] - y0) / slope)
    return StepTangent(R=slope / U, L=L, t_star=float(ts[i]), y_star=float(ys[i]), slope=slope,
                       U=U, t0=float(t0), y0=y0)


@dataclass(frozen=True)
class Oscillation:
    """Oscillation read from a record: growth_rate sigma [1/s] of the amplitude
    (A ~ exp(sigma t); < 0 decays), period [s], amplitude (last half-cycle, peak to peak / 2),
    extrema (number used). sigma = -inf, period = nan: no oscillation (fewer than 3 extrema).
    """

    growth_rate: float
    period: float
    amplitude: float
    extrema: int

    @property
    def oscillates(self) -> bool:
        return self.extrema >= 3


def _extrema(t: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the strict local extrema of z, refined by parabolas."""
    dz = np.diff(z)
    idx = np.flatnonzero(np.sign(dz[:-1]) * np.sign(dz[1:]) < 0) + 1
    tt, zz = [], []
    for i in idx:
        x = t[i - 1:i + 2] - t[i]
        a, b, c = np.polyfit(x, z[i - 1:i + 2], 2)
        xv = float(np.clip(-b / (2 * a), x[0], x[2])) if a != 0 else 0.0
        tt.append(t[i] + xv)
        zz.append(c - b * b / (4 * a) if a != 0 else z[i])
    return np.array(tt), np.array(zz)


def oscillation(t, y, *, t_start: float | None = None) -> Oscillation:
    """Growth rate and period of the oscillation in y over t >= t_start (default: second half).

    Half-cycle amplitudes A_i = |z_{i+1} - z_i| / 2 between successive extrema z_i of
    y - mean(y) at the midpoint times; sigma = slope of a straight-line fit of ln A_i;
    period = twice the mean spacing of the extrema.

    >>> t = np.linspace(0.0, 20.0, 20001)
    >>> osc = oscillation(t, 3.0 + np.exp(-0.1 * t) * np.sin(2.0 * t))
    >>> round(osc.growth_rate, 3), round(osc.period, 3), round(float(np.pi), 3)
    (-0.1, 3.142, 3.142)
    """
    t, y = as_record(t, y, min_len=5)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D, got shape {y.shape}")
    t_start = 0.5 * (t[0] + t[-1]) if t_start is None else float(t_start)
    if not t[0] <= t_start < t[-1]:
        raise ValueError(f"t_start must lie in the record [{t[0]}, {t[-1]}), got {t_start}")
    sel = t >= t_start
    ts, z = t[sel], y[sel] - np.mean(y[sel])
    te, ze = _extrema(ts, z)
    if te.size < 3:
        return Oscillation(-np.inf, float("nan"), 0.0, int(te.size))
    amp = 0.5 * np.abs(np.diff(ze))
    tm = 0.5 * (te[1:] + te[:-1])
    if np.any(amp <= 0):
        return Oscillation(-np.inf, float("nan"), 0.0, 0)
    sigma = float(np.polyfit(tm, np.log(amp), 1)[0]) if amp.size >= 2 else 0.0
    period = float(2.0 * np.mean(np.diff(te)))
    return Oscillation(sigma, period, float(amp[-1]), int(te.size))


@dataclass(frozen=True)
class UltimateGain:
    """Result of the gain sweep: K_u, T_u [s], and every run as (K, growth_rate, period)."""

    K_u: float
    T_u: float
    runs: tuple[tuple[float, float, float], ...]

    @property
    def omega_u(self) -> float:
        """Oscillation frequency at K_u [rad/s], 2 pi / T_u."""
        return 2.0 * np.pi / self.T_u

    def gains(self, kind: str = "PID") -> ZNGains:
        """The seed's ultimate-gain table applied to (K_u, T_u)."""
        return zn_ultimate_gains(self.K_u, self.T_u, kind)

    def as_dict(self) -> dict[str, float]:
        """Signal-style names of LABS.md §4.8: K_u, T_u."""
        return {"K_u": self.K_u, "T_u": self.T_u}


def ultimate_gain_experiment(simulate: Callable[[float], tuple[np.ndarray, np.ndarray]],
                             K_start: float, *, factor: float = 1.5, K_max: float = 1e6,
                             rel_tol: float = 1e-3, t_start: float | None = None,
                             max_runs: int = 80) -> UltimateGain:
    """Sweep K_test until sustained oscillation (seed 001 §7.5); K_u, T_u.

    simulate: K -> (t (K,) [s], y (K,)), the proportional loop's response to some
              excitation (a small step or kick of theta_d), long enough for several
              periods in its later part;
    K_start:  first gain (below K_u); the sweep multiplies by ``factor`` until the
              oscillation grows (growth rate > 0), then bisects (geometric mean) the
              bracket to the relative width ``rel_tol``. T_u is the period measured at
              the bracket's ends, interpolated to the crossing of sigma = 0.

    >>> def loop(K):  # closed loop (s + 1)^3 + K = 0: poles -1 + K^(1/3) e^(+-i pi/3)
    ...     t = np.linspace(0.0, 40.0, 4001)
    ...     s = -1.0 + np.cbrt(K) * np.exp(1j * np.pi / 3)
    ...     return t, np.exp(s.real * t) * np.cos(s.imag * t)
    >>> res = ultimate_gain_experiment(loop, 1.0)
    >>> round(res.K_u, 2), round(res.T_u, 3), round(float(2 * np.pi / np.sqrt(3)), 3)
    (8.0, 3.628, 3.628)
    """
    K = check_positive("K_start", K_start)
    factor = float(factor)
    if not factor > 1.0:
        raise ValueError(f"factor must be > 1, got {factor}")
    K_max = check_positive("K_max", K_max)
    rel_tol = check_positive("rel_tol", rel_tol)
    runs: list[tuple[float, float, float]] = []

    def run(K: float) -> Oscillation:
        if len(runs) >= max_runs:
            raise RuntimeError(f"no sustained oscillation found within max_runs = {max_runs}")
        t, y = simulate(K)
        osc = oscillation(t, y, t_start=t_start)
        if not osc.oscillates and not np.all(np.isfinite(y)):
            raise RuntimeError(f"the loop diverged without oscillating at K = {K}")
        runs.append((K, osc.growth_rate, osc.period))
        return osc

    lo = run(K)
    if lo.growth_rate > 0:
        raise ValueError(f"K_start = {K} already gives a growing oscillation; start lower")
    K_lo = K
    while True:
        K *= factor
        if K > K_max:
            raise RuntimeError(f"the oscillation does not grow up to K_max = {K_max}: no K_u")
        hi = run(K)
        if hi.growth_rate > 0:
            K_hi = K
            break
        K_lo, lo = K, hi
    while K_hi / K_lo - 1.0 > rel_tol:
        K = float(np.sqrt(K_lo * K_hi))
        mid = run(K)
        if mid.growth_rate > 0:
            K_hi, hi = K, mid
        else:
            K_lo, lo = K, mid
    if not lo.oscillates:
        raise RuntimeError("no oscillation below the instability: the loop does not oscillate "
                           "at the limit (no ultimate gain in the Ziegler-Nichols sense)")
    # interpolate to sigma = 0 inside the final bracket (sigma is smooth in K there)
    w = lo.growth_rate / (lo.growth_rate - hi.growth_rate)
    K_u = float(K_lo + w * (K_hi - K_lo))
    T_u = float(lo.period + w * (hi.period - lo.period))
    return UltimateGain(K_u, T_u, tuple(runs))
