"""What the REST API accepts and answers, as pydantic models (they are its OpenAPI schema).

Request bodies are strict (``{"seconds": "1"}`` and ``{"seconds": true}`` are refused:
numbers are numbers, lab ids and action names are strings) and take no unknown fields.
Every status a route can answer is documented with its body (`answers`), so a client
generated from ``/openapi.json`` (or schemathesis) knows each one.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from app.session import lab_ids

__all__ = ["ActBody", "Closed", "ErrorBody", "Health", "OpenBody", "Opened", "ParamErrorBody",
           "RunBody", "SessionInfo", "State", "answers"]

_STRICT = ConfigDict(strict=True, extra="forbid")


class OpenBody(BaseModel):
    model_config = _STRICT
    lab: str = Field(description="a lab id from GET /api/labs (another answers 404)",
                     examples=["reference-model"], max_length=100,
                     json_schema_extra=lambda schema: schema.update(enum=lab_ids()))
    params: dict[str, Any] | None = Field(
        default=None, description="initial parameter values {name: value} (spec units)")


class RunBody(BaseModel):
    model_config = _STRICT
    seconds: float = Field(gt=0, le=600, allow_inf_nan=False, examples=[1.0],
                           description="simulated seconds to advance, 0 < seconds <= 600")


class ActBody(BaseModel):
    model_config = _STRICT
    name: str = Field(description="one of the lab's actions (spec.actions[].name)",
                      max_length=100)


class ErrorBody(BaseModel):
    detail: str = Field(description="what is wrong, in a sentence")


class ParamErrorBody(ErrorBody):
    param: str = Field(description="the parameter, argument or 'body' that is wrong")


class Event(BaseModel):
    seq: int
    t: float | None
    kind: str = Field(description='"diverged", "singular" or "info"')
    message: str


State = dict[str, Any]  # {"t", "paused", "q", "qd", ...the lab's signals}; NaN as null


class SessionInfo(BaseModel):
    id: str
    lab: str
    params: dict[str, Any]
    state: State
    paused: bool = Field(description="true after a divergence, until reset")
    playing: bool = Field(description="advancing in real time (a page session with a tab)")
    clients: int = Field(description="tabs attached")
    page: str = Field(description="the session's page: /labs/<lab>/s/<id>/")
    events: list[Event]
    error: str | None
    pending: bool = Field(description="a page session whose first tab has not attached")


class Opened(SessionInfo):
    token: str = Field(description="the session's owner token: send it as "
                                   "'Authorization: Bearer <token>' to change the session")


class Closed(BaseModel):
    id: str
    closed: bool


class WorkerHealth(BaseModel):
    index: int
    alive: bool
    pid: int


class Health(BaseModel):
    ok: bool = Field(description="at least one worker serves")
    status: str = Field(description='"ok" (every worker serves), "degraded" (some are down '
                                    'or restarting) or "down" (none serves; HTTP 503)')
    workers: list[WorkerHealth]
    sessions: int
    max_sessions: int
    restarts: int
    streams: dict[str, int]


_RETRY = {"Retry-After": {"description": "seconds to wait before trying again",
                          "schema": {"type": "string"}}}
_ANSWERS: dict[int, dict[str, Any]] = {
    403: {"model": ErrorBody, "description": "the session belongs to another client: send "
                                              "its token (or use the browser that opened it)"},
    404: {"model": ErrorBody, "description": "no such lab or session (closed, expired)"},
    413: {"model": ParamErrorBody, "description": "the body is longer than the server accepts"},
    415: {"model": ParamErrorBody, "description": "the body is not JSON"},
    422: {"model": ParamErrorBody, "description": "bad input, named with its range; nothing "
                                                  "changed"},
    429: {"model": ErrorBody, "headers": _RETRY,
          "description": "too many sessions or runs from this client, or this worker's run "
                         "queue is full"},
    503: {"model": ErrorBody, "headers": _RETRY,
          "description": "the server is full, or the session's worker is down or restarting"},
}


def answers(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The ``responses=`` of a route: the documented error answers it can give."""
    return {s: _ANSWERS[s] for s in statuses}
