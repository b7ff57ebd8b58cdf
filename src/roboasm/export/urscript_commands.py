"""From the motion log to URScript statements: the turn between the robots and one handler per command.

:func:`write_step` writes one verified subtask into the program of the robot that does it, passing
the turn (a handshake, see :mod:`roboasm.export.urscript_text`) whenever the acting robot changes,
at a subtask boundary or inside a subtask whose script moves both. Every subtask and every log
entry gets a comment (``# s05 Release: ...``, ``# log 12: release``); an entry that failed in the
verified run (and was rolled back) is skipped.

The log does not say which commands are linear: it is inferred from the command name, after the
simulator's structure (:data:`JOINT_COMMANDS` become ``movej``, :data:`LINEAR_COMMANDS` ``movel``;
``pick_tool`` and ``return_tool`` are tool changes; gripper, vise and vision commands are calls).
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from typing import Any

from roboasm.api.types import LogEntry
from roboasm.errors import valid_names
from roboasm.export.urscript_options import ExportError
from roboasm.export.urscript_text import number
from roboasm.export.urscript_writer import Arm, Writer, joint_path
from roboasm.records import StepRecord

__all__ = ["HANDLERS", "JOINT_COMMANDS", "LINEAR_COMMANDS", "Handler", "write_step"]

JOINT_COMMANDS = frozenset({"move_joints", "move_to", "move_cartesian", "home"})
"""Commands the simulator runs as one joint-space move (``movej``)."""
LINEAR_COMMANDS = frozenset({"move_linear", "insert", "fasten", "push"})
"""Commands the simulator runs as one straight TCP line (``movel``)."""

Handler = Callable[[Writer, Arm, LogEntry, StepRecord], None]


# --- the turn -------------------------------------------------------------------------------
def write_step(w: Writer, step: StepRecord) -> None:
    """Write one verified subtask into the program of the robot that does it."""
    s = step.subtask
    _turn(w, _actor(w, step), s.id)
    assert w.holder is not None
    w.arms[w.holder].comment(f"{s.id} {s.behavior.value}: {s.description}")
    for entry in step.log:
        _entry(w, entry, step)


def _actor(w: Writer, step: StepRecord) -> str:
    """The robot that does ``step``: the first to move, else the subtask's, else the turn's holder."""
    moving = next((e.robot for e in step.log if e.robot is not None and e.result == "ok"), None)
    return moving or step.subtask.robot or w.holder or next(iter(w.arms))


def _turn(w: Writer, robot: str, step_id: str) -> None:
    """Give the turn to ``robot`` (a handshake if another robot holds it)."""
    if robot not in w.arms:
        raise ExportError(
            f"robot {robot!r} is not in the workcell", f"run step {step_id}", valid_names(w.arms)
        )
    if w.holder is not None and robot != w.holder:
        w.arms[w.holder].code(f"handoff()  # {step_id}: the turn goes to {robot}")
        w.arms[robot].code(f"accept_handoff()  # {step_id}: the turn comes from {w.holder}")
    w.holder = robot
    arm = w.arms[robot]
    if not arm.started:
        arm.started = True
        if w.o.start_move:
            arm.comment("start: the joints the verified run started from")
            w.movej(arm, arm.q)


def _entry(w: Writer, entry: LogEntry, step: StepRecord) -> None:
    """Write one command of the motion log."""
    s = step.subtask
    if entry.robot is not None and entry.result == "ok" and entry.robot != w.holder:
        _turn(w, entry.robot, s.id)
        w.arms[entry.robot].comment(f"{s.id} {s.behavior.value} (continued): {s.description}")
    assert w.holder is not None
    arm = w.arms[w.holder]
    arm.comment(f"log {entry.index}: {entry.command}")
    if entry.result != "ok":
        arm.comment("failed in the verified run and was rolled back: skipped")
        return
    handler = HANDLERS.get(entry.command)
    if handler is not None:
        handler(w, arm, entry, step)
    elif entry.joint_path:
        raise ExportError(
            f"unknown motion command {entry.command!r}",
            f"{step.subtask.id} log entry {entry.index}",
            valid_names(HANDLERS),
        )
    else:
        arm.comment(f"{entry.command} {entry.args}: nothing to do on the controller")


# --- one handler per command ----------------------------------------------------------------
def _arg(entry: LogEntry, key: str) -> Any:
    """A command argument as the value it was (the log keeps ``repr``); the raw text otherwise."""
    raw = entry.args.get(key)
    if raw is None:
        return None
    try:
        return ast.literal_eval(raw)
    except (ValueError, SyntaxError):
        return raw


def _joint(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """A joint-space command: ``movej`` to each planned via point (if any), then to its last waypoint."""
    w.vias(arm, entry)
    w.movej(arm, joint_path(entry, step)[-1])


def _linear(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``move_linear``: ``movel`` at the linear speed."""
    w.movel(arm, joint_path(entry, step)[-1], w.o.linear_speed, w.hint(entry, step, None))


