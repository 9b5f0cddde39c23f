"""Robot -> Pinocchio model: the fast model engine inside the control loop.

A DH link factors as A_i(q) = J(q) C_i (seed 000 eq. 3.1), where J(q) is the
pure joint motion (Rot(z, q) for revolute, Trans(z, q) for prismatic; both
commute with Rot(z, theta_i) Trans(z, d_i)) and C_i = Rot(z, theta_i)
Trans(z, d_i) Trans(x, a_i) Rot(x, alpha_i) is constant. So Pinocchio joint i
sits at DH frame K_{i-1}, moves about/along its z axis, and the next joint's
placement is C_i. The link's inertia, given about its centre of mass in K_i
axes (seed 000 §4.1.3), is moved into the joint frame by C_i.

Frames ``K0`` ... ``Kn`` are added as operational frames at the DH frames, so
``data.oMf[model.getFrameId("Kn")]`` is T_0_n.

Pinocchio's world frame is K_0; gravity is set to ``robot.gravity_0``.
Viscous joint friction F_D is not part of Pinocchio's rigid-body algorithms:
callers add ``fd * qd`` (see `friction`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from app.arm.robot import Link, Robot

__all__ = ["build_model", "constant_part", "friction"]


def constant_part(link: Link) -> pin.SE3:
    """C_i = Rz(theta_off) Tz(d_off) Tx(a) Rx(alpha): DH transform at q = 0."""
    theta, d, a, alpha = link.dh(0.0)
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    R = np.array([[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0.0, sa, ca]])
    p = np.array([a * ct, a * st, d])
    return pin.SE3(R, p)


def build_model(robot: Robot) -> pin.Model:
    """A Pinocchio model of ``robot`` with joints "q1".."qn" and frames "K0".."Kn"."""
    model = pin.Model()
    model.name = robot.name
    model.gravity.linear = np.asarray(robot.gravity_0, dtype=float)
    parent = 0
    placement = pin.SE3.Identity()
    model.addFrame(pin.Frame("K0", 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    for i, link in enumerate(robot.links, start=1):
        joint = pin.JointModelRZ() if link.kind == "R" else pin.JointModelPZ()
        jid = model.addJoint(parent, joint, placement, f"q{i}")
        C = constant_part(link)
        com = C.act(link.s)
        inertia = C.rotation @ link.I @ C.rotation.T
        model.appendBodyToJoint(jid, pin.Inertia(link.m, com, inertia), pin.SE3.Identity())
        model.lowerPositionLimit[jid - 1] = link.q_min
        model.upperPositionLimit[jid - 1] = link.q_max
        model.addFrame(pin.Frame(f"K{i}", jid, 0, C, pin.FrameType.OP_FRAME))
        parent, placement = jid, C
    return model


def friction(robot: Robot, qd: np.ndarray) -> np.ndarray:
    """(n,) viscous joint friction torques F_D qd of seed 000 eq. (4.2)."""
    return np.array([lk.fd for lk in robot.links]) * np.asarray(qd, dtype=float)
