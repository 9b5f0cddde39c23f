"""The public way a worker learns which session a tab is: the relay introduces it.

With viser's live connections (`app.web.compat.viser_queue.client_path`) a worker
reads a tab's request path, ``/s/<session id>``. viser's public API has no way
from a ClientHandle to its connection, so without that fast path the front's
relay introduces every tab: before it relays the browser's first message it sends
the worker one ``ViewerCameraMessage`` whose ``image_width`` is the session's
`ticket`. viser reports a client connected on its first camera message, so the
connect callback reads the ticket from the public ``client.camera.image_width``
(before the browser's own camera message replaces it: an ``async`` callback runs
on viser's loop inside that message's handling) and finds the session
(`introduced`). The message is viser's wire protocol, a plain msgpack dict, as a
browser sends it; the worker's view sets the camera right after.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from typing import Any

import msgspec

__all__ = ["camera_message", "introduced", "introduction", "ticket"]


def ticket(sid: str) -> int:
    """A session's 48-bit introduction ticket (a hash of its id: a collision among a
    worker's sessions is about n**2 / 2**49 likely).

    >>> ticket("abc") == ticket("abc") != ticket("abd")
    True
    >>> 0 < ticket("abc") < 2 ** 48
    True
    """
    return int.from_bytes(hashlib.blake2b(sid.encode(), digest_size=6).digest(), "little")


def camera_message(position: tuple[float, float, float] = (2.0, -2.0, 1.5),
                   look_at: tuple[float, float, float] = (0.0, 0.0, 0.5),
                   width: int = 1280, height: int = 720) -> bytes:
    """A tab's camera as its browser sends it: a msgpack ``ViewerCameraMessage``."""
    return msgspec.msgpack.encode({
        "wxyz": (1.0, 0.0, 0.0, 0.0), "position": position, "fov": 0.9, "near": 0.01,
        "far": 100.0, "image_height": height, "image_width": width, "look_at": look_at,
        "up_direction": (0.0, 0.0, 1.0), "type": "ViewerCameraMessage"})


def introduction(sid: str) -> bytes:
    """The message the relay sends a worker ahead of a tab of session ``sid``."""
    return camera_message(width=ticket(sid), height=1)


def introduced(client: Any, sids: Iterable[str]) -> str | None:
    """The session among ``sids`` whose tab ``client`` (a viser ClientHandle, in its
    connect callback) was introduced as, or None."""
    width = client.camera.image_width
    return next((sid for sid in sids if ticket(sid) == width), None)
