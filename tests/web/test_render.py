"""The web's renderers without a browser: maths, tables, XY charts, images, the scene
kinds, labels, gizmos, the refresh bundle, the CLI's help and the kernel-cache note."""

from __future__ import annotations

import math
import re
import sys
import types

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from app.arm.rotations import euler_abc
from app.lab.spec import ImagePanel, MatrixPanel, Param, Pick, SceneNode, XYPlot, XYSeries
from app.session import lab_ids, lab_spec
from app.web import posepack
from app.web.gizmo import bound_pose, bound_values
from app.web.images import ImageFeed, colorize, render
from app.web.matrices import matrix_html
from app.web.numbers import fmt, numbers_html
from app.web.panel import _log_marks
from app.web.refresh import Content
from app.web.scene import ARROW_DASHES, LABEL_LIFT_M, SceneLayout, arrow_parts
from app.web.sceneview import SceneView, polyline_segments
from app.web.typeset import lecture_html, math_failures
from app.web.xyplots import EQUAL_RATIO, xy_config, xy_data
from tests.web.fixture_lab import FIXTURE, FixtureSession

# ------------------------------------------------------------------ maths


def test_display_equations_become_numbered_mathml_and_inline_maths_stays_inline():
    html = lecture_html(FIXTURE.text)
    assert html.count("<math") == 3 and 'display="block"' in html
    assert '<span class="al-eqn">(5.11)</span>' in html  # the number beside, not inside
    assert "\\tag" not in html and "(5.11)</mtext>" not in html
    assert "<code>code $x$</code>" in html  # maths inside code is left as written
    assert "$" not in html.replace("<code>code $x$</code>", "")
    assert "<mfrac>" in html and "<mover>" in html  # \frac, \tilde, \dot typeset


def test_a_wide_equation_scrolls_in_its_own_box_beside_its_number():
    style = lecture_html("$$a \\tag{1}$$").split("</style>")[0]
    assert re.search(r"\.al-eqm\{[^}]*overflow-x:auto", style)
    assert re.search(r"\.al-eqm\{[^}]*min-width:0", style)  # may shrink below its content
    assert re.search(r"\.al-eqn\{[^}]*flex:0 0 auto", style)  # the number never shrinks


def test_operator_names_get_latex_s_thin_spaces_but_not_before_a_parenthesis():
    from app.web.typeset import mathml

    out, ok = mathml(r"Mgl\sin q_1 + \cos(x)")
    thin = '<mspace width="0.167em" />'
    assert ok and f"<mi>l</mi>{thin}<mi>sin</mi>{thin}<msub>" in out
    assert f"{thin}<mi>cos</mi><mo stretchy=\"false\">&#x00028;</mo>" in out


def test_a_display_formula_inside_a_list_item_keeps_the_list():
    html = lecture_html("1. Choose $a$:\n\n   $$x = 1 \\tag{5.4}$$\n\n   or a PT1.\n2. Solve")
    body = html.split("</style>")[1]
    assert body.count("<li>") == 2 and body.index("(5.4)") < body.index("</li>")


def test_raw_html_in_a_lab_text_is_escaped_not_run():
    assert "<script>" not in lecture_html("<script>alert(1)</script> $x$")


@pytest.mark.parametrize("lab", lab_ids())
def test_every_lab_text_and_preset_text_typesets_without_a_failed_formula(lab):
    spec = lab_spec(lab)
    for text in [spec.text, *(p.text for p in spec.presets)]:
        assert math_failures(text) == [], (lab, text[:60])
        lecture_html(text)


# ------------------------------------------------------------------ numbers and tables


def test_rounding_noise_shows_as_zero_in_the_live_numbers_and_in_tables():
    R = euler_abc(0.5, 0.0, 0.0)
    R[2, 0] = 3.062e-17
    panel = MatrixPanel("R", "R", "R", rows=("x", "y", "z"), cols=("l", "m", "n"))
    table = matrix_html(panel, R)
    assert "e-17" not in table and table.count("<td>0</td>") == 4  # 3 exact zeros + noise
    assert "<td>0.8776</td>" in table  # cos 0.5, four digits
    numbers = numbers_html(FIXTURE.signals, {"R": R.tolist(), "tip": [3.062e-17, 0.5]})
    assert "e-17" not in numbers
    assert fmt(3.062e-17) == "0" and fmt(-2.5e-9) == "-2.5e-09"  # small but not noise


