"""Small pieces of the web layer: settings, the CLI, CSV, numbers, plots, panel labels."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from app.lab.runtime import jsonable
from app.lab.spec import Param, Plot, Series, Signal
from app.web import serve
from app.web.errors import validation_message
from app.web.numbers import numbers_html
from app.web.plots import plot_arrays, plot_signals, uplot_config
from app.web.routes.sessions import history_csv
from app.web.settings import Settings, get_settings


def test_settings_defaults_use_every_core_and_env_overrides(monkeypatch):
    get_settings.cache_clear()
    monkeypatch.setenv("ARMLAB_PORT", "8123")
    monkeypatch.setenv("ARMLAB_IDLE_MINUTES", "2.5")
    try:
        s = get_settings()
        assert s.port == 8123 and s.idle_minutes == 2.5
        assert get_settings() is s  # cached: read once
    finally:
        get_settings.cache_clear()
    d = Settings()
    assert d.n_workers == Settings.cores() >= 1 and d.session_limit == round(32 * Settings.cpus())
    assert Settings(workers=3, max_sessions=7).n_workers == 3
    assert Settings(workers=3, max_sessions=7).session_limit == 7


def test_serve_command_line_maps_onto_settings():
    s = serve.parse(["--host", "0.0.0.0", "--port", "9000", "--workers", "3",
                     "--max-sessions", "12", "--idle-minutes", "4"])
    assert (s.host, s.port, s.workers, s.max_sessions, s.idle_minutes) == (
        "0.0.0.0", 9000, 3, 12, 4.0)
    with pytest.raises(SystemExit):
        serve.parse(["--port", "0"])


def test_serve_takes_environment_settings_under_its_command_line(monkeypatch):
    monkeypatch.setenv("ARMLAB_HANDOFF", "0")
    monkeypatch.setenv("ARMLAB_STREAM_HZ", "20")
    monkeypatch.setenv("ARMLAB_PORT", "8123")
    get_settings.cache_clear()
    try:
        s = serve.parse(["--port", "9000"])
        assert (s.handoff, s.stream_hz, s.port) == (False, 20.0, 9000)  # the flag wins
        assert serve.parse([]).port == 8123  # the environment's default
    finally:
        get_settings.cache_clear()


def test_history_csv_round_trips_scalars_vectors_and_matrices():
    hist = {"t": [0.0, 0.001], "x": [1.5, None], "q": [[1.0, 2.0], [3.0, 4.0]],
            "T": [[[1, 0], [0, 1]], [[0, 1], [1, 0]]]}
    rows = list(csv.reader(io.StringIO(history_csv(hist))))
    assert rows[0] == ["t", "x", "q[1]", "q[2]", "T[1,1]", "T[1,2]", "T[2,1]", "T[2,2]"]
    assert rows[2] == ["0.001", "", "3.0", "4.0", "0", "1", "1", "0"]


def test_jsonable_turns_non_finite_numbers_into_null():
    out = jsonable({"a": [np.inf, -np.inf, np.nan, 1.0], "m": np.eye(2)})
    assert out == {"a": [None, None, None, 1.0], "m": [[1.0, 0.0], [0.0, 1.0]]}


def test_live_numbers_show_units_matrices_and_flags():
    sigs = (Signal("R", "", (3, 3), label="R"), Signal("singular", "", (), label="singular"),
            Signal("m", "kg"), Signal("big", "", (100,)))
    html = numbers_html(sigs, {"R": np.eye(3).tolist(), "singular": True, "m": 2.5,
                               "big": list(range(100))})
    assert html.count("<tr><td>") == 3 and "yes" in html and "m [kg]" in html and "2.5" in html
    assert "big" not in html  # too many numbers to read: plots and CSV show those


def test_plot_series_pick_the_indexed_element_and_dashed_references():
    p = Plot("q1", "Joint 1", "rad", (Series("q", 0, "q_1"), Series("q_ref", 0, "q_ref,1",
                                                                    dashed=True)))
    assert plot_signals([p, p]) == ["q", "q_ref"]
    cfg = uplot_config(p)
    assert cfg["series"][2]["dash"] and "dash" not in cfg["series"][1]
    assert cfg["scales"]["x"]["time"] is False
    t, q, qr = plot_arrays(p, {"t": [0, 1], "q": [[5, 6], [7, 8]], "q_ref": [[1, 2], [3, 4]]})
    assert q.tolist() == [5, 7] and qr.tolist() == [1, 3]
    t, q, qr = plot_arrays(p, {"t": [0, 1]})  # a signal not recorded: gaps, not a crash
    assert len(q) == 2 and all(math.isnan(x) for x in q)


def test_validation_errors_name_the_field():
    name, msg = validation_message([{"loc": ("body", "seconds"), "msg": "Input should be a "
                                     "valid number"}])
    assert name == "seconds" and msg.startswith("seconds: Input should be")


def test_param_widget_label_is_symbol_and_unit():
    from app.web.panel import param_label

    assert param_label(Param("T", "T", "s", 0.01, 1, 0.01, 0.1)) == "T [s]"


def test_a_hosted_session_steps_by_its_own_wall_clock_capped_and_never_twice():
    from app.session import Session
    from app.web.host import HostedSession

    h = HostedSession(Session.open("reference-model"), live=True, wake=lambda: None)
    h.playing = True  # as its first tab does (`HostedSession.attach`)
    try:
        t = lambda: h.s.state()["t"]  # noqa: E731
        h.step_to(100.0, 0.1)             # the first step starts its clock: no time yet
        assert t() == 0.0
        h.step_to(100.05, 0.1)            # 50 ms of wall -> 50 ms simulated
        assert t() == pytest.approx(0.05, abs=1e-9)
        h.step_to(100.05, 0.1)            # stepped again at once: nothing owed, no error
        assert t() == pytest.approx(0.05, abs=1e-9) and h.error is None
        h.step_to(100.65, 0.1)            # 0.6 s not followed (a stall): capped at 0.1 s
        assert t() == pytest.approx(0.15, abs=1e-9)
        h.playing = False
        h.step_to(101.65, 0.1)            # held: its clock moves on, the sim does not
        h.playing = True
        h.step_to(101.67, 0.1)            # resumed: only the 20 ms since the last step
        assert t() == pytest.approx(0.17, abs=1e-9)
    finally:
        h.close()


def test_a_stall_is_repaid_with_headroom_and_only_up_to_the_debt_cap():
    from app.session import Session
    from app.web.host import MAX_DEBT_S, HostedSession

    h = HostedSession(Session.open("reference-model"), live=True, wake=lambda: None)
    h.playing = True  # as its first tab does (`HostedSession.attach`)
    try:
        t = lambda: h.s.state()["t"]  # noqa: E731
        h.step_to(0.0, 0.1)
        h.step_to(0.3, 0.1)                      # a 0.3 s pause: 0.1 s stepped, 0.2 s owed
        assert t() == pytest.approx(0.1, abs=1e-9)
        h.step_to(0.32, 0.1, repay=0.0)           # an overloaded pass repays nothing
        assert t() == pytest.approx(0.12, abs=1e-9)
        h.step_to(0.34, 0.1, repay=0.25)          # 20 ms + 5 ms of the debt
        assert t() == pytest.approx(0.145, abs=1e-9)
        now = 0.34
        for _ in range(60):                       # 1.2 s of short passes: the rest is repaid
            now += 0.02
            h.step_to(now, 0.1, repay=0.25)
        assert t() == pytest.approx(now, abs=1e-9)  # the simulation kept the wall clock
        h.step_to(now + 0.02, 0.1, repay=0.25)    # no debt left: real time, not faster
        assert t() == pytest.approx(now + 0.02, abs=1e-9)
        now += 0.02
        h.step_to(now + 5.0, 0.1)                 # a long pause: the debt stops at the cap
        now += 5.0
        for _ in range(200):
            now += 0.02
            h.step_to(now, 0.1, repay=0.25)
        assert now - t() == pytest.approx(5.0 - 0.1 - MAX_DEBT_S, abs=1e-9)
        h.step_to(now + 1.0, 0.1)                 # paused 1 s while held: nothing is owed
        h.playing = False
        h.step_to(now + 1.5, 0.1)
        h.playing = True
        before = t()
        h.step_to(now + 1.52, 0.1, repay=0.25)
        assert t() - before == pytest.approx(0.02, abs=1e-9)
    finally:
        h.close()


def test_a_reset_neither_repays_an_old_stall_nor_shows_the_old_run_s_events_again():
    from app.session import Session
    from app.web.host import HostedSession

    h = HostedSession(Session.open("reference-model"), live=True, wake=lambda: None)
    h.playing = True  # as its first tab does (`HostedSession.attach`)
    try:
        h.s.set(robot="planar-2r")              # a rebuild: one info event
        assert [e["kind"] for e in h._new_events()] == ["info"]
        assert h._new_events() == []
        h.step_to(0.0, 0.05)
        h.step_to(0.3, 0.05)                      # a pause: 0.25 s owed
        h.gui_transport("Reset")
        # only the reset's own note: the rebuild was shown before the reset
        assert [e["message"] for e in h._new_events()] == ["reset: t = 0"]
        t0 = h.s.state()["t"]
        h.step_to(0.32, 0.05, repay=0.25)          # a fresh run: 20 ms, nothing repaid
        assert h.s.state()["t"] - t0 == pytest.approx(0.02, abs=1e-9)
    finally:
        h.close()


_UNWARMED = """
import importlib, pkgutil
import app
from app.web.worker import warm_up
from numba.core.registry import CPUDispatcher
warm_up()
names = [m.name for m in pkgutil.walk_packages(app.__path__, "app.")]
kernels = {f"{n}.{k}": f for n in names for k, f in vars(importlib.import_module(n)).items()
           if isinstance(f, CPUDispatcher) and f.py_func.__module__ == n
           and f.targetoptions.get("inline") != "always"}  # inlined: part of their callers
print(len(kernels), *sorted(k for k, f in kernels.items() if not f.signatures))
"""


def test_a_worker_compiles_every_kernel_before_its_first_tab():
    """`warm_up` runs every compiled kernel of app/ once (a fresh interpreter: a kernel
    first met in a running worker compiles holding the GIL and stalls its sessions)."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _UNWARMED], capture_output=True, text=True,
                         timeout=300, check=True).stdout.split()
    assert int(out[0]) >= 10 and out[1:] == []  # the kernels found, none left to compile
