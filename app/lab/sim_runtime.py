"""Plant-in-the-loop runtimes: a lab's builders, its parameter routes, `app.sim.loop.Loop`.

A lab declares where each parameter goes (`app.lab.spec.Param.route`) and
supplies small builders, pure functions of the parameters:

=============================  ======================================================
``build_model(params)``        what the controller computes with (a `RobotModel` of
                               the nominal robot, the flexible joint's parameters)
``build_plant(params, model)``     the plant (MuJoCo)
``plant_change(params, model)``    the plant's new state of affairs, as a commit
``build_controller(params, model)``  the controller
``gains(params)``              the live gains: ``controller.set_gains(**gains)``
``build_scenario(params, model)``  the desired motion
``sample(meas, ref, u)``       the recorded signal values (``signal_names`` order)
=============================  ======================================================

`SimRuntime.update` applies a change route by route: it first builds every new
part the routes name (a bad value raises there and changes nothing), sets the
gains (a controller's ``set_gains`` is all-or-nothing), then commits in a fixed
order: params, model, plant, controller, scenario. "rebuild" (and "") builds
everything anew at t = 0; "model" rebuilds the model, changes the plant and
rebuilds the controller on it, state going on; "view" touches nothing physical.

`ArmSimRuntime` supplies the builders of a rigid arm (`app.sim.plant.Plant`)
from three smaller ones: ``robot_of`` (the nominal robot, ``params["robot"]``),
``plant_robot`` (the plant's robot: ``params["model_error"]`` scales its inertia) and
``payload`` (``params["payload"]`` kg at the flange), and draws the arm, the payload
and a ghost arm of a controller signal. Actions: ``act_step`` (the next target now)
and ``act_drop_load`` (the load falls off), offered by a lab that declares them.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from app.arm.dh import world_frames
from app.arm.robot import Robot
from app.control.base import Controller, Measurement, Setpoint
from app.control.model import RobotModel
from app.lab.paths import Trail
from app.lab.runtime import LabRuntime
from app.lab.scene import ArmScene
from app.lab.spec import ParamError, Route, SceneNode, Shape
from app.robots import shared
from app.sim.loop import Loop, PlantLike
from app.sim.plant import Plant
from app.sim.scenario import Scenario

__all__ = ["ArmSimRuntime", "SimRuntime", "same_geometry", "same_robot"]

GHOST_COLOR = (30, 150, 80)
GHOST_OPACITY = 0.45
PAYLOAD_COLOR = (200, 60, 60)
TRAIL_COLOR = (220, 120, 20)
PATH_COLOR = (40, 40, 40)
TRAIL_EVERY = 5  # records per trail point (50 Hz at the default 4 ms)


class SimRuntime(LabRuntime):
    """A lab that runs a plant, a controller and a scenario through `Loop`.

    ``q0`` (n,) is where the arm starts after every reset (at rest): `start_pose`.
    """

    #: Names of the recorded signals, in `sample` order (subclasses set it).
    signal_names: tuple[str, ...] = ()

    def __init__(self, params: Mapping[str, Any], **options: Any) -> None:
        super().__init__(params, **options)
        self._install(self._assemble(self.params))

    # -- builders (pure: they read params and the model, never change the running lab) --
    def build_model(self, params: Mapping[str, Any]) -> Any:
        """What the controller computes with (default: nothing)."""
        return None

    @abstractmethod
    def build_plant(self, params: Mapping[str, Any], model: Any) -> PlantLike:
        """A new plant for ``params``."""

    def plant_change(self, params: Mapping[str, Any], model: Any) -> Callable[[], None]:
        """The change of the running plant that ``params`` ask for (route "plant" or
        "model"), built now and returned as a commit that cannot fail."""
        raise TypeError(f"{type(self).__name__} routes a parameter to the plant but has no "
                        "plant_change builder")

    @abstractmethod
    def build_controller(self, params: Mapping[str, Any], model: Any) -> Controller:
        """A new controller for ``params`` (routes "controller", "model", "rebuild")."""

    def gains(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """The live gains of the running controller (route "gains")."""
        return {}

    @abstractmethod
    def build_scenario(self, params: Mapping[str, Any], model: Any) -> Scenario:
        """The desired motion for ``params`` (route "scenario")."""

    def start_pose(self, model: Any, scenario: Scenario) -> np.ndarray:
        """(n,) where the plant starts at t = 0: the scenario's first set point."""
        return scenario.start

    def guard(self) -> str | None:
        """A lab's own divergence test on the physics, run with every plant check."""
        return None

    @abstractmethod
    def sample(self, meas: Measurement, ref: Setpoint, u: np.ndarray) -> tuple:
        """Recorded values at one sample, in `signal_names` order."""

    # -- building and committing ---------------------------------------------------
    def _assemble(self, params: Mapping[str, Any]) -> tuple:
        """Every part for ``params``, built before anything is replaced."""
        model = self.build_model(params)
        scenario = self.build_scenario(params, model)
        return (model, self.build_plant(params, model), self.build_controller(params, model),
                scenario, self.start_pose(model, scenario))

    def _install(self, parts: tuple) -> None:
        self.model, plant, controller, scenario, q0 = parts
        self.start(plant, controller, scenario, q0)

    def update(self, params: Mapping[str, Any], changed: Mapping[str, Route]) -> dict[str, Any]:
        routes = set(changed.values())
        try:
            if routes & {"rebuild", ""}:
                parts = self._assemble(params)
                self.params = dict(params)
                self._install(parts)
                self.log.emit(0.0, "info", f"{', '.join(sorted(changed))}: a new model, t = 0")
                return dict(self.params)
            model = self.build_model(params) if "model" in routes else self.model
            plant = self.plant_change(params, model) if routes & {"plant", "model"} else None
            controller = (self.build_controller(params, model)
                          if routes & {"controller", "model"} else None)
            scenario = self.build_scenario(params, model) if "scenario" in routes else None
            if "gains" in routes and controller is None:
                self.controller.set_gains(**self.gains(params))  # all or nothing
        except ParamError:
            raise
        except (ValueError, KeyError) as exc:
            raise ParamError(", ".join(sorted(changed)), str(exc)) from None
        # -- commit: nothing below can fail ------------------------------------------
        self.params = dict(params)
        self.model = model
        if plant is not None:
            plant()
        if controller is not None:
            self.replace_controller(controller)
        if scenario is not None:
            self.replace_scenario(scenario)
        if "view" in routes:
            self.scene_version += 1
        return dict(self.params)

    def start(self, plant: PlantLike, controller: Controller, scenario: Scenario,
              q0: np.ndarray) -> None:
        """Install the parts, place the arm at q0 and start at t = 0 with a fresh history."""
        self.plant, self.controller, self.scenario = plant, controller, scenario
        self.q0 = np.array(q0, dtype=float)
        self._new_loop()
        self.restart()
        self.new_recorder()
        self.pause_reason = None  # a fresh start at t = 0 (a rebuild) is not paused

    def _new_loop(self) -> None:
        self.loop = Loop(self.plant, self.controller, self.scenario, on_record=self._record,
                         record_period=self.record_period, guard=self.guard)

    def replace_controller(self, controller: Controller) -> None:
        """Swap in a new controller (e.g. another sampling period) at the current state.

        Time and the plant state go on; the controller starts from the current
        measurement, the scenario catches up with the current time.
        """
        self.controller = controller
        self._new_loop()

    def replace_scenario(self, scenario: Scenario) -> None:
        """Swap in a new desired motion; it starts at the current time."""
        self.scenario = self.loop.scenario = scenario

    def act_step(self) -> None:
        """The action "step": the scenario jumps to its next target now."""
        self.scenario.trigger(self.t)
        self.log.emit(self.t, "info", "step: next target now")

    def _record(self, t: float, meas: Measurement, ref: Setpoint, u: np.ndarray) -> None:
        self.recorder.append(t, self.sample(meas, ref, u))

    @property
    def t(self) -> float:
        return self.plant.t

    def signal_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        vals = self._now()
        return [(name, np.shape(v)) for name, v in zip(self.signal_names, vals, strict=True)]

    def _now(self) -> tuple:
        meas = Measurement(self.plant.t, self.plant.q, self.plant.qd)
        return self.sample(meas, self.scenario.setpoint(self.plant.t), self.loop.u)

    def values(self) -> dict[str, Any]:
        out = {"q": self.plant.q, "qd": self.plant.qd}
        # copies: a sample's values may be views the controller writes again (its signals);
        # a read-only array is a kept value nobody writes (`LabRuntime.state` reuses its lists)
        out.update((name, v.copy() if isinstance(v, np.ndarray) and v.flags.writeable else v)
                   for name, v in zip(self.signal_names, self._now(), strict=True))
        return out

    def advance(self, seconds: float) -> None:
        reason = self.loop.run(seconds)
        if reason is not None:
            self.pause(reason)

    def restart(self) -> None:
        self.plant.reset(self.q0)
        self.loop.reset()