def test_a_matrix_table_has_row_and_column_headers_with_units_and_scales_its_columns():
    panel = MatrixPanel("dh", "DH table", "dh", rows=("1", "2"), cols=("θ", "d", "a", "α"),
                        col_units=("deg", "m", "m", "deg"),
                        col_scale=(180 / math.pi, 1.0, 1.0, 180 / math.pi))
    table = matrix_html(panel, [[math.pi / 2, 0.3, 0.0, -math.pi / 2],
                                [0.0, 0.0, 0.45, 0.0]])
    assert [h for h in re.findall(r"<th>([^<]*)</th>", table) if h] == [
        "θ [deg]", "d [m]", "a [m]", "α [deg]", "1", "2"]
    assert re.findall(r"<td>([^<]*)</td>", table)[:4] == ["90", "0.3", "0", "-90"]
    assert re.search(r"\.al-mx\{[^}]*overflow-x:auto", table)  # scrolls, never cut off


def test_a_per_joint_matrix_shows_the_rows_the_robot_has():
    panel = MatrixPanel("J", "J", "J", rows=tuple(f"q{i}" for i in range(1, 7)))
    table = matrix_html(panel, np.ones((2, 3)))
    assert table.count("<tr>") == 3 and "q3" not in table


# ------------------------------------------------------------------ XY charts

LOCUS = FIXTURE.plots[1]


def test_xy_chart_is_uplot_scatter_mode_with_one_xy_pair_per_series():
    cfg = xy_config(LOCUS)
    assert cfg["mode"] == 2 and len(cfg["series"]) == len(LOCUS.series) + 1
    assert all(s["facets"][0]["scale"] == "x" and s["facets"][1]["scale"] == "y"
               for s in cfg["series"][1:])
    s = FixtureSession.open_fixture()
    try:
        state = s.state()
    finally:
        s.close()
    data, scales = xy_data(LOCUS, state, {})
    locus = np.asarray(state["locus"])
    np.testing.assert_allclose(data[1][0], locus[:, 0, 0])
    np.testing.assert_allclose(data[1][1], locus[:, 0, 1])
    np.testing.assert_allclose(data[2][1], locus[:, 1, 1])
    assert list(data[0]) == scales["x"]["range"]


def test_equal_axes_have_one_length_per_unit_and_hold_every_point():
    rng = np.random.default_rng(3)
    for _ in range(50):
        xs, ys = rng.normal(size=20) * rng.uniform(0.1, 50), rng.normal(size=20)
        state = {"locus": np.stack([np.stack([xs, ys], -1)] * 2, 1), "poles": [[xs[0], ys[0]]]}
        data, scales = xy_data(LOCUS, state, {})
        (x0, x1), (y0, y1) = scales["x"]["range"], scales["y"]["range"]
        assert (x1 - x0) == pytest.approx(EQUAL_RATIO * (y1 - y0))
        assert x0 <= xs.min() and xs.max() <= x1 and y0 <= ys.min() and ys.max() <= y1


def test_current_poles_are_rings_about_each_pole_with_gaps_between():
    state = {"locus": np.zeros((3, 2, 2)), "poles": [[-1.0, 2.0], [-1.0, -2.0]]}
    data, scales = xy_data(LOCUS, state, {})
    rx, ry = data[3]
    assert rx.count(None) == 1 and ry.count(None) == 1  # two rings, one gap
    k = rx.index(None)
    centres = []
    for ring_x, ring_y in ((rx[:k], ry[:k]), (rx[k + 1:], ry[k + 1:])):
        assert ring_x[0] == pytest.approx(min(ring_x)) and ring_x[-1] == pytest.approx(max(ring_x))
        centres.append(((min(ring_x) + max(ring_x)) / 2, (min(ring_y) + max(ring_y)) / 2))
    assert sorted(centres) == pytest.approx([(-1.0, -2.0), (-1.0, 2.0)])


