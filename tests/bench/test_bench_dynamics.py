"""`armlab bench dynamics` runs and prints its table (figures only, no timing asserted)."""

from __future__ import annotations

import re

from app.bench import dynamics as bench
from app.cli import main as armlab


def test_bench_prints_one_row_per_quantity_with_agreeing_results(capsys):
    assert bench.main(["--repeat", "2", "--number", "1"]) == 0
    out = capsys.readouterr().out
    assert "articulated-6r" in out
    rows = [line for line in out.splitlines()
            if re.match(r"^(tau|M\(q\)|b\(q|qdd)", line)]
    assert len(rows) == 4, out
    for line in rows:
        numpy_us, _name, pin_us, ratio, diff = line.split()[-5:]
        numpy_us, pin_us, ratio, diff = (float(v) for v in (numpy_us, pin_us, ratio, diff))
        assert numpy_us > 0 and pin_us > 0 and ratio > 0
        assert diff < 1e-8, line  # numpy and Pinocchio computed the same numbers


def test_armlab_cli_dispatches_to_the_dynamics_bench(capsys):
    assert armlab(["bench", "dynamics", "--robot", "planar-2r", "--repeat", "1",
                   "--number", "1"]) == 0
    assert "planar-2r (RR, n = 2)" in capsys.readouterr().out


def test_a_bench_named_with_help_prints_its_own_options_and_runs_nothing(capsys):
    assert armlab(["bench", "web", "--help"]) == 0
    out = capsys.readouterr().out
    assert "armlab bench web" in out and "--steps" in out and "server:" not in out
    assert armlab(["bench", "--help"]) == 0
    out = capsys.readouterr().out
    assert "armlab bench" in out and "'web'" in out and "--steps" not in out
