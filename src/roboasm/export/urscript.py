"""URScript export of a verified run: the programs the real cell's UR-10e controllers run.

:func:`export_urscript` walks the verified steps in plan order and writes, per robot, one
``def <robot>_program(): ... end`` followed by the line that calls it:

* **Joint-space motions** (``move_joints``, ``move_to``, ``move_cartesian``, ``home`` and the approach
  of a tool change) become ``movej`` to the *joints* the simulation ran to, so the controller
  cannot choose another IK branch.
* **Linear motions** (``move_linear``, ``insert``, ``fasten``'s run-down and the slides into and out
  of a rack slot) become ``movel`` to the TCP pose at their end joints (flange FK composed with the
  mounted tool's TCP). The log does not say which commands are linear: it is inferred from the
  command name, after the simulator's structure (:data:`JOINT_COMMANDS`, :data:`LINEAR_COMMANDS`;
  a tool change is a joint approach, a slide in and a slide out, split where the log repeats a
  waypoint and where the flange reaches the slot).
* ``set_tcp`` whenever the mounted tool changes (tool changer length + gripper TCP, as the
  simulator composes flange -> TCP), ``set_payload`` at every tool change, grasp and release
  (tool mass + part mass, centre of gravity approximated); gripper, tool changer, ratchet and vise
  actions are the configurable calls of :class:`UrOptions`. Every subtask and every log entry gets
  a comment (``# s05 Release: ...``, ``# log 12: release``).

Frames: a ``movel`` target is ``pose_trans(<frame>_frame, p[...])`` relative to a frame that can
be re-taught on the real cell, declared at the top of each program as its pose in *that robot's*
base frame: ``vise_frame`` (vise top), ``tray_frame`` (tray top; ``bin_frame`` in assorted mode),
``rack_frame``. The frame is the one the command's pose names (``slot:``, ``approach:``, ``mate:``,
``rack:``, ``vise``), else by command (tool changes: rack; insert and fasten: vise), else by the
subtask's target (``slot`` -> tray, ``approach``/``mate``/``vise`` -> vise, ``rack`` -> rack), else the
nearest declared frame within :attr:`UrOptions.frame_radius`, else the robot base (plain ``p[...]``).

Interlock: only the robot holding the *turn* moves. When the acting robot changes from A to B (at
a subtask boundary, or inside a subtask whose script moves both), A calls ``handoff()`` and B
``accept_handoff()``, a four-phase handshake:

1. A waits until its acknowledge input is low, then raises its request output;
2. B, waiting for its request input to be high, raises its acknowledge output;
3. A sees the acknowledge, drops its request and waits for the acknowledge to drop;
4. B sees the request drop, drops its acknowledge and proceeds; A next waits for its turn back.

Each step waits for a level, not an edge, so no edge can be missed whatever the timing.
**Wiring assumption:** each robot's standard digital output ``n`` is wired to the other robot's
standard digital input ``n``, for ``n`` = :attr:`UrOptions.handoff_io` (request) and
:attr:`UrOptions.ack_io` (acknowledge). Both programs clear both outputs when they start. Cells of
one or two robots only.

Cycle time (:attr:`UrExport.cycle_seconds`): per robot, its own motion time plus the settle time
after each IO action, *not* counting the time it waits for the other robot, which is
:attr:`UrExport.wait_seconds` (the rest of the serialised cell cycle, :attr:`UrExport.cell_seconds`).
A joint move takes the trapezoidal time of its largest joint delta at ``joint_speed`` /
``joint_accel``, a linear move that of its TCP travel at its speed and ``linear_accel``; pure
reorientation, blending and the handshakes' own latency are not counted.
"""

from __future__ import annotations

import ast
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from roboasm.api.types import LogEntry
from roboasm.errors import InputError, valid_names
from roboasm.pipeline.records import RunRecord, StepRecord
from roboasm.types import Pose
from roboasm.workcell import kinematics
from roboasm.workcell.cell import initial_state
from roboasm.workcell.config import RobotConfig
from roboasm.workcell.layout import Layout
from roboasm.workcell.state import CellState

