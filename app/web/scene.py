"""A lab's 3D scene as a few batched viser nodes, updated with one message each.

`SceneLayout` turns the static `SceneNode` list of a session (``scene_nodes()``)
into instanced geometry groups: every capsule is a cylinder instance plus two
sphere caps, spheres and ellipsoids are sphere instances, boxes are cube
instances, frames are one batched-axes node. Opaque and translucent (ghost)
parts go in separate groups so depth sorting only touches the ghosts.
`SceneLayout.pack` maps the per-frame world poses (``scene_pose_array()``) to the
arrays each group needs; `SceneView` sends a group's arrays only when they
moved, as ONE ``SceneNodeUpdateMessage`` per group (viser's property setters
would send one message per property).

Viser's world is z up in metres, as the lab's poses are.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from app.lab.spec import SceneNode
from app.robots.visuals import mesh_path
from app.web import posepack
from app.web.fastpath import update_scene_node

__all__ = ["Frame", "Group", "SceneLayout", "SceneView", "wxyz_from_R"]

ROOT = "/lab"
#: scene kinds that are not instanced geometry (`app.lab.spec.SceneKind`): this layout
#: leaves them out
UNBATCHED = ("polyline", "points", "plane", "frustum", "label", "arrow", "gizmo")
_MOVE_TOL = 1e-7  # [m] / [-]: smaller changes are not worth a message


def wxyz_from_R(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z), w >= 0, of rotation matrices R (N, 3, 3) -> (N, 4).

    Shepperd's method (`app.web.posepack.wxyz`): the largest of 4w^2, 4x^2, 4y^2,
    4z^2 is the pivot, so no division is by a small number (exact at 180 degrees).

    >>> R = np.array([[[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]])  # Rot(z, 90 deg)
    >>> np.round(wxyz_from_R(R), 6).tolist()
    [[0.707107, 0.0, 0.0, 0.707107]]
    """
    return posepack.wxyz(np.asarray(R, dtype=float).reshape(-1, 3, 3))