def _insert(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``insert``: ``movel`` along the joint axis at the contact speed, relative to the vise; where
    the arm first changed joint configuration to follow that line, ``movej`` through its via
    points to the line's start."""
    w.vias(arm, entry)
    w.movel(arm, joint_path(entry, step)[-1], w.o.contact_speed, w.hint(entry, step, "vise"))


def _fasten(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``fasten``: the ratchet runs while the nut goes down the thread (a ``movel``)."""
    w.call(arm, "fasten_start", part=arm.part or "")
    _insert(w, arm, entry, step)
    w.call(arm, "fasten_stop", part=arm.part or "")


def _pick_tool(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``pick_tool``: approach, slide in, lock, slide out with the new TCP."""
    w.tool_change(arm, entry, step, str(_arg(entry, "tool")), mount=True)


def _return_tool(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``return_tool``: approach, slide in, unlock, slide out with the bare flange."""
    if arm.tool is None:
        where = f"{step.subtask.id} log entry {entry.index}"
        raise ExportError(f"{arm.name} returns a tool it never mounted", where, "is the run complete?")
    w.tool_change(arm, entry, step, arm.tool, mount=False)


def _fingers(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``open`` (to a width, fully by default) or ``close`` an empty gripper."""
    del step
    width = _arg(entry, "width") if entry.command == "open" else 0.0
    if not isinstance(width, int | float):
        width = w.layout.config.gripper(arm.tool).stroke if arm.tool else 0.0
    w.call(arm, entry.command, width=number(float(width)), width_mm=f"{float(width) * 1e3:.1f}")


def _grasp(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``grasp``: close on the part, then the payload with the part."""
    del step
    part = str(_arg(entry, "part"))
    w.call(arm, "grasp", part=part)
    arm.part = part if part in {p.id for p in w.layout.assembly.parts} else None
    w.payload(arm)


def _release(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``release``: open, then the payload of the tool alone."""
    del entry, step
    w.call(arm, "release", part=arm.part or "")
    arm.part = None
    w.payload(arm)


def _vise(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``vise.clamp`` / ``vise.release``, signalled by the robot holding the turn."""
    del step
    w.call(arm, "clamp" if entry.command == "vise.clamp" else "unclamp")


def _detect(w: Writer, arm: Arm, entry: LogEntry, step: StepRecord) -> None:
    """``detect``: a comment (vision is not on the controller), or the configured call."""
    del step
    part, camera = str(_arg(entry, "part")), str(_arg(entry, "camera"))
    arm.comment(f"{camera} detects {part}: the motions use the poses the verified run saw")
    if w.o.calls["detect"].strip():
        w.call(arm, "detect", part=part, camera=camera)


HANDLERS: dict[str, Handler] = {
    **dict.fromkeys(JOINT_COMMANDS, _joint),
    "move_linear": _linear,
    "insert": _insert,
    "push": _insert,  # onto the part's end and on to its seat: one straight line along its axis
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
"""The handler of each command of the motion log that the controller has to do something for."""
