"""The robot catalogue against the seeds' DH examples, closed forms and physics.

Forward kinematics here is a small inline product of seed 000 eq. (3.1)
matrices, independent of app.arm.dh; kinetic energies come from finite
differences of centre-of-mass positions, independent of any dynamics code.
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from app.robots import load, names, planar_2r, tr_robot
from app.robots.articulated_6r import T_G_PRINTED
from app.robots.flexible_link import FLEX

RNG = np.random.default_rng(20240601)

EXPECTED = {  # id -> (n, kinds), as each module documents
    "planar-2r": (2, "RR"),
    "rr-sphere": (2, "RR"),
    "tr-robot": (2, "PR"),
    "rrt": (3, "RRP"),
    "cylindrical-3": (3, "RPP"),
    "articulated-6r": (6, "RRRRRR"),
    "planar-3r": (3, "RRR"),
    "flexible-link": (1, "R"),
}


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Seed 000 eq. (3.1), written out."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def frames(robot, q) -> list[np.ndarray]:
    """[T_0_0, T_0_1, ..., T_0_n] by eq. (3.3)."""
    out = [np.eye(4)]
    for row in robot.dh_table(q):
        out.append(out[-1] @ dh_matrix(*row))
    return out


def com_positions(robot, q) -> np.ndarray:
    """(n, 3) centres of mass in K_0: T_0_i (s_i, 1)."""
    Ts = frames(robot, q)
    return np.array([(Ts[i + 1] @ np.r_[lk.s, 1.0])[:3] for i, lk in enumerate(robot.links)])


def kinetic_energy(robot, q, qd, h=1e-6) -> float:
    """sum 1/2 m v_c^2 + 1/2 w^T I w, velocities by central differences along qd."""
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    Tp, Tm = frames(robot, q + h * qd), frames(robot, q - h * qd)
    cp, cm = com_positions(robot, q + h * qd), com_positions(robot, q - h * qd)
    T0 = frames(robot, q)
    energy = 0.0
    for i, lk in enumerate(robot.links):
        v = (cp[i] - cm[i]) / (2 * h)
        dR = (Tp[i + 1][:3, :3] - Tm[i + 1][:3, :3]) / (2 * h)
        W = T0[i + 1][:3, :3].T @ dR           # skew(omega) in K_{i+1}
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        energy += 0.5 * lk.m * v @ v + 0.5 * w @ lk.I @ w
    return energy


def random_q(robot) -> np.ndarray:
    lo, hi = robot.q_limits
    return RNG.uniform(lo, hi)


# -- every robot ----------------------------------------------------------------


def test_catalogue_lists_the_documented_robots():
    assert names() == list(EXPECTED)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_every_robot_loads_with_documented_structure(name):
    robot = load(name)
    assert robot.name == name
    assert (robot.n, robot.kinds) == EXPECTED[name]
    assert robot.title and robot.source and "seed" in robot.source
    assert "home" in robot.poses
    lo, hi = robot.q_limits
    assert np.all(lo < hi)
    for pose, q in robot.poses.items():
        assert q.shape == (robot.n,), pose
        assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12), pose
    R = robot.T_w_0[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_every_link_inertia_is_physically_realisable(name):
    for i, lk in enumerate(load(name).links):
        assert lk.m > 0, f"link {i + 1} has no mass"
        moments = np.linalg.eigvalsh(lk.I)
        assert moments.min() > 0, f"link {i + 1}: inertia not positive definite"
        for a, b, c in itertools.permutations(moments):
            assert a + b >= c * (1 + 1e-9), f"link {i + 1}: triangle inequality {moments}"


@pytest.mark.parametrize("name", list(EXPECTED))
def test_mujoco_accepts_every_link_as_a_body(name):
    """MuJoCo's own compiler checks mass, positive definiteness and the triangle inequality."""
    bodies = []
    for i, lk in enumerate(load(name).links):
        I = lk.I
        full = " ".join(f"{v:.12g}" for v in (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2],
                                             I[1, 2]))
        bodies.append(f'<body name="b{i}" pos="{i} 0 1"><freejoint/>'
                      f'<inertial pos="0 0 0" mass="{lk.m:.12g}" fullinertia="{full}"/></body>')
    xml = f"<mujoco><worldbody>{''.join(bodies)}</worldbody></mujoco>"
    model = mujoco.MjModel.from_xml_string(xml)
    assert model.nbody == len(bodies) + 1


