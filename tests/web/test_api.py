"""The REST API, in-process (FastAPI TestClient) and against a live ``armlab serve``.

Every route does what the Session API does; every bad input (unknown lab or
session, NaN, out of range, wrong type, malformed body) answers 4xx with a
message naming the parameter, and leaves the session exactly as it was.
"""

from __future__ import annotations

import csv
import io
import json
import math

import pytest
from fastapi.testclient import TestClient

from app.session import lab_ids, lab_spec
from app.web.client import SessionTokens
from app.web.main import create_app
from app.web.settings import Settings

LAB = "reference-model"


@pytest.fixture(scope="module", params=["testclient", "live"])
def api(request, live_factory):
    """An httpx-style client that owns the sessions it opens (it sends their tokens back):
    the app in-process, or a live server over TCP."""
    if request.param == "testclient":
        with TestClient(create_app(Settings(workers=1, max_sessions=30))) as client:
            client.auth = SessionTokens()
            yield client
    else:
        yield live_factory("--workers", "1", "--max-sessions", "30").http


@pytest.fixture
def sid(api):
    r = api.post("/api/sessions", json={"lab": LAB})
    assert r.status_code == 201, r.text
    sid = r.json()["id"]
    yield sid
    api.delete(f"/api/sessions/{sid}")


def snapshot(api, sid: str) -> dict:
    body = api.get(f"/api/sessions/{sid}").json()
    return {"params": body["params"], "t": body["state"]["t"], "paused": body["paused"]}


def test_labs_route_lists_every_registered_lab_with_its_page(api):
    r = api.get("/api/labs")
    assert r.status_code == 200
    labs = r.json()
    assert [lab["id"] for lab in labs] == lab_ids()
    for lab in labs:
        spec = lab_spec(lab["id"])
        assert lab["title"] == spec.title and lab["section"] == spec.section
        assert lab["page"] == f"/labs/{lab['id']}/"
        assert [p["name"] for p in lab["params"]] == [p.name for p in spec.params]
        assert api.get(f"/api/labs/{lab['id']}").json()["id"] == lab["id"]


def test_unknown_lab_spec_is_404_naming_the_labs(api):
    r = api.get("/api/labs/no-such-lab")
    assert r.status_code == 404
    assert "no-such-lab" in r.json()["detail"] and LAB in r.json()["detail"]


def test_open_session_starts_at_t0_with_the_spec_defaults(api, sid):
    body = api.get(f"/api/sessions/{sid}").json()
    assert body["lab"] == LAB and body["id"] == sid
    assert len(sid) >= 20  # secrets.token_urlsafe(16): 128 random bits
    defaults = lab_spec(LAB).defaults()  # the page shows those the defaults do not hide
    hidden = lab_spec(LAB).hidden(defaults)
    assert body["params"] == {k: v for k, v in defaults.items() if k not in hidden}
    assert body["state"]["t"] == 0.0 and body["paused"] is False
    assert body["page"] == f"/labs/{LAB}/s/{sid}/"


def test_open_session_with_initial_params_applies_them(api):
    r = api.post("/api/sessions", json={"lab": LAB, "params": {"T": 0.25, "kind": "PT1"}})
    assert r.status_code == 201
    body = r.json()
    assert body["params"]["T"] == 0.25 and body["params"]["kind"] == "PT1"
    api.delete(f"/api/sessions/{body['id']}")


def test_two_sessions_of_one_lab_are_independent(api, sid):
    other = api.post("/api/sessions", json={"lab": LAB}).json()["id"]
    assert other != sid
    api.patch(f"/api/sessions/{sid}/params", json={"T": 0.3})
    api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.2})
    assert api.get(f"/api/sessions/{other}").json()["params"]["T"] == lab_spec(LAB).param(
        "T").default
    assert api.get(f"/api/sessions/{other}").json()["state"]["t"] == 0.0
    api.delete(f"/api/sessions/{other}")


def test_patch_params_sets_all_given_values(api, sid):
    r = api.patch(f"/api/sessions/{sid}/params", json={"T": 0.2, "d": 0.5, "joint": 2})
    assert r.status_code == 200, r.text
    params = r.json()["params"]
    assert (params["T"], params["d"], params["joint"]) == (0.2, 0.5, 2)
    assert api.get(f"/api/sessions/{sid}").json()["params"] == params


