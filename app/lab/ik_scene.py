"""What the inverse-kinematics page draws (LABS.md §4.3, 3D).

The arm at the q in use; every closed-form solution of the target as a translucent
ghost arm (`app.lab.ghosts.GhostArms`, one colour per branch, the one in use
highlighted) with arrows along its joint axes z_{i−1} (the front and back solutions
of an arm without shoulder offset, and the two wrists, put their links on the same
lines: the axes show they turn the other way) and a label naming its branch and
whether it lies within the joint ranges; at a wrist singularity two more ghosts of
the family (θ4 + δ, θ6 − δ) (seed 000 Fig. 3.11); the draggable target
(`app.lab.target.target_gizmo`) and the frame X_d of the desired pose now; for a
spherical wrist the wrist centre o_c = p_d − d6 R_d z (seed 001 §2.3.2) and the vector
d6 z_6 from it to p_d; for the planar elbow its reachable annulus |a1 − a2| ≤ r ≤
a1 + a2 and, dashed, the circle inside which the joint range |q2| ≤ q2,max no longer
reaches (seed 001 §1.4.2); for the TR robot (seed 000 App. A) its reach in the x_0-z_0
plane, the stroke of the slide widened by the rod, |x| <= L (`app.arm.ik.ik_tr`), with
the gizmo bound to (x, z) in that plane; in CLIK the trail of TCP iterates and the error arrow from
the TCP to p_d; a status label at the target.

>>> from app.robots import load
>>> scene = IKScene(load("planar-2r"), analytic=True, orientation=False)
>>> [n.name for n in scene.nodes() if n.kind in ("gizmo", "polyline")]
['target', 'reach_outer', 'reach_inner', 'reach_range']
>>> scene.binds, IKScene(load("tr-robot"), analytic=True, orientation=False).binds
(('x', 'y'), ('x', 'z'))
"""

from __future__ import annotations

import math

import numpy as np

from app.arm.dh import world_frames
from app.arm.ik.prismatic import is_tr
from app.arm.robot import Robot
from app.arm.rotations import homogeneous
from app.lab.ghosts import GHOST_COLORS, GhostArms, batched_frames
from app.lab.ik_params import plane_axis
from app.lab.scene import ArmScene, arm_scale, arrow_pose
from app.lab.spec import SceneNode
from app.lab.target import POSITION, TARGET, target_gizmo

__all__ = ["IKScene"]

WRIST, ERROR, TRAIL = (150, 60, 200), (220, 40, 40), (30, 120, 220)
LABEL_LIFT = 0.035  # labels float this far above the point they name [m], ghosts' stacked
AXIS_LENGTH, AXIS_OPACITY = 0.05, 0.6  # a ghost's joint-axis arrows: per metre of arm scale


_I4 = np.eye(4)


def _at(p: np.ndarray) -> np.ndarray:
    """(4, 4) a pure translation to p (3,) [m]."""
    T = _I4.copy()
    T[:3, 3] = p
    return T


_XZ = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])  # Rx(90°)


def _stadium(robot: Robot, k: int = 48) -> tuple[tuple[float, float, float], ...]:
    """The TR robot's reach in K_0 (seed 000 (A2): x = -L cos q_2, z = q_1 + L sin q_2
    for theta_1 = d_1 = 0): half circles of radius L about the ends of the stroke
    q_1 in [q_1,min, q_1,max], joined by |x| = L; (2k + 3) points, closed."""
    L, lo, hi = robot.links[1].a, robot.links[0].q_min, robot.links[0].q_max
    a = np.linspace(0.0, math.pi, k + 1)
    top = [(L * math.cos(t), 0.0, hi + L * math.sin(t)) for t in a]       # (L, hi) -> (-L, hi)
    bottom = [(-L * math.cos(t), 0.0, lo - L * math.sin(t)) for t in a]   # (-L, lo) -> (L, lo)
    return tuple((float(x), y, float(z)) for x, y, z in (*top, *bottom, top[0]))


def _circle(r: float, z: float, k: int = 96) -> tuple[tuple[float, float, float], ...]:
    a = np.linspace(0.0, 2.0 * math.pi, k + 1)
    return tuple((float(r * math.cos(x)), float(r * math.sin(x)), z) for x in a)


