"""One client's nodes of a `SceneLayout`, and their incremental updates.

`SceneView.create` adds every batched group, single node (polyline, point cloud,
camera frustum, gizmo) and label at the poses of a first `Frame`;
`SceneView.update` sends the entries that moved since (one direct websocket
message, or one viser message per entry); `SceneView.set_data` sends the
geometry and texts a runtime computes (``Session.scene_data()``: a TCP trail's
points, a label's text) when they change.

Labels that coincide (`Frame.leaders`) are shown as one: the first carries every
text ("K5, K6, TCP"), the others are hidden; when the arm moves them apart they
are shown one by one again. The labels shown sit alternately above-right and
below-left of their points (`LABEL_ANCHORS`), so two frames close together (a
wrist centre and the flange a few centimetres on) do not print over each other.

A gizmo drag goes to ``drag(node, local pose)`` (the view validates it as a
`Session.set` of the bound parameters); while this tab drags, its gizmo pose is
not overwritten by the stream, and after the drag (or a refused value) it is sent
again, so it snaps to the parameters' pose.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from app.lab.spec import SceneNode
from app.web import posepack
from app.web.compat.viser_queue import set_pose, update_node
from app.web.scene import Frame, SceneLayout, unit_mesh

__all__ = ["LABEL_ANCHORS", "SceneView", "polyline_segments"]

LABEL_ANCHORS = ("bottom-left", "top-right")  # the k-th label shown: text above-right, ...


def polyline_segments(points: Any) -> np.ndarray:
    """(M, 3) points of a polyline -> (max(M - 1, 1), 2, 3) float32 line segments
    (a polyline of fewer than two points is one zero-length segment at its point).

    >>> polyline_segments([[0, 0, 0], [1, 0, 0], [1, 1, 0]]).tolist()
    [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]]
    """
    p = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    p = p[np.isfinite(p).all(axis=1)]
    if len(p) < 2:
        q = p[:1] if len(p) else np.zeros((1, 3), np.float32)
        return np.ascontiguousarray(np.stack([q, q], axis=1))
    return np.ascontiguousarray(np.stack([p[:-1], p[1:]], axis=1))


def _cloud(points: Any) -> np.ndarray:
    p = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    p = p[np.isfinite(p).all(axis=1)]
    return np.ascontiguousarray(p if len(p) else np.zeros((1, 3), np.float32))


class SceneView:
    """The nodes of one layout in one client's scene, and their incremental updates.

    drag: ``drag(node, local, phase)`` for a gizmo moved in this tab (``local`` (4, 4):
          the gizmo's pose in its node's frame; ``phase`` "update" or "end"); returns
          False if the value was refused (then, and after the drag, the caller has the
          tab sent a frame: the gizmo goes back to the parameters' pose).
    """

    def __init__(self, scene, layout: SceneLayout,
                 drag: Callable[[SceneNode, np.ndarray, str], bool] | None = None) -> None:
        self.scene = scene
        self.layout = layout
        self.sent: Frame | None = None
        self.handles: list = []
        self._by_name: dict[str, Any] = {}  # node handles by scene name
        self._drag = drag
        self._labels: list = []  # label handles, in layout.labels order
        self._texts = [text for _, text in layout.labels]
        self._shown: list[tuple[str, bool, str]] = []  # (text, visible, anchor) as sent
        self._data: dict[str, Any] = {}  # scene_data last sent, by node name
        self._dragging: set[int] = set()  # gizmo nodes this tab is dragging
        self._resend: set[int] = set()  # gizmo nodes to send again (drag ended, refused)
        self._parents: np.ndarray | None = None
        self._gizmo_entries = {i: [k for k, (name, _) in enumerate(layout.entries)
                                   if name == layout.single_name(i)] for i in layout.gizmos}
        self._label_entries = set(layout.label_entries.tolist())

    # ------------------------------------------------------------------ create
    def create(self, frame: Frame) -> None:
        """Add every group, single node and label at the poses of ``frame``."""
        lay = self.layout
        for g in lay.groups:
            arr = frame[g.name]
            scales = arr.get("batched_scales", np.asarray(g.scales, dtype=np.float32))
            if g.shape == "axes":
                h = self.scene.add_batched_axes(
                    g.name, arr["batched_wxyzs"], arr["batched_positions"],
                    batched_scales=np.asarray(scales)[:, 0],
                    axes_length=1.0, axes_radius=0.035)
            else:
                vertices, faces = unit_mesh(g.shape)
                h = self.scene.add_batched_meshes_simple(
                    g.name, vertices, faces, arr["batched_wxyzs"], arr["batched_positions"],
                    batched_scales=scales, batched_colors=np.asarray(g.colors, np.uint8),
                    batched_opacities=(np.asarray(g.opacities, np.float32)
                                       if g.translucent else None),
                    lod="off", cast_shadow=not g.translucent, receive_shadow=not g.translucent)
            self.handles.append(h)
            self._by_name[g.name] = h
        for i in lay.singles:
            arr = frame[lay.single_name(i)]
            h = self._single(i, arr["position"], arr["wxyz"])
            self.handles.append(h)
            self._by_name[lay.single_name(i)] = h
        shown = self._label_texts(frame.leaders)
        for (i, _), (text, visible, anchor) in zip(lay.labels, shown, strict=True):
            name = lay.label_name(i)
            h = self.scene.add_label(name, text or " ", position=frame[name]["position"],
                                     font_screen_scale=0.8, visible=visible, anchor=anchor)
            self._labels.append(h)
            self.handles.append(h)
            self._by_name[name] = h
        self._shown = shown
        self._parents = frame.parents
        self.sent = Frame(lay, frame.data.copy(), frame.leaders, frame.parents)

    def _single(self, i: int, position: np.ndarray, wxyz: np.ndarray):
        n = self.layout.nodes[i]
        name = self.layout.single_name(i)
        pose = {"position": tuple(map(float, position)), "wxyz": tuple(map(float, wxyz))}
        size = tuple(float(x) for x in n.size) or (0.1,)
        color = tuple(int(c) for c in n.color)
        if n.kind == "polyline":
            return self.scene.add_line_segments(
                name, polyline_segments(n.points), color, thickness=size[0], **pose)
        if n.kind == "points":
            return self.scene.add_point_cloud(
                name, _cloud(n.points), np.asarray(color, np.uint8), point_size=size[0],
                point_shape="circle", precision="float32", **pose)
        if n.kind == "frustum":
            fov, aspect, depth = (size + (4.0 / 3.0, 0.2))[:3] if len(size) < 3 else size[:3]
            return self.scene.add_camera_frustum(
                name, fov, aspect, scale=depth, color=color, thickness=0.004, **pose)
        # gizmo: translation in the node's x-y plane (2 binds), in space (3), and turns (6)
        h = self.scene.add_transform_controls(
            name, scale=size[0], disable_rotations=len(n.binds) < 6,
            active_axes=(True, True, len(n.binds) != 2), depth_test=False, **pose)
        h.on_update(lambda ev, i=i: self._on_drag(i, ev))
        return h

    # ------------------------------------------------------------------ labels
    def _label_texts(self, leaders: tuple[int, ...] | None) -> list[tuple[str, bool, str]]:
        """(text, visible, anchor) per label: a leader shows every text at its place, the
        labels shown take the anchors in turn."""
        out: list[tuple[str, bool, str]] = []
        turn = 0
        for k in range(len(self._texts)):
            if leaders is not None and leaders[k] != k:
                out.append((self._texts[k], False, LABEL_ANCHORS[0]))
                continue
            texts = [self._texts[j] for j in range(len(self._texts))
                     if (j == k if leaders is None else leaders[j] == k) and self._texts[j]]
            out.append((", ".join(texts), bool(texts), LABEL_ANCHORS[turn % len(LABEL_ANCHORS)]))
            turn += bool(texts)
        return out

    def _relabel(self, leaders: tuple[int, ...] | None) -> None:
        shown = self._label_texts(leaders)
        for h, new, old in zip(self._labels, shown, self._shown, strict=True):
            if new[0] != old[0] and new[0]:
                h.text = new[0]
            if new[1] != old[1]:
                h.visible = new[1]
            if new[2] != old[2]:
                h.anchor = new[2]
        self._shown = shown

    # ------------------------------------------------------------------ gizmos
    def _on_drag(self, i: int, ev: Any) -> None:
        """A gizmo of this tab moved (viser's thread pool): validate it as a set."""
        phase = getattr(ev, "phase", "update")
        if phase == "start":
            self._dragging.add(i)
            return
        if phase == "end":  # the stream may move it again, to the parameters' pose
            self._dragging.discard(i)
            self._resend.add(i)
        parents = self._parents
        target = ev.target
        if self._drag is not None and parents is not None:
            k = self.layout.gizmos.index(i)
            world = np.eye(4)
            w, x, y, z = (float(v) for v in target.wxyz)
            world[:3, :3] = _matrix_of(w, x, y, z)
            world[:3, 3] = np.asarray(target.position, dtype=float)
            local = np.linalg.solve(parents[k], world)
            if not self._drag(self.layout.nodes[i], local, phase):
                self._resend.add(i)

    # ------------------------------------------------------------------ frames
    def update(self, frame: Frame, labels: bool = True, stream: Any = None) -> int:
        """Send each entry that moved; returns the node updates sent (0: none).

        ``labels=False`` leaves the labels where they are this time (they follow at
        a lower rate: one message per label is most of a frame through viser).
        ``stream``: a ready `DirectStream` that carries all of the frame's updates
        as one websocket message; without one each entry goes as one viser message.
        """
        if self._resend and self.sent is not None:  # (a gizmo: rare)
            for i in list(self._resend):
                self._resend.discard(i)
                for k in self._gizmo_entries.get(i, ()):
                    a = self.layout.starts[k]
                    b = self.layout.starts[k + 1] if k + 1 < len(self.layout.starts) \
                        else len(self.sent.data)
                    self.sent.data[a:b] = np.inf  # differs from any pose: sent again
        if frame.parents is not None:
            self._parents = frame.parents
        if labels and self._labels and self.sent is not None \
                and frame.leaders != self.sent.leaders:
            self._relabel(frame.leaders)
        moved = frame.moved(self.sent)
        if not moved:
            return 0
        lay = self.layout
        picks = moved if labels else [k for k in moved if k not in self._label_entries]
        if self._dragging:
            held = {k for i in self._dragging for k in self._gizmo_entries.get(i, ())}
            picks = [k for k in picks if k not in held]
        if not picks:
            return 0
        # what the tab has once these go: the picked entries new, the rest as they were
        sent_data = (posepack.merge(self.sent.data, frame.data, lay.starts,
                                    np.asarray(picks, dtype=np.int64))
                     if self.sent is not None else frame.data.copy())
        if stream is not None:
            stream.send(frame, picks)
        else:
            for k in picks:
                name, props = lay.entries[k]
                if lay.kinds[k] == "update":
                    # all the node's arrays in one message, each its own copy (the wire
                    # owns it)
                    update_node(self.scene, self._by_name[name], {
                        p: frame.data[a:b].reshape(shape).copy() for p, a, b, shape in props})
                else:
                    _, a, b, _ = props[0]
                    set_pose(self.scene, self._by_name[name], lay.kinds[k],
                             frame.data[a:b].copy())
        leaders = frame.leaders if labels or self.sent is None else self.sent.leaders
        self.sent = Frame(lay, sent_data, leaders, frame.parents)
        return len(picks)

    # ------------------------------------------------------------- scene data
    def set_data(self, data: Mapping[str, Any], stream: Any = None) -> int:
        """Send the dynamic geometry and texts of ``data`` (`Session.scene_data`) that
        changed since last sent; returns the nodes updated."""
        lay = self.layout
        updates: list[tuple[str, dict[str, Any]]] = []
        relabel = False
        label_of = {i: k for k, (i, _) in enumerate(lay.labels)}
        for i in lay.dynamic:
            n = lay.nodes[i]
            value = data.get(n.name)
            if value is None:
                continue
            if n.kind == "label":
                text = str(value)
                if self._texts[label_of[i]] != text:
                    self._texts[label_of[i]] = text
                    relabel = True
                continue
            old = self._data.get(n.name)
            new = np.asarray(value, dtype=np.float32)
            if old is not None and old.shape == new.shape and np.array_equal(old, new,
                                                                             equal_nan=True):
                continue
            self._data[n.name] = new
            points = polyline_segments(new) if n.kind == "polyline" else _cloud(new)
            updates.append((lay.single_name(i), {"points": points}))
        if relabel:
            self._relabel(self.sent.leaders if self.sent is not None else None)
        if updates:
            if stream is not None:
                stream.send_scene(updates)
            else:
                for name, props in updates:
                    update_node(self.scene, self._by_name[name], props)
        return len(updates) + int(relabel)

    def remove(self) -> None:
        for h in self.handles:
            try:
                h.remove()
            except Exception:  # the client may already be gone
                pass
        self.handles.clear()
        self._by_name.clear()
        self._labels.clear()
        self.sent = None


def _matrix_of(w: float, x: float, y: float, z: float) -> np.ndarray:
    """(3, 3) rotation of a quaternion (w, x, y, z) (normalised first)."""
    s = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
    w, x, y, z = w / s, x / s, y / s, z / s
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
