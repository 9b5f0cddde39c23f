"""The two viser 1.1.1 internals armlab streams through (pinned by tests/web/test_viser_pins.py).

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
"""

from __future__ import annotations

from typing import Any

from viser import _messages

__all__ = ["update_gui", "update_scene_node"]


def update_scene_node(scene: Any, name: str, updates: dict[str, Any]) -> None:
    """Queue one update of scene node ``name`` on ``scene`` (a ClientHandle's SceneApi)."""
    scene._queue_scene_message(_messages.SceneNodeUpdateMessage(name, updates))


def update_gui(handle: Any, updates: dict[str, Any]) -> None:
    """Queue one update of the GUI element behind ``handle`` (e.g. {"data": arrays})."""
    impl = handle._impl
    impl.gui_api._websock_interface.queue_message(_messages.GuiUpdateMessage(impl.uuid, updates))