class IKScene:
    """Nodes and poses of the page for ``robot`` in one mode (analytic or CLIK, with or
    without the orientation task: the gizmo binds what the task uses)."""

    def __init__(self, robot: Robot, analytic: bool, orientation: bool) -> None:
        self.robot, self.mode = robot, (analytic, orientation)
        self.arm = ArmScene(robot)
        self.scale = arm_scale(robot)
        axis = plane_axis(robot)
        self.planar = axis == 2
        # a plane of motion: the gizmo's node x-y plane is it (K_0, or turned by Rx(90°)
        # so that node y is z_0 for the TR robot), bound to its two coordinates
        self.binds = POSITION[:2] if self.planar else ("x", "z") if axis == 1 else (
            TARGET if robot.n >= 6 and (analytic or orientation) else POSITION)
        self.gizmo_frame = _XZ if axis == 1 else _I4
        self.tr_reach = _stadium(robot) if is_tr(robot) else None
        last = robot.links[-1]
        self.r6 = (np.array([last.a, last.d * math.sin(last.alpha), last.d * math.cos(last.alpha)])
                   if robot.n == 6 and robot.kinds == "RRRRRR" else None)
        self.ghosts: GhostArms | None = None
        self.Q = np.zeros((0, robot.n))
        self.family_q = np.zeros((0, robot.n))
        self.texts: list[str] = []

    # -- the ghosts -------------------------------------------------------------------------
    def show(self, solved, family: np.ndarray) -> bool:
        """Ghosts for ``solved`` (an `app.lab.ik_runtime.Solved`) and the wrist family
        (k, n); True if the node list changed (count or the one highlighted)."""
        rep = solved.report
        sols = rep.solutions if rep is not None else None
        Q = np.zeros((0, self.robot.n)) if sols is None else sols.q
        texts = []
        for i in range(len(Q)):
            # a ghost outside the joint ranges by its number only (✗): eight long labels
            # over arms that share their first links would cover each other
            if not sols.within_limits[i] and not (i == solved.index and self.mode[0]):
                texts.append(" · ".join([f"{i + 1} ✗"] + (
                    ["singular: " + ", ".join(sols.singular[i])] if sols.singular[i] else [])))
                continue
            words = [f"{i + 1} {' '.join(sols.branches[i])}"]
            if not sols.within_limits[i]:
                words.append("out of range")
            if sols.singular[i]:
                words.append("singular: " + ", ".join(sols.singular[i]))
            if i == solved.index and self.mode[0]:
                words.append("in use")
            texts.append(" · ".join(words))
        texts += [f"θ4 {d:+.0f}°, θ6 {-d:+.0f}°: same T_d" for d in (30.0, -30.0)][:len(family)]
        self.Q = np.vstack([Q, family]) if len(family) else Q
        self.family_q, self.texts = family, texts
        active = solved.index if self.mode[0] else None
        count = len(self.Q)
        if count == 0:
            changed, self.ghosts = self.ghosts is not None, None
            return changed
        if self.ghosts is None or self.ghosts.count != count:
            self.ghosts = GhostArms(self.robot, count, active=active)
            return True
        return self.ghosts.set_active(active)

    # -- nodes ------------------------------------------------------------------------------------
    def nodes(self) -> list[SceneNode]:
        s = self.scale
        out = list(self.arm.nodes())
        if self.ghosts is not None:
            out += self.ghosts.nodes()
            for k in range(self.ghosts.count):  # which way each joint turns (z_{i-1})
                out += [SceneNode(f"ghost{k}/axis{i}", "arrow", (0.004 * s,), GHOST_COLORS[k],
                                  AXIS_OPACITY) for i in range(1, self.robot.n + 1)]
            out += [SceneNode(f"ghost{k}/label", "label") for k in range(self.ghosts.count)]
        out += [target_gizmo(self.binds, scale=0.25 * s),
                SceneNode("X_d", "frame", (0.12 * s,), label="X_d")]
        if self.r6 is not None:
            out += [SceneNode("o_c", "sphere", (0.02 * s,), WRIST, label="o_c"),
                    SceneNode("d6_z6", "arrow", (0.006 * s,), WRIST, label="d6 z6")]
        if self.planar and self.robot.n == 2:
            a1, a2 = (abs(lk.a) for lk in self.robot.links)
            z = sum(lk.d for lk in self.robot.links)
            q2 = max(abs(self.robot.links[1].q_min), abs(self.robot.links[1].q_max))
            r_range = math.sqrt(max(a1 * a1 + a2 * a2 + 2 * a1 * a2 * math.cos(q2), 0.0))
            out += [SceneNode("reach_outer", "polyline", (0.004,), (90, 90, 90),
                              points=_circle(a1 + a2, z)),
                    SceneNode("reach_inner", "polyline", (0.004,), (90, 90, 90),
                              points=_circle(abs(a1 - a2), z)),
                    SceneNode("reach_range", "polyline", (0.003,), (200, 90, 30),
                              points=_circle(r_range, z), style="dashed")]
        if self.tr_reach is not None:
            out.append(SceneNode("reach_outer", "polyline", (0.004,), (90, 90, 90),
                                 points=self.tr_reach))
        if not self.mode[0]:
            out += [SceneNode("trail", "polyline", (0.004,), TRAIL),
                    SceneNode("error", "arrow", (0.006 * s,), ERROR)]
        out.append(SceneNode("status", "label"))
        return out

    def _ghost_poses(self) -> dict[str, np.ndarray]:
        """The ghosts' node and label poses (kept while the ghosts' joint vectors stay)."""
        key = (self.ghosts, self.Q)
        if getattr(self, "_ghost_key", (None, None))[0] is not key[0] or \
                self._ghost_key[1] is not key[1]:
            F = batched_frames(self.robot, self.Q)
            poses = dict(zip(self.ghosts.names, self.ghosts.pose_array(self.Q, F), strict=True))
            length = AXIS_LENGTH * self.scale
            for k in range(len(F)):
                for i in range(1, self.robot.n + 1):
                    poses[f"ghost{k}/axis{i}"] = arrow_pose(F[k, i - 1, :3, 3],
                                                            length * F[k, i - 1, :3, 2])
            # above the elbow (the end of link 2), stacked: ghosts whose links coincide
            # (front and back of an arm without shoulder offset, a wrist flip) read apart
            for k, elbow in enumerate(F[:, min(2, self.robot.n - 1), :3, 3]):
                poses[f"ghost{k}/label"] = _at(elbow + (0.0, 0.0, LABEL_LIFT * (2 + k)))
            self._ghost_key, self._ghost_cache = key, poses
        return self._ghost_cache

    def wrist_centre(self, p: np.ndarray, R: np.ndarray) -> np.ndarray:
        """o_c = p − R r_6 (r_6 = d6 z for a6 = α6 = 0) in K_0 [m]; NaN without a wrist."""
        return p - R @ self.r6 if self.r6 is not None else np.full(3, np.nan)

    def poses(self, q: np.ndarray, p_d: np.ndarray, T_d: np.ndarray,
              o_c: np.ndarray) -> dict[str, np.ndarray]:
        """World poses by name: the arm at q, the ghosts, the target (its node frame K_0:
        the gizmo sits at T_w_0 times the sliders' pose), X_d = (p_d, R_d), o_c, arrows."""
        W = self.robot.T_w_0
        out = self.arm.poses(world_frames(self.robot, q))
        if self.ghosts is not None:
            out.update(self._ghost_poses())
        X_d = W @ homogeneous(T_d[:3, :3], p_d)
        out["target"], out["X_d"] = W @ self.gizmo_frame, X_d
        if self.r6 is not None:
            oc = W[:3, :3] @ o_c + W[:3, 3]
            out["o_c"] = _at(oc)
            out["d6_z6"] = arrow_pose(oc, X_d[:3, 3] - oc)
        if self.planar and self.robot.n == 2:
            for name in ("reach_outer", "reach_inner", "reach_range"):
                out[name] = W.copy()
        if self.tr_reach is not None:
            out["reach_outer"] = W.copy()
        if not self.mode[0]:
            tcp = out["tcp"][:3, 3]
            out["trail"] = _I4.copy()
            out["error"] = arrow_pose(tcp, X_d[:3, 3] - tcp)
        out["status"] = _at(X_d[:3, 3] + (0.0, 0.0, 3 * LABEL_LIFT))
        return out

    def data(self, trail: np.ndarray, message: str) -> dict[str, np.ndarray | str]:
        """The dynamic geometry: the TCP trail (M, 3) in the world from K_0 points, the
        ghost labels, the status text."""
        W = self.robot.T_w_0
        out: dict[str, np.ndarray | str] = {"status": message}
        if not self.mode[0]:
            out["trail"] = trail @ W[:3, :3].T + W[:3, 3]
        for k, text in enumerate(self.texts[:0 if self.ghosts is None else self.ghosts.count]):
            out[f"ghost{k}/label"] = text
        return out