__all__ = [
    "DEFAULT_CALLS",
    "JOINT_COMMANDS",
    "LINEAR_COMMANDS",
    "ExportError",
    "UrExport",
    "UrOptions",
    "export_urscript",
    "move_seconds",
    "rotation_vector",
]

Mat = NDArray[np.float64]

JOINT_COMMANDS = frozenset({"move_joints", "move_to", "move_cartesian", "home"})
"""Commands the simulator runs as one joint-space move (``movej``)."""
LINEAR_COMMANDS = frozenset({"move_linear", "insert", "fasten"})
"""Commands the simulator runs as one straight TCP line (``movel``)."""

DEFAULT_CALLS: dict[str, str] = {
    "open": "set_tool_digital_out(0, False)",
    "close": "set_tool_digital_out(0, True)",
    "grasp": "set_tool_digital_out(0, True)",
    "release": "set_tool_digital_out(0, False)",
    "tool_lock": "set_standard_digital_out(4, True)",
    "tool_unlock": "set_standard_digital_out(4, False)",
    "fasten_start": "set_standard_digital_out(5, True)",
    "fasten_stop": "set_standard_digital_out(5, False)",
    "clamp": "set_standard_digital_out(6, True)",
    "unclamp": "set_standard_digital_out(6, False)",
    "detect": "",
}
"""URScript for each action (several lines allowed; empty: a comment only). Placeholders:
``{robot}``, ``{tool}``, ``{part}``, ``{camera}``, ``{width}`` (m) and ``{width_mm}``."""

_PLACEHOLDERS: dict[str, Any] = {
    "robot": "",
    "tool": "",
    "part": "",
    "camera": "",
    "width": 0.0,
    "width_mm": 0.0,
}
_DECIMALS = 8
"""Digits after the point of joints (rad) and poses (m, rad): 1e-8."""
_FRAME_KINDS = {"slot": "tray", "approach": "vise", "mate": "vise", "vise": "vise", "rack": "rack"}
_POSE_FRAME = re.compile(r"frame='([^']*)'")
_SLOT_TOLERANCE = 1e-6
"""How close (m) a tool change's path must bring the flange to the slot."""


class ExportError(InputError):
    """A run cannot be exported, or a program cannot be sent: one line, what, where, what would do."""


