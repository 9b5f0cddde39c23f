"""`armlab bench api`: a tiny run starts its server, generates requests and reports."""

from __future__ import annotations

import re

from app.bench.api import _cap_run
from app.cli import main as armlab


class _Case:
    def __init__(self, path: str, body) -> None:
        self.operation = type("Op", (), {"path": path})()
        self.body = body


def test_generated_runs_are_cut_to_a_short_run_and_other_bodies_left_alone():
    long, bad, other = (_Case("/api/sessions/{sid}/run", {"seconds": 600.0}),
                        _Case("/api/sessions/{sid}/run", {"seconds": "1"}),
                        _Case("/api/sessions/{sid}/params", {"seconds": 600.0}))
    for case in (long, bad, other):
        _cap_run(case)
    assert long.body == {"seconds": 2.0}  # valid stays valid, and quick
    assert bad.body == {"seconds": "1"} and other.body == {"seconds": 600.0}


def test_a_tiny_api_bench_runs_and_reports_no_failure(capsys):
    assert armlab(["bench", "api", "--cases", "40", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^\d+ requests in \d+ s \(", out, re.M), out
    assert "server errors (5xx): 0" in out and "schema failures: 0" in out
