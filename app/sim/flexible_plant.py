"""The single-link flexible-joint robot of seed 001 §8.3.3 (§7.7) simulated in MuJoCo.

Equations of motion (seed 001 §8.3.3, with §7.7's viscous friction B_l, B_m):

    I q1'' + B_l q1' + Mgl sin(q1) + k (q1 - q2) = 0       (link)
    J q2'' + B_m q2' + k (q2 - q1)              = u       (rotor, reflected)

q1 is the link angle (q1 = 0 hangs straight down, the stable rest), q2 the motor
angle reflected through the gear (§7.7: theta_m <- theta_m / r, J <- r^2 J_m), u
the motor torque [N m] reflected likewise. The seed's sentence calling q1 and q2
"the angles of the motor rotor and the link respectively" contradicts its own
equations (gravity acts on q1); we follow the equations, as app.robots.flexible_link
does.

MuJoCo realisation: link and rotor are separate bodies on coaxial hinges "q1",
"q2" about the horizontal axis z_0 (world +x) through the pivot; a fixed tendon
"spring" of length q1 - q2 with stiffness k and spring length 0 couples them
(force -k (q1 - q2) on q1, +k (q1 - q2) on q2); a motor actuator "u" acts on q2;
joint damping gives B_l and B_m; world gravity -z gives -Mgl sin(q1) with the
link's centre of mass at distance l_eff along x_1, x_1 = world -z at q1 = 0.

Only I, J, Mgl, k, B_l, B_m enter the dynamics of a fixed-axis pair, so the link
body is realised as mass m_eff = Mgl / (g l_eff) at l_eff with its own moment
I - m_eff l_eff^2 about the centre of mass; l_eff = l unless m l^2 would exceed I
(after `set_params`), then l_eff = I g / Mgl (a point mass). Masses and moments
are written into the compiled model at run time (as in app.sim.mjcf), so
`set_params` needs no recompilation.

Integrator "implicitfast" as for `app.sim.plant.Plant` (damping implicit, one
Euler-cost step). Its positions update with the new velocities (semi-implicit
Euler), which is symplectic for the undamped system: the energy oscillates by
O(omega dt) but does not drift.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from app.arm.rotations import quaternion_from_matrix
from app.robots.flexible_link import FLEX, LENGTH, RADIUS, FlexibleJointParams
from app.robots.flexible_link import make as make_link
from app.sim.mj_base import MjPlantBase
from app.sim.mjcf import INTEGRATORS, set_const

__all__ = ["FlexiblePlant"]

_NO_CONTACT = dict(contype=0, conaffinity=0, density=0.0, mass=0.0, group=1)
_ROTOR_RADIUS = 0.08   # visual [m]
_ROTOR_OFFSET = -0.06  # rotor disc behind the link along z_0 (visual) [m]
_PARAMS = ("I", "J", "k", "Mgl", "B_l", "B_m", "m", "l", "g")


class FlexiblePlant(MjPlantBase):
    """Seed 001 §8.3.3 flexible joint in MuJoCo: q = (q1 link, q2 rotor), input u [N m].

    params: `app.robots.flexible_link.FlexibleJointParams` (I, J, k, m, l, g, B_l, B_m).
    dt:     physics step [s];  integrator: as `app.sim.plant.Plant`.
    u_max:  optional motor torque limit [N m] (clamped by MuJoCo); None = unlimited.

    Accessors ``q``, ``qd``, ``qacc`` (2,) and ``t`` return copies; ``qacc`` after
    `step` belongs to the state at the start of the last step. ``u`` in `step` is
    the motor torque [N m], a scalar or (1,). State, stepping and `check`:
    `app.sim.mj_base.MjPlantBase`, shared with `app.sim.plant.Plant`.

    With the spring relaxed and the link hanging, nothing moves:

    >>> p = FlexiblePlant()
    >>> p.step(0.0, nsteps=100)
    >>> p.q.tolist(), round(p.t, 6), p.check()
    ([0.0, 0.0], 0.1, None)
    """

    n = 2
    nu = 1
    input_kind = "tau"

    def __init__(
        self,
        params: FlexibleJointParams = FLEX,
        *,
        dt: float = 1e-3,
        integrator: str = "implicitfast",
        u_max: float | None = None,
        qacc_limit: float = 1e7,
    ) -> None:
        super().__init__(qacc_limit)
        self.params = params
        model = _build_spec(dt, integrator, u_max).compile()
        self._bind(model, mujoco.MjData(model))
        self._link = model.body("link1").id
        self._rotor = model.body("rotor").id
        self._site_ids = np.array([model.site("K0").id, model.site("K1").id])
        self._apply(params)

    # -- parameters ------------------------------------------------------------
    def set_params(self, **changes: float) -> None:
        """Change any of I, J, k, Mgl, B_l, B_m (and m, l, g) at run time; state kept.

        Mgl is stored through the mass: m = Mgl / (g l). Raises ValueError naming the
        parameter for unknown names, non-finite values, I, J <= 0 or k, Mgl, B < 0.
        """
        unknown = set(changes) - set(_PARAMS)
        if unknown:
            raise ValueError(f"unknown flexible-joint parameter(s) {sorted(unknown)}; "
                             f"choose from {list(_PARAMS)}")
        p = self.params
        values = {k: float(v) for k, v in changes.items()}
        for name, v in values.items():
            if not np.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v}")
        mgl = values.pop("Mgl", None)
        p = replace(p, **values)
        if mgl is not None:
            if p.g * p.l <= 0:
                raise ValueError("Mgl needs g > 0 and l > 0 to set the mass")
            p = replace(p, m=mgl / (p.g * p.l))
        self._apply(p)

    def _apply(self, p: FlexibleJointParams) -> None:
        for name in ("I", "J"):
            if not getattr(p, name) > 0:
                raise ValueError(f"{name} must be > 0 kg m^2, got {getattr(p, name)}")
        for name in ("k", "B_l", "B_m", "m", "l", "g"):
            if not getattr(p, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(p, name)}")
        m = self.model
        mgl = p.Mgl
        if mgl <= 0.0:
            m_eff, l_eff = 0.0, p.l
        elif p.m * p.l**2 <= p.I:
            m_eff, l_eff = p.m, p.l
        else:  # not a body: keep I and Mgl with a point mass closer to the axis
            l_eff = p.I * p.g / mgl
            m_eff = mgl / (p.g * l_eff)
        i_com = max(p.I - m_eff * l_eff**2, 0.0)
        m.body_mass[self._link] = m_eff
        m.body_ipos[self._link] = (l_eff, 0.0, 0.0)
        m.body_inertia[self._link] = (i_com, i_com, i_com)
        m.body_inertia[self._rotor] = (p.J, p.J, p.J)
        m.tendon_stiffness[0] = p.k
        m.dof_damping[:] = (p.B_l, p.B_m)
        m.opt.gravity[:] = (0.0, 0.0, -p.g)
        set_const(m, self.data)
        self.params = p

    # -- state -------------------------------------------------------------------
    def energy(self) -> float:
        """Total energy [J]: 1/2 I q1'^2 + 1/2 J q2'^2 + Mgl (1 - cos q1) + 1/2 k (q1 - q2)^2."""
        p, (q1, q2), (w1, w2) = self.params, self._qpos, self._qvel
        return float(0.5 * p.I * w1 * w1 + 0.5 * p.J * w2 * w2
                     + p.Mgl * (1.0 - np.cos(q1)) + 0.5 * p.k * (q1 - q2) ** 2)

    # -- poses -----------------------------------------------------------------------
    def frames(self) -> np.ndarray:
        """(2, 4, 4) world poses of K_0 (pivot) and K_1 (link tip) at the current q."""
        return self._site_poses(self._site_ids)

    def rotor_pose(self) -> np.ndarray:
        """(4, 4) world pose of the rotor body (x axis marks the angle q2)."""
        return self._body_pose(self._rotor)


def _build_spec(dt: float, integrator: str, u_max: float | None) -> mujoco.MjSpec:
    """Link and rotor on coaxial hinges with the spring tendon (module docstring)."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {list(INTEGRATORS)}, got {integrator!r}")
    spec = mujoco.MjSpec()
    spec.modelname = "flexible-joint"
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = False
    spec.option.timestep = float(dt)
    spec.option.integrator = INTEGRATORS[integrator]
    for bit in ("mjDSBL_CONTACT", "mjDSBL_AUTORESET", "mjDSBL_ISLAND"):
        spec.option.disableflags |= int(getattr(mujoco.mjtDisableBit, bit))
    world = spec.worldbody
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.5, 1.5, 0.05],
                   rgba=[0.8, 0.8, 0.82, 1], **_NO_CONTACT)
    T = make_link().T_w_0
    base = world.add_body(name="base", pos=T[:3, 3], quat=quaternion_from_matrix(T[:3, :3]))
    base.add_site(name="K0", size=[RADIUS, 0, 0])
    base.add_geom(name="axle", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  fromto=[0, 0, 2 * _ROTOR_OFFSET, 0, 0, RADIUS], size=[0.6 * RADIUS, 0, 0],
                  rgba=[0.25, 0.25, 0.3, 1], **_NO_CONTACT)
    link = base.add_body(name="link1")
    link.explicitinertial = True
    link.mass, link.ipos, link.inertia = 1.0, [LENGTH / 2, 0, 0], [1.0, 1.0, 1.0]
    link.add_joint(name="q1", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    link.add_geom(name="link", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                  fromto=[0, 0, 0, LENGTH, 0, 0], size=[RADIUS, 0, 0],
                  rgba=[0.93, 0.55, 0.15, 1], **_NO_CONTACT)
    link.add_site(name="K1", pos=[LENGTH, 0, 0], size=[RADIUS, 0, 0])
    link.add_site(name="tcp", pos=[LENGTH, 0, 0], size=[RADIUS, 0, 0])
    rotor = base.add_body(name="rotor")
    rotor.explicitinertial = True
    rotor.mass, rotor.ipos, rotor.inertia = 1.0, [0, 0, 0], [1.0, 1.0, 1.0]
    rotor.add_joint(name="q2", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    rotor.add_geom(name="rotor", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                   fromto=[0, 0, _ROTOR_OFFSET - 0.01, 0, 0, _ROTOR_OFFSET + 0.01],
                   size=[_ROTOR_RADIUS, 0, 0], rgba=[0.3, 0.45, 0.8, 1], **_NO_CONTACT)
    rotor.add_geom(name="rotor_mark", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                   fromto=[0, 0, _ROTOR_OFFSET, _ROTOR_RADIUS, 0, _ROTOR_OFFSET],
                   size=[0.2 * RADIUS, 0, 0], rgba=[0.95, 0.95, 0.95, 1], **_NO_CONTACT)
    spring = spec.add_tendon(name="spring", stiffness=1.0, springlength=[0.0, 0.0])
    spring.wrap_joint("q1", 1.0)
    spring.wrap_joint("q2", -1.0)
    act = spec.add_actuator(name="u", target="q2", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_motor()
    if u_max is not None:
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-float(u_max), float(u_max)]
    return spec
