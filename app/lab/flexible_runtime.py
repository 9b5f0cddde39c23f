"""A `SimRuntime` of the single flexible joint (seed 001 §7.7, §8): plant, experiments, drawing.

`FlexibleSimRuntime` supplies the plant side of a flexible-joint lab: the model
is the `FlexibleJointParams` of the parameters k, J, I, Mgl, B_m, B_l (what the
plant is and what its controller believes: route "model"), the plant is
`app.sim.flexible_plant.FlexiblePlant`, the link starts hanging at rest, the loop
stops when the spring winds past half a turn (the physical blow-up of an unstable
loop), and the scene is `app.lab.flexible_scene.FlexibleJointScene` (its spring a
dynamic polyline). It also gives the closed-loop poles of the loop linearised at a
set point (`poles_at`, kept per set point: it changes only at a step) and the root
locus of a PD over a gain range (`locus`). A lab adds the controllers, their gains,
the set points and the recorded signals.

What the page shows of the lecture's analysis, as state values (`analysis_values`,
kept per parameter set; declared by `analysis_signals`):

- §7.7: the resonance sqrt(k (J + I)/(J I)) and antiresonance sqrt(k/I) (with Mgl, at
  the hanging link: `app.control.flexible_transmission`), and 20 log10 |G| of
  Θ_l/U = k/(p_l p_m - k^2) and Θ_m/U = p_l/(p_l p_m - k^2) over the sweep band;
- the sine sweep (`act_sweep`): `app.sim.flexible_sweep.SweepJob` on a copy of the
  plant, off the real-time loop, one batch of frequencies per `run` call (so a page
  keeps its frame rate), results as state (NaN until it ran: `Signal.made_by`) and an
  event with what it found; a change of the plant clears them;
- §8.3.3: [X1 X2 X3 X4] = ad_f^k g (`app.control.flexible_geometry.ad_fields`), its
  determinant (numeric and k^2/(J^4 I^2)), rank and the largest bracket [X_i, X_j] of
  those (constant) fields, relative to them.

`fl_signals(meas, u)` gives the linearising coordinates y = T(x) (§8.3.3 Step 4,
`app.control.flexible.fl_coordinates`) and v, the input of the linear chain
y1' = y2, .., y4' = v: the feedback-linearizing controller's own v, for any other law
(u - alpha(x))/beta(x) (the same relation, `fl_alpha_beta`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import replace
from functools import lru_cache
from typing import Any

import numpy as np

from app.control import flexible as fx
from app.control import flexible_geometry as fg
from app.control import flexible_transmission as ft
from app.control.analysis import tf_response
from app.control.base import Measurement
from app.lab.flexible_scene import FlexibleJointScene
from app.lab.sim_runtime import SimRuntime
from app.lab.spec import MatrixPanel, Pick, SceneNode, Signal, XYPlot, XYSeries
from app.robots.flexible_link import FLEX, FlexibleJointParams
from app.sim.flexible_plant import FlexiblePlant
from app.sim.flexible_sweep import SweepJob
from app.sim.scenario import Scenario

__all__ = ["BODE_POINTS", "KP_RANGE", "LOCUS_POINTS", "PLANT_KEYS", "SWEEP_POINTS",
           "FlexibleJointScene", "FlexibleSimRuntime", "analysis_panels", "analysis_signals",
           "bode_plot", "flexible_params", "locus_signals"]

#: The parameters a flexible-joint lab names its plant by (and their FlexibleJointParams).
PLANT_KEYS = ("k", "J", "I", "Mgl", "B_m", "B_l")
BODE_POINTS = 200
#: The PD gain range [N m/rad] of the root locus, and its number of gains.
KP_RANGE, LOCUS_POINTS = (1.0, 200.0), 60
LOCUS_KP = np.linspace(*KP_RANGE, LOCUS_POINTS)
LOCUS_KP.setflags(write=False)
_LOCUS_GAINS = tuple(LOCUS_KP.tolist())
SWEEP = {"points": 40, "refine": 9, "t_start": 1.0, "amplitude": 0.1, "batch": 1}
SWEEP_POINTS = SWEEP["points"] + 2 * SWEEP["refine"]


def flexible_params(params: Mapping[str, Any]) -> FlexibleJointParams:
    """`FlexibleJointParams` of the sliders k, J, I, B_m, B_l and Mgl (which sets the mass).

    >>> flexible_params({"k": 20.0, "J": 0.1, "I": 0.2, "Mgl": 4.905, "B_m": 0.5, "B_l": 0.0}).m
    2.0
    """
    p = replace(FLEX, **{k: float(params[k]) for k in ("I", "J", "k", "B_m", "B_l")})
    return replace(p, m=params["Mgl"] / (p.g * p.l))


@lru_cache(maxsize=64)
def _locus(kind: str, Kd: float, gains: tuple[float, ...], p: FlexibleJointParams,
           q1_eq: float) -> np.ndarray:
    L = fx.root_locus(kind, np.array(gains), Kd, p, q1_eq)
    return _frozen(np.stack((L.real, L.imag), axis=-1))


@lru_cache(maxsize=64)
def _link_pd_limit(p: FlexibleJointParams, Kd: float) -> float:
    return fx.link_pd_stability_limit(p, Kd=Kd)


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only: a kept value that `LabRuntime.state` converts once."""
    a.setflags(write=False)
    return a


