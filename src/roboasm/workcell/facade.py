"""What a script's ``main(workcell)`` holds in-process: the API's commands over a :class:`Simulation`.

These classes implement the :mod:`roboasm.api` Protocols and nothing else; snapshots, restores and
the motion log stay on the Simulation. In-process this is not a security boundary (Python reaches
private attributes): scripts from a model only ever see it through the isolated runner's proxy.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from roboasm.api.errors import NameNotFoundError, ToolError
from roboasm.api.types import Detection, Joints, PartInfo, ToolInfo
from roboasm.types import Pose
from roboasm.workcell.pushing import push

if TYPE_CHECKING:
    from roboasm.workcell.sim import Simulation

__all__ = ["Facade"]


class _Robot:
    """A robot as a script sees it."""

    API_PROTOCOL: ClassVar[str] = "Robot"
    """The :mod:`roboasm.api` Protocol this implements (the sandbox proxies it as that)."""

    def __init__(self, sim: Simulation, name: str) -> None:
        self._sim, self._name = sim, name

    @property
    def name(self) -> str:
        return self._name

    @property
    def gripper(self) -> _Gripper | None:
        tool = self._sim.mounted(self._name)
        return None if tool is None else _Gripper(self._sim, self._name, tool)

    def joints(self) -> Joints:
        return self._sim.cell.state.joints[self._name]

    def tcp_pose(self) -> Pose:
        return Pose.from_matrix(self._sim.cell.flange(self._name) @ self._sim.flange_to_tcp(self._name))

    def _run(self, command: str, fn: Callable[[list[Sequence[float]]], None], **args: Any) -> None:
        with self._sim.command(self._name, command, **args) as path:
            fn(path)

    def move_joints(self, joints: Sequence[float]) -> None:
        q = [float(v) for v in joints]
        if len(q) != 6:
            raise ValueError(f"move_joints needs 6 joint values, got {len(q)}")
        self._run("move_joints", lambda p: self._sim.move_joints(self._name, q, p), joints=q)

    def move_to(self, pose: Pose) -> None:
        self._run("move_to", lambda p: self._sim.move_to(self._name, pose, p), pose=pose)

    def move_linear(self, pose: Pose) -> None:
        self._run("move_linear", lambda p: self._sim.move_linear(self._name, pose, p), pose=pose)

    def home(self) -> None:
        home = self._sim.layout.config.robots[self._sim.workcell.robots.index(self._name)].home
        self._run("home", lambda p: self._sim.transit(self._name, home, p))

    def pick_tool(self, tool: str) -> _Gripper:
        self._run("pick_tool", lambda p: self._sim.pick_tool(self._name, tool, p), tool=tool)
        gripper = self.gripper
        assert gripper is not None
        return gripper

    def return_tool(self) -> None:
        self._run("return_tool", lambda p: self._sim.return_tool(self._name, p))

    def insert(self, host: str, distance: float | None = None, stop_short: float = 0.0) -> None:
        def run(path: list[Sequence[float]]) -> None:
            self._sim.handler.insert(self._name, host, distance, path, stop_short=stop_short)

        self._run("insert", run, host=host, distance=distance, stop_short=stop_short)

    def push(self, part: str, host: str) -> None:
        def run(path: list[Sequence[float]]) -> None:
            push(self._sim.handler, self._name, part, host, path)

        self._run("push", run, part=part, host=host)

    def fasten(self) -> None:
        def run(path: list[Sequence[float]]) -> None:
            handler = self._sim.handler
            tool = self._sim.mounted(self._name)
            part = handler.holding(tool) if tool else None
            if part is None or part not in handler.step or handler.step[part].host is None:
                raise ToolError("fasten() needs a held nut whose bolt is known from the assembly sequence")
            handler.insert(self._name, handler.step[part].host or "", None, path, fasten=True)

        self._run("fasten", run)


class _Gripper:
    """The mounted tool as a script sees it."""

    API_PROTOCOL: ClassVar[str] = "Gripper"
    """The :mod:`roboasm.api` Protocol this implements (the sandbox proxies it as that)."""

    def __init__(self, sim: Simulation, robot: str, tool: str) -> None:
        self._sim, self._robot, self._tool = sim, robot, tool

    @property
    def name(self) -> str:
        return self._tool

    @property
    def holding(self) -> str | None:
        return self._sim.handler.holding(self._tool) or self._sim.cell.state.gripping.get(self._tool)

    @property
    def held_grasp(self) -> Pose | None:
        part = self.holding
        if part is None:
            return None
        tcp = self._sim.cell.tcp(self._tool)
        return Pose.from_matrix(np.linalg.inv(self._sim.cell.part_pose(part)) @ tcp, frame=f"part:{part}")

    def move_cartesian(self, pose: Pose) -> None:
        with self._sim.command(self._robot, "move_cartesian", pose=pose) as path:
            self._sim.move_to(self._robot, pose, path)

    def open(self, width: float | None = None) -> None:
        with self._sim.command(self._robot, "open", width=width):
            self._sim.handler.open_or_close(self._robot, width)

    def close(self) -> None:
        with self._sim.command(self._robot, "close"):
            self._sim.handler.open_or_close(self._robot, 0.0)

    def grasp(self, part: str) -> None:
        with self._sim.command(self._robot, "grasp", part=part):
            self._sim.handler.grasp(self._robot, part)

    def release(self) -> None:
        with self._sim.command(self._robot, "release"):
            self._sim.handler.release(self._robot)


class _Camera:
    """A wrist camera as a script sees it."""

    API_PROTOCOL: ClassVar[str] = "Camera"
    """The :mod:`roboasm.api` Protocol this implements (the sandbox proxies it as that)."""

    def __init__(self, sim: Simulation, name: str) -> None:
        self._sim, self._name = sim, name

    @property
    def name(self) -> str:
        return self._name

    def detect(self, part: str) -> Detection:
        detection: list[Detection] = []
        with self._sim.command(None, "detect", camera=self._name, part=part):
            detection.append(self._sim.vision.detect(self._name, part))
        return detection[0]


class _Vise:
    """The vise as a script sees it."""

    API_PROTOCOL: ClassVar[str] = "Vise"
    """The :mod:`roboasm.api` Protocol this implements (the sandbox proxies it as that)."""

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    @property
    def holding(self) -> str | None:
        return self._sim.cell.state.vise_clamped

    def clamp(self) -> None:
        with self._sim.command(None, "vise.clamp"):
            self._sim.handler.clamp()

    def release(self) -> None:
        with self._sim.command(None, "vise.release"):
            self._sim.handler.unclamp()


class Facade:
    """The workcell as a script sees it: commands and read-only queries."""

    API_PROTOCOL: ClassVar[str] = "Workcell"
    """The :mod:`roboasm.api` Protocol this implements (the sandbox proxies it as that)."""

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    @property
    def robots(self) -> tuple[str, ...]:
        return tuple(r.name for r in self._sim.layout.config.robots)

    @property
    def cameras(self) -> tuple[str, ...]:
        return tuple(r.camera.name for r in self._sim.layout.config.robots if r.camera)

    @property
    def vise(self) -> _Vise:
        return _Vise(self._sim)

    def camera(self, name: str) -> _Camera:
        if name not in self.cameras:
            raise NameNotFoundError("camera", name, self.cameras)
        return _Camera(self._sim, name)

    def robot(self, name: str) -> _Robot:
        if name not in self.robots:
            raise NameNotFoundError("robot", name, self.robots)
        return _Robot(self._sim, name)

    def parts(self) -> list[PartInfo]:
        a = self._sim.layout.assembly
        hosts = {s.part: s for s in a.sequence}
        return [
            PartInfo(
                id=p.id,
                name=p.description or p.id,
                part_class=p.part_class,
                mass=p.mass,
                size=_extents(*self._sim.handler.local_box[p.id]),
                centre=_middle(*self._sim.handler.local_box[p.id]),
                host=hosts[p.id].host if p.id in hosts else None,
                insert_axis=hosts[p.id].direction if p.id in hosts else None,
                push=self._sim.layout.pushes.get(p.id),
            )
            for p in a.parts
        ]

    def tools(self) -> list[ToolInfo]:
        state = self._sim.cell.state
        return [
            ToolInfo(
                name=g.name,
                description=g.description,
                holds=list(g.holds.classes),
                mounted_on=state.tools[g.name].robot,
                stroke=g.stroke,
                ratcheting=g.ratcheting,
                grips=g.grips,
            )
            for g in self._sim.layout.config.grippers
        ]

    def frame(self, name: str) -> Pose:
        return self._sim.frame(name)

    def grasp_pose(self, part: str, tool: str) -> Pose:
        grasps = self._sim.layout.grasps
        if (part, tool) not in grasps:
            raise NameNotFoundError("grasp", f"{part} with {tool}", [f"{p} with {t}" for p, t in grasps])
        return grasps[(part, tool)]


def _middle(lo: Any, hi: Any) -> tuple[float, float, float]:
    """Box centre in the part's own frame, rounded to 0.1 mm."""
    return (
        round(float(lo[0] + hi[0]) / 2, 4),
        round(float(lo[1] + hi[1]) / 2, 4),
        round(float(lo[2] + hi[2]) / 2, 4),
    )


def _extents(lo: Any, hi: Any) -> tuple[float, float, float]:
    """Box extents along the part's own axes, rounded to 0.1 mm."""
    return (round(float(hi[0] - lo[0]), 4), round(float(hi[1] - lo[1]), 4), round(float(hi[2] - lo[2]), 4))
