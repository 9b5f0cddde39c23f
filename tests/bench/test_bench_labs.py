"""`armlab bench labs` runs every lab and prints one row per bench situation (no timing
asserted)."""

from __future__ import annotations

import labs
from app.bench.labs import ROWS
from app.cli import main as armlab


def test_bench_labs_prints_a_row_per_lab_with_positive_figures(capsys):
    assert armlab(["bench", "labs", "--seconds", "0.05", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    ids = set(labs.ids())
    lines = [line for line in out.splitlines() if line.split() and line.split()[0] in ids]
    rows = [line.split() for line in lines]
    assert [r[0] for r in rows] == [lab for lab, _ in ROWS]
    assert {lab for lab, _ in ROWS} == ids  # every live lab has a row
    mrac = [line for line in lines if line.startswith("mrac")]
    assert [line.split()[1] for line in mrac] == ["articulated-6r", "articulated-6r",
                                                  "planar-2r"]
    assert "(shadow=True)" in mrac[1]
    for r in rows:
        speed, cpu_speed, us, rt_ms, sessions = r[2:7]
        assert float(speed.rstrip("x")) > 0 and float(cpu_speed.rstrip("x")) > 0
        assert float(us) > 0 and float(rt_ms) > 0 and float(sessions) > 0
    assert "(bare MuJoCo+CT)" in out