def _gap_bands(xs: list) -> list[tuple[float, float]]:
    """What uPlot clips away for the gaps of a series (alignGaps 0): per gap, the x band
    from the sample before it to the sample after it (a reversed band clips nothing)."""
    return [(xs[i - 1], xs[i + 1]) for i, v in enumerate(xs) if v is None
            and xs[i + 1] >= xs[i - 1]]


def test_points_rings_go_left_to_right_so_no_gap_band_clips_a_ring():
    rng = np.random.default_rng(5)
    cx, cy = rng.uniform(-5.0, 5.0, 30), rng.uniform(-5.0, 5.0, 30)  # unsorted, as a path is
    plot = XYPlot("p", "points", "x", "", "y", "", (
        XYSeries(Pick("cx", (None,), "state"), Pick("cy", (None,), "state"), "p", "points"),))
    data, _ = xy_data(plot, {"cx": cx, "cy": cy}, {})
    xs, ys = data[1]
    bands = _gap_bands(xs)
    assert bands == sorted(bands)  # uPlot's clip walks the bands left to right
    rings = [[]]
    for x, y in zip(xs, ys, strict=True):
        rings.append([]) if x is None else rings[-1].append((x, y))
    assert len(rings) == 30
    for ring in rings:  # every ring whole: inside no band but at its own ends
        for x, _ in ring:
            assert not any(lo < x - 1e-9 and x + 1e-9 < hi for lo, hi in bands)
    got = sorted(((min(r)[0] + max(r)[0]) / 2, (min(p[1] for p in r) + max(p[1] for p in r)) / 2)
                 for r in rings)
    assert got == pytest.approx(sorted(zip(cx, cy, strict=True)))


def test_a_long_history_of_points_stays_under_uplot_s_dense_path_threshold():
    plot = XYPlot("p", "s_j", "s_1", "", "s_j", "", (
        XYSeries(Pick("s", (0,)), Pick("s", (1,)), "s2", "points"),))
    s = np.linspace(0.0, 1.0, 600)
    data, _ = xy_data(plot, {}, {"s": np.stack([s, s ** 2], axis=1)})
    xs, _ = data[1]
    # uPlot thins a series of 4 samples or more per pixel column as if x rose
    assert len(xs) < 4 * 318 and xs.count(None) == 99
    assert max(v for v in xs if v is not None) == pytest.approx(1.0, abs=0.05)  # the newest


def test_a_history_marker_is_the_newest_sample_and_a_missing_signal_is_empty_not_an_error():
    plot = XYPlot("pp", "phase", "e", "", "ė", "", (
        XYSeries(Pick("e"), Pick("ed"), kind="marker"),
        XYSeries(Pick("absent", (), "state"), Pick("absent", (), "state"))))
    data, _ = xy_data(plot, {}, {"e": np.array([1.0, 2.0, 5.0]), "ed": np.array([0, 0, 7.0])})
    xs, ys = data[1]
    assert (min(xs) + max(xs)) / 2 == pytest.approx(5.0)  # one ring about the newest sample
    assert (min(ys) + max(ys)) / 2 == pytest.approx(7.0) and None not in xs
    assert len(data[2][0]) == 0


# ------------------------------------------------------------------ images


def test_colour_maps_map_the_value_range_onto_their_ends():
    v = np.array([[0.0, 5.0, 10.0]])
    grey = colorize(v, "grey")
    assert grey[0, 0].tolist() == [0, 0, 0] and grey[0, 2].tolist() == [255, 255, 255]
    assert grey[0, 1].tolist() == [128, 128, 128]
    occ = colorize(np.array([[0.0, 0.49, 0.5, 1.0]]), "occupancy")
    assert occ[0, 0].tolist() == occ[0, 1].tolist() != occ[0, 2].tolist() == occ[0, 3].tolist()
    assert colorize(np.array([[np.nan, 1.0]]), "heat")[0, 0].tolist() == [222, 222, 222]