class UrOptions(BaseModel):
    """How the programs move, signal and call the cell's devices."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    joint_speed: float = Field(default=1.05, gt=0, description="movej speed (rad/s).")
    joint_accel: float = Field(default=1.4, gt=0, description="movej acceleration (rad/s^2).")
    linear_speed: float = Field(default=0.25, gt=0, description="movel speed (m/s).")
    linear_accel: float = Field(default=1.2, gt=0, description="movel acceleration (m/s^2).")
    contact_speed: float = Field(
        default=0.02, gt=0, description="movel speed (m/s) of insert, fasten and rack-slot slides."
    )
    blend_radius: float = Field(
        default=0.0, ge=0, description="r (m) of a motion followed directly by another motion; else 0."
    )
    settle_seconds: float = Field(default=0.3, ge=0, description="sleep() after each IO action.")
    calls: dict[str, str] = Field(default_factory=lambda: dict(DEFAULT_CALLS))
    handoff_io: int = Field(default=0, ge=0, le=7, description="Standard DO/DI of the handoff request.")
    ack_io: int = Field(default=1, ge=0, le=7, description="Standard DO/DI of the acknowledge.")
    tool_masses: dict[str, float] = Field(default_factory=dict, description="Gripper -> mass (kg).")
    default_tool_mass: float = Field(default=1.0, ge=0, description="Mass (kg) of a gripper not listed.")
    frame_radius: float = Field(default=0.35, gt=0, description="Nearest-frame fallback radius (m).")
    start_move: bool = Field(default=True, description="movej to the run's start joints at the first turn.")

    @field_validator("calls", mode="before")
    @classmethod
    def _merge_calls(cls, value: Any) -> dict[str, str]:
        given = dict(value or {})
        unknown = sorted(set(given) - set(DEFAULT_CALLS))
        if unknown:
            raise ValueError(f"unknown call {unknown[0]!r} ({valid_names(DEFAULT_CALLS)})")
        merged = DEFAULT_CALLS | {str(k): str(v) for k, v in given.items()}
        for key, template in merged.items():
            _check_template(key, template)
        return merged

    @model_validator(mode="after")
    def _two_lines(self) -> UrOptions:
        if self.handoff_io == self.ack_io:
            raise ValueError("handoff_io and ack_io must be two different digital lines")
        return self

    def render_call(self, key: str, **values: Any) -> list[str]:
        """The URScript lines of action ``key`` with ``values`` filled in."""
        return [ln for ln in self.calls[key].format(**(_PLACEHOLDERS | values)).splitlines() if ln.strip()]

    def tool_mass(self, tool: str) -> float:
        """The mass (kg) of gripper ``tool``."""
        return self.tool_masses.get(tool, self.default_tool_mass)


def _check_template(key: str, template: str) -> None:
    """ValueError unless ``template`` formats with the known placeholders."""
    try:
        template.format(**_PLACEHOLDERS)
    except (KeyError, IndexError, ValueError) as exc:
        raise ValueError(
            f"call {key!r}: bad placeholder {exc} (valid: {', '.join(sorted(_PLACEHOLDERS))})"
        ) from None


@dataclass(frozen=True)
class UrExport:
    """One URScript program per robot, with estimated times (see the module docstring)."""

    programs: dict[str, str]
    cycle_seconds: dict[str, float]
    wait_seconds: dict[str, float]

    @property
    def cell_seconds(self) -> float:
        """The whole cell's cycle: the robots never move at once, so their times add up."""
        return float(sum(self.cycle_seconds.values()))

    def write(self, folder: Path) -> list[Path]:
        """Write ``<robot>.script`` per robot into ``folder`` (created if missing)."""
        folder.mkdir(parents=True, exist_ok=True)
        paths = []
        for robot, text in self.programs.items():
            path = folder / f"{robot}.script"
            path.write_text(text, encoding="utf-8")
            paths.append(path)
        return paths


def move_seconds(distance: float, speed: float, accel: float) -> float:
    """Time of a trapezoidal (triangular when short) velocity profile over ``distance``."""
    if distance <= 0.0:
        return 0.0
    if distance >= speed * speed / accel:
        return distance / speed + speed / accel
    return 2.0 * math.sqrt(distance / accel)


def rotation_vector(m: Mat) -> tuple[float, float, float]:
    """The rotation of the 4x4 (or 3x3) ``m`` as a rotation vector (axis times angle, rad)."""
    full = np.eye(4)
    full[:3, :3] = np.asarray(m, dtype=float)[:3, :3]
    w, x, y, z = Pose.from_matrix(full).quaternion
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return (0.0, 0.0, 0.0)
    lead = next((v for v in (x, y, z) if abs(v) > 1e-9), 0.0)
    if abs(w) < 1e-12 and lead < 0:  # a half turn: +-pi about the axis is the same; print one of them
        x, y, z = -x, -y, -z
    angle = 2.0 * math.atan2(s, w)
    return (x / s * angle, y / s * angle, z / s * angle)


def _num(v: float) -> str:
    """A number with :data:`_DECIMALS` digits, never ``-0.0...``."""
    text = f"{v:.{_DECIMALS}f}"
    return f"{0.0:.{_DECIMALS}f}" if float(text) == 0.0 else text


def _nums(values: Any) -> str:
    """Numbers separated by commas."""
    return ", ".join(_num(float(v)) for v in values)


def _p(m: Mat) -> str:
    """A 4x4 pose as a URScript pose literal ``p[x, y, z, rx, ry, rz]``."""
    return f"p[{_nums([*m[:3, 3], *rotation_vector(m)])}]"


def _tz(z: float) -> Mat:
    """A translation of ``z`` along z."""
    m = np.eye(4)
    m[2, 3] = z
    return m