# -- planar-2r: seed 000 §3.4 and seed 001 §5.7.2 ---------------------------------


def seed000_T_0_2(q1: float, q2: float, h1: float, h2: float) -> np.ndarray:
    """The product matrix printed in seed 000 §3.4 for Fig. 3.4."""
    C1, S1, C2, S2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    return np.array([
        [C1 * C2 - S1 * S2, -(C1 * S2 + S1 * C2), 0, h2 * (C1 * C2 - S1 * S2) + h1 * C1],
        [S1 * C2 + C1 * S2, -S1 * S2 + C1 * C2, 0, h2 * (S1 * C2 + C1 * S2) + h1 * S1],
        [0, 0, 1, 0],
        [0, 0, 0, 1],
    ])


def test_planar_2r_reproduces_seed000_fig34_product():
    robot = load("planar-2r")
    for q in [robot.pose("fig-3.4"), *(random_q(robot) for _ in range(5))]:
        T = frames(robot, q)[-1]
        assert np.allclose(T, seed000_T_0_2(*q, planar_2r.H1, planar_2r.H2), atol=1e-12)


def test_planar_2r_figure_pose_puts_tcp_at_h1_minus_h2():
    """Fig. 3.4 pose (0, -90 deg): TCP at (h1, -h2) in K_0, derived by hand."""
    robot = load("planar-2r")
    p = frames(robot, robot.pose("fig-3.4"))[-1][:3, 3]
    assert np.allclose(p, [planar_2r.H1, -planar_2r.H2, 0.0])


def test_planar_2r_moves_in_a_vertical_plane_with_gravity_along_minus_y0():
    robot = load("planar-2r")
    assert np.allclose(robot.gravity_0, [0.0, -robot.g, 0.0])
    # the joint axes z_0 are horizontal in the world
    assert np.isclose(robot.T_w_0[2, 2], 0.0)


def test_elbow_parameters_reproduce_kinetic_energy_of_the_links():
    """1/2 qd^T D(p) qd of seed 001 §1.4.4 equals the energy of the moving bodies."""
    robot = load("planar-2r").with_payload(0.7, (-0.05, 0.0, 0.01))
    p1, p2, p3, _, _ = planar_2r.elbow_parameters(robot)
    for _ in range(5):
        q, qd = random_q(robot), RNG.normal(size=2)
        c2 = np.cos(q[1])
        D = np.array([[p1 + p2 + 2 * p3 * c2, p2 + p3 * c2], [p2 + p3 * c2, p2]])
        assert np.isclose(0.5 * qd @ D @ qd, kinetic_energy(robot, q, qd), rtol=1e-7)


def test_elbow_parameters_reproduce_potential_energy_of_the_links():
    """P = g (p4 sin q1 + p5 sin(q1 + q2)) (seed 001 §5.7.2), from world COM heights."""
    robot = load("planar-2r")
    p = planar_2r.elbow_parameters(robot)
    pg = planar_2r.elbow_parameters(robot, with_g=True)
    assert np.allclose(pg[:3], p[:3]) and np.allclose(pg[3:], robot.g * p[3:])
    masses = np.array([lk.m for lk in robot.links])

    def potential(q):
        c = com_positions(robot, q)
        z_world = (robot.T_w_0 @ np.c_[c, np.ones(2)].T)[2]
        return robot.g * masses @ z_world

    for _ in range(5):
        qa, qb = random_q(robot), random_q(robot)
        closed = [robot.g * (p[3] * np.sin(q[0]) + p[4] * np.sin(q[0] + q[1])) for q in (qa, qb)]
        assert np.isclose(potential(qa) - potential(qb), closed[0] - closed[1])


def test_elbow_parameters_refuse_an_offset_centre_of_mass():
    robot = load("planar-2r").with_link(1, s=(-0.2, 0.05, 0.0))
    with pytest.raises(ValueError, match="s_y"):
        planar_2r.elbow_parameters(robot)