def test_overlays_are_drawn_where_their_extent_puts_them():
    panel = ImagePanel("c", "c", "occ", extent=(-180.0, 180.0, -90.0, 90.0),
                       colormap="occupancy", overlays=(
                           XYSeries(Pick("p", (None, 0), "state"), Pick("p", (None, 1), "state")),
                           XYSeries(Pick("g", (0,), "state"), Pick("g", (1,), "state"),
                                    kind="marker")))
    state = {"occ": np.zeros((90, 180)), "p": [[-180.0, 0.0], [180.0, 0.0]], "g": [90.0, 45.0]}
    img = render(panel, state)
    H, W = img.shape[:2]
    assert (H, W) == (180, 360)  # scaled by whole pixels to a longer side of at least 256
    white = np.array([255, 255, 255])
    row = round((90 - 0) / 180 * (H - 1))  # y = 0: the middle row
    assert (img[row, 10:-10] != white).any(axis=1).all()  # the path crosses the picture
    assert (img[10, :] == white).all()  # far from it: untouched
    gr, gc = round((90 - 45) / 180 * (H - 1)), round((90 + 180) / 360 * (W - 1))
    assert (img[gr, gc] != white).any() and (img[gr - 4, gc] != white).any()  # a disc


def test_an_image_is_pushed_only_when_it_changes_and_at_most_max_hz():
    panel = ImagePanel("c", "c", "occ", max_hz=2.0)
    feed = ImageFeed(panel)
    a, b = {"occ": np.zeros((4, 4))}, {"occ": np.eye(4)}
    assert feed.due(a, now=0.0) is not None
    assert feed.due(a, now=10.0) is None  # unchanged
    assert feed.due(b, now=10.1) is not None
    assert feed.due({"occ": np.ones((4, 4))}, now=10.3) is None  # 0.2 s < 1 / 2 Hz
    assert feed.due({"occ": np.ones((4, 4))}, now=10.7) is not None


# ------------------------------------------------------------------ scene kinds

def _pose(R: np.ndarray, p, length: float = 1.0) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 2] *= length
    T[:3, 3] = p
    return T


def test_an_arrow_runs_from_its_origin_along_z_for_the_z_column_s_length():
    R = Rotation.from_euler("xyz", [0.4, -0.3, 1.0]).as_matrix()
    lay = SceneLayout(1, [SceneNode("f", "arrow", (0.01,))])
    frame = lay.pack({"f": _pose(R, (0.1, 0.2, 0.3), 0.5)})
    shaft = frame["/lab/v1/solid_arrow_cylinder"]
    head = frame["/lab/v1/solid_arrow_cone"]
    head_len, shaft_len = arrow_parts(np.array([0.5]), np.array([0.01]))
    np.testing.assert_allclose(shaft["batched_positions"][0], (0.1, 0.2, 0.3), atol=1e-6)
    np.testing.assert_allclose(shaft["batched_scales"][0], (0.01, 0.01, shaft_len[0]), atol=1e-6)
    tip_base = np.array([0.1, 0.2, 0.3]) + R[:, 2] * shaft_len[0]
    np.testing.assert_allclose(head["batched_positions"][0], tip_base, atol=1e-6)
    assert head_len[0] + shaft_len[0] == pytest.approx(0.5)
    q = head["batched_wxyzs"][0]  # the cone points along the arrow
    z = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()[:, 2]
    np.testing.assert_allclose(z, R[:, 2], atol=1e-6)


def test_a_dashed_arrow_is_dashes_with_gaps_covering_its_shaft():
    lay = SceneLayout(1, [SceneNode("f", "arrow", (0.01,), style="dashed")])
    frame = lay.pack({"f": _pose(np.eye(3), (0, 0, 0), 1.0)})
    dashes = frame["/lab/v1/solid_arrow_cylinder"]
    z0, dz = dashes["batched_positions"][:, 2], dashes["batched_scales"][:, 2]
    assert len(z0) == ARROW_DASHES
    _, shaft = arrow_parts(np.array([1.0]), np.array([0.01]))
    piece = shaft[0] / (2 * ARROW_DASHES - 1)
    np.testing.assert_allclose(z0, 2 * piece * np.arange(ARROW_DASHES), atol=1e-6)
    np.testing.assert_allclose(dz, piece, atol=1e-6)
    assert z0[-1] + dz[-1] == pytest.approx(shaft[0], abs=1e-6)


