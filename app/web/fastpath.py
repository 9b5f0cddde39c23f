"""The viser 1.1.1 internals armlab streams through (pinned by tests/web/test_viser_pins.py).

A handle's property setter sends one message per property and type-checks
the value through ``typing`` on every call (~0.1 ms for a uPlot's data).
At 30 frames per second for dozens of sessions that is the budget, so the
streaming path queues the very messages the setters would queue, directly:

- `update_scene_node`: ONE ``SceneNodeUpdateMessage`` carrying several
  properties of a node (positions, orientations, scales of a batched mesh),
  through the scene API's owner-stamping ``_queue_scene_message``;
- `update_gui`: ONE ``GuiUpdateMessage`` for a GUI element (a plot's data).

The server-side props of those handles are not kept in step: armlab never
reads them back, and client-scoped elements are not replayed by viser.

Both messages also serialise themselves (`wire_dict`): viser's generic
``as_serializable_dict`` walks the type hints of every field (~11 us a
message, most of a frame's cost on the event loop); these carry only
strings, numbers and contiguous arrays, so the wire dict is built directly:
the same dict, field for field (pinned against viser's own output).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
from viser import _messages
from viser.infra._messages import wire_field_names

__all__ = ["update_gui", "update_scene_node", "wire_dict"]


def _wire(value: Any, buffers: list | None) -> Any:
    """A value as viser's wire format has it: an array as a binary placeholder (or inline)."""
    if isinstance(value, np.ndarray):
        data = value.data if value.flags.c_contiguous else value.copy().data
        if buffers is None:
            return data
        buffers.append(data)
        return {"__binary_index": len(buffers) - 1, "dtype": value.dtype.str}
    if isinstance(value, (tuple, list)):
        return type(value)(_wire(v, buffers) for v in value)
    return value


def wire_dict(message: Any, fields: tuple[str, ...], buffers: list | None = None) -> dict:
    """``message.as_serializable_dict(buffers)`` for a message of plain fields and arrays."""
    out = {}
    for name in fields:
        value = getattr(message, name)
        out[name] = ({k: _wire(v, buffers) for k, v in value.items()}
                     if isinstance(value, dict) else _wire(value, buffers))
    out["type"] = type(message).__name__
    return out


_SCENE_FIELDS = wire_field_names(_messages.SceneNodeUpdateMessage)  # name, updates, owner
_GUI_FIELDS = wire_field_names(_messages.GuiUpdateMessage)  # uuid, updates


def update_scene_node(scene: Any, name: str, updates: dict[str, Any]) -> None:
    """Queue one update of scene node ``name`` on ``scene`` (a ClientHandle's SceneApi)."""
    msg = _messages.SceneNodeUpdateMessage(name, updates)
    msg.as_serializable_dict = partial(wire_dict, msg, _SCENE_FIELDS)
    scene._queue_scene_message(msg)


def update_gui(handle: Any, updates: dict[str, Any]) -> None:
    """Queue one update of the GUI element behind ``handle`` (e.g. {"data": arrays})."""
    impl = handle._impl
    msg = _messages.GuiUpdateMessage(impl.uuid, updates)
    msg.as_serializable_dict = partial(wire_dict, msg, _GUI_FIELDS)
    impl.gui_api._websock_interface.queue_message(msg)
