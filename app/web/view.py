"""One browser tab's view of a hosted session: theme, camera, panel, scene, plots.

A `LabView` is built when viser reports the tab connected and lives as long
as its websocket. The worker's real-time loop feeds it: `frame` with the
packed poses (sent only where they moved), `refresh` with plots, numbers,
status and parameter values at plot rate, `notify` for session events.
Every call tolerates a tab that has just gone away.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.lab.spec import LabSpec
from app.web.fastpath import update_gui
from app.web.panel import Panel, PanelHost
from app.web.plots import time_plots, uplot_config
from app.web.scene import Frame, SceneLayout, SceneView

__all__ = ["LabView"]

EVENT_COLORS = {"diverged": "red", "singular": "yellow", "info": "blue"}
EVENT_TITLES = {"diverged": "Simulation stopped", "singular": "Singularity", "info": "Note"}
LABEL_EVERY = 3  # frame labels follow every 3rd pose frame (10 Hz at 30 Hz), or at once on change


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
        gui.main_panel.dock_right()
        gui.set_panel_label(spec.title)
        # viser's default image-based light washes colours out to pastel (and a ghost to
        # white on white): a dimmer environment keeps the links' colours readable
        client.scene.configure_environment_map("warehouse", environment_intensity=0.45)
        client.scene.add_grid("/floor", width=4.0, height=4.0, cell_size=0.1,
                              section_size=0.5, plane="xy")
        self.scene = SceneView(client.scene, layout)
        with client.atomic():
            self.scene.create(packed)
        self.frame_camera(extent)
        self.panel = Panel(gui, spec, params, host, self.notify,
                           csv_url=f"/api/sessions/{sid}/history.csv")
        self.plots = []
        if self.panel.plot_folder is not None:
            with self.panel.plot_folder:
                for p in time_plots(spec.plots):
                    # Never an empty x column: viser's chart keeps its x zoom relative to the
                    # data span, and the span of no data (inf - inf) would stick as NaN.
                    blank = (np.array([0.0, 1.0]),) + tuple(
                        np.full(2, np.nan) for _ in p.series)
                    self.plots.append(gui.add_uplot(blank, **uplot_config(p)))
        if stream is not None:
            stream.hold()  # no direct frame before the nodes it moves exist

    def frame_camera(self, extent: tuple[np.ndarray, float]) -> None:
        """Look at the robot from the front-right, far enough to see its reach."""
        centre, radius = extent
        direction = np.array([1.0, -1.3, 0.8])
        direction /= np.linalg.norm(direction)
        camera = self.client.camera
        with self.client.atomic():  # position first: it drags look_at along (viser 1.1.1)
            camera.up_direction = (0.0, 0.0, 1.0)
            camera.position = tuple(centre + 2.4 * radius * direction)
            camera.look_at = tuple(centre)

    def rebuild(self, layout: SceneLayout, packed: Frame) -> None:
        """A new scene_nodes() version (robot or DH table changed): swap the nodes."""
        if self.closed:
            return
        with self.client.atomic():
            self.scene.remove()
            self.scene = SceneView(self.client.scene, layout)
            self.scene.create(packed)
        if self.stream is not None:
            self.stream.hold()

    def frame(self, packed: Frame, flush: bool = False) -> int:
        """Send what moved: one direct websocket message with every group and label,
        or (no direct stream, or viser still has messages to deliver first) one viser
        message per group in one atomic window, labels at a third of the rate.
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

    def refresh(self, plot_data: Sequence[tuple[np.ndarray, ...]] | None, numbers: str,
                params: Mapping[str, Any], status: tuple[float, bool, bool, float]) -> None:
        """Plot data (one tuple per spec plot), live numbers, status, parameter values.

        The plots, numbers and status go as ONE direct websocket message when the tab's
        stream is ready (`DirectStream.send_gui`: viser's buffer costs about as much per
        message as the message itself, and a refresh is seven of them), else through
        viser in one atomic window; widget values always through viser."""
        if self.closed:
            return
        updates = [] if plot_data is None else [
            (handle, {"data": data}) for handle, data in zip(self.plots, plot_data, strict=False)]
        updates += self.panel.content_updates(numbers, status)
        stream = self.stream
        if updates and stream is not None and not stream.backed_up() and stream.ready():
            stream.send_gui([(handle._impl.uuid, props) for handle, props in updates])
            updates = []
        with self.client.atomic():
            for handle, props in updates:
                update_gui(handle, props)
            self.panel.sync(params)

    def notify(self, title: str, body: str, color: str = "blue") -> None:
        if self.closed:
            return
        self.client.add_notification(title, body, color=color, auto_close_seconds=8.0)

    def event(self, event: Mapping[str, Any]) -> None:
        kind = str(event.get("kind", "info"))
        self.notify(f"{EVENT_TITLES.get(kind, kind)} at t = {float(event.get('t', 0.0)):.2f} s",
                    str(event.get("message", "")), EVENT_COLORS.get(kind, "blue"))