def test_planes_are_thin_boxes_and_single_nodes_move_by_position_and_orientation():
    nodes = [SceneNode("w", "plane", (0.4, 0.3)), SceneNode("c", "frustum", (0.8, 1.3, 0.2))]
    lay = SceneLayout(2, nodes)
    cube = next(g for g in lay.groups if g.shape == "cube")
    assert cube.scales[0][:2] == (0.4, 0.3) and cube.scales[0][2] < 0.01
    T = _pose(Rotation.from_euler("z", 0.7).as_matrix(), (1.0, 2.0, 3.0))
    frame = lay.pack({"w": np.eye(4), "c": T})
    single = frame[lay.single_name(1)]
    np.testing.assert_allclose(single["position"], (1, 2, 3))
    ref = Rotation.from_matrix(T[:3, :3]).as_quat()[[3, 0, 1, 2]]
    np.testing.assert_allclose(np.abs(single["wxyz"]), np.abs(ref), atol=1e-6)
    assert [lay.kinds[k] for k, (n, _) in enumerate(lay.entries) if n == lay.single_name(1)] \
        == ["position", "wxyz"]


def test_labels_sit_above_their_frame_origins_and_coinciding_ones_lead_together():
    nodes = [SceneNode(f"K{i}", "frame", (0.1,), label=f"K{i}") for i in range(4)]
    lay = SceneLayout(1, nodes)
    T = np.tile(np.eye(4), (4, 1, 1))
    T[:, :3, 3] = [[0, 0, 0], [0.5, 0, 0], [0.5, 0, 0.004], [0, 1, 0]]  # K1, K2 coincide
    frame = lay.pack(T)
    for i, _ in lay.labels:
        np.testing.assert_allclose(frame[lay.label_name(i)]["position"],
                                   T[i, :3, 3] + (0, 0, LABEL_LIFT_M), atol=1e-6)
    assert frame.leaders == (0, 1, 1, 3)
    T[2, :3, 3] = (0.5, 0.2, 0.0)  # moved apart: each its own again
    assert lay.pack(T).leaders == (0, 1, 2, 3)


class _Recorder:
    """A stand-in for a client's SceneApi: records what would be queued."""

    def __init__(self) -> None:
        self.messages: list = []
        self.handles: dict[str, _Handle] = {}

    def _queue_scene_message(self, msg) -> None:
        self.messages.append(msg)

    def __getattr__(self, name: str):
        if not name.startswith("add_"):
            raise AttributeError(name)

        def add(node_name, *args, **kwargs):
            if name == "add_label":
                kwargs["text"] = args[0]
            h = _Handle(node_name, kwargs)
            self.handles[node_name] = h
            return h

        return add


class _Handle:
    def __init__(self, name: str, kwargs: dict) -> None:
        self.name, self.kwargs = name, kwargs
        self.text = kwargs.get("text")
        self.visible = kwargs.get("visible", True)
        self.anchor = kwargs.get("anchor")

    def on_update(self, fn) -> None:
        self.callback = fn

    def remove(self) -> None:
        pass


def _labels_of(rec: _Recorder, lay: SceneLayout) -> dict[str, tuple[str, bool]]:
    return {lay.label_name(i): (rec.handles[lay.label_name(i)].text,
                                rec.handles[lay.label_name(i)].visible)
            for i, _ in lay.labels}


def test_the_labels_shown_sit_on_alternate_sides_of_their_points():
    s = FixtureSession.open_fixture(q1=30.0)
    try:
        version, nodes = s.scene_nodes()
        lay = SceneLayout(version, nodes)
        rec = _Recorder()
        SceneView(rec, lay).create(lay.pack(s.scene_pose_array()))
        shown = [rec.handles[lay.label_name(i)] for i, _ in lay.labels
                 if rec.handles[lay.label_name(i)].visible]
        anchors = [h.anchor for h in shown]
        assert len(anchors) >= 3 and all(a != b for a, b in zip(anchors[:-1], anchors[1:],
                                                                  strict=True))
    finally:
        s.close()


def test_a_moved_frame_moves_its_label_by_a_set_position_message():
    s = FixtureSession.open_fixture(q1=0.0)
    try:
        version, nodes = s.scene_nodes()
        lay = SceneLayout(version, nodes)
        rec = _Recorder()
        view = SceneView(rec, lay)
        view.create(lay.pack(s.scene_pose_array()))
        s.set(q1=90.0)
        view.update(lay.pack(s.scene_pose_array()))
        moved = {m.name: np.asarray(m.position) for m in rec.messages
                 if type(m).__name__ == "SetPositionMessage"}
        k2 = lay.label_name(lay.names.index("K2"))
        np.testing.assert_allclose(moved[k2], (0.0, 0.4, LABEL_LIFT_M), atol=1e-6)
        assert not any("position" in getattr(m, "updates", {}) for m in rec.messages)
    finally:
        s.close()