def sweep_band(p: FlexibleJointParams) -> tuple[float, float]:
    """(0.3 ω_a, 3 ω_r) [rad/s] of the hanging link: a band holding both features."""
    return 0.3 * ft.antiresonance(p), 3.0 * ft.resonance(p)


@lru_cache(maxsize=32)
def _analysis(p: FlexibleJointParams) -> dict[str, Any]:
    """The parameter-only state values (module docstring)."""
    band = sweep_band(p)
    w = np.geomspace(*band, BODE_POINTS)
    X = fg.ad_fields(p)
    scale = float(np.abs(X).max())
    fields = [lambda x, c=c: c for c in X.T]
    brackets = max(float(np.linalg.norm(fg.lie_bracket(fields[i], fields[j], np.zeros(4))))
                   for i in range(4) for j in range(i + 1, 4))
    return {
        "omega_r": ft.resonance(p), "omega_a": ft.antiresonance(p), "bode_omega": _frozen(w),
        "bode_link_db": _frozen(20.0 * np.log10(np.abs(tf_response(*ft.link_tf(p), w)))),
        "bode_motor_db": _frozen(20.0 * np.log10(np.abs(tf_response(*ft.motor_tf(p), w)))),
        "ad_matrix": _frozen(X),
        "frobenius": _frozen(np.array([[np.linalg.det(X), fg.frobenius_det(p),
                                        np.linalg.matrix_rank(X, tol=1e-9 * scale),
                                        brackets / scale]])),
    }


def _sweep_values(job: SweepJob | None) -> dict[str, Any]:
    """The sweep's state values (NaN-padded to SWEEP_POINTS; read-only arrays)."""
    nan = np.full(SWEEP_POINTS, np.nan)
    w, lk, mo = nan, nan, nan
    if job is not None and job.link.omega.size:
        k = job.link.omega.size
        w, lk, mo = (np.concatenate((x, nan[:SWEEP_POINTS - k])) for x in (
            job.link.omega, 20 * np.log10(job.link.magnitude),
            20 * np.log10(job.motor.magnitude)))
    done = job is not None and job.done
    return {"sweep_omega": _frozen(w), "sweep_link_db": _frozen(lk), "sweep_motor_db": _frozen(mo),
            "sweep_resonance": job.resonance if done else math.nan,
            "sweep_antiresonance": job.antiresonance if done else math.nan,
            "sweep_progress": 0.0 if job is None else job.progress}


def analysis_signals() -> tuple[Signal, ...]:
    """The state values of `FlexibleSimRuntime.analysis_values` (record=False)."""
    def state(name, unit, shape, doc, label, **kw):
        return Signal(name, unit, shape, doc, label, record=False, **kw)

    sweep = {"made_by": "sweep"}
    return (
        state("omega_r", "rad/s", (), "resonance sqrt(k (J + I)/(J I)) (§7.7; Mgl at q1 = 0)",
              "ω_r"),
        state("omega_a", "rad/s", (), "antiresonance of Θ_m/U, sqrt(k/I) (Mgl at q1 = 0)", "ω_a"),
        state("bode_omega", "rad/s", (BODE_POINTS,), "frequencies of the model curves", "ω"),
        state("bode_link_db", "dB", (BODE_POINTS,), "20 log10 |Θ_l/U| of the model", "|Θ_l/U|"),
        state("bode_motor_db", "dB", (BODE_POINTS,), "20 log10 |Θ_m/U| of the model", "|Θ_m/U|"),
        state("sweep_omega", "rad/s", (SWEEP_POINTS,), "frequencies swept", "ω", **sweep),
        state("sweep_link_db", "dB", (SWEEP_POINTS,), "measured |Θ_l/U|", "|Θ_l/U|", **sweep),
        state("sweep_motor_db", "dB", (SWEEP_POINTS,), "measured |Θ_m/U|", "|Θ_m/U|", **sweep),
        state("sweep_resonance", "rad/s", (), "resonance the sweep found", "ω_r", **sweep),
        state("sweep_antiresonance", "rad/s", (), "antiresonance the sweep found", "ω_a",
              **sweep),
        state("sweep_progress", "", (), "fraction of the sweep done (0: none yet)", "sweep"),
        state("ad_matrix", "", (4, 4), "[X1 X2 X3 X4], X_k+1 = ad_f^k g (§8.3.3 Step 2)", "X"),
        state("frobenius", "", (1, 4), "det [X1..X4] (numeric, k²/(J⁴I²)), rank, "
              "max |[X_i, X_j]| / max |X|", "Frobenius"),
    )