def _axes_and_scale(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split ellipsoid blocks M = R diag(s) (N, 3, 3) into R (N, 3, 3) and s (N, 3).

    A collapsed semi-axis (s = 0, a singular Jacobian) keeps a valid R: that
    column is rebuilt as the cross product of the other two. Left-handed axes
    (an SVD's U may have det -1) get their first column negated: the
    ellipsoid is the same, and only a proper rotation has a quaternion.
    """
    s = np.linalg.norm(M, axis=1)  # column norms (N, 3)
    R = M / np.where(s > 1e-12, s, 1.0)[:, None, :]
    for k in range(3):
        bad = s[:, k] <= 1e-12
        if np.any(bad):
            i, j = (k + 1) % 3, (k + 2) % 3
            a, b = R[bad][:, :, i], R[bad][:, :, j]
            c = np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                          a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                          a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)
            norm = np.linalg.norm(c, axis=1, keepdims=True)
            c = np.where(norm > 1e-12, c / np.where(norm > 0, norm, 1.0), np.eye(3)[k])
            Rb = R[bad]
            Rb[:, :, k] = c
            R[bad] = Rb
    left = np.linalg.det(R) < 0.0
    if np.any(left):
        R[left, :, 0] *= -1.0
    return R, np.maximum(s, 1e-4)


def _unit_meshes() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    cyl = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=20)
    cyl.apply_translation((0.0, 0.0, 0.5))  # along +z from 0 to 1, as a capsule's axis
    sph = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    return {k: (np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.uint32))
            for k, m in (("cylinder", cyl), ("sphere", sph), ("cube", box))}


_MESHES: dict[str, tuple[np.ndarray, np.ndarray]] = {}


def unit_mesh(shape: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and faces (F, 3) of the unit cylinder, sphere or cube, or of a
    mesh part's file (``mesh:<path under assets/>``, `app.robots.visuals`), loaded once."""
    if not _MESHES:
        _MESHES.update(_unit_meshes())
    if shape not in _MESHES and shape.startswith("mesh:"):
        m = trimesh.load(mesh_path(shape[5:]), force="mesh")
        _MESHES[shape] = (np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.uint32))
    return _MESHES[shape]


@dataclass
class Group:
    """One instanced geometry node: which scene nodes feed it and how.

    shape:  "cylinder", "sphere" or "cube" (unit mesh), "mesh:<file>" (a mesh part) or
            "axes" (frames).
    nodes:  index of the feeding SceneNode per instance (N,).
    role:   per instance, how its pose is derived: "body" (the node's pose),
            "cap0"/"cap1" (capsule end spheres), "ellipsoid".
    scales: (N, 3) static per-axis scales (ellipsoids rescale each frame).
    colors: (N, 3) uint8; opacities (N,) or None for opaque groups.
    """

    name: str
    shape: str
    nodes: list[int] = field(default_factory=list)
    role: list[str] = field(default_factory=list)
    scales: list[tuple[float, float, float]] = field(default_factory=list)
    colors: list[tuple[int, int, int]] = field(default_factory=list)
    opacities: list[float] = field(default_factory=list)
    translucent: bool = False

    @property
    def dynamic_scale(self) -> bool:
        return "ellipsoid" in self.role


class SceneLayout:
    """The groups for one ``scene_nodes()`` version, and the pose -> array packing.

    >>> nodes = [SceneNode("K0", "frame", (0.2,), label="K_0"),
    ...          SceneNode("link1", "capsule", (0.5, 0.05), (200, 100, 50))]
    >>> lay = SceneLayout(3, nodes)
    >>> sorted(g.name for g in lay.groups)
    ['/lab/v3/frames', '/lab/v3/solid_cylinder', '/lab/v3/solid_sphere']
    >>> T = np.eye(4); T[:3, 3] = (1.0, 0.0, 0.0)
    >>> frame = lay.pack({"K0": np.eye(4), "link1": T})
    >>> frame["/lab/v3/solid_sphere"]["batched_positions"].tolist()  # both caps
    [[1.0, 0.0, 0.0], [1.0, 0.0, 0.5]]
    """

    def __init__(self, version: int, nodes: Sequence[SceneNode]) -> None:
        self.version = version
        self.nodes = list(nodes)
        self.names = [n.name for n in self.nodes]
        self.prefix = f"{ROOT}/v{version}"
        groups: dict[str, Group] = {}

        def group(shape: str, translucent: bool) -> Group:
            tag = shape if not shape.startswith("mesh:") else \
                "mesh_" + shape[5:].removesuffix(".glb").replace("/", "_")
            key = f"{self.prefix}/{'ghost' if translucent else 'solid'}_{tag}"
            if shape == "axes":
                key = f"{self.prefix}/frames"
            if key not in groups:
                groups[key] = Group(key, shape, translucent=translucent)
            return groups[key]

        self.labels: list[tuple[int, str]] = []
        for i, n in enumerate(self.nodes):
            ghost = n.opacity < 1.0
            size = tuple(float(x) for x in n.size) or (0.1,)

            def add(g: Group, role: str, scale: tuple[float, float, float],
                    i: int = i, n: SceneNode = n) -> None:
                g.nodes.append(i)
                g.role.append(role)
                g.scales.append(scale)
                g.colors.append(tuple(int(c) for c in n.color))
                g.opacities.append(float(n.opacity))

            if n.kind == "frame":
                add(group("axes", False), "body", (size[0],) * 3)
            elif n.kind == "capsule":
                length, radius = size[0], size[1] if len(size) > 1 else 0.05
                add(group("cylinder", ghost), "body", (radius, radius, length))
                add(group("sphere", ghost), "cap0", (radius,) * 3)
                add(group("sphere", ghost), "cap1", (radius,) * 3)
            elif n.kind == "sphere":
                add(group("sphere", ghost), "body", (size[0],) * 3)
            elif n.kind == "box":
                ext = (size * 3)[:3] if len(size) < 3 else size[:3]
                add(group("cube", ghost), "body", tuple(ext))
            elif n.kind == "mesh":  # one group per mesh file: ghosts share it, batched
                add(group(f"mesh:{n.mesh}", ghost), "body", (size[0],) * 3)
            elif n.kind == "ellipsoid":
                add(group("sphere", True if n.opacity < 1.0 else ghost), "ellipsoid", (1.0,) * 3)
            elif n.kind in UNBATCHED:
                pass  # one viser node each, not an instanced group (not drawn here yet)
            else:
                raise ValueError(f"scene node {n.name!r}: unknown kind {n.kind!r}")
            if n.label:
                self.labels.append((i, n.label))
        self.groups = list(groups.values())
        self._idx = {g.name: np.asarray(g.nodes, dtype=int) for g in self.groups}
        self._caps = {g.name: np.asarray(
            [0.0 if r != "cap1" else self.nodes[k].size[0]
             for k, r in zip(g.nodes, g.role, strict=True)]) for g in self.groups}
        self._last = np.tile(np.eye(4), (len(self.nodes), 1, 1))
        self.entries = self._entries()
        self.starts = np.asarray([props[0][1] for _, props in self.entries], dtype=np.intp)
        self._plan()

    def stack(self, poses: Mapping[str, np.ndarray] | np.ndarray) -> np.ndarray:
        """World poses (N, 4, 4) in node order.

        ``poses``: by name (a node missing keeps its last pose) or already an
        (N, 4, 4) array in node order (``Session.scene_pose_array``).
        """
        if isinstance(poses, np.ndarray):
            if poses.shape != self._last.shape:
                raise ValueError(f"expected poses {self._last.shape}, got {poses.shape}")
            return poses
        out = self._last
        for i, name in enumerate(self.names):
            T = poses.get(name)
            if T is not None:
                out[i] = T
        return out

    def _plan(self) -> None:
        """Index arrays that turn (N, 4, 4) poses into a `Frame`'s data in one gather.

        Instances of the fixed-scale groups, in group order: node, cap offset
        along the node's z [m]; the data vector is then
        (positions (M, 3), quaternions (M, 4), labels (L, 3)) flattened and
        gathered into the `entries` order. Groups with per-frame scales
        (ellipsoids) are packed on their own (`_pack_dynamic`).
        """
        nodes: list[int] = []
        caps: list[float] = []
        first: dict[str, int] = {}  # a fixed-scale group's first instance
        for g in self.groups:
            if not g.dynamic_scale:
                first[g.name] = len(nodes)
                nodes += list(self._idx[g.name])
                caps += list(self._caps[g.name])
        m = len(nodes)
        self._inst = np.asarray(nodes, dtype=np.intp)
        self._inst_cap = np.asarray(caps, dtype=float)
        self._label_nodes = np.asarray([i for i, _ in self.labels], dtype=np.intp)
        gather = np.zeros(sum(b - a for _, props in self.entries for _, a, b, _ in props),
                          dtype=np.intp)
        n_groups = len(self.groups)
        self._dynamic = []
        for k, (_, props) in enumerate(self.entries):
            g = self.groups[k] if k < n_groups else None
            if g is not None and g.dynamic_scale:
                self._dynamic.append((g, props))
                continue
            for prop, a, b, _ in props:
                if g is None:  # label k - n_groups: after the instances' arrays
                    gather[a:b] = 7 * m + 3 * (k - n_groups) + np.arange(3)
                elif prop == "batched_positions":
                    gather[a:b] = 3 * first[g.name] + np.arange(b - a)
                else:  # batched_wxyzs
                    gather[a:b] = 3 * m + 4 * first[g.name] + np.arange(b - a)
        self._gather = gather

    def pack(self, poses: Mapping[str, np.ndarray] | np.ndarray) -> Frame:
        """This frame's arrays for every group (and label), as one flat float32 `Frame`.

        ``poses``: (N, 4, 4) in node order, or a mapping by name (see `stack`).
        """
        T = np.ascontiguousarray(self.stack(poses), dtype=float)
        # positions (capsule caps along z), quaternions, labels lifted 2 cm: one call
        data = posepack.pack(T, self._inst, self._inst_cap, self._label_nodes, 0.02,
                             self._gather)
        for g, props in self._dynamic:
            self._pack_dynamic(g, props, T, data)
        return Frame(self, data)

    def _pack_dynamic(self, g: Group, props: list, T: np.ndarray, data: np.ndarray) -> None:
        """Positions, rotations and per-axis scales of a group with ellipsoids, into data."""
        idx = self._idx[g.name]
        p = T[idx, :3, 3] + T[idx, :3, 2] * self._caps[g.name][:, None]
        R, s = _axes_and_scale(T[idx, :3, :3].copy())
        scales = np.asarray(g.scales, dtype=float)
        ell = np.asarray([r == "ellipsoid" for r in g.role])
        scales[ell] = s[ell]
        for (_, a, b, _), arr in zip(props, (p, wxyz_from_R(R), scales), strict=True):
            data[a:b] = arr.ravel()

    def _entries(self) -> list[tuple[str, list[tuple[str, int, int, tuple[int, ...]]]]]:
        """(node name, [(prop, start, stop, shape)]) in the order `pack` concatenates."""
        out, k = [], 0

        def take(prop: str, shape: tuple[int, ...]) -> tuple[str, int, int, tuple[int, ...]]:
            nonlocal k
            n = int(np.prod(shape))
            k += n
            return prop, k - n, k, shape

        for g in self.groups:
            n = len(g.nodes)
            props = [take("batched_positions", (n, 3)), take("batched_wxyzs", (n, 4))]
            if g.dynamic_scale:
                props.append(take("batched_scales", (n, 3)))
            out.append((g.name, props))
        for i, _ in self.labels:
            out.append((f"{self.prefix}/label_{i}", [take("position", (3,))]))
        return out

    def extent(self, poses: Mapping[str, np.ndarray] | np.ndarray) -> tuple[np.ndarray, float]:
        """Centre (3,) and radius [m] of the scene's node origins, for framing the camera.

        Non-finite poses (a diverged simulation) are left out; with none left the
        camera frames a 1 m sphere about the origin.
        """
        T = self.stack(poses)
        pts = T[:, :3, 3]
        pts = pts[np.isfinite(pts).all(axis=1)]
        if not len(pts):
            return np.zeros(3), 1.0
        centre = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
        radius = float(np.max(np.linalg.norm(pts - centre, axis=1))) + 0.25
        return centre, max(radius, 0.4)


class Frame:
    """One frame of a layout: all group arrays in one flat float32 vector ``data``.

    ``frame[name]`` gives a node's {prop: array} (views into ``data``);
    `moved` compares two frames group by group in one vectorised pass.
    """

    def __init__(self, layout: SceneLayout, data: np.ndarray) -> None:
        self.layout = layout
        self.data = data

    def __getitem__(self, name: str) -> dict[str, np.ndarray]:
        for entry, props in self.layout.entries:
            if entry == name:
                return {p: self.data[a:b].reshape(shape) for p, a, b, shape in props}
        raise KeyError(name)

    def keys(self) -> list[str]:
        return [name for name, _ in self.layout.entries]

    def moved(self, last: Frame | None, tol: float = _MOVE_TOL) -> list[int]:
        """Indices of the entries that moved by more than ``tol`` since ``last``."""
        n = len(self.layout.entries)
        if last is None or last.layout is not self.layout or not n:
            return list(range(n))
        return posepack.moved(self.data, last.data, self.layout.starts, tol).tolist()


class SceneView:
    """The nodes of one layout in one client's scene, and their incremental updates."""

    def __init__(self, scene, layout: SceneLayout) -> None:
        self.scene = scene
        self.layout = layout
        self.sent: Frame | None = None
        self.handles: list = []

    def create(self, frame: Frame) -> None:
        """Add every group (and label) at the poses of ``frame``."""
        for g in self.layout.groups:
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
        for i, text in self.layout.labels:
            name = f"{self.layout.prefix}/label_{i}"
            h = self.scene.add_label(name, text, position=frame[name]["position"],
                                     font_screen_scale=0.8)
            self.handles.append(h)
        self.sent = Frame(self.layout, frame.data.copy())

    def update(self, frame: Frame, labels: bool = True, stream: Any = None) -> int:
        """Send each group whose arrays moved; returns the node updates sent (0: none).

        ``labels=False`` leaves the frame labels where they are this time (they
        follow at a lower rate: one message per label is most of a frame).
        ``stream``: a ready `DirectStream` that carries all of the frame's node
        updates as one websocket message; without one each group goes as one
        viser message.
        """
        moved = frame.moved(self.sent)
        if not moved:
            return 0
        entries = self.layout.entries
        n_groups = len(self.layout.groups)
        picks = moved if labels else [k for k in moved if k < n_groups]
        # what the tab has once these go: the picked entries new, the rest as they were
        sent_data = (posepack.merge(self.sent.data, frame.data, self.layout.starts,
                                    np.asarray(picks, dtype=np.int64))
                     if self.sent is not None else frame.data.copy())
        if stream is not None:
            stream.send(frame, picks)
        else:
            for k in picks:
                name, props = entries[k]
                # all the node's arrays in one message, each its own copy (the wire owns it)
                update_scene_node(self.scene, name, {p: frame.data[a:b].reshape(shape).copy()
                                                     for p, a, b, shape in props})
        self.sent = Frame(self.layout, sent_data)
        return len(picks)

    def remove(self) -> None:
        for h in self.handles:
            try:
                h.remove()
            except Exception:  # the client may already be gone
                pass
        self.handles.clear()
        self.sent = None
