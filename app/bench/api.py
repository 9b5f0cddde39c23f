"""``armlab bench api``: the REST API against its own OpenAPI schema, property-based.

Starts ``armlab serve`` on a free loopback port (per-client limits lifted: every
generated request comes from one address) and runs schemathesis on
``/openapi.json``: every operation with generated valid and invalid input, then
stateful scenarios along the schema's links (open a session, then use its id and
its token). Every answer must be documented (status, body schema, content type,
headers); none may be a 5xx. It prints the requests made by status, and every
failure with the request that caused it.

    armlab bench api [--cases 3000] [--seed N]

`check_api` is the same run against a server that is already up (tests/web runs
a few hundred cases of it in CI). Test tooling: it needs the ``[test]`` extra.
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import httpx

__all__ = ["Report", "check_api", "main"]

RUN_CAP_S = 2.0  # generated runs are cut to this many simulated seconds (600 takes minutes)
# Operations whose valid input depends on the session's lab (its parameter names and
# ranges, its actions, its signals): the schema cannot say which names a session has,
# so a schema-valid request may rightly be refused (422 naming the parameter).
# Schemathesis's "schema-valid request rejected" check is not run on them.
LAB_DEPENDENT = {("POST", "/api/sessions"), ("PATCH", "/api/sessions/{sid}/params"),
                 ("POST", "/api/sessions/{sid}/act"), ("GET", "/api/sessions/{sid}/history"),
                 ("GET", "/api/sessions/{sid}/history.csv")}
# A DELETE that succeeded leaves nothing for the "ignored auth" check's probes (sent
# after it, without the token) but a 404: the session is gone, whoever asks. That the
# token is needed to close a session is tested in tests/web/test_hardening.py.
AFTER_THE_FACT = {("DELETE", "/api/sessions/{sid}")}


@dataclass
class Report:
    """What a run did: requests by HTTP status, and each failure as text."""

    calls: int = 0
    statuses: Counter = field(default_factory=Counter)
    failures: list[str] = field(default_factory=list)


def _cap_run(case: Any) -> None:
    """A generated ``seconds`` above `RUN_CAP_S` is cut to it (valid stays valid)."""
    body = case.body
    if (case.operation.path.endswith("/run") and isinstance(body, dict)
            and isinstance(body.get("seconds"), (int, float))
            and not isinstance(body.get("seconds"), bool) and body["seconds"] > RUN_CAP_S):
        case.body = {**body, "seconds": RUN_CAP_S}


def check_api(base_url: str, cases: int = 300, seed: int | None = None) -> Report:
    """Run about ``cases`` generated requests against the server at ``base_url``."""
    import hypothesis
    import schemathesis
    from hypothesis import HealthCheck, Phase
    from schemathesis.core.failures import FailureGroup
    from schemathesis.specs.openapi.checks import ignored_auth, positive_data_acceptance

    schema = schemathesis.openapi.from_url(f"{base_url}/openapi.json")
    schema.config.update(base_url=base_url)
    report = Report()
    tokens: dict[str, str] = {}  # session id -> owner token, from POST /api/sessions
    operations = [r.ok() for r in schema.get_all_operations()]
    per_op = max(5, cases // (2 * len(operations)))
    quiet = {"deadline": None, "database": None, "derandomize": seed is not None,
             "suppress_health_check": list(HealthCheck), "print_blob": False}

    def auth(case: Any) -> dict[str, str]:
        """The owner's token of the case's session, as headers the check knows are given
        (explicit, not generated: its probes then take them away and expect 403)."""
        sid = (case.path_parameters or {}).get("sid")
        return {"Authorization": f"Bearer {tokens[sid]}"} if sid in tokens else {}

    def learn(case: Any, response: Any) -> None:
        report.calls += 1
        report.statuses[response.status_code] += 1
        if (case.method.upper() == "POST" and case.operation.path == "/api/sessions"
                and response.status_code == 201):
            body = response.json()
            tokens[body["id"]] = body["token"]

    def check(case: Any, response: Any, headers: dict[str, str]) -> None:
        key = (case.method.upper(), case.operation.path)
        excluded = ([positive_data_acceptance] if key in LAB_DEPENDENT else []) + (
            [ignored_auth] if key in AFTER_THE_FACT else [])
        try:
            case.validate_response(response, headers=headers or None,
                                   excluded_checks=excluded)
        except FailureGroup as exc:
            report.failures.append(f"{case.method} {case.formatted_path} "
                                   f"-> {response.status_code}: {exc}")
        except AssertionError as exc:
            report.failures.append(f"{case.method} {case.formatted_path} "
                                   f"-> {response.status_code}: {exc}")

    for op in operations:  # stateless: each operation on its own
        @hypothesis.settings(max_examples=per_op, phases=[Phase.generate], **quiet)
        @hypothesis.given(case=op.as_strategy())
        def one(case: Any) -> None:
            _cap_run(case)
            headers = auth(case)
            response = case.call(headers=headers or None)
            learn(case, response)
            check(case, response, headers)

        if seed is not None:
            one = hypothesis.seed(seed)(one)
        one()

    class Scenario(schema.as_state_machine()):  # stateful: along the links
        def before_call(self, case: Any) -> None:
            _cap_run(case)

        def get_call_kwargs(self, case: Any) -> dict[str, Any]:
            headers = auth(case)
            return {"headers": headers} if headers else {}

        def after_call(self, response: Any, case: Any) -> None:
            learn(case, response)

        def validate_response(self, response: Any, case: Any, **kwargs: Any) -> None:
            check(case, response, kwargs.get("headers") or {})

        def teardown(self) -> None:  # close what this scenario opened
            with httpx.Client(base_url=base_url, timeout=30) as http:
                for sid, token in list(tokens.items()):
                    http.delete(f"/api/sessions/{sid}",
                                headers={"Authorization": f"Bearer {token}"})
                    tokens.pop(sid, None)

    left = max(5, (cases - report.calls) // 6)
    Scenario.run(settings=hypothesis.settings(max_examples=left, stateful_step_count=6,
                                              **quiet))
    return report


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="armlab bench api", description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", type=int, default=3000, help="generated requests, about")
    p.add_argument("--seed", type=int, default=None, help="a fixed seed (reproducible run)")
    a = p.parse_args(argv or [])
    if a.cases < 10:
        p.error("--cases must be >= 10")
    port = _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "app.cli", "serve", "--port", str(port), "--workers", "1",
         "--max-sessions", "100", "--api-sessions-per-address", "100", "--open-burst", "100000",
         "--open-per-minute", "100000"], stdout=subprocess.DEVNULL,
        # every generated request comes from the opener's address: the token is the only
        # key, so the owner rule is what the auth checks see (Settings.script_address)
        env={**os.environ, "ARMLAB_SCRIPT_ADDRESS": "0"})
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90.0
        while True:
            try:
                if httpx.get(f"{base}/api/health", timeout=2.0).json().get("ok"):
                    break
            except (httpx.HTTPError, ValueError):
                pass
            if time.monotonic() > deadline or server.poll() is not None:
                print("armlab bench api: the server did not start", file=sys.stderr)
                return 1
            time.sleep(0.3)
        t0 = time.perf_counter()
        report = check_api(base, a.cases, a.seed)
        wall = time.perf_counter() - t0
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
    by_status = ", ".join(f"{s}: {n}" for s, n in sorted(report.statuses.items()))
    print(f"{report.calls} requests in {wall:.0f} s ({by_status})")
    print(f"server errors (5xx): {sum(n for s, n in report.statuses.items() if s >= 500)}")
    print(f"schema failures: {len(report.failures)}")
    for failure in report.failures[:20]:
        print("\n" + failure)
    return 0 if not report.failures else 1