# -- rr-sphere: seed 000 Fig. 3.5 ----------------------------------------------------


def test_rr_sphere_tcp_lies_on_the_sphere_about_the_shoulder():
    """q1 azimuth, q2 elevation: p = (0, 0, d1) + a2 (c2 c1, c2 s1, s2), by hand."""
    robot = load("rr-sphere")
    d1, a2 = robot.links[0].d, robot.links[1].a
    assert robot.links[0].alpha == np.pi / 2 and robot.links[1].alpha == 0.0
    for _ in range(10):
        q1, q2 = random_q(robot)
        p = frames(robot, (q1, q2))[-1][:3, 3]
        hand = np.array([0.0, 0.0, d1]) + a2 * np.array([np.cos(q2) * np.cos(q1),
                                                         np.cos(q2) * np.sin(q1), np.sin(q2)])
        assert np.allclose(p, hand, atol=1e-12)
        axes = frames(robot, (q1, q2))
        assert abs(axes[0][:3, 2] @ axes[1][:3, 2]) < 1e-12     # perpendicular joint axes
    assert np.allclose(robot.gravity_0, [0.0, 0.0, -robot.g])


def test_rr_sphere_kinetic_energy_matches_the_hand_derived_mass_matrix():
    """M11 = I_col + I_t c2^2 + I_ax s2^2 + m2 (a2/2 c2)^2, M22 = I_t + m2 (a2/2)^2, M12 = 0,
    with I_col the column's moment about z_0 and I_t, I_ax the arm's about its centre."""
    robot = load("rr-sphere")
    col, arm = robot.links
    I_col, I_ax, I_t = col.I[1, 1], arm.I[0, 0], arm.I[1, 1]
    m2, half = arm.m, arm.a / 2.0
    assert np.isclose(arm.I[1, 1], arm.I[2, 2])
    for _ in range(5):
        q, qd = random_q(robot), RNG.normal(size=2)
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        M = np.diag([I_col + I_t * c2**2 + I_ax * s2**2 + m2 * (half * c2) ** 2,
                     I_t + m2 * half**2])
        assert np.isclose(0.5 * qd @ M @ qd, kinetic_energy(robot, q, qd), rtol=1e-7)


def test_rr_sphere_upright_pose_is_singular_the_home_pose_is_not():
    robot = load("rr-sphere")
    Jv = {k: geometric_jacobian(robot, robot.pose(k))[:3] for k in ("upright", "home")}
    assert np.linalg.matrix_rank(Jv["upright"], tol=1e-9) == 1   # joint 1 does not move it
    assert np.linalg.matrix_rank(Jv["home"], tol=1e-9) == 2


# -- planar-3r: redundancy for a planar position task ----------------------------------


def test_planar_3r_self_motion_moves_the_joints_not_the_tip():
    """n = 3 > m = 2: J_xy has a null vector; moving along it leaves the tip in place
    (second order in the step)."""
    robot = load("planar-3r")
    assert np.allclose(robot.gravity_0, [0.0, -robot.g, 0.0])
    for q in [robot.pose("home"), *(random_q(robot) for _ in range(4))]:
        J = geometric_jacobian(robot, q)[:2]
        assert np.linalg.matrix_rank(J, tol=1e-9) == 2
        null = np.linalg.svd(J)[2][-1]
        tip = frames(robot, q)[-1][:3, 3]
        for h in (1e-3, 2e-3):
            moved = frames(robot, q + h * null)[-1][:3, 3]
            assert np.linalg.norm(moved - tip) < 2.0 * h**2
        assert np.allclose(frames(robot, q)[-1][:3, 3][:2], [
            sum(a * np.cos(np.sum(q[:i + 1])) for i, a in enumerate(lk.a for lk in robot.links)),
            sum(a * np.sin(np.sum(q[:i + 1])) for i, a in enumerate(lk.a for lk in robot.links))])


# -- tr-robot: seed 000 App. A ---------------------------------------------------


