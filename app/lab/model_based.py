"""Pieces of the model-based control labs (seed 000 §5.1): the reference model's sliders
and gains, and the joint-space line a move should stay on.

`reference_model_params` are the sliders of (5.2)-(5.10): the kind (PT2, PT1 or the
general model with b1, b2), T and d shared by all joints or, with the "per joint"
switch, T_i and d_i (the diagonals of (5.9), starting from the distinct `EACH_T`), and
the sampling period h.
`reference_gains` turns them into `app.control.reference_model.ReferenceModelController`'s
gains: b1 is set as a fraction of a1 = 2 d/T, so b1/a1 = b2 = 1 (B1 = A1, B2 = I: exact
tracking, §5.2's (5.16)) stays exact whatever T and d are.

`JointLine` (a mixin for `app.lab.sim_runtime.ArmSimRuntime`): a lab that names the two
poses of its move (``ends(params, model)``) gets the progress s_i of every joint along
it, their spread (`app.lab.paths.progress`, `progress_spread`, evaluated with the line's
constants kept per parameter set: a record's share is two numpy operations) and the
TCP image of the line as the reference path.

>>> g = reference_gains({"kind": "general", "T": 0.1, "d": 1.0, "b1": 1.0, "b2": 1.0,
...                      "per_joint": False}, 2)
>>> float(g["b1"]), g["b2"]
(20.0, 1.0)
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from app.lab.arm_params import per_joint_params, per_joint_values
from app.lab.paths import line_image
from app.lab.spec import Param, Params

__all__ = ["EACH_T", "JointLine", "reference_gains", "reference_model_params"]

#: The per-joint T_i the switch starts from [s]: distinct (joint 1 fast, joint 3 slow), so
#: switching "per joint" on shows the joints leaving the joint-space line at once.
EACH_T = (0.05, 0.1, 0.3, 0.1, 0.1, 0.1)


def reference_model_params(group: str = "Reference model", n_max: int = 6) -> tuple[Param, ...]:
    """kind, per_joint, T, d, T_1..T_n_max, d_1..d_n_max, b1, b2, h (routes "gains", h
    "controller"); the shared T, d or the per-joint ones are hidden by the switch."""
    each, ds = f"{group}: per joint (5.9)", tuple(f"d{i}" for i in range(1, n_max + 1))
    return (
        Param("kind", "Reference model", "", 0, 0, 0, "PT2", kind="choice", route="gains",
              options=("PT2", "PT1", "general"), group=group,
              hides={"PT2": ("b1", "b2"), "PT1": ("b1", "b2", "d", *ds)},
              doc="PT2 (5.4)/(5.9), PT1 (5.6)/(5.10) or the general (5.2) with b1, b2"),
        Param("per_joint", "per joint", "", 0, 1, 1, False, kind="bool", route="gains",
              group=group, doc="each joint its own T_i, d_i (the diagonals of (5.9))",
              hides={False: tuple(f"T{i}" for i in range(1, n_max + 1)) + ds,
                     True: ("T", "d")}),
        Param("T", "T", "s", 0.002, 1.0, 0.001, 0.1, route="gains", group=group,
              doc="time constant T of (5.4)/(5.6), shared by all joints"),
        Param("d", "d", "", 0.1, 2.0, 0.05, 1.0, route="gains", group=group,
              doc="damping d of the PT2 (5.4); 1 = critically damped"),
        *per_joint_params("T", "T", "s", 0.002, 1.0, 0.001, EACH_T[:n_max], "time constant T_i",
                          n_max, route="gains", group=each),
        *per_joint_params("d", "d", "", 0.1, 2.0, 0.05, 1.0, "damping d_i", n_max,
                          route="gains", group=each),
        Param("b1", "b₁/a₁", "", 0.0, 1.0, 0.05, 1.0, route="gains", group=group,
              doc="general model (5.2): b_1,i as a fraction of a_1,i = 2 d_i/T_i (1: B1 = A1)"),
        Param("b2", "b₂", "", 0.0, 1.0, 0.05, 1.0, route="gains", group=group,
              doc="general model (5.2): b_2,i (1: B2 = I; with B1 = A1 exact tracking (5.16))"),
        Param("h", "h", "ms", 0, 0, 0, "1", kind="choice", options=("1", "2", "5", "10", "20"),
              route="controller", group=group, doc="controller sampling period (zero-order hold)"),
    )


def reference_gains(params: Params, n: int) -> dict[str, Any]:
    """kind, T, d ((n,) per joint or shared) and b1 = (b1/a1) 2 d/T [1/s], b2 of ``params``."""
    T, d = (per_joint_values(params, k, n) for k in ("T", "d"))
    return {"kind": params["kind"], "T": T, "d": d, "b2": params["b2"],
            "b1": params["b1"] * 2.0 * np.asarray(d) / np.asarray(T)}


class JointLine(ABC):
    """The move q_a -> q_b a lab names with ``ends(params, model)``, for an ArmSimRuntime."""

    @abstractmethod
    def ends(self, params: Params, model: Any) -> tuple[np.ndarray, np.ndarray]:
        """(q_a, q_b) (n,) of the move for ``params`` and the controller's ``model``."""

    def line(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q_a, q_b, moving (n,) bool, TCP points (41, 3)) for the current parameters."""
        return self._line_now()[2:6]

    def _line_now(self) -> tuple:
        kept = getattr(self, "_line", None)
        if kept is None or kept[0] is not self.params or kept[1] is not self.model:
            q_a, q_b = self.ends(self.params, self.model)
            moving = q_b != q_a
            inv = np.where(moving, 1.0 / np.where(moving, q_b - q_a, 1.0), 0.0)
            kept = self._line = (self.params, self.model, q_a, q_b, moving,
                                 line_image(self.nominal, q_a, q_b), inv,
                                 np.flatnonzero(moving).tolist())
        return kept

    def reference_path(self) -> np.ndarray:
        """(41, 3) the TCP along the joint-space line, world [m] (the "tcp_path" node)."""
        return self.line()[3]

    def line_progress(self, q: np.ndarray) -> tuple[np.ndarray, float]:
        """(s (n,), spread) of the joint values q (n,) along the line: `app.lab.paths`'
        `progress` and `progress_spread`, with 1/(q_b - q_a) kept (once per record)."""
        kept = self._line_now()
        s = (q - kept[2]) * kept[6]
        moving = kept[7]
        if len(moving) < 2:
            return s, 0.0
        values = s.tolist()
        x = [values[i] for i in moving]
        return s, max(x) - min(x)
