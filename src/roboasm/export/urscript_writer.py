"""The statements of the URScript programs: motions, tool changes, TCP, payload and IO calls.

:class:`Writer` holds one :class:`Arm` per robot (its program as it is being written, and what the
robot carries at that point) and appends to it:

* **Joint-space motions** become ``movej`` to the *joints* the simulation ran to, so the controller
  cannot choose another IK branch (:meth:`Writer.movej`).
* **Linear motions** become ``movel`` to the TCP pose at their end joints (flange FK composed with
  the mounted tool's TCP), relative to a frame that can be re-taught (:meth:`Writer.movel`, see
  :mod:`roboasm.export.urscript_frames`). A tool change is a joint approach, a slide in and a slide
  out, split where the log repeats a waypoint and where the flange reaches the slot.
* ``set_tcp`` whenever the mounted tool changes (tool changer length + gripper TCP, as the
  simulator composes flange -> TCP), ``set_payload`` at every tool change, grasp and release
  (tool mass + part mass, centre of gravity approximated); device actions are the configurable
  calls of :class:`UrOptions`, each followed by the settle time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.api.types import LogEntry
from roboasm.errors import valid_names
from roboasm.export.urscript_frames import base_frames, frame_hint, linear_target, nearest_frame, world_frames
from roboasm.export.urscript_options import ExportError, UrOptions
from roboasm.export.urscript_text import Line, numbers, one_line, pose_literal, program_text
from roboasm.export.urscript_timing import joint_seconds, linear_seconds
from roboasm.records import RunRecord, StepRecord
from roboasm.workcell import kinematics
from roboasm.workcell.cell import initial_state
from roboasm.workcell.config import RobotConfig
from roboasm.workcell.layout import Layout
from roboasm.workcell.state import CellState

__all__ = ["Arm", "Writer", "joint_path"]

Mat = NDArray[np.float64]

_SLOT_TOLERANCE = 1e-6
"""How close (m) a tool change's path must bring the flange to the slot."""


@dataclass
class Arm:
    """One robot's program as it is being written, and what the robot carries at that point."""

    name: str
    base_inv: Mat
    changer: Mat
    q: Mat
    tool: str | None
    part: str | None
    frames: dict[str, Mat]
    tool_tcps: dict[str, Mat]
    lines: list[Line] = field(default_factory=list)
    seconds: float = 0.0
    started: bool = False

    @property
    def flange_to_tcp(self) -> Mat:
        """Flange -> TCP of the mounted tool (identity without one), as the simulator composes it."""
        return np.eye(4) if self.tool is None else self.changer @ self.tool_tcps[self.tool]

    def tcp(self, q: Mat) -> Mat:
        """The TCP pose in the base frame at joints ``q``."""
        return np.asarray(kinematics.forward(q) @ self.flange_to_tcp)

    def code(self, text: str) -> None:
        """Append a statement."""
        self.lines.append(("code", text))

    def comment(self, text: str) -> None:
        """Append a one-line comment."""
        self.lines.append(("comment", f"# {one_line(text)}"))

    def move(self, text: str) -> None:
        """Append a motion whose blend radius is filled in when the program is rendered."""
        self.lines.append(("move", text))