def same_geometry(a: Robot, b: Robot) -> bool:
    """True if two robots have the same DH chain and base mounting (masses may differ)."""
    return (a.n == b.n and np.array_equal(a.T_w_0, b.T_w_0) and all(
        (x.kind, x.theta, x.d, x.a, x.alpha) == (y.kind, y.theta, y.d, y.a, y.alpha)
        for x, y in zip(a.links, b.links, strict=True)))


def _same_fields(a: Any, b: Any) -> bool:
    """Equal dataclass instances, numpy fields compared by value."""
    if a is b:
        return True
    if a is None or b is None or type(a) is not type(b):
        return False
    return all(np.array_equal(getattr(a, f), getattr(b, f)) if isinstance(getattr(a, f),
               np.ndarray) else getattr(a, f) == getattr(b, f)
               for f in a.__dataclass_fields__)


def same_robot(a: Robot, b: Robot) -> bool:
    """True if two robots are the same model: geometry, every link's inertial and
    friction data and the drive (a plant need not be rebuilt)."""
    return a is b or (same_geometry(a, b) and _same_fields(a.drive, b.drive) and all(
        _same_fields(x, y) for x, y in zip(a.links, b.links, strict=True)))


class ArmSimRuntime(SimRuntime):
    """A `SimRuntime` of a rigid arm (`app.sim.plant.Plant`) with the standard scene.

    The model is a `RobotModel` of ``robot_of(params)`` (the nominal robot,
    ``self.nominal``); the plant is ``plant_robot(params, nominal)`` carrying
    ``payload(params)`` kg at the flange. A "plant" change rebuilds MuJoCo's model
    only if the plant's robot really changes (`same_robot`) and moves the payload.

    The scene is the plant's arm (`ArmScene` posed at ``plant.frames()``), a
    payload sphere at the flange while the payload mass is > 0, and, if
    ``ghost_signal`` names a controller signal (q_ref, q_R), a translucent ghost
    arm posed by forward kinematics of the nominal robot at that signal: the
    plant's own MuJoCo kinematics when both arms have the same geometry, else
    app.arm.dh.world_frames (T_w_0 T_0_i).

    The spec declares units for the RV6 drive (U_s [V]); on a robot without a drive the
    page shows torque units (`app.lab.spec.direct_drive_unit`), or ``drive_units``
    (signal -> unit) where that rule does not fit.

    Paths (`app.lab.paths`): with ``trail_seconds`` > 0 the scene has the polyline
    "tcp_trail", the TCP's last ``trail_seconds`` (a point every ``TRAIL_EVERY`` records);
    with ``path_node`` the polyline "tcp_path", the world points `reference_path` gives
    (the path the TCP should follow). Both are dynamic nodes (`scene_data`).
    """

    ghost_signal: str | None = None
    drive_units: Mapping[str, str] = {}
    trail_seconds: float = 0.0
    path_node: bool = False

    # -- the three small builders ----------------------------------------------------
    def robot_of(self, params: Mapping[str, Any]) -> Robot:
        """The nominal robot (what the controller believes): the catalogue's ``robot``."""
        return shared(params["robot"])

    def plant_robot(self, params: Mapping[str, Any], nominal: Robot) -> Robot:
        """The plant's robot: the nominal one with its link masses and inertias scaled by
        ``params["model_error"]`` (M / M~; default 1: the model is exact)."""
        f = float(params.get("model_error", 1.0))
        return nominal if f == 1.0 else nominal.scaled_inertia(f)

    def payload(self, params: Mapping[str, Any]) -> float:
        """Payload point mass [kg] at the flange (default: ``params["payload"]`` or 0)."""
        return float(params.get("payload", 0.0))

    def hidden(self, params: Mapping[str, Any]) -> set[str]:
        """Parameters without effect for ``params`` (default: none)."""
        return set()

    def reference_path(self) -> np.ndarray:
        """(M, 3) world points [m] of the path the TCP should follow, drawn as "tcp_path"
        when ``path_node`` is set (a lab that sets it overrides this)."""
        raise NotImplementedError(f"{type(self).__name__} sets path_node but gives no path")

    # -- SimRuntime builders from them -------------------------------------------------
    @property
    def nominal(self) -> Robot:
        return self.model.robot

    def build_model(self, params: Mapping[str, Any]) -> RobotModel:
        return RobotModel(self.robot_of(params))

    def build_plant(self, params: Mapping[str, Any], model: RobotModel) -> Plant:
        return Plant(self.plant_robot(params, model.robot), payload_mass=self.payload(params))

    def plant_change(self, params: Mapping[str, Any], model: RobotModel) -> Callable[[], None]:
        robot, mass = self.plant_robot(params, model.robot), self.payload(params)
        if not (np.isfinite(mass) and mass >= 0.0):
            raise ValueError(f"payload must be a finite mass >= 0 kg, got {mass}")
        rebuild = not same_robot(robot, self.plant.robot)

        def commit() -> None:
            if rebuild:
                geometry = same_geometry(robot, self.plant.robot)
                self.plant.rebuild(robot)
                if not geometry:
                    self._scene()
            if mass != self.plant.payload_mass:
                self.set_payload(mass)
        return commit

    def shape_of(self, params: Mapping[str, Any]) -> Shape:
        robot = self.robot_of(params)
        units = {} if robot.drive is not None else dict(self.drive_units)
        return Shape.of(robot, frozenset(self.hidden(params)), units)

    # -- running ---------------------------------------------------------------------------
    def start(self, plant: PlantLike, controller: Controller, scenario: Scenario,
              q0: np.ndarray) -> None:
        self._truth: tuple[Any, float, RobotModel] | None = None
        self.trail = Trail(max(2, round(self.trail_seconds / (TRAIL_EVERY * self.record_period))),
                           TRAIL_EVERY) if self.trail_seconds > 0 else None
        super().start(plant, controller, scenario, q0)
        self._scene()

    def _record(self, t: float, meas: Measurement, ref: Setpoint, u: np.ndarray) -> None:
        if self.trail is not None:
            self.trail.offer(self._tcp_position)
        super()._record(t, meas, ref, u)

    def _tcp_position(self) -> np.ndarray:
        return self.plant.tcp()[:3, 3]

    def _scene(self) -> None:
        self.arm = ArmScene(self.plant.robot)
        self.ghost = None if self.ghost_signal is None else ArmScene(
            self.nominal, prefix="ghost/", opacity=GHOST_OPACITY, frames=False,
            color=GHOST_COLOR, meshes=False)
        # The controller's arm usually differs from the plant in masses only: then the
        # plant's own kinematics poses the ghost (MuJoCo), else app.arm.dh does.
        self._ghost_same_geometry = self.ghost is not None and same_geometry(
            self.nominal, self.plant.robot)
        self.scene_version += 1

    def restart(self) -> None:
        """t = 0 at q0, the payload back at ``payload(params)`` (after a drop)."""
        mass = self.payload(self.params)
        if self.plant.payload_mass != mass:
            self.set_payload(mass)
        super().restart()
        if self.trail is not None:
            self.trail.clear()

    def set_payload(self, mass: float) -> None:
        """Change the plant's payload [kg] now (the controller is not told)."""
        had = self.plant.payload_mass > 0.0
        self.plant.set_payload(mass)
        if had != (mass > 0.0):
            self.scene_version += 1

    def act_drop_load(self) -> None:
        """The action "drop_load": the payload falls off now (the controller is not told);
        reset brings it back."""
        if self.plant.payload_mass == 0.0:
            self.log.emit(self.t, "info", "no load to drop")
            return
        self.set_payload(0.0)
        self.log.emit(self.t, "info", "load dropped: the arm is lighter than the controller "
                                      "was tuned for")

    def true_model(self) -> RobotModel:
        """A `RobotModel` of the plant as it is now (its robot and payload): the TRUE
        M*, b* a display signal may show; rebuilt only when the plant changes."""
        robot, mass = self.plant.robot, self.plant.payload_mass
        if self._truth is None or self._truth[0] is not robot or self._truth[1] != mass:
            self._truth = (robot, mass, RobotModel(robot.with_payload(
                mass, self.plant.payload_offset)))
        return self._truth[2]

    # -- scene -------------------------------------------------------------------------------
    def scene_nodes(self) -> list[SceneNode]:
        nodes = self.arm.nodes()
        if self.ghost is not None:
            nodes += self.ghost.nodes()
        if self.plant.payload_mass > 0.0:
            nodes.append(SceneNode("payload", "sphere", (1.8 * self.arm.radius,),
                                   PAYLOAD_COLOR, label="payload"))
        if self.trail is not None:
            nodes.append(SceneNode("tcp_trail", "polyline", (0.004,), TRAIL_COLOR))
        if self.path_node:
            nodes.append(SceneNode("tcp_path", "polyline", (0.002,), PATH_COLOR, style="dashed"))
        return nodes

    def scene_data(self) -> dict[str, np.ndarray | str]:
        """The TCP trail (at least two points: the TCP now, twice, before any record) and
        the reference path, (M, 3) world points [m]."""
        out: dict[str, np.ndarray | str] = {}
        if self.trail is not None:
            pts = self.trail.points()
            out["tcp_trail"] = pts if len(pts) >= 2 else np.repeat(
                self.plant.tcp()[None, :3, 3], 2, axis=0)
        if self.path_node:
            out["tcp_path"] = self.reference_path()
        return out

    def scene_poses(self) -> dict[str, np.ndarray]:
        names = [n.name for n in self.scene_nodes()]
        return dict(zip(names, self.scene_pose_array(), strict=True))

    def scene_pose_array(self) -> np.ndarray:
        """(N, 4, 4) in ``scene_nodes()`` order: arm, ghost (at the controller's
        ``ghost_signal``), payload; two batched products, no per-node work."""
        parts = [self.arm.pose_array(self.plant.frames())]
        if self.ghost is not None:
            q_ghost = self.controller.signals()[self.ghost_signal]
            F = (self.plant.frames_at(q_ghost) if self._ghost_same_geometry
                 else world_frames(self.nominal, q_ghost))
            parts.append(self.ghost.pose_array(F))
        if self.plant.payload_mass > 0.0:
            parts.append(self.plant.payload_pose()[None])
        paths = (self.trail is not None) + self.path_node  # polylines in world coordinates
        if paths:
            parts.append(np.broadcast_to(np.eye(4), (paths, 4, 4)))
        return np.concatenate(parts) if len(parts) > 1 else parts[0]