def test_coinciding_labels_show_as_one_text_and_split_when_the_frames_part():
    s = FixtureSession.open_fixture(q1=30.0)
    try:
        version, nodes = s.scene_nodes()
        lay = SceneLayout(version, nodes)
        rec = _Recorder()
        view = SceneView(rec, lay)
        view.create(lay.pack(s.scene_pose_array()))
        view.set_data(s.scene_data())
        shown = _labels_of(rec, lay)
        name = {n: lay.label_name(lay.names.index(n)) for n in ("K0", "K1", "tcp", "tau")}
        assert shown[name["K0"]] == ("K0, K1", True) and shown[name["K1"]][1] is False
        assert shown[name["tcp"]] == ("TCP, τ = 3.0 N m", True)
        assert shown[name["tau"]][1] is False
    finally:
        s.close()


def test_scene_data_sends_a_polyline_s_new_points_only_when_they_change():
    s = FixtureSession.open_fixture(q1=20.0)
    try:
        version, nodes = s.scene_nodes()
        lay = SceneLayout(version, nodes)
        rec = _Recorder()
        view = SceneView(rec, lay)
        view.create(lay.pack(s.scene_pose_array()))
        assert view.set_data(s.scene_data()) >= 2  # trail, cloud (and the τ label)
        trail = [m for m in rec.messages if type(m).__name__ == "SceneNodeUpdateMessage"
                 and m.name == lay.single_name(lay.names.index("trail"))]
        pts = trail[-1].updates["points"]
        np.testing.assert_allclose(pts, polyline_segments(s.scene_data()["trail"]))
        assert pts.shape == (11, 2, 3)
        n = len(rec.messages)
        assert view.set_data(s.scene_data()) == 0 and len(rec.messages) == n
    finally:
        s.close()


def test_a_gizmo_s_pose_and_its_six_bound_values_are_inverse_maps():
    params = {p.name: p for p in FIXTURE.params}
    binds = ("x", "y", "z", "A", "B", "C")
    rng = np.random.default_rng(5)
    for _ in range(100):
        v = {"x": rng.uniform(-1, 1), "y": rng.uniform(-100, 100), "z": rng.uniform(0, 1),
             "A": rng.uniform(-179, 179), "B": rng.uniform(-85, 85), "C": rng.uniform(-179, 179)}
        T = bound_pose(binds, v, params)
        np.testing.assert_allclose(T[:3, :3], euler_abc(*np.radians([v["A"], v["B"], v["C"]])))
        assert T[1, 3] == pytest.approx(v["y"] / 100.0)  # y is in cm
        back = bound_values(binds, T, params)
        assert back == pytest.approx(v, abs=1e-6)


def test_a_gizmo_is_drawn_at_its_node_pose_times_the_bound_pose():
    lay = SceneLayout(1, [SceneNode("g", "gizmo", (0.1,), binds=("x", "y", "z"))])
    parent = _pose(Rotation.from_euler("z", 0.5).as_matrix(), (1.0, 0.0, 0.0))
    local = np.eye(4)
    local[:3, 3] = (0.2, 0.0, 0.0)
    frame = lay.pack(parent[None], {0: local})
    np.testing.assert_allclose(frame[lay.single_name(0)]["position"],
                               (1 + 0.2 * math.cos(0.5), 0.2 * math.sin(0.5), 0.0), atol=1e-6)
    np.testing.assert_allclose(frame.parents[0], parent)


def test_leaders_kernel_groups_points_within_the_tolerance_in_every_coordinate():
    P = np.array([0, 0, 0, 0.005, 0, 0, 0.02, 0, 0, 0.005, 0.005, 0.005], np.float32)
    assert posepack.leaders(P, 0.01).tolist() == [0, 0, 2, 0]


# ------------------------------------------------------------------ panel pieces


