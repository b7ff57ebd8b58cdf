"""The simulated workcell behind the API: :class:`Simulation` (host side) and its facade.

A script receives ``Simulation.workcell``: an object with only the API's commands and
read-only queries. Snapshots, restores and the motion log stay on the :class:`Simulation`.
Every command runs as a transaction: on any :class:`WorkcellError` the cell is restored to its
state before the command, the error is logged, and it is raised to the script.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import DetectionError, MotionError, NameNotFoundError, ToolError, WorkcellError
from roboasm.api.types import LogEntry, Via
from roboasm.types import Pose
from roboasm.workcell import motion
from roboasm.workcell.cell import Cell
from roboasm.workcell.handling import Handler
from roboasm.workcell.layout import Layout
from roboasm.workcell.pushing import push_frame
from roboasm.workcell.state import CellState, ToolPlace
from roboasm.workcell.transit import at_target, target_hit, transit
from roboasm.workcell.vision import Vision

__all__ = ["Simulation"]

Mat = NDArray[np.float64]
_RACK_SLIDE = 0.08
"""Distance (m) tools are slid out of and into their rack slots: twice the depth of a rack shelf (40 mm),
so the tool is clear of its shelf before it moves sideways."""
_SAME_BRANCH = 1e-6
"""IK solutions closer than this (rad, every joint) to the arm's joints are the branch it is on."""


