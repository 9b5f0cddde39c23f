"""The REST API against its own OpenAPI schema, property-based (schemathesis, Hypothesis).

Against a live ``armlab serve``: every operation with generated (valid and invalid)
input, then stateful scenarios that follow the schema's links (open a session, use
its id and its token: set, run, reset, act, read, close). Every answer must be
documented (status, body schema, content type, headers) and none may be a 5xx.
The size of a run is `CASES` (about a minute here); ``armlab bench api`` runs more.
"""

from __future__ import annotations

import pytest

from app.bench.api import check_api

pytestmark = pytest.mark.server

CASES = 800  # generated requests over all operations and the stateful scenarios together


@pytest.fixture(scope="module")
def live(live_factory):
    # generated clients all come from 127.0.0.1: its share of sessions is lifted, and the
    # token is the only key (no credential-less scripts from the opener's address), so the
    # schema's auth checks see the owner rule itself
    return live_factory("--workers", "1", "--max-sessions", "60",
                        "--api-sessions-per-address", "60", "--open-burst", "100000",
                        "--open-per-minute", "100000", env={"ARMLAB_SCRIPT_ADDRESS": "0"})


def test_every_answer_conforms_to_the_schema_and_none_is_a_server_error(live):
    report = check_api(live.url, cases=CASES, seed=13)
    assert report.failures == [], "\n\n".join(report.failures[:5])
    assert report.calls >= CASES // 2  # it really ran
    assert report.statuses.get(201, 0) > 0 and report.statuses.get(200, 0) > 0
    assert not any(status >= 500 for status in report.statuses)
    log = live.log.read_text()
    assert "Traceback" not in log, log[-3000:]