def test_run_advances_simulated_time_by_the_seconds_asked(api, sid):
    state = api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.5}).json()
    assert state["t"] == pytest.approx(0.5, abs=1e-6)
    state = api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.25}).json()
    assert state["t"] == pytest.approx(0.75, abs=1e-6)
    assert len(state["q"]) == 6


def test_history_returns_the_recorded_signals_since_reset(api, sid):
    api.post(f"/api/sessions/{sid}/run", json={"seconds": 1.0})
    hist = api.get(f"/api/sessions/{sid}/history", params={"signals": "q,q_ref"}).json()
    assert set(hist) == {"t", "q", "q_ref"}
    t = hist["t"]
    assert len(t) == len(hist["q"]) == len(hist["q_ref"]) > 10
    assert all(b > a for a, b in zip(t, t[1:], strict=False)) and t[-1] <= 1.0 + 1e-9
    recent = api.get(f"/api/sessions/{sid}/history",
                     params={"signals": "q", "since": 0.5, "max_points": 5}).json()
    assert 0 < len(recent["t"]) <= 5 and min(recent["t"]) >= 0.5 - 1e-9


def test_history_csv_has_one_column_per_element_and_one_row_per_sample(api, sid):
    api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.3})
    r = api.get(f"/api/sessions/{sid}/history.csv", params={"signals": "q,e"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    assert "attachment" in r.headers["content-disposition"]
    rows = list(csv.reader(io.StringIO(r.text)))
    assert rows[0] == (["t [s]"] + [f"q[{i}] [rad]" for i in range(1, 7)]
                       + [f"e[{i}] [rad]" for i in range(1, 7)])
    hist = api.get(f"/api/sessions/{sid}/history", params={"signals": "q,e"}).json()
    assert len(rows) - 1 == len(hist["t"])
    assert [float(x) for x in rows[-1][1:7]] == pytest.approx(hist["q"][-1])


def test_reset_returns_to_t0_and_keeps_the_params(api, sid):
    api.patch(f"/api/sessions/{sid}/params", json={"T": 0.4})
    api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.3})
    body = api.post(f"/api/sessions/{sid}/reset").json()
    assert body["state"]["t"] == 0.0 and body["params"]["T"] == 0.4
    assert len(api.get(f"/api/sessions/{sid}/history", params={"signals": "q"}).json()["t"]) <= 1


def test_act_triggers_a_spec_action(api, sid):
    name = lab_spec(LAB).actions[0].name
    r = api.post(f"/api/sessions/{sid}/act", json={"name": name})
    assert r.status_code == 200, r.text
    assert r.json()["id"] == sid


def test_delete_closes_the_session_for_good(api):
    sid = api.post("/api/sessions", json={"lab": "euler-angles"}).json()["id"]
    assert api.delete(f"/api/sessions/{sid}").status_code == 200
    assert api.get(f"/api/sessions/{sid}").status_code == 404
    assert api.delete(f"/api/sessions/{sid}").status_code == 404


def test_health_reports_live_workers(api):
    health = api.get("/api/health").json()
    assert health["ok"] is True and all(w["alive"] for w in health["workers"])


def test_state_with_non_finite_numbers_is_still_valid_json(api):
    # "too fast for the sampling (diverges)" is the lab's own diverging preset.
    preset = lab_spec(LAB).preset("too fast for the sampling (diverges)").values
    sid = api.post("/api/sessions", json={"lab": LAB, "params": dict(preset)}).json()["id"]
    r = api.post(f"/api/sessions/{sid}/run", json={"seconds": 3.0})
    assert r.status_code == 200
    json.loads(r.text)  # strict JSON: NaN would not parse as a number here
    body = api.get(f"/api/sessions/{sid}").json()
    assert body["paused"] is True and any(e["kind"] == "diverged" for e in body["events"])
    api.delete(f"/api/sessions/{sid}")


# ----------------------------------------------------------------- bad input
NAN = '{"T": NaN}'
BAD_PARAMS = [
    (NAN, "T", "[0.002, 1] s"),
    ({"T": 5}, "T", "outside the range [0.002, 1] s"),
    ({"T": -1}, "T", "outside the range"),
    ({"T": "fast"}, "T", "expected a finite number"),
    ({"T": True}, "T", "expected a finite number"),
    ({"T": None}, "T", "expected a finite number"),
    ('{"T": Infinity}', "T", "finite"),
    ({"kind": "PT3"}, "kind", "'PT2'"),
    ({"joint": 2.5}, "joint", "whole number"),
    ({"joint": 99}, "joint", "outside the range [0, 6]"),
    ({"warp": 1}, "warp", "unknown parameter"),
    ({"T": 0.2, "d": 99}, "d", "outside the range [0.1, 2]"),  # all or nothing: T not set
    ([0.2], "", ""),
    ("not json", "", ""),
]