class Simulation:
    """Owns the cell, the motion log and the state; scripts get its ``workcell`` facade."""

    def __init__(self, layout: Layout, state: CellState | None = None) -> None:
        self.cell = Cell(layout, state)
        self.layout = layout
        self.log: list[LogEntry] = []
        self._effects: list[dict[str, str]] = []
        self._vias: list[list[Via]] = []
        self.arms = {r.name: motion.ArmModel(r.name, self.cell.base(r.name)) for r in layout.config.robots}
        self.handler = Handler(self)
        self.vision = Vision(self)
        from roboasm.workcell.facade import Facade

        self.workcell = Facade(self)

    def snapshot(self) -> CellState:
        """The current state: kept as it is, for states are frozen and every change makes a new one."""
        return self.cell.state

    def restore(self, state: CellState) -> None:
        """Make ``state`` current (host side only)."""
        self.cell.apply(state)

    @contextmanager
    def command(self, robot: str | None, name: str, **args: Any) -> Iterator[list[Sequence[float]]]:
        """Run one command as a transaction; yields a list to collect the joint path into."""
        before = self.snapshot()
        path: list[Sequence[float]] = []
        self._effects.append({})
        self._vias.append([])
        try:
            yield path
        except WorkcellError as exc:
            self.restore(before)
            self._effects.pop()
            self._vias.pop()
            self._record(robot, name, args, path, exc)
            raise
        self._record(robot, name, args, path, None, effects=self._effects.pop(), via=self._vias.pop())

    def note(self, **effects: str) -> None:
        """Record what the running command did to parts (``grasped=part_03``) in its log entry."""
        if self._effects:
            self._effects[-1].update(effects)

    def _record(
        self,
        robot: str | None,
        name: str,
        args: dict[str, Any],
        path: list[Sequence[float]],
        exc: Exception | None,
        *,
        effects: dict[str, str] | None = None,
        via: list[Via] | None = None,
    ) -> None:
        entry = LogEntry(
            index=len(self.log),
            robot=robot,
            command=name,
            args={k: repr(v) for k, v in args.items()},
            joint_path=[tuple(float(v) for v in q) for q in path],
            result="error" if exc else "ok",
            error=f"{type(exc).__name__}: {exc}" if exc else None,
            effects=effects or {},
            via=via or [],
        )
        self.log.append(entry)

    # --- frames -----------------------------------------------------------------------------
    def world(self, pose: Pose) -> Mat:
        """A pose in any named frame, as a world matrix."""
        if pose.frame == "world":
            return pose.matrix()
        return self.frame(pose.frame).matrix() @ pose.matrix()

    def frame(self, name: str) -> Pose:
        """A named frame: the layout's, ``approach:<part>``, ``push:<part>``, ``home:<robot>`` and
        ``tcp:<robot>``."""
        kind, _, ref = name.partition(":")
        if kind == "slot" and self.layout.config.mode == "assorted":
            raise DetectionError(
                f"in assorted mode the poses of parts in the bin are unknown; "
                f"find {ref} with a camera: workcell.camera(name).detect({ref!r})"
            )
        host = self.handler.step[ref].host if kind == "push" and ref in self.handler.step else None
        if host is not None:  # push:<part> for a part that goes into a host; else unknown, as any
            return Pose.from_matrix(push_frame(self.handler, ref, host))
        if kind in ("home", "tcp") and ref in self.arms:
            q = self.layout.config.robots[[r.name for r in self.layout.config.robots].index(ref)].home
            m = self.cell.flange(ref, q if kind == "home" else None) @ self.flange_to_tcp(ref)
            return Pose.from_matrix(m)
        return self.layout.frame(name)

    def flange_to_tcp(self, robot: str) -> Mat:
        """Flange -> TCP of the mounted tool (identity without a tool)."""
        tool = self.mounted(robot)
        if tool is None:
            return np.eye(4)
        return self.cell.changer(robot) @ self.cell.tool_tcp(tool)

    def mounted(self, robot: str) -> str | None:
        """The tool on ``robot``'s flange."""
        return next((t for t, p in self.cell.state.tools.items() if p.robot == robot), None)

    def tool_length(self, robot: str) -> float:
        """How far the tool (and what it holds) sticks out past the flange (m)."""
        tool = self.mounted(robot)
        return 0.0 if tool is None else float(np.linalg.norm(self.flange_to_tcp(robot)[:3, 3])) + 0.05

    # --- motions ----------------------------------------------------------------------------
    def _free_to_move(self, robot: str) -> None:
        tool = self.mounted(robot)
        if tool is not None and tool in self.cell.state.gripping:
            part = self.cell.state.gripping[tool]
            raise ToolError(f"{tool} still grips {part}, which is mated to its host; release() before moving")

    def move_joints(self, robot: str, q: Sequence[float] | Mat, path: list[Sequence[float]]) -> None:
        """Checked joint move of ``robot`` to ``q``."""
        self._free_to_move(robot)
        motion.check_limits(self.arms[robot], q)
        points = motion.joint_waypoints(self.cell.state.joints[robot], q, self.tool_length(robot))
        self.cell.check_motion(robot, points)
        path.extend(points.tolist())

    def transit(self, robot: str, q: Sequence[float] | Mat, path: list[Sequence[float]]) -> None:
        """Checked joint move of ``robot`` to ``q``, planned around what the straight move would hit."""
        self._free_to_move(robot)
        motion.check_limits(self.arms[robot], q)
        vias = transit(self, robot, q, path)
        if self._vias:
            self._vias[-1].extend(vias)

    def move_to(self, robot: str, pose: Pose, path: list[Sequence[float]]) -> None:
        """Planned joint move that puts the TCP at ``pose``, on the nearest collision-free IK branch."""
        here = self.cell.state.joints[robot]
        options = motion.candidates(self.arms[robot], self.world(pose), self.flange_to_tcp(robot), here)
        free = next((q for q in options if self._free_at(robot, q)), None)
        if free is None:
            self._free_to_move(robot)
            self._collides_at(robot, options[0])
        self.transit(robot, options[0] if free is None else free, path)

    def _collides_at(self, robot: str, q: Mat) -> None:
        """Raise the CollisionError of ``robot`` at target joints ``q`` (limits first)."""
        motion.check_limits(self.arms[robot], q)
        taken = at_target(self, robot, q)
        if taken is not None:
            raise taken

    def _free_at(self, robot: str, q: Sequence[float] | Mat) -> bool:
        """True if ``robot`` (with what it carries) is collision-free at joints ``q``."""
        try:
            motion.check_limits(self.arms[robot], q)
        except WorkcellError:
            return False
        return target_hit(self, robot, q) is None

    def move_linear(
        self, robot: str, pose: Pose, path: list[Sequence[float]], extra: set[frozenset[str]] | None = None
    ) -> None:
        """Checked straight-line TCP move to ``pose`` (``extra``: contacts allowed on the way)."""
        if not extra:
            self._free_to_move(robot)
        start = self.cell.flange(robot) @ self.flange_to_tcp(robot)
        points = motion.linear_waypoints(
            self.arms[robot],
            start,
            self.world(pose),
            self.flange_to_tcp(robot),
            self.cell.state.joints[robot],
        )
        self.cell.check_motion(robot, points, extra or ())
        path.extend(points.tolist())

    def move_linear_any_branch(
        self, robot: str, pose: Pose, path: list[Sequence[float]], extra: set[frozenset[str]] | None = None
    ) -> None:
        """:meth:`move_linear`; where the arm's IK branch cannot follow the line (it would collide,
        leave reach or pass a singularity), first a planned move to another branch at the same
        TCP pose, nearest first, from which the line is free. The error is the first branch's if
        none is."""
        try:
            self.move_linear(robot, pose, path, extra)
            return
        except MotionError as exc:
            blocked = exc
        here = np.asarray(self.cell.state.joints[robot], dtype=float)
        start = self.cell.flange(robot) @ self.flange_to_tcp(robot)
        options = motion.candidates(self.arms[robot], start, self.flange_to_tcp(robot), here)
        for q in (q for q in options if float(np.abs(q - here).max()) > _SAME_BRANCH):
            if self._free_at(robot, q) and self._line_from(robot, q, (pose, path, extra)):
                return
        raise blocked

    def _line_from(
        self, robot: str, q: Mat, line: tuple[Pose, list[Sequence[float]], set[frozenset[str]] | None]
    ) -> bool:
        """Move to branch ``q``, then along the line; True if both are free, else the cell, the
        path and the via points are as they were. The line's start is a via point where the arm
        stops (the export's ``movej`` there, then its ``movel``)."""
        pose, path, extra = line
        state, steps, vias = self.cell.state, len(path), len(self._vias[-1]) if self._vias else 0
        try:
            self.transit(robot, q, path)
            if self._vias:
                self._vias[-1].append(Via(joints=tuple(float(v) for v in q)))
            self.move_linear(robot, pose, path, extra)
            return True
        except MotionError:
            self.cell.apply(state)
            del path[steps:]
            if self._vias:
                del self._vias[-1][vias:]
            return False

    # --- tools ------------------------------------------------------------------------------
    def pick_tool(self, robot: str, tool: str, path: list[Sequence[float]]) -> None:
        """Approach the slot from the front, slide in, lock the tool on, slide out."""
        self._known_tool(tool)
        if (current := self.mounted(robot)) is not None:
            raise ToolError(f"{robot} already has {current}; return_tool() first")
        place = self.cell.state.tools[tool]
        if place.robot is not None or place.pose is None:
            raise ToolError(f"{tool} is not in the rack (mounted on {place.robot})")
        slot = place.pose.matrix()
        self._to_slot(robot, slot, path)
        tools = dict(self.cell.state.tools)
        tools[tool] = ToolPlace(robot=robot)
        self.cell.apply(self.cell.state.model_copy(update={"tools": tools}))
        self.move_linear(robot, self._slot_tcp(robot, self._front(slot)), path)

    def return_tool(self, robot: str, path: list[Sequence[float]]) -> None:
        """Slide the tool into its slot, unlock it, back away."""
        tool = self.mounted(robot)
        if tool is None:
            raise ToolError(f"{robot} has no tool to return")
        if any(a.held_by(tool) for a in self.cell.state.parts.values()):
            raise ToolError(f"{tool} still holds a part; release it first")
        slot = self.layout.tool_slots[tool].matrix()
        self._to_slot(robot, slot, path)
        tools = dict(self.cell.state.tools)
        tools[tool] = ToolPlace(pose=Pose.from_matrix(slot))
        self.cell.apply(self.cell.state.model_copy(update={"tools": tools}))
        self.move_linear(robot, self._slot_tcp(robot, self._front(slot)), path)

    def _to_slot(self, robot: str, slot: Mat, path: list[Sequence[float]]) -> None:
        """Move so that the flange's mount frame ends at ``slot``, coming in from the front."""
        self.move_to(robot, self._slot_tcp(robot, self._front(slot)), path)
        self.move_linear(robot, self._slot_tcp(robot, slot), path)

    def _slot_tcp(self, robot: str, mount_at: Mat) -> Pose:
        """Where the TCP is when the flange's mount frame is at ``mount_at``."""
        flange = mount_at @ np.linalg.inv(self.cell.changer(robot))
        return Pose.from_matrix(flange @ self.flange_to_tcp(robot))

    def _front(self, slot: Mat) -> Mat:
        front = slot.copy()
        front[:3, 3] += np.array([0.0, -_RACK_SLIDE, 0.0])
        return front

    def _known_tool(self, tool: str) -> None:
        if tool not in self.cell.state.tools:
            raise NameNotFoundError("tool", tool, list(self.cell.state.tools))
