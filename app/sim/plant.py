"""The plant: a Robot simulated in MuJoCo, driven by motor voltages U_s or joint torques tau.

`Plant` owns one ``mujoco.MjModel``/``MjData`` pair built by `app.sim.mjcf.build_spec`
(DH factorisation A_i = J(q_i) C_i, inertia exactly as the Robot, drives as fixed
tendons; see that module). With a drive the equations of motion are seed 000
eq. (4.13)/(4.17),

    M(q) qdd + b(q, qd) = S_G [K_M U_s - M_R(Omega) - J_A dOmega],  Omega = S_G^T qd,

and without one M(q) qdd + b(q, qd) = tau (eq. 4.4a, 4.5), b including the viscous
joint friction F_D qd of eq. (4.2).

Integrator: "implicitfast" (default). It integrates the velocity-dependent forces
(joint damping F_D, and the motor friction reflected through the gear ratio squared,
S_G F_v S_G^T, the stiffest term of a geared arm) implicitly, so a 1 ms step stays
stable where an explicit step diverges (dt F_v r^2 / M > 2), at the cost of one Euler
step (RK4 costs four). A motor geared to one joint reflects its friction as joint
damping, which MuJoCo's "euler" also treats implicitly; a coupled motor's (tendon
damping) only "implicitfast" does. The reflected motor inertia is armature
(of the joint for a motor geared to one joint, else of the tendon), i.e. part of the
mass matrix, exact for every integrator. "implicitfast"
drops only the Coriolis-term derivatives, which are small at arm speeds.

Contacts are disabled (the floor is for looks). MuJoCo's auto-reset is disabled too:
a diverged state stays in place so `check` can report it and the session can pause.

State accessors ``q``, ``qd``, ``qacc`` and ``t`` return COPIES (safe to keep).
After ``step``, ``qacc`` is the acceleration MuJoCo computed for the state at the
start of the last step (MuJoCo integrates after computing it); after ``set_state``
or ``reset`` it belongs to the new state. (State, stepping and `check` are
`app.sim.mj_base.MjPlantBase`, shared with the flexible-joint plant.)

Runtime changes: `set_payload` (mass and offset of a point mass welded at K_n),
`rebuild` (new DH/inertial/drive parameters; keeps time, state, payload and input).
``model`` and ``data`` are replaced by `rebuild`: don't keep references to them.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from app.arm.robot import Robot
from app.sim.mj_base import MjPlantBase
from app.sim.mjcf import apply_exact_inertia, build_spec, constant_transform, set_const

__all__ = ["Plant"]


class Plant(MjPlantBase):
    """A Robot in MuJoCo (seed 000 §4.1-4.3): the simulated arm the controllers drive.

    robot:   the arm (`app.arm.robot.Robot`).
    dt:      physics step [s].
    drives:  if True and robot.drive is set, the input is U_s [V] (n,) through the
             motors and gear train; else it is tau (n,) [N m | N] on the joints.
    payload_mass, payload_offset: point mass [kg] at payload_offset (3,) in K_n [m].
    floor:   True (plane at world z = 0), a height [m], or False; visual only.
    integrator: "implicitfast" (default, see module docstring), "implicit", "euler", "rk4".
    limits:  enforce the joint ranges link.q_min/q_max (soft MuJoCo limits).
    qacc_limit: |qacc| above this [rad/s^2 | m/s^2] counts as divergence in `check`
             (1e7: a 10^4 rad/s velocity jump in one 1 ms step; MuJoCo's own limit is 1e10).

    A link turning about the vertical z_0 axis feels no gravity torque and stays put:

    >>> r = Robot.from_dh([[0, 0, 1.0, 0]], masses=[1.0], name="pendulum")
    >>> p = Plant(r)
    >>> p.set_state([0.0], [0.0]); p.step([0.0], nsteps=10)
    >>> p.input_kind, round(p.t, 6), p.q.round(9).tolist(), p.check()
    ('tau', 0.01, [0.0], None)
    """

    def __init__(
        self,
        robot: Robot,
        *,
        dt: float = 1e-3,
        drives: bool = True,
        payload_mass: float = 0.0,
        payload_offset: Sequence[float] = (0.0, 0.0, 0.0),
        floor: bool | float = True,
        integrator: str = "implicitfast",
        limits: bool = False,
        qacc_limit: float = 1e7,
    ) -> None:
        super().__init__(qacc_limit)
        self._opts = dict(dt=float(dt), drives=bool(drives), floor=floor,
                          integrator=integrator, limits=bool(limits))
        self._payload_mass = 0.0
        self._payload_offset = _offset(payload_offset)
        self._compile(robot)
        self.set_payload(payload_mass)

    # -- construction --------------------------------------------------------
    def _compile(self, robot: Robot) -> None:
        spec = build_spec(robot, payload_offset=self._payload_offset, **self._opts)
        model = spec.compile()
        data = mujoco.MjData(model)
        apply_exact_inertia(model, robot, data)
        self._bind(model, data)
        self.robot = robot
        self.n = robot.n
        self.nu = model.nu
        self.input_kind = "U_s" if (self._opts["drives"] and robot.drive is not None) else "tau"
        self._site_ids = np.array([model.site(f"K{i}").id for i in range(self.n + 1)])
        self._tcp_ids = np.array([model.site("tcp").id])
        self._payload_id = model.body("payload").id
        self._payload_geom = model.geom("payload").id
        self._C_n = constant_transform(robot.links[-1])
        self._guard.reset()

    def rebuild(self, robot: Robot) -> None:
        """Rebuild the MuJoCo model for new DH/inertial/drive parameters of ``robot``.

        Keeps t, the payload (mass and offset) and, where the dimensions match, q, qd
        and the held input (the input only if ``input_kind`` is unchanged); otherwise
        they start at zero. Replaces ``model`` and ``data``. A whole model compile, so
        not for every slider step of a mass (`set_payload` is; ``armlab bench plant``
        prints both).
        """
        t, kind = self.data.time, self.input_kind
        q, qd, ctrl = self.q, self.qd, self._ctrl.copy()
        self._compile(robot)
        self.set_payload(self._payload_mass)
        self.data.time = t
        if q.size == self.n:
            self._qpos[:] = q
            self._qvel[:] = qd
        if ctrl.size == self._ctrl.size and kind == self.input_kind:
            self._ctrl[:] = ctrl
        mujoco.mj_forward(self.model, self.data)

    # -- input -----------------------------------------------------------------
    @property
    def u(self) -> np.ndarray:
        """(n,) the input held now, U_s [V] or tau [N m | N] (copy, before MuJoCo's clamp)."""
        return self._ctrl.copy()

    # -- payload -----------------------------------------------------------------
    @property
    def payload_mass(self) -> float:
        """Payload point mass [kg]."""
        return self._payload_mass

    @property
    def payload_offset(self) -> np.ndarray:
        """(3,) payload position in K_n [m] (copy)."""
        return self._payload_offset.copy()

    def set_payload(self, mass: float, offset: Sequence[float] | None = None) -> None:
        """Change the payload at run time: point mass [kg] >= 0 at offset (3,) in K_n [m].

        The payload is a separate body welded to link n; mass 0 is an exactly
        massless body (allowed for a body without joints). Body mass and position
        are written into the model and the derived constants refreshed with
        mj_setConst (`app.sim.mjcf.set_const`: t, q, qd and input are kept, qacc is
        recomputed). The result is the rigid-body model of
        ``robot.with_payload(mass, offset)``, without recompiling the model.
        """
        mass = float(mass)
        if not (np.isfinite(mass) and mass >= 0.0):
            raise ValueError(f"payload mass must be a finite value >= 0 kg, got {mass}")
        if offset is not None:
            self._payload_offset = _offset(offset)
        p = self._C_n @ np.r_[self._payload_offset, 1.0]
        self.model.body_pos[self._payload_id] = p[:3]
        self.model.body_mass[self._payload_id] = mass
        self.model.body_ipos[self._payload_id] = 0.0   # the point mass sits at the body origin
        self.model.body_iquat[self._payload_id] = (1.0, 0.0, 0.0, 0.0)
        self.model.body_inertia[self._payload_id] = 0.0
        self.model.geom_rgba[self._payload_geom, 3] = 1.0 if mass > 0 else 0.0
        self._payload_mass = mass
        set_const(self.model, self.data)

    # -- poses ---------------------------------------------------------------------
    def frames(self) -> np.ndarray:
        """(n+1, 4, 4) world poses of the DH frames K_0..K_n at the current q."""
        return self._site_poses(self._site_ids)

    def frames_at(self, q: np.ndarray) -> np.ndarray:
        """(n+1, 4, 4) world poses of K_0..K_n at joint values q (n,), the state untouched.

        Forward kinematics of this arm's geometry (mj_kinematics on a second MjData),
        e.g. for a ghost arm at q_ref (hot: every frame).
        """
        kin = getattr(self, "_kin", None)
        if kin is None or kin[0] is not self.model:
            kin = self._kin = (self.model, mujoco.MjData(self.model))
        kin[1].qpos[:] = q
        return self._site_poses(self._site_ids, kin[1])

    def tcp(self) -> np.ndarray:
        """(4, 4) world pose of the tool frame K_n at the current q."""
        return self._site_poses(self._tcp_ids)[0]

    def payload_pose(self) -> np.ndarray:
        """(4, 4) world pose of the payload point (axes of link n's body)."""
        return self._body_pose(self._payload_id)

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """World poses (n, 4, 4) and lengths (n,) [m] of the link capsules, for rendering.

        Capsule i runs from the origin of K_{i-1} to the origin of K_i (it stretches
        with a prismatic joint); its pose has the origin at the midpoint and z along
        the link (x, y from K_i; z_i itself for zero-length links).
        """
        F = self.frames()
        n = self.n
        start, end = F[:-1, :3, 3], F[1:, :3, 3]
        seg = end - start
        length = np.sqrt(np.einsum("ij,ij->i", seg, seg))
        poses = np.zeros((n, 4, 4))
        poses[:, 3, 3] = 1.0
        poses[:, :3, 3] = 0.5 * (start + end)
        for i in range(n):
            R = F[i + 1, :3, :3]
            if length[i] < 1e-9:
                poses[i, :3, :3] = R
                continue
            z = seg[i] / length[i]
            x = R[:, 0] - (R[:, 0] @ z) * z
            if x @ x < 1e-12:
                x = R[:, 1] - (R[:, 1] @ z) * z
            x /= np.sqrt(x @ x)
            y = np.array([z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2],
                          z[0] * x[1] - z[1] * x[0]])
            poses[i, :3, 0], poses[i, :3, 1], poses[i, :3, 2] = x, y, z
        return poses, length

    # -- divergence guard -----------------------------------------------------------
    @property
    def qacc_limit(self) -> float:
        """|qacc| above this [rad/s^2 | m/s^2] counts as divergence in `check`."""
        return self._guard.qacc_limit

    @qacc_limit.setter
    def qacc_limit(self, value: float) -> None:
        self._guard.qacc_limit = float(value)


def _offset(v: Sequence[float]) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(3)
    if not np.isfinite(a).all():
        raise ValueError(f"payload offset must be finite, got {a.tolist()}")
    return a
