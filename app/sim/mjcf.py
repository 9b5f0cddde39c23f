"""Robot -> MuJoCo model (`mujoco.MjSpec`): the plant's rigid bodies, joints and drives.

Kinematics. A DH link factors as A_i(q) = J(q_i) C_i (seed 000 eq. 3.1, the same
factorisation as `app.robots.pinocchio_model`): J(q) = Rot(z, q) for a revolute
joint or Trans(z, q) for a prismatic one, and C_i = Rot(z, theta_i) Trans(z, d_i)
Trans(x, a_i) Rot(x, alpha_i) is constant (the joint value q_i = 0). So MuJoCo body
"link<i>" has the frame K_{i-1} at q = 0, a hinge ("R") or slide ("P") joint "q<i>"
along its local z through its origin, and is placed in body "link<i-1>" by C_{i-1}.
Theta and d offsets live in the placements, so ``qpos == q`` exactly. The base body
"base" is the frame K_0, placed in the world at ``robot.T_w_0``; gravity is -z of the
world, hence ``robot.gravity_0`` in K_0. Sites "K0".."Kn" sit at the DH frames and
"tcp" at K_n.

Inertia. Link i (seed 000 §4.1.3: mass m_i, centre of mass s_i in K_i, tensor I_SP,i
about the centre of mass in K_i axes) belongs to body "link<i>" whose frame is
K_{i-1} J(q_i); there the centre of mass is C_i s_i and the tensor R_Ci I R_Ci^T.
MuJoCo stores it diagonalised (principal moments and their axes), and its compiler
refuses moving bodies with zero mass or moments and tensors that violate the
triangle inequality (point masses, planar "I_zz only" links). So the spec carries
an admissible stand-in and `apply_exact_inertia` writes the exact principal moments
and masses into the compiled model (MuJoCo's runtime has no such checks) and then
refreshes the derived constants with ``mj_setConst``. The dynamics are therefore
EXACTLY those of the Robot (tests compare with Pinocchio and app.arm.dynamics).

Drives (seed 000 §4.2-4.3). One fixed tendon "motor<k>" per motor whose length is
the motor angle Omega_k = sum_j S_G[j, k] q_j (Omega = T_G^-1 qd = S_G^T qd, eq. 4.8,
4.11), with armature J_A[k] (motor inertia, eq. 4.7), damping F_v[k] and frictionloss
F_c[k] (M_R(Omega) = F_v Omega + F_c sign Omega); a motor geared to a single joint
carries J_A and F_v as that joint's armature and damping instead (`_add_drive`). A
motor actuator "u<k>" on tendon k with gear K_M[k] takes ctrl = U_s[k] in
[-U_max, U_max] (eq. 4.6). The tendon maps
forces back with its Jacobian S_G^T, so the joint side reads

    M qdd + b = S_G [K_M U_s - M_R(Omega) - J_A dOmega]          (eq. 4.12, 4.13)

which is eq. (4.17) once solved for qdd. Without a drive the actuators are joint
motors with gear 1 (input tau [N m | N]) and no armature. Viscous joint friction
F_D (link.fd, eq. 4.2) is MuJoCo joint damping.

Geometry is visual only: capsules along each link, spheres at the joints, a
floor plane; every geom has contype = conaffinity = 0 and no mass, and contacts
are disabled in the options.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from app.arm.dh import link_transform
from app.arm.robot import Link, Robot
from app.arm.rotations import quaternion_from_matrix

__all__ = [
    "INTEGRATORS",
    "ExactInertia",
    "apply_exact_inertia",
    "build_spec",
    "constant_transform",
    "link_inertia",
    "reach",
    "set_const",
]

INTEGRATORS: dict[str, mujoco.mjtIntegrator] = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}

# Admissible stand-in for a zero mass / zero principal moment at compile time only.
_STAND_IN = 1e-6
_NO_CONTACT = dict(contype=0, conaffinity=0, density=0.0, mass=0.0, group=1)
_LINK_RGBA = (0.93, 0.55, 0.15, 1.0)
_JOINT_RGBA = (0.25, 0.25, 0.3, 1.0)


def constant_transform(link: Link) -> np.ndarray:
    """(4, 4) C_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) at q_i = 0 (seed 000 eq. 3.1)."""
    return link_transform(link, 0.0)


@dataclass(frozen=True)
class ExactInertia:
    """Link i's inertial data in body "link<i>" (frame K_{i-1} J(q_i)), MuJoCo style.

    mass [kg]; ipos (3,) centre of mass C_i s_i [m]; iquat (4,) principal axes
    (w, x, y, z); principal (3,) exact principal moments [kg m^2] (>= 0).
    """

    mass: float
    ipos: np.ndarray
    iquat: np.ndarray
    principal: np.ndarray


def link_inertia(link: Link) -> ExactInertia:
    """Link inertia moved from K_i (seed 000 §4.1.3) into the body frame K_{i-1} by C_i.

    I_body = R_C I_SP R_C^T, centre of mass C_i s_i, then diagonalised.
    """
    C = constant_transform(link)
    R = C[:3, :3]
    tensor = R @ link.I @ R.T
    tensor = 0.5 * (tensor + tensor.T)
    principal, axes = np.linalg.eigh(tensor)
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1.0
    scale = max(float(np.abs(principal).max()), 1.0)
    principal = np.where(np.abs(principal) < 1e-15 * scale, 0.0, principal)
    if principal.min() < 0:
        raise ValueError(f"link {link.name or '?'}: inertia tensor is not positive "
                         f"semi-definite (principal moments {principal.tolist()})")
    return ExactInertia(link.m, C[:3, :3] @ link.s + C[:3, 3], quaternion_from_matrix(axes),
                        principal)


def reach(robot: Robot) -> float:
    """A length scale of the arm [m]: sum of |p_i| at q = 0, at least 0.1 m."""
    total = sum(float(np.linalg.norm(constant_transform(lk)[:3, 3])) for lk in robot.links)
    return max(total, 0.1)


def build_spec(
    robot: Robot,
    *,
    dt: float = 1e-3,
    drives: bool = True,
    payload_offset: Sequence[float] = (0.0, 0.0, 0.0),
    floor: bool | float = True,
    integrator: str = "implicitfast",
    limits: bool = False,
) -> mujoco.MjSpec:
    """The MjSpec of ``robot`` (see the module docstring for the construction).

    drives:  use robot.drive (U_s input, tendons) if it has one, else joint torques.
    payload_offset: (3,) position of the payload point mass in K_n [m]; the body
             "payload" is welded to link n with mass 0 until `Plant.set_payload`.
    floor:   True for a plane at world z = 0, a float for a plane at that height,
             False for none (visual only either way).
    limits:  enforce link.q_min/q_max as MuJoCo joint limits (soft constraints).
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {list(INTEGRATORS)}, got {integrator!r}")
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    spec = mujoco.MjSpec()
    spec.modelname = robot.name or "robot"
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.fusestatic = False
    spec.compiler.autolimits = False
    opt = spec.option
    opt.timestep = float(dt)
    opt.integrator = INTEGRATORS[integrator]
    opt.gravity = [0.0, 0.0, -float(robot.g)]
    opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ISLAND)  # one tree: islands cost only

    size = reach(robot)
    radius = float(np.clip(0.03 * size, 0.006, 0.05))
    world = spec.worldbody
    if floor is not False:
        height = 0.0 if floor is True else float(floor)
        world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, pos=[0, 0, height],
                       size=[2 * size, 2 * size, 0.05], rgba=[0.8, 0.8, 0.82, 1], **_NO_CONTACT)
    T = robot.T_w_0
    base = world.add_body(name="base", pos=T[:3, 3], quat=quaternion_from_matrix(T[:3, :3]))
    base.add_site(name="K0", size=[0.5 * radius, 0, 0])
    base.add_geom(name="base", type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[0, 0, -radius],
                  size=[2.2 * radius, radius, 0], rgba=_JOINT_RGBA, **_NO_CONTACT)

    parent, placement = base, np.eye(4)
    drive = robot.drive if drives else None
    for i, link in enumerate(robot.links, start=1):
        C = constant_transform(link)
        if link.kind == "P":  # visual rail of the slide, fixed in the parent body
            lo = placement @ np.array([0.0, 0.0, link.q_min, 1.0])
            hi = placement @ np.array([0.0, 0.0, link.q_max, 1.0])
            if np.linalg.norm(hi[:3] - lo[:3]) > 1e-9:
                parent.add_geom(name=f"rail{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                fromto=np.r_[lo[:3], hi[:3]], size=[0.6 * radius, 0, 0],
                                rgba=_JOINT_RGBA, **_NO_CONTACT)
        body = parent.add_body(name=f"link{i}", pos=placement[:3, 3],
                               quat=quaternion_from_matrix(placement[:3, :3]))
        inertial = link_inertia(link)
        body.explicitinertial = True
        body.mass = max(inertial.mass, _STAND_IN)
        body.ipos = inertial.ipos
        body.iquat = inertial.iquat
        body.inertia = np.full(3, max(float(inertial.principal.max()), _STAND_IN))
        jtype = mujoco.mjtJoint.mjJNT_HINGE if link.kind == "R" else mujoco.mjtJoint.mjJNT_SLIDE
        joint = body.add_joint(name=f"q{i}", type=jtype, axis=[0, 0, 1], damping=link.fd)
        if limits:
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            joint.range = [link.q_min, link.q_max]
        body.add_geom(name=f"joint{i}", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                      size=[1.4 * radius, 0, 0], rgba=_JOINT_RGBA, **_NO_CONTACT)
        if np.linalg.norm(C[:3, 3]) > 1e-9:
            body.add_geom(name=f"capsule{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                          fromto=np.r_[0.0, 0.0, 0.0, C[:3, 3]], size=[radius, 0, 0],
                          rgba=_LINK_RGBA, **_NO_CONTACT)
        body.add_site(name=f"K{i}", pos=C[:3, 3], quat=quaternion_from_matrix(C[:3, :3]),
                      size=[0.5 * radius, 0, 0])
        parent, placement = body, C

    parent.add_site(name="tcp", pos=placement[:3, 3],
                    quat=quaternion_from_matrix(placement[:3, :3]), size=[0.5 * radius, 0, 0])
    p = placement @ np.r_[np.asarray(payload_offset, dtype=float).reshape(3), 1.0]
    payload = parent.add_body(name="payload", pos=p[:3])
    payload.explicitinertial = True
    payload.mass = 0.0
    payload.add_geom(name="payload", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                     size=[1.8 * radius, 0, 0], rgba=[0.2, 0.45, 0.85, 0.0], **_NO_CONTACT)

    if drive is None:
        for i in range(1, robot.n + 1):
            act = spec.add_actuator(name=f"u{i}", target=f"q{i}",
                                    trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_motor()
    else:
        _add_drive(spec, drive, dt)
    return spec


def _add_drive(spec: mujoco.MjSpec, drive, dt: float) -> None:
    """Tendons Omega = S_G^T q and voltage-driven motors (seed 000 eq. 4.6-4.13).

    A motor geared to ONE joint (column k of S_G has the single entry s at joint j, so
    Omega_k = s q_j) reflects its inertia and viscous friction onto that joint as
    J_A[k] s^2 and F_v[k] s^2: the same terms of M and b as tendon armature and
    damping (S_G J_A S_G^T, S_G F_v S_G^T are diagonal there), carried by the joint's
    armature and damping, which MuJoCo adds to the mass matrix diagonal and
    integrates implicitly at a fraction of the tendon's cost (hot: a tendon's
    constraint rows are a large share of a step). Coupled motors (a column with
    several entries, e.g. a wrist differential) keep them on the tendon. Every motor
    keeps its tendon: its length is Omega_k, it carries the dry friction F_c[k] and
    the actuator.
    """
    S_G = np.asarray(drive.S_G)
    for k in range(drive.n):
        geared = np.flatnonzero(S_G[:, k])
        J_A, F_v = float(drive.J_A[k]), float(drive.F_v[k])
        if len(geared) == 1:
            s = float(S_G[geared[0], k])
            joint = spec.joint(f"q{geared[0] + 1}")
            joint.armature += J_A * s * s
            joint.damping[0] += F_v * s * s
            J_A = F_v = 0.0
        tendon = spec.add_tendon(name=f"motor{k + 1}", armature=J_A, damping=F_v,
                                 frictionloss=float(drive.F_c[k]))
        # Dry friction as a stiff soft constraint: the shortest time constant MuJoCo
        # advises (2 dt) and impedance 0.99, so a joint below breakaway creeps at
        # ~1e-5 of its unopposed acceleration per (1/s) instead of ~1e-3 by default.
        tendon.solref_friction = [2.0 * dt, 1.0]
        tendon.solimp_friction = [0.99, 0.99, 0.001, 0.5, 2.0]
        for j in range(drive.n):
            if S_G[j, k] != 0.0:
                tendon.wrap_joint(f"q{j + 1}", float(S_G[j, k]))
        act = spec.add_actuator(name=f"u{k + 1}", target=f"motor{k + 1}",
                                trntype=mujoco.mjtTrn.mjTRN_TENDON)
        act.set_to_motor()
        act.gear = [float(drive.K_M[k]), 0, 0, 0, 0, 0]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-float(drive.U_max[k]), float(drive.U_max[k])]


def set_const(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """mj_setConst (derived constants after a run-time change of masses) keeping the state.

    mj_setConst evaluates the model at qpos0 in ``data``; the integration state
    (time, qpos, qvel, act, ctrl, warm start, ...) is saved and restored around it
    and mj_forward recomputes qacc and the poses: far cheaper than a fresh MjData
    (a payload slider calls it).
    """
    what = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(model, what))
    mujoco.mj_getState(model, data, state, what)
    mujoco.mj_setConst(model, data)
    mujoco.mj_setState(model, data, state, what)
    mujoco.mj_forward(model, data)


def apply_exact_inertia(model: mujoco.MjModel, robot: Robot, data: mujoco.MjData) -> None:
    """Write link masses and principal moments exactly as the Robot has them; `set_const`."""
    for i, link in enumerate(robot.links, start=1):
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"link{i}")
        inertial = link_inertia(link)
        model.body_mass[bid] = inertial.mass
        model.body_inertia[bid] = inertial.principal
        model.body_iquat[bid] = inertial.iquat
    set_const(model, data)
