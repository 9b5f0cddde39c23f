"""Print the figures quoted in docs/gaps-first-five.md, measured through the Session API.

Each figure is measured the way its test measures it (the tests' own helpers are reused
where they exist), against the reference the test uses: a seed's closed form, finite
differences, another run. Run from the repository root (a few minutes on a quiet box):

    PYTHONPATH=$PWD python docs/gaps_first_five_figures.py
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np

from app.arm.dh import dh_matrix, world_frames
from app.robots import load
from app.session import Session, lab_spec
from tests.labs import test_flexible_joint as tfj
from tests.labs import test_mrac as tm
from tests.labs import test_reference_model as trm


def say(key: str, text: str, value) -> None:
    print(f"{key:4s} {text}: {value}")


def euler() -> None:
    s = Session.open("euler-angles")
    s.preset("axis (1, 1, 1)/√3, θ = 120°")
    cyclic = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    say("E1", "max |R - [[0,0,1],[1,0,0],[0,1,0]]| at k = (1,1,1)/√3, θ = 120°",
        f"{np.abs(np.array(s.state()['R']) - cyclic).max():.1e}")
    rng, worst, worst_det = np.random.default_rng(0), 0.0, 0.0
    closed = {"zyz": lambda b, c: -math.sin(b), "abc": lambda b, c: math.cos(b),
              "rpy": lambda b, c: -math.cos(b),
              "axis-angle": lambda b, c: -2.0 * math.sin(b) * (1.0 - math.cos(c))}
    for conv in closed:
        for _ in range(10):
            a = np.round(rng.uniform(-170, 170, 3), 3)
            r = np.round(rng.uniform(-90, 90, 3), 3)
            s.set(convention=conv, A=a[0], B=a[1], C=a[2], A_dot=r[0], B_dot=r[1], C_dot=r[2])
            h = 1e-6
            Rs = []
            for sign in (1.0, -1.0):
                s.set(**{k: x + sign * h * y for k, x, y in zip("ABC", a, r, strict=True)})
                Rs.append(np.array(s.state()["R"]))
            s.set(**dict(zip("ABC", a, strict=True)))
            S = (Rs[0] - Rs[1]) / (2 * h) @ np.array(s.state()["R"]).T
            fd = np.array([S[2, 1], S[0, 2], S[1, 0]])
            worst = max(worst, np.abs(fd - np.array(s.state()["omega"])).max())
            b, c = np.radians(a[1:])
            worst_det = max(worst_det, abs(s.state()["det_B"] - closed[conv](b, c)))
    say("E2", "max |vee(Ṙ Rᵀ) - B(α) α̇| (central differences, 40 random poses) [rad/s]",
        f"{worst:.1e}")
    say("E2", "max |det B - closed form| (ZYZ -sin θ, ABC cos B, RPY, angle-axis)",
        f"{worst_det:.1e}")
    s = Session.open("euler-angles")
    A, B, C = np.radians([30.0, 20.0, 10.0])
    A0 = np.array([[math.cos(A), -math.sin(A), 0], [math.sin(A), math.cos(A), 0], [0, 0, 1]])
    A1 = np.array([[math.cos(B), 0, -math.sin(B)], [0, 1, 0], [math.sin(B), 0, math.cos(B)]])
    say("E3", "max |printed product 1A 2A 0A - R| at the defaults (the misprint's size)",
        f"{np.abs(A1 @ A1 @ A0 - np.array(s.state()['R'])).max():.3f}")


def dh_lab() -> None:
    s = Session.open("dh-kinematics", robot="rr-sphere", mode="assign frames")
    s.set(x_angle=-90.0, o_shift=0.0)
    st = s.state()
    robot = load("rr-sphere")
    prev = np.array(st["frames"])[0]
    T = np.linalg.inv(robot.T_w_0) @ s.scene_poses()["ex_K"]
    err = np.abs(np.linalg.inv(prev) @ T - dh_matrix(*np.array(st["ex_dh"])[0])).max()
    say("D1", "rr-sphere K_1 at the crossing: DH1, DH2", np.array(st["ex_check"])[0][2:])
    say("D1", "max |A_1 of the placed frames - (3.1) of the row read off|", f"{err:.1e}")
    say("D2", "rr-sphere α_1 [deg]", round(math.degrees(np.array(st["dh"])[0, 3]), 9))
    s = Session.open("dh-kinematics")
    s.preset("shoulder singularity (wrist centre on z_0)")
    st = s.state()
    T = np.array(st["T_0_n"])
    wrist = T[:3, 3] - load("articulated-6r").links[5].d * T[:3, 2]
    sigma = np.linalg.svd(np.array(st["J"]), compute_uv=False)
    say("D3", "shoulder preset: |(x_c, y_c)| [m], σ_6, σ_5 of J",
        (f"{np.abs(wrist[:2]).max():.1e}", f"{sigma[-1]:.1e}", f"{sigma[-2]:.3f}"))
    r = np.linalg.norm(Session.open("dh-kinematics", robot="planar-2r").scene_data()[
        "workspace"], axis=1)
    say("D4", "planar-2r workspace radii [m] (|q2| <= 160°)", (f"{r.min():.4f}", f"{r.max():.4f}"))


def reference_model() -> None:
    t, q, _ = trm.step_response("planar-2r", kind="PT2", per_joint=True, T1=0.05, T2=0.2,
                                d1=0.6, d2=1.0)
    D = math.radians(trm.STEP_DEG)
    errs = [np.abs(q[:, i] - q[0, i] - D * trm.pt2_step(t, T, d)).max() / D
            for i, (T, d) in enumerate(((0.05, 0.6), (0.2, 1.0)))]
    say("R1", "per joint T_i, d_i: max |q_i - own PT2 (5.5)| / Δq, joints 1, 2",
        [f"{x:.4f}" for x in errs])
    t, e = trm.quintic_run("planar-2r", "general")
    say("R2", "general model B2 = I, B1 = A1, B0 = A0: max |e| on the quintic [rad]",
        f"{np.abs(e).max():.2e}")
    t, e_pt2 = trm.quintic_run("planar-2r", "PT2")
    k = int(np.argmin(np.abs(t - 1.0)))
    lead = 2 * 1.0 * 0.1 * trm.quintic(t[k:k + 1], math.radians(20.0), 2.0, 1)[0]
    say("R2", "PT2 lag at mid-move [rad], 2dT·q̇_d [rad], ratio",
        (f"{e_pt2[k, 0]:.4f}", f"{lead:.4f}", f"{e_pt2[k, 0] / lead:.3f}"))
    for robot, own in (("planar-2r", {"T1": 0.05, "T2": 0.3}),
                       ("articulated-6r", {"T1": 0.05, "T3": 0.3})):
        model = load(robot)
        for per_joint, values in ((False, {}), (True, own)):
            s = Session.open("reference-model", robot=robot, per_joint=per_joint, **values)
            s.run(3.0)
            h = s.history_arrays(["q", "spread"])
            q0, D = h["q"][0], math.radians(20.0)
            line = np.array([world_frames(model, q0 + x * D * np.ones(q0.size))[-1][:3, 3]
                             for x in np.linspace(0.0, 1.0, 201)])
            off = trm.segment_distance(np.asarray(s.scene_data()["tcp_trail"]), line).max()
            say("R3", f"{robot}, {'different' if per_joint else 'shared'} T_i: "
                "max spread of s_i, TCP trail off the line [mm]",
                (f"{h['spread'].max():.2e}", f"{1000 * off:.2f}"))


def mrac() -> None:
    s = Session.open("mrac", adapt=False, T=0.12, d=0.9)
    s.reset()
    s.run(2.0)
    frozen = s.history_arrays(["beta_ratio"])["beta_ratio"]
    s = Session.open("mrac", T=0.12, d=0.9)
    s.reset()
    s.run(2.0)
    adapted = s.history_arrays(["beta_ratio"])["beta_ratio"]
    say("M1", "β/b: max |β/b - 1| frozen; swing of β/b adapted (joints 1-3)",
        (f"{np.abs(frozen - 1).max():.1e}", [f"{x:.3f}" for x in np.ptp(adapted[:, :3], 0)]))
    rms, fro, s = tm.rms_now()
    say("M2", "default swing, RMS(ε) frozen / adapted at t = 8 s (joints 1-3)",
        [f"{x:.2f}" for x in (fro / rms)[:3]])
    h = s.history_arrays(["rms_ratio"])
    later = h["rms_ratio"][h["t"] > 3.0][:, :3]
    say("M2", "same, smallest ratio from t = 3 s to 8 s (joints 1-3)",
        [f"{x:.2f}" for x in later.min(axis=0)])
    values = dict(lab_spec("mrac").preset("fast swing, slow adaptation").values)
    rms, fro, _ = tm.rms_now(**values)
    say("M3", "fast swing (P = 0.5 s), γ_P = 1: RMS(ε) frozen / adapted at t = 8 s",
        [f"{x:.2f}" for x in (fro / rms)[:3]])
    say("M4", "the a, b panel at T = 0.1 s, d = 1 [s², s]", Session.open("mrac").state()["ab"])
    for preset, joint in (("direct drive: drop the load, watch it ring", 1),
                          ("drop the load, watch it ring", 1)):
        s = Session.open("mrac")
        s.preset(preset)
        s.run(4.5)
        s.act("drop_load")
        s.run(7.5)
        before, after, _ = tm.step_shapes(s, joint, [3.0, 6.0, 9.0], 3.0)
        say("M5", f"{preset}: ε_{joint + 1} swing-back / peak before, after the drop; "
            "swing-back after [deg]", (f"{before[1]:.2f}", f"{after[1]:.2f}",
                                       f"{math.degrees(after[1] * abs(after[0])):.2f}"))


def flexible() -> None:
    s = Session.open("flexible-joint", controller="link-PD", Kd=0.0)
    st = s.state()
    locus, gains = np.array(st["locus"]), np.array(st["locus_Kp"])
    j = int(np.argmax(locus[:, :, 0].max(axis=1) > 0))
    say("F1", "link-PD, K_D = 0: the locus crosses between K_P [N m/rad] (k = 20)",
        (f"{gains[j - 1]:.2f}", f"{gains[j]:.2f}"))
    values = lab_spec("flexible-joint").preset("sine sweep: no gravity, no friction").values
    s = Session.open("flexible-joint", **values)
    st = tfj.sweep(s)
    P = s.params
    w_r = math.sqrt(P["k"] * (P["J"] + P["I"]) / (P["J"] * P["I"]))
    w_a = math.sqrt(P["k"] / P["I"])
    say("F2", "ω_r, ω_a closed form [rad/s]", (f"{w_r:.3f}", f"{w_a:.3f}"))
    say("F2", "sine sweep of the MuJoCo plant: ω_r, ω_a found [rad/s], errors [%]",
        (f"{st['sweep_resonance']:.3f}", f"{st['sweep_antiresonance']:.3f}",
         f"{100 * abs(st['sweep_resonance'] / w_r - 1):.2f}",
         f"{100 * abs(st['sweep_antiresonance'] / w_a - 1):.2f}"))
    s = Session.open("flexible-joint", controller="FL", B_m=0.0)
    s.run(0.3)
    det, closed, rank, bracket = s.state()["frobenius"][0]
    say("F3", "det [X1..X4], k²/(J⁴I²), rank, max |[X_i, X_j]|",
        (f"{det:.4g}", f"{closed:.4g}", rank, bracket))
    s = Session.open("flexible-joint", controller="FL", B_m=0.0, period=4.0)
    s.run(3.9)
    h = s.history_arrays(["y", "v"])
    t, y, v = h["t"], h["y"], h["v"]
    dt, f = t[1] - t[0], y[:, 3]
    dy4 = (-f[4:] + 8 * f[3:-1] - 8 * f[1:-3] + f[:-4]) / (12 * dt)
    late = (v - 0.5e-3 * np.gradient(v, t))[2:-2]
    keep = t[2:-2] > 0.02
    say("F3", "FL: max |ẏ4 - v(t - h/2)| / max |v|",
        f"{np.abs(dy4 - late)[keep].max() / np.abs(v[2:-2][keep]).max():.1e}")


def issue() -> None:
    for lab in ("reference-model", "mrac"):
        s = Session.open(lab, robot="planar-2r")
        s.run(1.0)
        h = s.history_arrays()
        blank = [(p.id, x.label) for p in s.spec.plots if hasattr(p.series[0], "signal")
                 for x in p.series if not np.isfinite(
                     h[x.signal] if x.index is None else h[x.signal][:, x.index]).all()]
        say("I1", f"{lab} on planar-2r: plots, series without data",
            ([p.id for p in s.spec.plots], blank))
    s = Session.open("flexible-joint")
    kp = s.params["Kp"]
    s.set(controller="link-PD")
    say("I5", "flexible-joint motor-PD K_P, then link-PD K_P, K_D, max Re(pole) [1/s]",
        (kp, s.params["Kp"], s.params["Kd"], round(max(p[0] for p in s.state()["poles"]), 3)))
    s = Session.open("reference-model", robot="planar-2r")
    s.run(75.0)
    t = s.history_arrays(["q"])["t"]
    say("I6", "reference-model history after 75 s: first t, last t, samples [s]",
        (t[0], round(float(t[-1]), 3), len(t)))
    out = subprocess.run([sys.executable, "-m", "app.cli", "--help"], capture_output=True,
                         text=True, check=True).stdout
    say("I7", "armlab --help", [ln.strip() for ln in out.splitlines() if ln.startswith("  ")])


if __name__ == "__main__":
    for part in (euler, dh_lab, reference_model, mrac, flexible, issue):
        part()