def test_a_log_slider_marks_its_decades():
    p = Param("K", "K", "N m/A", 1e-6, 1.0, 0.0, 1e-3, scale="log")
    marks = _log_marks(p)
    assert [k for k, _ in marks] == [-6, -4, -2, 0]
    assert [float(t) for _, t in marks] == [10.0 ** k for k, _ in marks]


def test_a_refresh_bundle_holds_every_plot_panel_and_the_preset_in_force():
    s = FixtureSession.open_fixture()
    try:
        s.preset("folded")
        s.run(0.5)
        content = Content(s.spec, 10.0, 200)
        histories = [s.history_arrays(names, since=0.0, max_points=200) if names else None
                     for names, _ in content.requests()]
        b = content.bundle(s.state(), s.params, histories, (s.state()["t"], True, False, 1.0),
                           (s.preset_name, s.preset_modified))
    finally:
        s.close()
    assert len(b.plots) == len(FIXTURE.plots) and b.preset == ("folded", False)
    t, x, y = b.plots[0]
    assert len(t) > 10 and np.isfinite(x).all() and np.isfinite(y).all()
    assert isinstance(b.panels[0], str) and "<table>" in b.panels[0]  # the matrix
    assert b.panels[1].shape[2] == 3  # the picture, due at once
    assert "R" not in re.findall(r"<th>([^<\[]*)", b.numbers)  # shown in its panel only


class _RecordingGui:
    """Just enough of viser's GUI API for `ExperimentPanel`: records what it adds, in order."""

    def __init__(self) -> None:
        self.made: list[tuple[str, str]] = []

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def add_panel(self):
        return types.SimpleNamespace(add_tab=lambda *a: self, dock_right=lambda: None,
                                     set_width=lambda w: None)

    def _add(self, kind: str, name: str):
        self.made.append((kind, name))
        return types.SimpleNamespace(remove=lambda: None, kind=kind, name=name)

    def add_html(self, content: str):
        return self._add("html", "")

    def add_uplot(self, data, **cfg):
        return self._add("uplot", cfg["title"])

    def add_image(self, image, label: str, format: str):
        return self._add("image", label)


def test_the_pictures_come_right_after_the_first_plot_and_the_tables_after_every_plot():
    from app.web.experiment import ExperimentPanel

    gui = _RecordingGui()
    panel = ExperimentPanel(gui, FIXTURE)
    made = [m for m in gui.made if m != ("html", "")]  # the lecture text, the tables, numbers
    assert made == [("uplot", "TCP [m]"), ("image", "C-space"), ("uplot", "Root locus"),
                    ("uplot", "Tip path")]
    assert gui.made[-2:] == [("html", ""), ("html", "")]  # the matrix table, the numbers
    # the handles still go by the spec's order: plots, then panels (matrix, image)
    assert [h.name for h in panel.plots] == ["TCP [m]", "Root locus", "Tip path"]
    assert [h.kind for h in panel.panels] == ["html", "image"]


# ------------------------------------------------------------------ the command line


def test_armlab_help_lists_each_subcommand_with_a_line(capsys):
    from app.cli import COMMANDS, main

    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for name, line in COMMANDS.items():
        assert re.search(rf"^  {name}\s+{re.escape(line)}$", out, re.M)
    assert main([]) == 2 and "serve" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["serve", "--help"])
    assert exc.value.code == 0 and "--max-sessions" in capsys.readouterr().out


def test_a_kernel_not_yet_in_numba_s_cache_is_reported_until_it_is_compiled(tmp_path):
    from app.web.kernelcache import uncompiled_kernels

    src = tmp_path / "armlab_cache_probe.py"
    src.write_text("from numba import njit\n\n@njit(cache=True)\n"
                   "def twice(x):\n    return 2.0 * x\n")
    name = "app._cache_probe_for_test"
    spec_ = __import__("importlib.util").util.spec_from_file_location(name, src)
    module = types.ModuleType(name)
    module.__file__ = str(src)
    sys.modules[name] = module
    try:
        spec_.loader.exec_module(module)
        assert f"{name}.twice" in (uncompiled_kernels() or [])
        assert module.twice(2.0) == 4.0
        assert f"{name}.twice" not in uncompiled_kernels()
    finally:
        del sys.modules[name]
