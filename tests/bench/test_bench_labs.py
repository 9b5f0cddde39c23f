"""`armlab bench labs` runs every first-wave lab and prints one row each (no timing asserted)."""

from __future__ import annotations

from app.cli import main as armlab


def test_bench_labs_prints_a_row_per_lab_with_positive_figures(capsys):
    assert armlab(["bench", "labs", "--seconds", "0.05", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines()
            if line.split() and line.split()[0] in ("euler-angles", "dh-kinematics",
                                                    "reference-model", "mrac",
                                                    "flexible-joint")]
    assert [r[0] for r in rows] == ["euler-angles", "dh-kinematics", "reference-model",
                                    "reference-model", "mrac", "mrac", "mrac", "flexible-joint"]
    assert [r[1] for r in rows if r[0] == "mrac"] == ["articulated-6r", "articulated-6r+shadow",
                                                      "planar-2r"]
    for r in rows:
        speed, cpu_speed, us, rt_ms, sessions = r[2:7]
        assert float(speed.rstrip("x")) > 0 and float(cpu_speed.rstrip("x")) > 0
        assert float(us) > 0 and float(rt_ms) > 0 and float(sessions) > 0
    assert "(bare MuJoCo+CT)" in out
