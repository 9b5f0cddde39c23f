"""The 3D view of a kinematics page: the arm, its velocity ellipsoid, workspace and exercise.

For dh-kinematics (seed 000 §3, seed 001 §2.2, §3.3.3, §4.1.2): the arm drawn from its DH
table (`app.lab.scene.ArmScene`), the ellipsoid of the TCP velocities unit joint rates
make (seed 001 §3.3.3, semi-axes ``ELLIPSOID_SCALE`` m per m/s), the workspace as a point
cloud computed once per robot (`app.lab.workspace_cloud.cloud`, in K_0: its node's pose
is T_w_0), and, while the student places a frame, the `FrameExercise` drawing with the
arm's own K_i left out (it would give the answer away).

>>> from app.arm.dh import frames
>>> from app.robots import shared
>>> view = KinematicsScene(shared("planar-2r"))
>>> F = frames(view.robot, [0.3, 0.5])
>>> ex = FrameExercise(view.robot, F, 1, 0.0, 0.0)
>>> names = [n.name for n in view.nodes(ex, hint=False, workspace=True)]
>>> "K1" in names, "ex_K" in names, "workspace" in names, len(view.data(ex, True)["workspace"])
(False, True, True, 1849)
"""

from __future__ import annotations

import numpy as np

from app.arm import jacobian
from app.arm.robot import Robot
from app.lab.dh_exercise import FrameExercise
from app.lab.scene import ArmScene, semi_axes_pose
from app.lab.spec import Param, SceneNode
from app.lab.workspace_cloud import cloud

__all__ = ["ELLIPSOID_SCALE", "WORKSPACE", "KinematicsScene"]

ELLIPSOID_SCALE = 0.25  # drawn semi-axis [m] per (m/s per unit joint rate)
CLOUD_COLOR = (150, 180, 230)
WORKSPACE = Param("workspace", "workspace cloud", "", 0, 1, 1, True, "the TCP over the joint "
                  "ranges (seed 001 §4.1.2)", kind="bool", route="view", group="Robot")


class KinematicsScene:
    """Nodes, poses and dynamic data of one robot's drawing (rebuild it for a new robot)."""

    def __init__(self, robot: Robot) -> None:
        self.robot, self.arm, self.cloud = robot, ArmScene(robot), cloud(robot)

    @classmethod
    def reuse(cls, old: KinematicsScene | None, robot: Robot) -> KinematicsScene:
        """``old`` if it draws the same robot (name and DH table), else a new view: the
        workspace is sampled once per robot, not per frame."""
        if old is not None and old.robot.name == robot.name and np.array_equal(
                old.robot.dh_table(), robot.dh_table()):
            return old
        return cls(robot)

    def nodes(self, exercise: FrameExercise | None, hint: bool, workspace: bool
              ) -> list[SceneNode]:
        mine = () if exercise is None else (
            f"K{exercise.i}", "tcp" if exercise.i == self.robot.n else "")
        out = [n for n in self.arm.nodes() if n.name not in mine]
        out.append(SceneNode("ellipsoid", "ellipsoid", (1.0,), (240, 120, 60), 0.35))
        if workspace:
            out.append(SceneNode("workspace", "points", (0.005,), CLOUD_COLOR, 0.5))
        return out + ([] if exercise is None else FrameExercise.nodes(hint))

    def poses(self, F: np.ndarray, q: np.ndarray, exercise: FrameExercise | None
              ) -> dict[str, np.ndarray]:
        """World poses from the DH frames F = T_0_i (n+1, 4, 4) at q (n,)."""
        T_w_0 = self.robot.T_w_0
        Fw = T_w_0 @ F
        out = self.arm.poses(Fw)
        lengths, dirs = jacobian.velocity_ellipsoid(self.robot, q, "linear")
        out["ellipsoid"] = semi_axes_pose(Fw[-1][:3, 3], T_w_0[:3, :3] @ dirs,
                                          lengths * ELLIPSOID_SCALE)
        out["workspace"] = T_w_0
        return out if exercise is None else {**out, **exercise.poses(T_w_0)}

    def data(self, exercise: FrameExercise | None, workspace: bool
             ) -> dict[str, np.ndarray | str]:
        out: dict[str, np.ndarray | str] = {"workspace": self.cloud} if workspace else {}
        return out if exercise is None else {**out, **exercise.data(self.robot.T_w_0)}
