"""euler-angles lab: its signals are the app.arm.rotations functions, and the seed's claims hold."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.arm import rotations as rot
from app.session import Session

MAPS = {"abc": (rot.euler_abc, rot.abc_from_matrix, rot.abc_frames),
        "zyz": (rot.euler_zyz, rot.zyz_from_matrix, rot.zyz_frames),
        "rpy": (rot.rpy, rot.rpy_from_matrix, rot.rpy_frames)}

angle = st.floats(-180.0, 180.0, allow_nan=False).map(lambda x: round(x, 3))
SESSION = Session.open("euler-angles")


@settings(max_examples=60, deadline=None)
@given(convention=st.sampled_from(sorted(MAPS)), A=angle, B=angle, C=angle)
def test_signals_equal_the_rotation_functions(convention, A, B, C):
    state = SESSION.set(convention=convention, A=A, B=B, C=C) and SESSION.state()
    forward, inverse, frames = MAPS[convention]
    a = [math.radians(x) for x in (A, B, C)]
    R = forward(*a)
    np.testing.assert_allclose(state["R"], R, atol=1e-12)
    np.testing.assert_allclose(state["angles"], np.degrees(list(inverse(R))), atol=1e-9)
    np.testing.assert_allclose(state["angles_alt"], np.degrees(list(inverse(R, branch=-1))),
                               atol=1e-9)
    assert state["singular"] == float(inverse(R).singular)
    F = frames(*a)
    np.testing.assert_allclose(state["R_R_1"], F.R_R_1, atol=1e-12)
    np.testing.assert_allclose(state["R_R_2"], F.R_R_2, atol=1e-12)
    # both recovered triples rebuild R (the inverse map is a right inverse)
    for key in ("angles", "angles_alt"):
        np.testing.assert_allclose(forward(*np.radians(state[key])), R, atol=1e-9)


def test_seed000_B_has_the_opposite_sign_of_the_common_convention():
    """Seed 000 (2.12) R = Rz(A) Ry(-B) Rx(C): equals seed 001 RPY with theta = -B."""
    s = Session.open("euler-angles", convention="abc", A=30.0, B=20.0, C=10.0)
    R_abc = np.array(s.state()["R"])
    s.set(convention="rpy", B=-20.0)
    np.testing.assert_allclose(s.state()["R"], R_abc, atol=1e-12)
    s.set(B=20.0)
    assert np.abs(np.array(s.state()["R"]) - R_abc).max() > 0.1
    # the first column is l = (cA cB, sA cB, sB), eq. (2.13)
    A, B = math.radians(30.0), math.radians(20.0)
    np.testing.assert_allclose(R_abc[:, 0], [math.cos(A) * math.cos(B),
                                             math.sin(A) * math.cos(B), math.sin(B)], atol=1e-12)


@pytest.mark.parametrize("convention,B", [("abc", 90.0), ("abc", -90.0), ("rpy", 90.0),
                                          ("zyz", 0.0), ("zyz", 180.0)])
def test_entering_a_singular_configuration_emits_one_singular_event(convention, B):
    s = Session.open("euler-angles", convention=convention, B=45.0)
    seq = s.events()[-1]["seq"] if s.events() else 0
    s.set(B=B)
    events = [e for e in s.events(since=seq) if e["kind"] == "singular"]
    assert len(events) == 1 and s.state()["singular"] == 1.0
    s.set(A=10.0)  # still singular: no new event
    assert len([e for e in s.events(since=seq) if e["kind"] == "singular"]) == 1
    s.set(B=45.0)
    assert s.state()["singular"] == 0.0


def test_intermediate_frames_follow_the_three_turns():
    s = Session.open("euler-angles", convention="abc", A=40.0, B=25.0, C=-15.0)
    st_ = s.state()
    R1, R2, R = (np.array(st_[k]) for k in ("R_R_1", "R_R_2", "R"))
    np.testing.assert_allclose(R1[:, 2], [0, 0, 1], atol=1e-12)      # K' keeps z_R
    np.testing.assert_allclose(R2[:, 1], R1[:, 1], atol=1e-12)       # K'' turned about y'
    np.testing.assert_allclose(R2[:, 0], R[:, 0], atol=1e-12)        # x'' = x_W
    poses = s.scene_poses()
    np.testing.assert_allclose(poses["K_W"][:3, :3], R, atol=1e-12)
    np.testing.assert_allclose(poses["K1"][:3, :3], R1, atol=1e-12)