def _one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines too) as one space."""
    return " ".join(text.split())


@dataclass
class _Arm:
    """One robot's program as it is being written, and what the robot carries at that point."""

    name: str
    base_inv: Mat
    changer: Mat
    q: Mat
    tool: str | None
    part: str | None
    frames: dict[str, Mat]
    tool_tcps: dict[str, Mat]
    lines: list[tuple[str, str]] = field(default_factory=list)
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
        self.lines.append(("comment", f"# {_one_line(text)}"))

    def move(self, text: str) -> None:
        """Append a motion whose blend radius is filled in when the program is rendered."""
        self.lines.append(("move", text))


Handler = Callable[["_Writer", _Arm, LogEntry, StepRecord], None]


class _Writer:
    """Turns verified steps into per-robot programs, passing the turn between the robots."""

    def __init__(self, record: RunRecord, layout: Layout, options: UrOptions) -> None:
        self.record, self.layout, self.o = record, layout, options
        cfg = layout.config
        self.tool_tcps = {g.name: g.tcp.pose().matrix() for g in cfg.grippers}
        self.world_frames = _frames(layout)
        state = _initial(record, layout)
        self.arms = {r.name: self._arm(r, state) for r in cfg.robots}
        self.holder: str | None = None

    def _arm(self, robot: RobotConfig, state: CellState) -> _Arm:
        inv = np.asarray(np.linalg.inv(robot.base.pose().matrix()), dtype=np.float64)
        tool = next((t for t, p in state.tools.items() if p.robot == robot.name), None)
        part = next((p for p, a in state.parts.items() if tool and a.parent == f"tcp:{tool}"), None)
        q = np.asarray(state.joints.get(robot.name, robot.home), dtype=float)
        frames = {name: inv @ m for name, m in self.world_frames.items()}
        arm = _Arm(robot.name, inv, _tz(robot.tool_changer_length), q, tool, part, frames, self.tool_tcps)
        arm.code(f"set_standard_digital_out({self.o.handoff_io}, False)")
        arm.code(f"set_standard_digital_out({self.o.ack_io}, False)")
        self.set_tcp(arm)
        return arm

    # --- the turn ---------------------------------------------------------------------------
    def step(self, step: StepRecord) -> None:
        """Write one verified subtask into the program of the robot that does it."""
        s = step.subtask
        self.turn(self._actor(step), s.id)
        assert self.holder is not None
        self.arms[self.holder].comment(f"{s.id} {s.behavior.value}: {s.description}")
        for entry in step.log:
            self.entry(entry, step)

    def _actor(self, step: StepRecord) -> str:
        moving = next((e.robot for e in step.log if e.robot is not None and e.result == "ok"), None)
        return moving or step.subtask.robot or self.holder or next(iter(self.arms))

    def turn(self, robot: str, step_id: str) -> None:
        """Give the turn to ``robot`` (a handshake if another robot holds it)."""
        if robot not in self.arms:
            raise ExportError(
                f"robot {robot!r} is not in the workcell", f"run step {step_id}", valid_names(self.arms)
            )
        if self.holder is not None and robot != self.holder:
            self.arms[self.holder].code(f"handoff()  # {step_id}: the turn goes to {robot}")
            self.arms[robot].code(f"accept_handoff()  # {step_id}: the turn comes from {self.holder}")
        self.holder = robot
        arm = self.arms[robot]
        if not arm.started:
            arm.started = True
            if self.o.start_move:
                arm.comment("start: the joints the verified run started from")
                self.movej(arm, arm.q)

    def entry(self, entry: LogEntry, step: StepRecord) -> None:
        """Write one command of the motion log."""
        s = step.subtask
        if entry.robot is not None and entry.result == "ok" and entry.robot != self.holder:
            self.turn(entry.robot, s.id)
            self.arms[entry.robot].comment(f"{s.id} {s.behavior.value} (continued): {s.description}")
        assert self.holder is not None
        arm = self.arms[self.holder]
        arm.comment(f"log {entry.index}: {entry.command}")
        if entry.result != "ok":
            arm.comment("failed in the verified run and was rolled back: skipped")
            return
        handler = _HANDLERS.get(entry.command)
        if handler is not None:
            handler(self, arm, entry, step)
        elif entry.joint_path:
            raise ExportError(
                f"unknown motion command {entry.command!r}",
                f"{step.subtask.id} log entry {entry.index}",
                valid_names(_HANDLERS),
            )
        else:
            arm.comment(f"{entry.command} {entry.args}: nothing to do on the controller")

    # --- motions ----------------------------------------------------------------------------
    def movej(self, arm: _Arm, q: Mat) -> None:
        """A joint move to ``q``."""
        o = self.o
        arm.seconds += move_seconds(float(np.max(np.abs(q - arm.q))), o.joint_speed, o.joint_accel)
        arm.move(f"movej([{_nums(q)}], a={o.joint_accel:g}, v={o.joint_speed:g}")
        arm.q = q

    def movel(self, arm: _Arm, q: Mat, speed: float, hint: str | None) -> None:
        """A straight TCP move to the TCP pose at ``q``, relative to the chosen frame."""
        start, end = arm.tcp(arm.q), arm.tcp(q)
        arm.seconds += move_seconds(
            float(np.linalg.norm(end[:3, 3] - start[:3, 3])), speed, self.o.linear_accel
        )
        frame = self._frame(arm, end, hint)
        target = (
            _p(end)
            if frame is None
            else f"pose_trans({frame}_frame, {_p(np.linalg.inv(arm.frames[frame]) @ end)})"
        )
        arm.move(f"movel({target}, a={self.o.linear_accel:g}, v={speed:g}")
        arm.q = q

    def _frame(self, arm: _Arm, tcp: Mat, hint: str | None) -> str | None:
        """The hinted frame if declared, else the nearest within the radius, else None (base)."""
        if hint in arm.frames:
            return hint
        near = [(float(np.linalg.norm(m[:3, 3] - tcp[:3, 3])), name) for name, m in arm.frames.items()]
        inside = [d for d in near if d[0] <= self.o.frame_radius]
        return min(inside)[1] if inside else None

    def hint(self, entry: LogEntry, step: StepRecord, by_command: str | None) -> str | None:
        """The frame a motion refers to: its pose's frame, its command's, its subtask target's."""
        found = _POSE_FRAME.search(entry.args.get("pose", ""))
        for name in (found.group(1) if found else None, by_command, step.subtask.target):
            kind = _FRAME_KINDS.get((name or "").partition(":")[0])
            if kind is not None:
                return "bin" if kind == "tray" and self.layout.config.mode == "assorted" else kind
        return None

    # --- tools, payload and IO --------------------------------------------------------------
    def tool_change(self, arm: _Arm, entry: LogEntry, step: StepRecord, tool: str, mount: bool) -> None:
        """Joint approach, slide into the slot, lock or unlock, new TCP and payload, slide out."""
        path = _path(entry, step)
        inside, slide = self._slot_indices(arm, path, tool, f"{step.subtask.id} log entry {entry.index}")
        hint = self.hint(entry, step, "rack")
        self.movej(arm, path[slide])
        self.movel(arm, path[inside], self.o.contact_speed, hint)
        self.call(arm, "tool_lock" if mount else "tool_unlock", tool=tool)
        arm.tool = tool if mount else None
        self.set_tcp(arm)
        self.movel(arm, path[-1], self.o.contact_speed, hint)

    def _slot_indices(self, arm: _Arm, path: Mat, tool: str, where: str) -> tuple[int, int]:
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

    def call(self, arm: _Arm, key: str, **values: Any) -> None:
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

    def set_tcp(self, arm: _Arm) -> None:
        """``set_tcp`` for the mounted tool, then its payload."""
        arm.code(f"set_tcp({_p(arm.flange_to_tcp)})")
        self.payload(arm)

    def payload(self, arm: _Arm) -> None:
        """``set_payload``: tool mass (centre halfway to the TCP) plus the held part's (at the TCP)."""
        if arm.tool is None:
            arm.code(f"set_payload({0.0:.4f}, [{_nums([0.0, 0.0, 0.0])}])")
            return
        tcp = arm.flange_to_tcp[:3, 3]
        tool_mass = self.o.tool_mass(arm.tool)
        part_mass = 0.0 if arm.part is None else self.layout.assembly.part(arm.part).mass
        mass = tool_mass + part_mass
        cog = (tool_mass * tcp / 2 + part_mass * tcp) / mass if mass > 0 else tcp / 2
        arm.code(f"set_payload({mass:.4f}, [{_nums(cog)}])")

    def program(self, arm: _Arm, wait: float) -> str:
        """The whole program text of ``arm``."""
        header = [
            f"# roboasm URScript export: run {self.record.run_id}, design {self.record.design},"
            f" {arm.name} (UR-10e)",
            f"# estimated {arm.seconds:.1f} s moving and settling, {wait:.1f} s waiting for the other robot",
            *(f"global {n}_frame = {_p(m)}" for n, m in arm.frames.items()),
            *_handshake(self.o),
        ]
        body = header + _render(arm.lines, self.o.blend_radius)
        name = f"{arm.name}_program"
        return "\n".join([f"def {name}():", *(f"  {line}" for line in body), "end", f"{name}()", ""])


