"""A lab's 3D scene as a few batched viser nodes, updated with one message each.

`SceneLayout` turns the static `SceneNode` list of a session (``scene_nodes()``)
into instanced geometry groups: every capsule is a cylinder instance plus two
sphere caps, spheres and ellipsoids are sphere instances, boxes and planes are
cube instances, arrows a cylinder shaft (or dashes) and a cone head, frames one
batched-axes node. Opaque and translucent (ghost) parts go in separate groups
so depth sorting only touches the ghosts; any number of ghost arms share them.
Polylines, point clouds, camera frustums and gizmos are single viser nodes,
labels too (a frame's label and a ``label`` node). `SceneLayout.pack` maps the
per-frame world poses (``scene_pose_array()``) to one flat float32 vector of what
each node needs (`Frame`), in *entries*: a group's arrays (one
``SceneNodeUpdateMessage``), a single node's or label's position
(``SetPositionMessage``: viser moves a node only through it; a position in a
props update is ignored by its client) and orientation (``SetOrientationMessage``).
`app.web.sceneview.SceneView` sends an entry only when it moved.

Labels whose origins coincide (K5 and K6 at a wrist centre, the TCP on K6) are
shown as one ("K5, K6, TCP"): `Frame.leaders` says which label leads each.

Viser's world is z up in metres, as the lab's poses are.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import trimesh

from app.lab.spec import SceneNode
from app.robots.visuals import mesh_path
from app.web import posepack

__all__ = ["ARROW_DASHES", "Frame", "GHOST_MIN_OPACITY", "Group", "HIGHLIGHT_OPACITY",
           "LABEL_MERGE_M", "SINGLE_KINDS", "SceneLayout", "arrow_parts", "unit_mesh"]

ROOT = "/lab"
_MOVE_TOL = 1e-7  # [m] / [-]: smaller changes are not worth a message
LABEL_LIFT_M = 0.02  # labels sit this far above their origin
LABEL_MERGE_M = 0.01  # labels closer than this [m] (in every coordinate) are shown as one
GHOST_MIN_OPACITY = 0.45  # a ghost fainter than this vanishes against the white page
HIGHLIGHT_OPACITY = 0.75  # a ghost with style "highlight" (the one in use)
ARROW_DASHES = 4  # a dashed arrow's shaft is this many dashes
PLANE_THICKNESS_M = 0.004
SINGLE_KINDS = ("polyline", "points", "frustum", "gizmo")  # one viser node each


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


def arrow_parts(length: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(head length, shaft length) [m] of arrows of ``length`` and shaft ``radius`` (N,).

    The head is 5 shaft radii long, but at most 40 % of a short arrow.

    >>> [a.tolist() for a in arrow_parts(np.array([1.0, 0.05]), np.array([0.01, 0.01]))]
    [[0.05, 0.02], [0.95, 0.03]]
    """
    head = np.minimum(5.0 * radius, 0.4 * length)
    return head, length - head


def _unit_meshes() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    cyl = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=20)
    cyl.apply_translation((0.0, 0.0, 0.5))  # along +z from 0 to 1, as a capsule's axis
    sph = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    cone = trimesh.creation.cone(radius=1.0, height=1.0, sections=20)  # base z = 0, tip z = 1
    return {k: (np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.uint32))
            for k, m in (("cylinder", cyl), ("sphere", sph), ("cube", box), ("cone", cone))}


_MESHES: dict[str, tuple[np.ndarray, np.ndarray]] = {}


def unit_mesh(shape: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and faces (F, 3) of the unit cylinder, sphere, cube or cone, or of
    a mesh part's file (``mesh:<path under assets/>``, `app.robots.visuals`), loaded once."""
    if not _MESHES:
        _MESHES.update(_unit_meshes())
    if shape not in _MESHES and shape.startswith("mesh:"):
        m = trimesh.load(mesh_path(shape[5:]), force="mesh")
        _MESHES[shape] = (np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.uint32))
    return _MESHES[shape]