def _send(api, method: str, url: str, body) -> object:
    if isinstance(body, str):
        return api.request(method, url, content=body, headers={"content-type": "application/json"})
    return api.request(method, url, json=body)


@pytest.mark.parametrize(("body", "name", "words"), BAD_PARAMS)
def test_bad_params_answer_422_naming_the_parameter_and_change_nothing(api, sid, body, name,
                                                                        words):
    before = snapshot(api, sid)
    r = _send(api, "PATCH", f"/api/sessions/{sid}/params", body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert isinstance(detail, str) and detail
    assert name in detail and words in detail
    assert snapshot(api, sid) == before


@pytest.mark.parametrize("body", [
    NAN.replace("T", "seconds"), {"seconds": 0}, {"seconds": -1}, {"seconds": 601},
    {"seconds": "abc"}, {}, '{"seconds": Infinity}', {"seconds": None}])
def test_bad_run_seconds_answer_422_naming_seconds_and_do_not_advance(api, sid, body):
    before = snapshot(api, sid)
    r = _send(api, "POST", f"/api/sessions/{sid}/run", body)
    assert r.status_code == 422, r.text
    assert "seconds" in r.json()["detail"]
    assert snapshot(api, sid) == before


@pytest.mark.parametrize(("query", "name"), [
    ({"signals": "q,warp_drive"}, "warp_drive"), ({"since": -1}, "since"),
    ({"max_points": 1}, "max_points"), ({"max_points": "many"}, "max_points")])
def test_bad_history_queries_answer_422_naming_the_argument(api, sid, query, name):
    before = snapshot(api, sid)
    r = api.get(f"/api/sessions/{sid}/history", params=query)
    assert r.status_code == 422, r.text
    assert name in r.json()["detail"]
    assert snapshot(api, sid) == before


@pytest.mark.parametrize("body", [{"name": "self_destruct"}, {}, {"name": 3}])
def test_bad_actions_answer_422_and_change_nothing(api, sid, body):
    before = snapshot(api, sid)
    r = api.post(f"/api/sessions/{sid}/act", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"]
    assert snapshot(api, sid) == before


@pytest.mark.parametrize(("body", "status", "word"), [
    ({"lab": "no-such-lab"}, 404, "no-such-lab"), ({}, 422, "lab"), ({"lab": 5}, 422, "lab"),
    ({"lab": LAB, "params": {"T": 5}}, 422, "T"), ({"lab": LAB, "params": [1]}, 422, "params"),
    ('{"lab": "reference-model", "params": {"d": NaN}}', 422, "d")])
def test_bad_open_requests_answer_4xx_and_open_nothing(api, body, status, word):
    before = api.get("/api/health").json()["sessions"]
    r = _send(api, "POST", "/api/sessions", body)
    assert r.status_code == status, r.text
    assert word in r.json()["detail"]
    assert api.get("/api/health").json()["sessions"] == before


@pytest.mark.parametrize(("method", "path", "body"), [
    ("GET", "", None), ("PATCH", "/params", {"T": 0.2}), ("POST", "/run", {"seconds": 1}),
    ("POST", "/reset", None), ("POST", "/act", {"name": "step"}), ("GET", "/history", None),
    ("GET", "/history.csv", None), ("DELETE", "", None)])
def test_every_route_answers_404_for_an_unknown_session(api, method, path, body):
    r = api.request(method, f"/api/sessions/not-a-session{path}",
                    **({"json": body} if body is not None else {}))
    assert r.status_code == 404, r.text
    assert "not-a-session" in r.json()["detail"]


def test_server_still_serves_after_the_bad_inputs(api, sid):
    state = api.post(f"/api/sessions/{sid}/run", json={"seconds": 0.1}).json()
    assert math.isclose(state["t"], 0.1, abs_tol=1e-6)
    assert api.get("/api/health").json()["ok"] is True