def _frames(layout: Layout) -> dict[str, Mat]:
    """The re-teachable frames in the world: vise top, tray top (or the bin), rack."""
    cfg = layout.config
    frames = {"vise": layout.vise_top.matrix()}
    if layout.tray_top is not None:
        frames["tray"] = layout.tray_top.matrix()
    if cfg.bin is not None:
        frames["bin"] = cfg.bin.pose.pose().matrix()
    frames["rack"] = cfg.rack.pose.pose().matrix()
    return frames


def _initial(record: RunRecord, layout: Layout) -> CellState:
    """The state the run started from (the configured one if the record does not say)."""
    if record.initial_state is None:
        return initial_state(layout)
    return CellState.model_validate(record.initial_state)


def _handshake(o: UrOptions) -> list[str]:
    """The two handshake functions (see the module docstring)."""
    h, a = o.handoff_io, o.ack_io

    def wait(line: int, high: bool) -> list[str]:
        test = "not " if high else ""
        return [f"  while {test}get_standard_digital_in({line}):", "    sync()", "  end"]

    return [
        "def handoff():",
        *wait(a, False),
        f"  set_standard_digital_out({h}, True)",
        *wait(a, True),
        f"  set_standard_digital_out({h}, False)",
        *wait(a, False),
        "end",
        "def accept_handoff():",
        *wait(h, True),
        f"  set_standard_digital_out({a}, True)",
        *wait(h, False),
        f"  set_standard_digital_out({a}, False)",
        "end",
    ]


