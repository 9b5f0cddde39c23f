"""Request bodies, refused early and clearly: before anything parses or forwards them.

`BodyGuard` is an ASGI middleware in front of every route. A request body

- longer than ``max_body_bytes`` is refused with 413: by its ``Content-Length``
  before a byte is read, or counted while a chunked body streams in;
- sent to the API (``/api/...``) as anything but JSON (``application/json`` or
  ``*/*+json``; no content type is read as JSON) is refused with 415;
- that is not UTF-8, not JSON, or nested deeper than `MAX_DEPTH` arrays and objects
  is refused with 422 (the front hands a body's values to its workers through
  pickle, which recurses once per level: a body nested a thousand deep would end in
  a RecursionError there).

Each refusal is a JSON ``{"detail": ..., "param": "body"}`` naming what is wrong
(a 413 also one log line with the client's address). A body that passes goes on unchanged
(it is replayed to the app as one message).
"""

from __future__ import annotations

import json
import logging
import re
from collections.abc import Awaitable, Callable
from typing import Any

import numpy as np

__all__ = ["MAX_DEPTH", "BodyGuard", "body_problem", "json_depth"]

log = logging.getLogger("armlab.http")

MAX_DEPTH = 32  # arrays and objects inside each other; a lab's body needs 2
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)
_OPEN = np.frombuffer(b"[{", np.uint8)
_CLOSE = np.frombuffer(b"]}", np.uint8)

Scope = dict[str, Any]
Receive = Callable[[], Awaitable[dict[str, Any]]]
Send = Callable[[dict[str, Any]], Awaitable[None]]


def json_depth(text: str) -> int:
    """How deep arrays and objects nest in a JSON text (brackets inside strings do not
    count), without parsing it: a regular expression drops the strings, a cumulative
    sum over the brackets left gives the depth.

    >>> json_depth('{"a": [1, {"b": "[[[{"}], "c": "\\\\"]"}')
    3
    >>> json_depth("7"), json_depth("[]"), json_depth("[" * 500 + "]" * 500)
    (0, 1, 500)
    """
    bare = np.frombuffer(_STRING.sub("", text).encode("utf-8"), np.uint8)
    if bare.size == 0:
        return 0
    steps = np.isin(bare, _OPEN).astype(np.int32) - np.isin(bare, _CLOSE).astype(np.int32)
    return max(0, int(np.cumsum(steps).max()))


def body_problem(body: bytes) -> str | None:
    """What is wrong with a JSON request body, or None if it is UTF-8 JSON nested at
    most `MAX_DEPTH` deep.

    >>> body_problem(b'{"T": 0.2}') is None
    True
    >>> print(body_problem(b'{"T": 0.2'))
    body: invalid JSON at line 1 column 10: Expecting ',' delimiter
    >>> body_problem(b'{"T": "\\xff"}')
    'body: not UTF-8 text (byte 7 is 0xff)'
    >>> body_problem(b"[" * 40 + b"]" * 40)
    'body: nested 40 deep; at most 32 arrays and objects inside each other'
    """
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as exc:
        return f"body: not UTF-8 text (byte {exc.start} is 0x{body[exc.start]:02x})"
    depth = json_depth(text)
    if depth > MAX_DEPTH:
        return (f"body: nested {depth} deep; at most {MAX_DEPTH} arrays and objects inside "
                "each other")
    try:
        json.loads(text)
    except json.JSONDecodeError as exc:
        return f"body: invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
    except (ValueError, RecursionError) as exc:  # e.g. an integer of more than 4300 digits
        return f"body: unreadable JSON: {str(exc)[:120]}"
    return None


def _is_json(content_type: str) -> bool:
    """True for no content type (read as JSON, as FastAPI does) and JSON media types.

    >>> [_is_json(c) for c in ("", "application/json; charset=utf-8",
    ...                        "application/merge-patch+json", "text/plain")]
    [True, True, True, False]
    """
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "" or media == "application/json" or (
        media.startswith("application/") and media.endswith("+json"))


class BodyGuard:
    """The ASGI middleware: bodies past ``limit`` bytes (413), API bodies that are not
    JSON (415), not UTF-8, not JSON or nested too deep (422), refused before the app."""

    def __init__(self, app: Callable[[Scope, Receive, Send], Awaitable[None]],
                 limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1")
                   for k, v in scope.get("headers", ())}
        length = headers.get("content-length", "")
        chunked = "chunked" in headers.get("transfer-encoding", "").lower()
        if not chunked and (not length.isdigit() or int(length) == 0):
            await self.app(scope, receive, send)  # no body (uvicorn refuses a bad length)
            return
        if length.isdigit() and int(length) > self.limit:
            await self._refuse(scope, send, 413, f"body: {int(length)} bytes; at most "
                               f"{self.limit} are accepted")
            return
        parts, size = [], 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.limit:
                await self._refuse(scope, send, 413, f"body: more than {self.limit} bytes; at "
                                   f"most {self.limit} are accepted")
                return
            parts.append(chunk)
            if not message.get("more_body", False):
                break
        body = b"".join(parts)
        if body and scope.get("path", "").startswith("/api/"):
            content_type = headers.get("content-type", "")
            if not _is_json(content_type):
                await self._refuse(scope, send, 415, f"body: content type {content_type[:60]!r}"
                                   "; send JSON (Content-Type: application/json)")
                return
            problem = body_problem(body)
            if problem is not None:
                await self._refuse(scope, send, 422, problem)
                return
        replayed = False

        async def replay() -> dict[str, Any]:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)

    @staticmethod
    async def _refuse(scope: Scope, send: Send, status: int, detail: str) -> None:
        if status == 413:  # a client pushing bulk; plain bad input is only answered
            client = scope.get("client") or ("unknown", 0)
            log.warning("refused %s %s %s: %d %s", client[0], scope.get("method", ""),
                        scope.get("path", "")[:80], status, detail)
        payload = json.dumps({"detail": detail, "param": "body"}).encode()
        headers = [(b"content-type", b"application/json"),
                   (b"content-length", str(len(payload)).encode())]
        if status == 413:  # the rest of the body is not read: this connection is done
            headers.append((b"connection", b"close"))
        await send({"type": "http.response.start", "status": status, "headers": headers})
        await send({"type": "http.response.body", "body": payload})