def locus_signals() -> tuple[Signal, ...]:
    """The state values of `FlexibleSimRuntime.locus_values`."""
    return (Signal("locus", "1/s", (LOCUS_POINTS, 4, 2), "root locus (Re, Im) over the K_P "
                   "range", "locus", record=False),
            Signal("locus_Kp", "N m/rad", (LOCUS_POINTS,), "the gains of the locus",
                   record=False),
            Signal("link_pd_limit", "N m/rad", (), "link-PD's K_P limit (Routh-Hurwitz)",
                   record=False))


def bode_plot(id: str = "bode") -> XYPlot:
    """|Θ_l/U| and |Θ_m/U| [dB] against ω: the model (lines) and the sweep (points)."""
    def series(y: str, label: str, kind: str = "line", x: str = "bode_omega") -> XYSeries:
        return XYSeries(Pick(x, (), "state"), Pick(y, (), "state"), label, kind)

    return XYPlot(id, "Bode: Θ_l/U, Θ_m/U (lines: model, points: sine sweep)", "ω", "rad/s",
                  "|G|", "dB", (series("bode_link_db", "Θ_l/U model"),
                                series("bode_motor_db", "Θ_m/U model"),
                                series("sweep_link_db", "Θ_l/U sweep", "points", "sweep_omega"),
                                series("sweep_motor_db", "Θ_m/U sweep", "points",
                                       "sweep_omega")))


def analysis_panels() -> tuple[MatrixPanel, ...]:
    """[X1 X2 X3 X4] and the Frobenius check (§8.3.3)."""
    xs = ("x1", "x2", "x3", "x4")
    return (MatrixPanel("ad", "[X1 X2 X3 X4] = ad_f^k g (§8.3.3)", "ad_matrix", xs,
                        ("X1", "X2", "X3", "X4")),
            MatrixPanel("frobenius", "Frobenius: rank 4, involutive", "frobenius", ("",),
                        ("det", "k²/(J⁴I²)", "rank", "max |[X_i, X_j]|")))