def _render(lines: list[tuple[str, str]], blend: float) -> list[str]:
    """Statements as text; a motion blends only into a motion that directly follows it."""
    out = []
    for k, (kind, text) in enumerate(lines):
        if kind != "move":
            out.append(text)
            continue
        following = next((kd for kd, _ in lines[k + 1 :] if kd != "comment"), None)
        out.append(f"{text}, r={blend if following == 'move' else 0.0:g})")
    return out


def _path(entry: LogEntry, step: StepRecord) -> Mat:
    """The entry's waypoints as an (n, 6) array; ExportError if it has none."""
    path = np.asarray(entry.joint_path, dtype=float)
    if path.ndim != 2 or path.shape[0] == 0 or path.shape[1] != 6:
        raise ExportError(
            f"{entry.command} has no joint path of 6 joints",
            f"{step.subtask.id} log entry {entry.index}",
            "export a run recorded by roboasm's simulator",
        )
    return path


def _arg(entry: LogEntry, key: str) -> Any:
    """A command argument as the value it was (the log keeps ``repr``); the raw text otherwise."""
    raw = entry.args.get(key)
    if raw is None:
        return None
    try:
        return ast.literal_eval(raw)
    except (ValueError, SyntaxError):
        return raw


def _joint(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """A joint-space command: ``movej`` to its last waypoint."""
    w.movej(arm, _path(entry, step)[-1])


def _linear(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``move_linear``: ``movel`` at the linear speed."""
    w.movel(arm, _path(entry, step)[-1], w.o.linear_speed, w.hint(entry, step, None))


def _insert(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``insert``: ``movel`` along the joint axis at the contact speed, relative to the vise."""
    w.movel(arm, _path(entry, step)[-1], w.o.contact_speed, w.hint(entry, step, "vise"))


def _fasten(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``fasten``: the ratchet runs while the nut goes down the thread (a ``movel``)."""
    w.call(arm, "fasten_start", part=arm.part or "")
    _insert(w, arm, entry, step)
    w.call(arm, "fasten_stop", part=arm.part or "")


def _pick_tool(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``pick_tool``: approach, slide in, lock, slide out with the new TCP."""
    w.tool_change(arm, entry, step, str(_arg(entry, "tool")), mount=True)


def _return_tool(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``return_tool``: approach, slide in, unlock, slide out with the bare flange."""
    if arm.tool is None:
        where = f"{step.subtask.id} log entry {entry.index}"
        raise ExportError(f"{arm.name} returns a tool it never mounted", where, "is the run complete?")
    w.tool_change(arm, entry, step, arm.tool, mount=False)


def _fingers(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``open`` (to a width, fully by default) or ``close`` an empty gripper."""
    del step
    width = _arg(entry, "width") if entry.command == "open" else 0.0
    if not isinstance(width, int | float):
        width = w.layout.config.gripper(arm.tool).stroke if arm.tool else 0.0
    w.call(arm, entry.command, width=_num(float(width)), width_mm=f"{float(width) * 1e3:.1f}")


def _grasp(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``grasp``: close on the part, then the payload with the part."""
    del step
    part = str(_arg(entry, "part"))
    w.call(arm, "grasp", part=part)
    arm.part = part if part in {p.id for p in w.layout.assembly.parts} else None
    w.payload(arm)


def _release(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``release``: open, then the payload of the tool alone."""
    del entry, step
    w.call(arm, "release", part=arm.part or "")
    arm.part = None
    w.payload(arm)


def _vise(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``vise.clamp`` / ``vise.release``, signalled by the robot holding the turn."""
    del step
    w.call(arm, "clamp" if entry.command == "vise.clamp" else "unclamp")


def _detect(w: _Writer, arm: _Arm, entry: LogEntry, step: StepRecord) -> None:
    """``detect``: a comment (vision is not on the controller), or the configured call."""
    del step
    part, camera = str(_arg(entry, "part")), str(_arg(entry, "camera"))
    arm.comment(f"{camera} detects {part}: the motions use the poses the verified run saw")
    if w.o.calls["detect"].strip():
        w.call(arm, "detect", part=part, camera=camera)


_HANDLERS: dict[str, Handler] = {
    **dict.fromkeys(JOINT_COMMANDS, _joint),
    "move_linear": _linear,
    "insert": _insert,
    "fasten": _fasten,
    "pick_tool": _pick_tool,
    "return_tool": _return_tool,
    "open": _fingers,
    "close": _fingers,
    "grasp": _grasp,
    "release": _release,
    "vise.clamp": _vise,
    "vise.release": _vise,
    "detect": _detect,
}


def export_urscript(record: RunRecord, layout: Layout, options: UrOptions | None = None) -> UrExport:
    """One URScript program per robot of ``layout`` from the verified steps of ``record``."""
    robots = [r.name for r in layout.config.robots]
    if len(robots) > 2:
        raise ExportError(
            f"the handshake links two robots, the cell has {len(robots)}",
            "workcell.toml",
            "one or two robots",
        )
    steps = sorted(record.verified(), key=lambda s: s.position)
    if not steps:
        raise ExportError("the run has no verified subtask", f"run {record.run_id}", "verify one first")
    writer = _Writer(record, layout, options or UrOptions())
    for step in steps:
        writer.step(step)
    busy = {name: arm.seconds for name, arm in writer.arms.items()}
    wait = {name: sum(busy.values()) - seconds for name, seconds in busy.items()}
    programs = {name: writer.program(arm, wait[name]) for name, arm in writer.arms.items()}
    return UrExport(programs, busy, wait)
