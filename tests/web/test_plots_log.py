"""A time plot drawn in decades (`Plot.log`): log₁₀ of the values, the rest left out."""

from __future__ import annotations

import numpy as np

from app.lab.spec import Plot, Series
from app.web.plots import plot_arrays, uplot_config


def test_a_log_plot_sends_log10_of_the_positive_values_and_says_so_on_its_axis():
    p = Plot("e", "Task error", "m", (Series("e", None, "‖e‖"),), log=True)
    h = {"t": [0.0, 0.1, 0.2, 0.3], "e": [1.0, 1e-3, 0.0, -2.0]}
    t, y = plot_arrays(p, h)
    np.testing.assert_allclose(t, [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_allclose(y[:2], [0.0, -3.0])
    assert np.isnan(y[2:]).all()                     # no log of 0 or of a negative value
    assert uplot_config(p)["axes"][1]["label"] == "log₁₀ (m)"
    plain = Plot("e", "Task error", "m", (Series("e", None, "‖e‖"),))
    np.testing.assert_allclose(plot_arrays(plain, h)[1], [1.0, 1e-3, 0.0, -2.0])
    assert uplot_config(plain)["axes"][1]["label"] == "m" and plain.as_dict()["log"] is False