@dataclass
class Group:
    """One instanced geometry node: which scene nodes feed it and how.

    shape:  "cylinder", "sphere", "cube", "cone" (unit mesh), "mesh:<file>" (a mesh
            part) or "axes" (frames).
    nodes:  index of the feeding SceneNode per instance (N,).
    role:   per instance, how its pose is derived: "body" (the node's pose),
            "cap0"/"cap1" (capsule end spheres), "ellipsoid", "shaft", "head",
            "dash<j>" (arrows: scaled by the pose's z column each frame).
    scales: (N, 3) static per-axis scales (ellipsoids and arrows rescale each frame).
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
    dynamic_scale: bool = False


def _opacity(n: SceneNode) -> float:
    if n.opacity >= 1.0:
        return 1.0
    floor = HIGHLIGHT_OPACITY if n.style == "highlight" else GHOST_MIN_OPACITY
    return max(float(n.opacity), floor)


class SceneLayout:
    """The groups, single nodes and labels of one ``scene_nodes()`` version, and the
    pose -> array packing.

    >>> nodes = [SceneNode("K0", "frame", (0.2,), label="K_0"),
    ...          SceneNode("link1", "capsule", (0.5, 0.05), (200, 100, 50))]
    >>> lay = SceneLayout(3, nodes)
    >>> sorted(g.name for g in lay.groups)
    ['/lab/v3/frames', '/lab/v3/solid_cylinder', '/lab/v3/solid_sphere']
    >>> T = np.eye(4); T[:3, 3] = (1.0, 0.0, 0.0)
    >>> frame = lay.pack({"K0": np.eye(4), "link1": T})
    >>> frame["/lab/v3/solid_sphere"]["batched_positions"].tolist()  # both caps
    [[1.0, 0.0, 0.0], [1.0, 0.0, 0.5]]
    >>> lay.kinds[-1], frame["/lab/v3/label_0"]["position"].tolist()  # K_0, lifted 2 cm
    ('position', [0.0, 0.0, 0.019999999552965164])
    """

    def __init__(self, version: int, nodes: Sequence[SceneNode]) -> None:
        self.version = version
        self.nodes = list(nodes)
        self.names = [n.name for n in self.nodes]
        self.prefix = f"{ROOT}/v{version}"
        groups: dict[str, Group] = {}

        def group(shape: str, translucent: bool, kind: str = "") -> Group:
            tag = shape if not shape.startswith("mesh:") else \
                "mesh_" + shape[5:].removesuffix(".glb").replace("/", "_")
            key = f"{self.prefix}/{'ghost' if translucent else 'solid'}_{kind}{tag}"
            if shape == "axes":
                key = f"{self.prefix}/frames"
            if key not in groups:
                groups[key] = Group(key, shape, translucent=translucent,
                                    dynamic_scale=kind in ("arrow_", "ellipsoid_"))
            return groups[key]

        #: (node index, text) per label: a frame's or a label node's (text "" until the
        #: runtime's scene_data gives one)
        self.labels: list[tuple[int, str]] = []
        self.singles: list[int] = []  # node indices of the SINGLE_KINDS
        self.gizmos: list[int] = []
        self.dynamic: list[int] = []  # nodes whose geometry or text is scene_data
        for i, n in enumerate(self.nodes):
            op = _opacity(n)
            ghost = op < 1.0
            size = tuple(float(x) for x in n.size) or (0.1,)

            def add(g: Group, role: str, scale: tuple[float, float, float],
                    i: int = i, n: SceneNode = n, op: float = op) -> None:
                g.nodes.append(i)
                g.role.append(role)
                g.scales.append(scale)
                g.colors.append(tuple(int(c) for c in n.color))
                g.opacities.append(op)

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
            elif n.kind == "plane":
                w, h = (size * 2)[:2] if len(size) < 2 else size[:2]
                add(group("cube", ghost), "body", (w, h, PLANE_THICKNESS_M))
            elif n.kind == "mesh":  # one group per mesh file: ghosts share it, batched
                add(group(f"mesh:{n.mesh}", ghost), "body", (size[0],) * 3)
            elif n.kind == "ellipsoid":
                add(group("sphere", ghost, "ellipsoid_"), "ellipsoid", (1.0,) * 3)
            elif n.kind == "arrow":
                r = size[0]
                shafts = [f"dash{j}" for j in range(ARROW_DASHES)] if n.style == "dashed" \
                    else ["shaft"]
                for role in shafts:
                    add(group("cylinder", ghost, "arrow_"), role, (r, r, 1.0))
                add(group("cone", ghost, "arrow_"), "head", (2.2 * r, 2.2 * r, 1.0))
            elif n.kind in SINGLE_KINDS:
                self.singles.append(i)
                if n.kind == "gizmo":
                    self.gizmos.append(i)
            elif n.kind == "label":
                pass
            else:
                raise ValueError(f"scene node {n.name!r}: unknown kind {n.kind!r}")
            if n.label or n.kind == "label":
                self.labels.append((i, n.label))
            if n.dynamic:
                self.dynamic.append(i)
        self.groups = list(groups.values())
        self._idx = {g.name: np.asarray(g.nodes, dtype=int) for g in self.groups}
        self._caps = {g.name: np.asarray(
            [0.0 if r != "cap1" else self.nodes[k].size[0]
             for k, r in zip(g.nodes, g.role, strict=True)]) for g in self.groups}
        self._last = np.tile(np.eye(4), (len(self.nodes), 1, 1))
        self.entries, self.kinds = self._entries()
        self.starts = np.asarray([props[0][1] for _, props in self.entries], dtype=np.intp)
        self.label_entries = np.asarray([k for k, (name, _) in enumerate(self.entries)
                                         if "/label_" in name], dtype=np.intp)
        self._plan()

    def single_name(self, i: int) -> str:
        return f"{self.prefix}/{self.nodes[i].kind}_{i}"

    def label_name(self, i: int) -> str:
        return f"{self.prefix}/label_{i}"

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

        Instances of the fixed-scale groups, then the single nodes, in that order:
        node, cap offset along the node's z [m]; the data vector is then
        (positions (M, 3), quaternions (M, 4), labels (L, 3)) flattened and
        gathered into the `entries` order. Groups with per-frame scales
        (ellipsoids, arrows) are packed on their own (`_pack_dynamic`).
        """
        nodes: list[int] = []
        caps: list[float] = []
        first: dict[str, int] = {}  # a fixed-scale group's first instance
        for g in self.groups:
            if not g.dynamic_scale:
                first[g.name] = len(nodes)
                nodes += list(self._idx[g.name])
                caps += list(self._caps[g.name])
        for i in self.singles:
            first[self.single_name(i)] = len(nodes)
            nodes.append(i)
            caps.append(0.0)
        m = len(nodes)
        self._inst = np.asarray(nodes, dtype=np.intp)
        self._inst_cap = np.asarray(caps, dtype=float)
        self._label_nodes = np.asarray([i for i, _ in self.labels], dtype=np.intp)
        gather = np.zeros(sum(b - a for _, props in self.entries for _, a, b, _ in props),
                          dtype=np.intp)
        by_group = {g.name: g for g in self.groups}
        self._dynamic = []
        label = 0
        for name, props in self.entries:
            g = by_group.get(name)
            if g is not None and g.dynamic_scale:
                self._dynamic.append((g, props))
                continue
            for prop, a, b, _ in props:
                if "/label_" in name:  # after the instances' arrays
                    gather[a:b] = 7 * m + 3 * label + np.arange(3)
                    label += 1
                elif prop in ("batched_positions", "position"):
                    gather[a:b] = 3 * first[name] + np.arange(b - a)
                else:  # batched_wxyzs / wxyz
                    gather[a:b] = 3 * m + 4 * first[name] + np.arange(b - a)
        self._gather = gather

    def pack(self, poses: Mapping[str, np.ndarray] | np.ndarray,
             local: Mapping[int, np.ndarray] | None = None) -> Frame:
        """This frame's arrays for every entry, as one flat float32 `Frame`.

        ``poses``: (N, 4, 4) in node order, or a mapping by name (see `stack`).
        ``local``: per gizmo node (index), the pose of its bound values in its node's
        frame (`app.web.gizmo.bound_pose`): the gizmo is drawn at pose @ local.
        """
        T = np.ascontiguousarray(self.stack(poses), dtype=float)
        parents = None
        if self.gizmos:
            parents = T[self.gizmos].copy()
            if local:
                T = T.copy()
                for i, L in local.items():
                    T[i] = T[i] @ L
        # positions (capsule caps along z), quaternions, labels lifted 2 cm (and which
        # labels coincide): one call
        leaders = None
        if len(self._label_nodes) > 1:
            data, lead = posepack.pack_leaders(T, self._inst, self._inst_cap,
                                               self._label_nodes, LABEL_LIFT_M, self._gather,
                                               LABEL_MERGE_M)
            leaders = tuple(lead.tolist())  # the tabs compare it with what they show
        elif len(self._inst) or len(self._label_nodes):
            data = posepack.pack(T, self._inst, self._inst_cap, self._label_nodes,
                                 LABEL_LIFT_M, self._gather)
        else:  # only per-frame scaled groups (ellipsoids, arrows): packed below
            data = np.zeros(len(self._gather), dtype=np.float32)
        for g, props in self._dynamic:
            self._pack_dynamic(g, props, T, data)
        return Frame(self, data, leaders, parents)

    def _pack_dynamic(self, g: Group, props: list, T: np.ndarray, data: np.ndarray) -> None:
        """Positions, rotations and per-axis scales of a group with ellipsoids or arrows,
        into data. An arrow runs along its pose's z column, whose length is its length."""
        idx = self._idx[g.name]
        R, s = _axes_and_scale(T[idx, :3, :3].copy())
        p = T[idx, :3, 3] + T[idx, :3, 2] * self._caps[g.name][:, None]
        scales = np.asarray(g.scales, dtype=float)
        roles = g.role
        if g.shape == "sphere":  # ellipsoids (and spheres in their group)
            ell = np.asarray([r == "ellipsoid" for r in roles])
            scales[ell] = s[ell]
        else:
            radius = np.asarray([self.nodes[k].size[0] for k in idx], dtype=float)
            length = np.where(s[:, 2] > 1.5e-4, s[:, 2], 0.0)
            head, shaft = arrow_parts(length, radius)
            z = R[:, :, 2]
            for k, role in enumerate(roles):
                if role == "head":
                    p[k] += z[k] * shaft[k]
                    scales[k, 2] = max(head[k], 1e-6)
                elif role == "shaft":
                    scales[k, 2] = max(shaft[k], 1e-6)
                else:  # dash j of ARROW_DASHES: every other piece of 2 D - 1
                    piece = shaft[k] / (2 * ARROW_DASHES - 1)
                    p[k] += z[k] * (2 * int(role[4:]) * piece)
                    scales[k, 2] = max(piece, 1e-6)
        for (_, a, b, _), arr in zip(props, (p, posepack.wxyz(R), scales), strict=True):
            data[a:b] = arr.ravel()

    def _entries(self) -> tuple[list[tuple[str, list[tuple[str, int, int, tuple[int, ...]]]]],
                                list[str]]:
        """(node name, [(prop, start, stop, shape)]) in the order `pack` concatenates,
        and per entry the message it goes as: "update" (SceneNodeUpdateMessage),
        "position" (SetPositionMessage) or "wxyz" (SetOrientationMessage)."""
        out, kinds, k = [], [], 0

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
            kinds.append("update")
        for i in self.singles:
            out.append((self.single_name(i), [take("position", (3,))]))
            out.append((self.single_name(i), [take("wxyz", (4,))]))
            kinds += ["position", "wxyz"]
        for i, _ in self.labels:
            out.append((self.label_name(i), [take("position", (3,))]))
            kinds.append("position")
        return out, kinds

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
        # the origins' spread, a margin for the links' and meshes' own size (a fixed 0.25 m
        # left a small scene, the frames lab's half metre, small in the view)
        radius = 1.05 * float(np.max(np.linalg.norm(pts - centre, axis=1))) + 0.1
        return centre, max(radius, 0.35)