def test_tr_robot_com_of_link2_follows_eq_A2():
    robot, par = load("tr-robot"), tr_robot.parameters()
    for _ in range(10):
        q1, q2 = random_q(robot)
        c = com_positions(robot, (q1, q2))
        l = par["l_SP2"]
        assert np.allclose(c[1], [-l * np.cos(q2), 0.0, q1 + l * np.sin(q2)], atol=1e-12)
        assert np.allclose(c[0], [0.0, 0.0, q1], atol=1e-12)            # (A1)


def test_tr_robot_link2_turns_about_y0_eq_A4_and_gravity_is_minus_x0():
    robot = load("tr-robot")
    R1 = frames(robot, (0.0, 0.0))[1][:3, :3]
    for _ in range(3):
        Ts = frames(robot, random_q(robot))
        assert np.allclose(Ts[1][:3, 2], [0.0, 1.0, 0.0])   # joint-2 axis = y_0 (A4)
        assert np.allclose(Ts[1][:3, :3], R1)                # link 1 never turns (A3)
    assert np.allclose(robot.gravity_0, [-robot.g, 0.0, 0.0])            # (A5)


def test_tr_robot_kinetic_energy_matches_mass_matrix_A13():
    robot, par = load("tr-robot"), tr_robot.parameters()
    m1, m2, l, Izz = par["m1"], par["m2"], par["l_SP2"], par["I_zz2"]
    for _ in range(5):
        q, qd = random_q(robot), RNG.normal(size=2)
        c2 = np.cos(q[1])
        M = np.array([[m1 + m2, m2 * l * c2], [m2 * l * c2, Izz + m2 * l**2]])
        assert np.isclose(0.5 * qd @ M @ qd, kinetic_energy(robot, q, qd), rtol=1e-7)
    assert [lk.fd for lk in robot.links] == [par["F_D1"], par["F_D2"]]


# -- rrt: seed 000 Fig. 3.6 -----------------------------------------------------


def test_rrt_table_has_the_figure_pose_and_constant_parameters():
    robot = load("rrt")
    table = robot.dh_table(robot.pose("fig-3.6"))
    h1, d_star = 0.5, 0.5
    expected = np.array([[np.pi, -h1, 0.0, np.pi / 2],
                         [-np.pi / 2, 0.0, 0.0, np.pi / 2],
                         [0.0, d_star, 0.0, 0.0]])
    assert np.allclose(table, expected)


def test_rrt_figure_pose_points_the_boom_horizontally_along_x0():
    """Hand product of the table: z_2 = +x_0, TCP at (d*, 0, -h1) in K_0, h1 above the floor."""
    robot = load("rrt")
    T = frames(robot, robot.pose("fig-3.6"))[-1]
    assert np.allclose(T[:3, 2], [1.0, 0.0, 0.0])
    assert np.allclose(T[:3, 3], [0.5, 0.0, -0.5])
    assert np.allclose((robot.T_w_0 @ T)[:3, 3], [0.5, 0.0, 0.5])


# -- cylindrical-3: seed 001 §2.2.3 -----------------------------------------------


def test_cylindrical_3_reproduces_seed001_A1_A2_A3():
    robot = load("cylindrical-3")
    d1 = robot.links[0].d
    c90, s90 = np.cos(-np.pi / 2), np.sin(-np.pi / 2)
    for _ in range(5):
        th1, d2, d3 = random_q(robot)
        c, s = np.cos(th1), np.sin(th1)
        A1 = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, d1], [0, 0, 0, 1]])
        A2 = np.array([[1, 0, 0, 0], [0, c90, -s90, 0], [0, s90, c90, d2], [0, 0, 0, 1]])
        A3 = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d3], [0, 0, 0, 1]])
        T = frames(robot, (th1, d2, d3))[-1]
        assert np.allclose(T, A1 @ A2 @ A3, atol=1e-12)
        # the product multiplied out by hand
        by_hand = np.array([[c, 0, -s, -s * d3], [s, 0, c, c * d3],
                            [0, -1, 0, d1 + d2], [0, 0, 0, 1]])
        assert np.allclose(T, by_hand, atol=1e-12)


# -- articulated-6r: seed 001 §2.3.2, seed 000 §4.2.2 ---------------------------------


