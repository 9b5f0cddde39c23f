"""Sine-sweep frequency response: amplitude ratio and phase by least squares, peaks and dips.

For each frequency omega the input u(t) = U sin(omega t) (any amplitude and phase)
drives the plant; after the transient, every signal x(t) of the record is fitted by

    x(t) ~ Re(X e^{j omega t}) + c_0 + c_1 t + ... + c_p t^p,

the phasor X = a - j b of a cos(omega t) + b sin(omega t) plus a polynomial trend of
degree ``trend`` (default 1: an offset and a drift, what an integrating or a free rigid
mode adds to a sine response started from rest), over a whole number of periods at
the record's end, by least squares weighted with a Hann taper (``taper="hann"``; the
model is fitted exactly either way, the taper only cuts the leakage of what the model
lacks — an undamped free oscillation at a nearby frequency — by orders of magnitude).
The frequency response is G(j omega) = Y / U: amplitude ratio |G| and phase arg G [rad].

Resonance peaks are the local maxima of |G| over the sweep, antiresonance dips the
local minima, each kept when it stands out by the factor ``min_prominence`` from the
lowest (highest) point between it and the next higher (lower) one (its bases), and,
when the phase is given, when the phase falls (peak: a pole pair) or rises (dip: a
zero pair) by at least ``min_phase_step`` between the points half way to its bases.
The phase test tells an antiresonance from a mere valley of |G| — e.g. between a
rigid-body roll-off and a resonance, where the phase stays flat. An undamped pair (a
frictionless plant: poles or zeros on the imaginary axis) makes the phase jump by pi,
whose direction the unwrapping cannot tell: a step of at least pi - min_phase_step
either way counts for a peak or a dip. Each is located by a
parabola through the three neighbouring samples in (ln omega, ln |G|).
Seed 001 §7.7's flexible transmission (resonance of Theta_l/U, antiresonance of
Theta_m/U) is what the sweep is for; the method itself is textbook system
identification (outside the seeds).

Public API
----------
``sine_phasor(t, x, omega, *, trend=1, taper="hann") -> complex``;
``frequency_point(t, u, y, omega, *, t_start=None, trend=1, taper="hann") -> complex``
G(j omega) (t_start default: the second half of the record);
``sine_sweep(simulate, omegas, *, t_start=None, trend=1, taper="hann") -> Sweep`` with
``simulate(omega) -> (t, u, y)``; ``sweep_from_records(records, ...)`` for recorded
(omega, t, u, y) tuples; ``Sweep``: omega (M,) [rad/s], G (M,) complex, ``magnitude``,
``phase`` (unwrapped, rad), ``peaks()``, ``dips()`` (phase-checked);
``resonance_peaks(omega, magnitude, *, phase=None, min_prominence=sqrt(2),
min_phase_step=pi/4)``, ``antiresonance_dips(...)`` -> (P,) [rad/s];
``tf_response(num, den, omega) -> complex`` of a polynomial transfer function
(coefficients highest power first, as numpy.polyval), for the reference curve.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from app.control.analysis._series import as_record, check_positive

__all__ = ["sine_phasor", "frequency_point", "Sweep", "sine_sweep", "sweep_from_records",
           "resonance_peaks", "antiresonance_dips", "tf_response"]

SQRT2 = float(np.sqrt(2.0))
TAPERS = ("hann", "none")


def tf_response(num, den, omega) -> np.ndarray:
    """G(j omega) = num(j omega)/den(j omega); coefficients highest power first.

    >>> G = tf_response([1.0], [1.0, 1.0], 1.0)   # 1/(s + 1) at 1 rad/s
    >>> round(float(abs(G)), 4), round(float(np.degrees(np.angle(G))), 1)
    (0.7071, -45.0)
    """
    s = 1j * np.asarray(omega, dtype=float)
    return np.polyval(np.asarray(num, dtype=float), s) / np.polyval(np.asarray(den, float), s)


def _window(t: np.ndarray, omega: float, t_start: float | None) -> np.ndarray:
    """Mask of the fit window: a whole number of periods ending at t[-1], from t_start on."""
    t_start = 0.5 * (t[0] + t[-1]) if t_start is None else float(t_start)
    if not t[0] <= t_start < t[-1]:
        raise ValueError(f"t_start must lie in the record [{t[0]}, {t[-1]}), got {t_start}")
    period = 2.0 * np.pi / omega
    n = np.floor((t[-1] - t_start) / period + 1e-9)
    if n < 1:
        raise ValueError(f"the fit window [{t_start}, {t[-1]}] s is shorter than one period "
                         f"({period:.4g} s at omega = {omega} rad/s)")
    return t >= t[-1] - n * period - 1e-12 * period


def sine_phasor(t, x, omega: float, *, trend: int = 1, taper: str = "hann") -> complex:
    """Phasor X of x(t) ~ Re(X e^{j omega t}) + polynomial of degree ``trend`` (least squares).

    t: (K,) [s]; x: (K,); omega [rad/s] > 0; trend -1 fits no offset. The whole record is
    fitted, weighted by a Hann taper sin^2(pi (t - t_0)/(t_K - t_0)) unless taper="none".

    >>> t = np.linspace(0.0, 10.0, 2001)
    >>> X = sine_phasor(t, 2.0 * np.cos(3.0 * t - 0.5) + 1.0 + 0.2 * t, 3.0)
    >>> round(float(abs(X)), 6), round(float(np.angle(X)), 6)
    (2.0, -0.5)
    """
    t, x = as_record(t, x, name="x")
    if x.ndim != 1:
        raise ValueError(f"x must be 1-D, got shape {x.shape}")
    omega = check_positive("omega", omega)
    if int(trend) != trend or trend < -1:
        raise ValueError(f"trend must be an integer >= -1 (-1: no offset), got {trend}")
    if taper not in TAPERS:
        raise ValueError(f"taper must be one of {TAPERS}, got {taper!r}")
    tc = t - 0.5 * (t[0] + t[-1])  # centred, scaled time keeps the trend columns conditioned
    scale = max(0.5 * (t[-1] - t[0]), 1e-300)
    cols = [np.cos(omega * t), np.sin(omega * t)] + [(tc / scale) ** p
                                                    for p in range(int(trend) + 1)]
    A = np.column_stack(cols)
    if t.size < A.shape[1]:
        raise ValueError(f"need at least {A.shape[1]} samples, got {t.size}")
    if taper == "hann":
        w = np.sin(np.pi * (t - t[0]) / (t[-1] - t[0]))  # sqrt of the Hann weights
        A, x = A * w[:, None], x * w
    coef = np.linalg.lstsq(A, x, rcond=None)[0]
    return complex(coef[0], -coef[1])


def frequency_point(t, u, y, omega: float, *, t_start: float | None = None,
                    trend: int = 1, taper: str = "hann") -> complex:
    """G(j omega) = Y/U from one sine record, fitted over whole periods after t_start.

    t: (K,) [s]; u, y: (K,); t_start default: half way through the record.

    >>> t = np.linspace(0.0, 20.0, 4001)
    >>> G = frequency_point(t, np.sin(2.0 * t), 0.5 * np.sin(2.0 * t - 1.0), 2.0)
    >>> round(float(abs(G)), 6), round(float(np.angle(G)), 6)
    (0.5, -1.0)
    """
    t, u = as_record(t, u, name="u")
    _, y = as_record(t, y, name="y")
    omega = check_positive("omega", omega)
    w = _window(t, omega, t_start)
    U = sine_phasor(t[w], u[w], omega, trend=trend, taper=taper)
    if not abs(U) > 1e-12 * max(1.0, float(np.max(np.abs(u[w])))):
        raise ValueError(f"the input u has no component at omega = {omega} rad/s")
    return sine_phasor(t[w], y[w], omega, trend=trend, taper=taper) / U


def _prominent_extrema(omega: np.ndarray, mag: np.ndarray, min_prominence: float,
                       phase: np.ndarray | None, phase_sign: float,
                       min_phase_step: float) -> np.ndarray:
    """Frequencies of the local maxima of mag standing out by min_prominence (a ratio);
    with phase, only those where phase_sign * (phase change across) >= min_phase_step."""
    out = []
    M = mag.size
    for i in range(1, M - 1):
        if not (mag[i] > mag[i - 1] and mag[i] >= mag[i + 1]):
            continue
        # topographic prominence: the lowest point on each side before a higher sample
        higher = np.flatnonzero(mag[:i] > mag[i])
        a = int(higher[-1]) if higher.size else 0
        base_l = a + int(np.argmin(mag[a:i]))
        higher = np.flatnonzero(mag[i + 1:] > mag[i])
        b = i + 1 + int(higher[0]) if higher.size else M
        base_r = i + 1 + int(np.argmin(mag[i + 1:b]))
        if mag[i] < min_prominence * max(mag[base_l], mag[base_r]):
            continue
        if phase is not None:
            step = phase[(i + base_r + 1) // 2] - phase[(i + base_l) // 2]
            # an undamped pair jumps by pi, up or down as the unwrapping happens to choose
            if phase_sign * step < min_phase_step and abs(step) < np.pi - min_phase_step:
                continue
        x, z = np.log(omega[i - 1:i + 2]), np.log(mag[i - 1:i + 2])
        c2, c1, _ = np.polyfit(x - x[1], z, 2)
        xv = float(np.clip(-c1 / (2 * c2), x[0] - x[1], x[2] - x[1])) if c2 < 0 else 0.0
        out.append(float(np.exp(x[1] + xv)))
    return np.array(out)


def _sweep_arrays(omega, magnitude, phase, min_prominence, min_phase_step):
    omega = np.asarray(omega, dtype=float)
    mag = np.asarray(magnitude, dtype=float)
    if omega.ndim != 1 or omega.shape != mag.shape or omega.size < 3:
        raise ValueError(f"omega and magnitude must be 1-D of equal length >= 3, got "
                         f"{omega.shape} and {mag.shape}")
    if np.any(np.diff(omega) <= 0) or np.any(omega <= 0):
        raise ValueError("omega must be positive and strictly increasing")
    if not np.all(np.isfinite(mag)) or np.any(mag <= 0):
        raise ValueError("magnitude must be finite and > 0")
    if phase is not None:
        phase = np.unwrap(np.asarray(phase, dtype=float))
        if phase.shape != omega.shape or not np.all(np.isfinite(phase)):
            raise ValueError(f"phase must be finite with the shape of omega {omega.shape}")
    p = float(min_prominence)
    if not p >= 1.0:
        raise ValueError(f"min_prominence must be >= 1 (a ratio), got {min_prominence}")
    step = float(min_phase_step)
    if not 0.0 <= step < 2 * np.pi:
        raise ValueError(f"min_phase_step must be in [0, 2 pi) rad, got {min_phase_step}")
    return omega, mag, phase, p, step


def resonance_peaks(omega, magnitude, *, phase=None, min_prominence: float = SQRT2,
                    min_phase_step: float = np.pi / 4) -> np.ndarray:
    """(P,) frequencies [rad/s] of the resonance peaks of a sampled |G(j omega)|.

    omega: (M,) increasing [rad/s]; magnitude: (M,) |G|; phase: optional (M,) arg G [rad]
    (then a peak needs a phase drop >= min_phase_step across it).

    >>> w = np.geomspace(0.5, 5.0, 200)
    >>> G = tf_response([4.0], [1.0, 0.2, 4.0], w)   # PT2, omega_n = 2, d = 0.05
    >>> [round(float(p), 3) for p in resonance_peaks(w, np.abs(G), phase=np.angle(G))]
    [1.995]

    (omega_n sqrt(1 - 2 d^2) = 1.995.)
    """
    omega, mag, phase, p, step = _sweep_arrays(omega, magnitude, phase, min_prominence,
                                               min_phase_step)
    return _prominent_extrema(omega, mag, p, phase, -1.0, step)


def antiresonance_dips(omega, magnitude, *, phase=None, min_prominence: float = SQRT2,
                       min_phase_step: float = np.pi / 4) -> np.ndarray:
    """(P,) frequencies [rad/s] of the antiresonance dips (local minima of |G|).

    With phase, a dip needs a phase rise >= min_phase_step across it (a zero pair).

    >>> w = np.geomspace(0.5, 5.0, 200)
    >>> G = tf_response([1.0, 0.1, 4.0], [1.0, 3.0, 1.0], w)   # zeros near +-2j
    >>> [round(float(p), 2) for p in antiresonance_dips(w, np.abs(G), phase=np.angle(G))]
    [2.0]
    """
    omega, mag, phase, p, step = _sweep_arrays(omega, magnitude, phase, min_prominence,
                                               min_phase_step)
    return _prominent_extrema(omega, 1.0 / mag, p, phase, +1.0, step)


@dataclass(frozen=True)
class Sweep:
    """Frequency response measured at omega (M,) [rad/s]: G (M,) complex = Y/U."""

    omega: np.ndarray
    G: np.ndarray

    @property
    def magnitude(self) -> np.ndarray:
        """(M,) amplitude ratio |G|."""
        return np.abs(self.G)

    @property
    def phase(self) -> np.ndarray:
        """(M,) phase arg G [rad], unwrapped along the sweep."""
        return np.unwrap(np.angle(self.G))

    def peaks(self, *, min_prominence: float = SQRT2,
              min_phase_step: float = np.pi / 4) -> np.ndarray:
        """Resonance frequencies [rad/s], phase-checked (see `resonance_peaks`)."""
        return resonance_peaks(self.omega, self.magnitude, phase=self.phase,
                               min_prominence=min_prominence, min_phase_step=min_phase_step)

    def dips(self, *, min_prominence: float = SQRT2,
             min_phase_step: float = np.pi / 4) -> np.ndarray:
        """Antiresonance frequencies [rad/s], phase-checked (see `antiresonance_dips`)."""
        return antiresonance_dips(self.omega, self.magnitude, phase=self.phase,
                                  min_prominence=min_prominence, min_phase_step=min_phase_step)


def sweep_from_records(records: Iterable[tuple[float, np.ndarray, np.ndarray, np.ndarray]], *,
                       t_start: float | None = None, trend: int = 1,
                       taper: str = "hann") -> Sweep:
    """Sweep from recorded (omega [rad/s], t (K,), u (K,), y (K,)) tuples, sorted by omega."""
    pts = sorted(((check_positive("omega", w),
                   frequency_point(t, u, y, w, t_start=t_start, trend=trend, taper=taper))
                  for w, t, u, y in records), key=lambda p: p[0])
    if not pts:
        raise ValueError("records is empty")
    return Sweep(np.array([p[0] for p in pts]), np.array([p[1] for p in pts]))


def sine_sweep(simulate: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]],
               omegas, *, t_start: float | None = None, trend: int = 1,
               taper: str = "hann") -> Sweep:
    """Run ``simulate(omega) -> (t, u, y)`` at every omega and fit each record.

    >>> def pt1(w):   # 1/(s + 1) driven by sin(w t) from rest, closed form
    ...     t = np.linspace(0.0, 30.0, 6001)
    ...     y = (np.sin(w * t) - w * np.cos(w * t) + w * np.exp(-t)) / (1 + w * w)
    ...     return t, np.sin(w * t), y
    >>> sw = sine_sweep(pt1, [0.5, 1.0, 2.0])
    >>> np.round(sw.magnitude, 4).tolist(), np.round(np.degrees(sw.phase), 2).tolist()
    ([0.8944, 0.7071, 0.4472], [-26.57, -45.0, -63.43])
    """
    omegas = np.atleast_1d(np.asarray(omegas, dtype=float))
    return sweep_from_records(((w, *simulate(float(w))) for w in omegas), t_start=t_start,
                              trend=trend, taper=taper)