class Frame:
    """One frame of a layout: all entry arrays in one flat float32 vector ``data``.

    ``frame[name]`` gives a node's {prop: array} (views into ``data``; a single
    node's position and orientation together); `moved` compares two frames entry
    by entry in one vectorised pass. ``leaders`` (L ints): per label, the index of the
    label it is shown with (itself, or the first one at the same place); None with
    fewer than two labels. ``parents``: the gizmos' node poses (G, 4, 4) or None.
    """

    def __init__(self, layout: SceneLayout, data: np.ndarray,
                 leaders: tuple[int, ...] | None = None,
                 parents: np.ndarray | None = None) -> None:
        self.layout = layout
        self.data = data
        self.leaders = leaders
        self.parents = parents

    def __getitem__(self, name: str) -> dict[str, np.ndarray]:
        out = {}
        for entry, props in self.layout.entries:
            if entry == name:
                out.update({p: self.data[a:b].reshape(shape) for p, a, b, shape in props})
        if not out:
            raise KeyError(name)
        return out

    def keys(self) -> list[str]:
        return list(dict.fromkeys(name for name, _ in self.layout.entries))

    def moved(self, last: Frame | None, tol: float = _MOVE_TOL) -> list[int]:
        """Indices of the entries that moved by more than ``tol`` since ``last``."""
        n = len(self.layout.entries)
        if last is None or last.layout is not self.layout or not n:
            return list(range(n))
        return posepack.moved(self.data, last.data, self.layout.starts, tol).tolist()