class FlexibleSimRuntime(SimRuntime):
    """Plant side of a flexible-joint lab (see the module docstring)."""

    def build_model(self, params: Mapping[str, Any]) -> FlexibleJointParams:
        return flexible_params(params)

    def build_plant(self, params: Mapping[str, Any], p: FlexibleJointParams) -> FlexiblePlant:
        return FlexiblePlant(p)

    def plant_change(self, params: Mapping[str, Any], p: FlexibleJointParams
                     ) -> Callable[[], None]:
        def commit() -> None:
            self.plant.set_params(**{k: getattr(p, k) for k in PLANT_KEYS})
            if self.sweep is not None:
                self.sweep = None
                self.log.emit(self.t, "info", "sine sweep cleared: the plant changed")
        return commit

    def start(self, plant, controller, scenario, q0) -> None:
        self.sweep: SweepJob | None = None
        super().start(plant, controller, scenario, q0)

    def start_pose(self, p: FlexibleJointParams, scenario: Scenario) -> np.ndarray:
        return np.zeros(2)  # hanging at rest: a first step comes at t = 0

    def guard(self) -> str | None:
        """The physical blow-up of an unstable loop: the spring wound past half a turn."""
        q1, q2 = self.plant.q
        if abs(q2 - q1) > math.pi:
            return (f"unstable: the spring is twisted by {math.degrees(q2 - q1):.0f}° at "
                    f"t = {self.plant.t:.2f} s (oscillation grew without bound)")
        return None

    def poles_at(self, kind: str, gains: Mapping[str, Any], q_d: float) -> np.ndarray:
        """(4, 2) Re, Im of the poles of loop ``kind`` ("motor_pd", "link_pd", "fl";
        `app.control.flexible.char_poly`) linearised at q1 = q_d, kept per set point and
        parameter values."""
        kept = getattr(self, "_poles", None)
        if kept is None or kept[0] != q_d or kept[1] is not self.params:
            pl = fx.closed_loop_poles(kind, gains, self.model, q1_eq=q_d)
            kept = self._poles = (q_d, self.params, np.column_stack((pl.real, pl.imag)))
        return kept[2]

    def locus(self, kind: str, Kd: float, gains: np.ndarray, q1_eq: float = 0.0) -> np.ndarray:
        """(N, 4, 2) Re, Im of a PD's poles at each K_P of ``gains`` (N,), one branch per
        column (`app.control.flexible.root_locus`), K_D = Kd, linearised at q1 = q1_eq (the
        set point, as `poles_at`); a copy."""
        return _locus(kind, float(Kd), tuple(map(float, gains)), self.model,
                      float(q1_eq)).copy()

    def energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Plant energy [J]: ½ I q̇1² + ½ J q̇2² + Mgl (1 − cos q1) + ½ k (q1 − q2)² (Python
        floats: the per-sample path; tested equal to the plant's own)."""
        p, q1, q2, w1, w2 = self.model, float(q[0]), float(q[1]), float(qd[0]), float(qd[1])
        return (0.5 * p.I * w1 * w1 + 0.5 * p.J * w2 * w2 + p.Mgl * (1.0 - math.cos(q1))
                + 0.5 * p.k * (q1 - q2) ** 2)

    def locus_values(self, kind: str, Kd: float, poles: np.ndarray, q_d: float) -> dict:
        """The root locus of PD ``kind`` over KP_RANGE at K_D = Kd, linearised at the set
        point q_d (for "fl", which has no gain to sweep: the current ``poles`` (4, 2) at
        every point), its gains and link-PD's stability limit (`locus_signals`)."""
        locus = (np.broadcast_to(poles, (LOCUS_POINTS, 4, 2)).copy() if kind == "fl"
                 else _locus(kind, float(Kd), _LOCUS_GAINS, self.model, float(q_d)))
        return {"locus": locus, "locus_Kp": LOCUS_KP,
                "link_pd_limit": _link_pd_limit(self.model, float(Kd))}

    # -- §8.3.3: the linearising coordinates --------------------------------------------
    def fl_signals(self, meas: Measurement, u: float) -> tuple[np.ndarray, float]:
        """(y (4,), v) at the sample: y = T(x), v the FL law's own or (u - alpha)/beta."""
        c = self.controller.signals()
        if "T" in c:  # the feedback linearization computed both at this sample
            return c["T"], float(c["v"])
        x = [float(meas.q[0]), float(meas.qd[0]), float(meas.q[1]), float(meas.qd[1])]
        alpha, beta = fx.fl_alpha_beta(self.model, x)
        return fx.fl_coordinates(self.model, x), (u - alpha) / beta

    # -- §7.7: the sine sweep ------------------------------------------------------------
    def act_sweep(self) -> None:
        """The action "sweep": a sine sweep of the plant as it is now, run in batches."""
        p = self.model
        lo, hi = sweep_band(p)  # at least 3 periods of the lowest frequency fitted
        duration = SWEEP["t_start"] + max(4.0, 3 * 2 * math.pi / lo)
        self.sweep = SweepJob(p, (lo, hi), duration=duration, **SWEEP)
        self.log.emit(self.t, "info", f"sine sweep {lo:.3g}-{hi:.3g} rad/s started")

    def run(self, seconds: float) -> None:
        job = self.sweep
        if job is not None and not job.done and job.step():
            self.log.emit(self.t, "info", f"sine sweep done: resonance {job.resonance:.4g} "
                          f"rad/s (model {ft.resonance(job.params):.4g}), antiresonance "
                          f"{job.antiresonance:.4g} rad/s (model "
                          f"{ft.antiresonance(job.params):.4g})")
        super().run(seconds)

    def values(self) -> dict[str, Any]:
        return {**super().values(), **self.analysis_values()}

    def analysis_values(self) -> dict[str, Any]:
        job = self.sweep
        key = (job, None if job is None else job.progress)
        kept = getattr(self, "_sweep_kept", None)
        if kept is None or kept[0] != key or kept[1] is not job:
            kept = self._sweep_kept = (key, job, _sweep_values(job))
        return {**_analysis(self.model), **kept[2]}

    # -- scene ---------------------------------------------------------------------------
    def scene_nodes(self) -> list[SceneNode]:
        return FlexibleJointScene().nodes()

    def scene_poses(self) -> dict[str, np.ndarray]:
        return FlexibleJointScene().poses(self.plant)

    def scene_data(self) -> dict[str, np.ndarray | str]:
        return FlexibleJointScene().data(self.plant)