def geometric_jacobian(robot, q) -> np.ndarray:
    Ts = frames(robot, q)
    p = Ts[-1][:3, 3]
    cols = [np.r_[np.cross(T[:3, 2], p - T[:3, 3]), T[:3, 2]] for T in Ts[:-1]]
    return np.array(cols).T


def test_articulated_6r_wrist_centre_and_elbow_law_of_seed001():
    """o_c = o - d6 R z (kinematic decoupling) and cos q3 law with a3 := d4."""
    robot = load("articulated-6r")
    d1, a2, d4, d6 = (robot.links[0].d, robot.links[1].a, robot.links[3].d, robot.links[5].d)
    for _ in range(10):
        q = random_q(robot)
        Ts = frames(robot, q)
        o, R = Ts[6][:3, 3], Ts[6][:3, :3]
        oc = o - d6 * R[:, 2]
        assert np.allclose(oc, Ts[3][:3, 3] + d4 * Ts[3][:3, 2])   # K_3 + d4 z_3 = wrist centre
        assert np.allclose(oc, Ts[4][:3, 3]) and np.allclose(oc, Ts[5][:3, 3])
        xc, yc, zc = oc
        cos_q3 = (xc**2 + yc**2 + (zc - d1) ** 2 - a2**2 - d4**2) / (2 * a2 * d4)
        assert np.isclose(cos_q3, np.cos(q[2]))


def test_articulated_6r_named_poses_singular_or_not_as_documented():
    robot = load("articulated-6r")
    dets = {k: abs(np.linalg.det(geometric_jacobian(robot, robot.pose(k))))
            for k in ("home", "ready", "stretched")}
    assert dets["home"] > 1e-2 and dets["ready"] > 1e-2
    assert dets["stretched"] < 1e-12
    T_home = frames(robot, robot.pose("home"))[-1]
    assert np.allclose(T_home[:3, 2], [0.0, 0.0, -1.0])        # tool points down
    # "shoulder": the wrist centre on z_0 (x_c = y_c = 0), elbow and wrist bent, rank 5
    shoulder = robot.pose("shoulder")
    assert np.allclose(frames(robot, shoulder)[4][:2, 3], 0.0, atol=1e-12)
    assert shoulder[2] != 0.0 and shoulder[4] != 0.0
    assert np.linalg.matrix_rank(geometric_jacobian(robot, shoulder), tol=1e-9) == 5


def test_rv6_speed_matrix_is_inverse_transpose_and_matches_the_print():
    drive = load("articulated-6r").drive
    assert np.allclose(drive.T_G @ drive.S_G.T, np.eye(6), atol=1e-15)   # eq. (4.11)
    assert np.allclose(drive.T_G, T_G_PRINTED, atol=1e-15)
    assert drive.S_G[4, 5] == -15.0 and drive.T_G[5, 4] == 1 / 15


# -- flexible-link: seed 001 §8.3.3 ----------------------------------------------


def test_flexible_link_hangs_at_q_zero_with_restoring_torque_mgl_sin_q():
    """World-height potential of the link equals -M g l cos q1 (+ const)."""
    robot = load("flexible-link")
    lk = robot.links[0]

    def height(q):
        c = com_positions(robot, [q])[0]
        return (robot.T_w_0 @ np.r_[c, 1.0])[2]

    qs = np.linspace(-np.pi, np.pi, 73)
    V = np.array([lk.m * robot.g * height(q) for q in qs])
    assert qs[np.argmin(V)] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(V - V[36], -FLEX.Mgl * (np.cos(qs) - 1.0))
    assert np.isclose(FLEX.Mgl, lk.m * robot.g * (lk.a + lk.s[0]))


def test_flexible_link_inertia_about_the_joint_is_I_of_flex():
    """1/2 I qd^2 of seed 001 §8.3.3 equals the link's kinetic energy."""
    robot = load("flexible-link")
    for q in (0.0, 0.7, -2.0):
        assert np.isclose(kinetic_energy(robot, [q], [1.3]), 0.5 * FLEX.I * 1.3**2, rtol=1e-7)