class Writer:
    """Writes the statements of each robot's program; ``holder`` is the robot holding the turn."""

    def __init__(self, record: RunRecord, layout: Layout, options: UrOptions) -> None:
        self.record, self.layout, self.o = record, layout, options
        cfg = layout.config
        self.tool_tcps = {g.name: g.tcp.pose().matrix() for g in cfg.grippers}
        self.world_frames = world_frames(layout)
        state = _initial(record, layout)
        self.arms = {r.name: self._arm(r, state) for r in cfg.robots}
        self.holder: str | None = None

    def _arm(self, robot: RobotConfig, state: CellState) -> Arm:
        inv = np.asarray(np.linalg.inv(robot.base.pose().matrix()), dtype=np.float64)
        tool = next((t for t, p in state.tools.items() if p.robot == robot.name), None)
        part = next((p for p, a in state.parts.items() if tool and a.held_by(tool)), None)
        q = np.asarray(state.joints.get(robot.name, robot.home), dtype=float)
        frames = base_frames(inv, self.world_frames)
        arm = Arm(robot.name, inv, _tz(robot.tool_changer_length), q, tool, part, frames, self.tool_tcps)
        arm.code(f"set_standard_digital_out({self.o.handoff_io}, False)")
        arm.code(f"set_standard_digital_out({self.o.ack_io}, False)")
        self.set_tcp(arm)
        return arm

    # --- motions ----------------------------------------------------------------------------
    def movej(self, arm: Arm, q: Mat) -> None:
        """A joint move to ``q``."""
        o = self.o
        arm.seconds += joint_seconds(arm.q, q, o)
        arm.move(f"movej([{numbers(q)}], a={o.joint_accel:g}, v={o.joint_speed:g}")
        arm.q = q

    def vias(self, arm: Arm, entry: LogEntry) -> None:
        """A planned move's corners: one ``movej`` each, blended by the radius the simulator checked."""
        o = self.o
        for via in entry.via:
            q = np.asarray(via.joints, dtype=float)
            arm.seconds += joint_seconds(arm.q, q, o)
            arm.lines.append(
                ("via", f"movej([{numbers(q)}], a={o.joint_accel:g}, v={o.joint_speed:g}, r={via.blend:g})")
            )
            arm.q = q

    def movel(self, arm: Arm, q: Mat, speed: float, hint: str | None) -> None:
        """A straight TCP move to the TCP pose at ``q``, relative to the chosen frame."""
        start, end = arm.tcp(arm.q), arm.tcp(q)
        arm.seconds += linear_seconds(start, end, speed, self.o)
        target = linear_target(arm.frames, nearest_frame(arm.frames, end, hint, self.o.frame_radius), end)
        arm.move(f"movel({target}, a={self.o.linear_accel:g}, v={speed:g}")
        arm.q = q

    def hint(self, entry: LogEntry, step: StepRecord, by_command: str | None) -> str | None:
        """The frame a motion refers to: its pose's frame, its command's, its subtask target's."""
        return frame_hint(entry, step, by_command, self.layout.config.mode == "assorted")

    # --- tools, payload and IO --------------------------------------------------------------
    def tool_change(self, arm: Arm, entry: LogEntry, step: StepRecord, tool: str, mount: bool) -> None:
        """Joint approach, slide into the slot, lock or unlock, new TCP and payload, slide out."""
        path = joint_path(entry, step)
        inside, slide = self._slot_indices(arm, path, tool, f"{step.subtask.id} log entry {entry.index}")
        hint = self.hint(entry, step, "rack")
        self.vias(arm, entry)
        self.movej(arm, path[slide])
        self.movel(arm, path[inside], self.o.contact_speed, hint)
        self.call(arm, "tool_lock" if mount else "tool_unlock", tool=tool)
        arm.tool = tool if mount else None
        self.set_tcp(arm)
        self.movel(arm, path[-1], self.o.contact_speed, hint)

    def _slot_indices(self, arm: Arm, path: Mat, tool: str, where: str) -> tuple[int, int]:
        """Where the flange is in the slot, and where the slide in starts (a repeated waypoint)."""
        if tool not in self.layout.tool_slots:
            raise ExportError(f"tool {tool!r} has no rack slot", where, valid_names(self.layout.tool_slots))
        slot = arm.base_inv @ self.layout.tool_slots[tool].matrix() @ np.linalg.inv(arm.changer)
        gaps = np.linalg.norm(kinematics.forward(path)[:, :3, 3] - slot[:3, 3], axis=1)
        inside = int(np.argmin(gaps))
        starts = [k for k in range(1, inside + 1) if np.array_equal(path[k], path[k - 1])]
        if gaps[inside] > _SLOT_TOLERANCE or not starts:
            raise ExportError(
                f"the tool change's path shows no slide into the slot of {tool}",
                where,
                "a log written by this version's simulator shows approach, slide in, slide out",
            )
        return inside, starts[-1]

    def call(self, arm: Arm, key: str, **values: Any) -> None:
        """The configured call of action ``key``, then the settle time."""
        lines = self.o.render_call(key, **({"robot": arm.name, "tool": arm.tool or ""} | values))
        if not lines:
            arm.comment(f"{key}: no call configured")
            return
        for line in lines:
            arm.code(line)
        if self.o.settle_seconds > 0 and key != "fasten_start":
            arm.code(f"sleep({self.o.settle_seconds:g})")
            arm.seconds += self.o.settle_seconds

    def set_tcp(self, arm: Arm) -> None:
        """``set_tcp`` for the mounted tool, then its payload."""
        arm.code(f"set_tcp({pose_literal(arm.flange_to_tcp)})")
        self.payload(arm)

    def payload(self, arm: Arm) -> None:
        """``set_payload``: tool mass (centre halfway to the TCP) plus the held part's (at the TCP)."""
        if arm.tool is None:
            arm.code(f"set_payload({0.0:.4f}, [{numbers([0.0, 0.0, 0.0])}])")
            return
        tcp = arm.flange_to_tcp[:3, 3]
        tool_mass = self.o.tool_mass(arm.tool)
        part_mass = 0.0 if arm.part is None else self.layout.assembly.part(arm.part).mass
        mass = tool_mass + part_mass
        cog = (tool_mass * tcp / 2 + part_mass * tcp) / mass if mass > 0 else tcp / 2
        arm.code(f"set_payload({mass:.4f}, [{numbers(cog)}])")

    # --- the program ------------------------------------------------------------------------
    def program(self, arm: Arm, wait: float) -> str:
        """The whole program text of ``arm``."""
        comments = [
            f"# roboasm URScript export: run {self.record.run_id}, design {self.record.design},"
            f" {arm.name} (UR-10e)",
            f"# estimated {arm.seconds:.1f} s moving and settling, {wait:.1f} s waiting for the other robot",
        ]
        return program_text(arm.name, comments, arm.frames, arm.lines, self.o)


def joint_path(entry: LogEntry, step: StepRecord) -> Mat:
    """The entry's waypoints as an (n, 6) array; ExportError if it has none."""
    path = np.asarray(entry.joint_path, dtype=float)
    if path.ndim != 2 or path.shape[0] == 0 or path.shape[1] != 6:
        raise ExportError(
            f"{entry.command} has no joint path of 6 joints",
            f"{step.subtask.id} log entry {entry.index}",
            "export a run recorded by roboasm's simulator",
        )
    return path


def _tz(z: float) -> Mat:
    """A translation of ``z`` along z."""
    m = np.eye(4)
    m[2, 3] = z
    return m


def _initial(record: RunRecord, layout: Layout) -> CellState:
    """The state the run started from (the configured one if the record does not say)."""
    if record.initial_state is None:
        return initial_state(layout)
    return CellState.model_validate(record.initial_state)
