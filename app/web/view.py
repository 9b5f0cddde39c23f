"""One browser tab's view of a hosted session: theme, layout, camera, panels, scene.

The page at 1440 x 900: the control panel docked left (`app.web.panel`), the
experiment panel docked right (plots, image and matrix panels, live numbers; the
lecture text in a second tab: `app.web.experiment`), the 3D view between them
with the camera framed on the robot.

A `LabView` is built when viser reports the tab connected and lives as long
as its websocket. The worker's real-time loop feeds it: `frame` with the
packed poses (sent only where they moved), `scene_data` with a runtime's dynamic
geometry, `refresh` with a refresh `Bundle` at plot rate, `respec` when the
session's shaped spec changes, `notify` for session events. Every call tolerates
a tab that has just gone away.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.lab.spec import LabSpec, SceneNode
from app.web.compat.viser_queue import gui_uuid, update_gui
from app.web.experiment import ExperimentPanel
from app.web.gizmo import bound_values
from app.web.panel import Panel, PanelHost
from app.web.refresh import Bundle
from app.web.scene import Frame, SceneLayout
from app.web.sceneview import SceneView

__all__ = ["CONTROLS_WIDTH_PX", "LabView"]

EVENT_COLORS = {"diverged": "red", "singular": "yellow", "info": "blue"}
EVENT_TITLES = {"diverged": "Simulation stopped", "singular": "Singularity", "info": "Note"}
LABEL_EVERY = 3  # frame labels follow every 3rd pose frame (10 Hz at 30 Hz), or at once on change
CONTROLS_WIDTH_PX = 360
CAMERA_DISTANCE = 2.6  # camera distance in scene radii (the view is about 640 px wide)


class LabView:
    """The widgets and scene nodes one client shows for one session."""

    def __init__(self, client, spec: LabSpec, sid: str, host: PanelHost,
                 params: Mapping[str, Any], layout: SceneLayout,
                 packed: Frame,
                 extent: tuple[np.ndarray, float], stream: Any = None) -> None:
        self.client = client
        self.stream = stream  # a DirectStream for the pose frames, or None
        self.spec = spec
        self.sid = sid
        self.host = host
        self.closed = False
        self.messages = 0
        self.frames = 0
        gui = client.gui
        gui.configure_theme(
            titlebar_content={"buttons": (
                {"text": "armlab: all labs", "icon": None, "href": "/"},
                {"text": "Help", "icon": "Description", "href": "/static/about.html"},
            ), "image": None},
            control_width="large", dark_mode=False, show_logo=False, show_share_button=False)
        gui.main_panel.dock_left()
        gui.main_panel.set_width(CONTROLS_WIDTH_PX)
        gui.set_panel_label(spec.title)
        # viser's default image-based light washes colours out to pastel (and a ghost to
        # white on white): a dimmer environment keeps the links' colours readable
        client.scene.configure_environment_map("warehouse", environment_intensity=0.45)
        client.scene.add_grid("/floor", width=4.0, height=4.0, cell_size=0.1,
                              section_size=0.5, plane="xy")
        self.scene = SceneView(client.scene, layout, self._drag)
        with client.atomic():
            self.scene.create(packed)
        self.frame_camera(extent)
        self.panel = Panel(gui, spec, params, host, self.notify,
                           csv_url=f"/api/sessions/{sid}/history.csv")
        self.experiment = ExperimentPanel(gui, spec)
        if stream is not None:
            stream.hold()  # no direct frame before the nodes it moves exist

    @property
    def plots(self) -> list:
        """The chart handles, in the spec's plot order."""
        return self.experiment.plots

    def frame_camera(self, extent: tuple[np.ndarray, float]) -> None:
        """Look at the robot from the front-right, far enough to see its reach."""
        centre, radius = extent
        direction = np.array([1.0, -1.3, 0.8])
        direction /= np.linalg.norm(direction)
        camera = self.client.camera
        with self.client.atomic():  # position first: it drags look_at along (viser 1.1.1)
            camera.up_direction = (0.0, 0.0, 1.0)
            camera.position = tuple(centre + CAMERA_DISTANCE * radius * direction)
            camera.look_at = tuple(centre)

    def rebuild(self, layout: SceneLayout, packed: Frame) -> None:
        """A new scene_nodes() version (robot or DH table changed): swap the nodes."""
        if self.closed:
            return
        with self.client.atomic():
            self.scene.remove()
            self.scene = SceneView(self.client.scene, layout, self._drag)
            self.scene.create(packed)
        if self.stream is not None:
            self.stream.hold()

    def respec(self, spec: LabSpec, params: Mapping[str, Any]) -> None:
        """The session's shaped spec changed (another robot, another law)."""
        if self.closed:
            return
        self.spec = spec
        with self.client.atomic():
            self.panel.respec(spec, params)
            self.experiment.rebuild(spec)
        if self.stream is not None:
            self.stream.hold()

    def _drag(self, node: SceneNode, local: np.ndarray, phase: str) -> bool:
        """A gizmo dragged in this tab: a validated set of its bound parameters. A refused
        value, and the end of the drag, redraw the scene: the gizmo goes back to the
        parameters' pose."""
        try:
            values = bound_values(node.binds, local, {p.name: p for p in self.spec.params})
            self.host.gui_set(values)
        except ValueError as exc:  # refused: the gizmo snaps back to the parameters
            self.notify("Not applied", str(exc), "red")
            self.host.gui_redraw()
            return False
        if phase == "end":
            self.host.gui_redraw()
        return True

    def frame(self, packed: Frame, flush: bool = False) -> int:
        """Send what moved: one direct websocket message with every entry, or (no
        direct stream, or viser still has messages to deliver first) one viser
        message per entry in one atomic window, labels at a third of the rate.
        Returns the node updates sent. While the tab is backed up nothing goes (and
        nothing is marked sent: the next frame carries what moved)."""
        if self.closed:
            return 0
        self.frames += 1
        stream = self.stream
        if stream is not None and stream.backed_up():
            stream.skipped += 1
            return 0
        if stream is not None and stream.ready():
            n = self.scene.update(packed, labels=True, stream=stream)
        else:
            labels = flush or self.frames % LABEL_EVERY == 0
            with self.client.atomic():
                n = self.scene.update(packed, labels=labels)
            if n and flush:
                self.client.flush()
        self.messages += n
        return n

    def scene_data(self, data: Mapping[str, Any]) -> None:
        """A runtime's dynamic geometry and texts (``Session.scene_data()``)."""
        if self.closed:
            return
        stream = self.stream
        if stream is not None and not stream.backed_up() and stream.ready():
            self.scene.set_data(data, stream)
        else:
            with self.client.atomic():
                self.scene.set_data(data)

    def refresh(self, bundle: Bundle) -> None:
        """Plots, tables, live numbers, status, parameter values, the preset in force.

        The plots, tables, numbers and status go as ONE direct websocket message when
        the tab's stream is ready (`DirectStream.send_gui`: viser's buffer costs about
        as much per message as the message itself), else through viser in one atomic
        window; widget values always through viser."""
        if self.closed:
            return
        updates = self.experiment.updates(bundle)
        updates += self.panel.content_updates(bundle.status)
        stream = self.stream
        if updates and stream is not None and not stream.backed_up() and stream.ready():
            stream.send_gui([(gui_uuid(handle), props) for handle, props in updates])
            updates = []
        with self.client.atomic():
            for handle, props in updates:
                update_gui(handle, props)
            self.panel.sync(bundle.params)
            self.panel.sync_preset(*bundle.preset)

    def notify(self, title: str, body: str, color: str = "blue") -> None:
        if self.closed:
            return
        self.client.add_notification(title, body, color=color, auto_close_seconds=8.0)

    def event(self, event: Mapping[str, Any]) -> None:
        kind = str(event.get("kind", "info"))
        self.notify(f"{EVENT_TITLES.get(kind, kind)} at t = {float(event.get('t', 0.0)):.2f} s",
                    str(event.get("message", "")), EVENT_COLORS.get(kind, "blue"))
