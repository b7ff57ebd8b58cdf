"""URScript export of a verified run: the programs the real cell's UR-10e controllers run.

:func:`export_urscript` walks the verified steps in plan order and writes, per robot, one
``def <robot>_program(): ... end`` followed by the line that calls it:

* **Joint-space motions** (``move_joints``, ``move_to``, ``move_cartesian``, ``home`` and the approach
  of a tool change) become ``movej`` to the *joints* the simulation ran to, so the controller
  cannot choose another IK branch. A planned move is one ``movej`` per via point of its log entry,
  each with the blend radius the simulator checked free, then one to its end.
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

This module is the export's public face; the work is done by:

* :mod:`roboasm.export.urscript_options`: :class:`UrOptions`, :data:`DEFAULT_CALLS`, :class:`ExportError`;
* :mod:`roboasm.export.urscript_commands`: the turn between the robots, one handler per log command;
* :mod:`roboasm.export.urscript_writer`: the statements (motions, tool changes, TCP, payload, calls);
* :mod:`roboasm.export.urscript_frames`: the frames that can be re-taught (vise, tray or bin, rack)
  that ``movel`` targets refer to, and how a motion's frame is chosen;
* :mod:`roboasm.export.urscript_text`: numbers, poses, the two-robot handshake (interlock and
  wiring assumption), the whole program text;
* :mod:`roboasm.export.urscript_timing`: the estimated motion, cycle and waiting times.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from roboasm.export.urscript_commands import JOINT_COMMANDS, LINEAR_COMMANDS, write_step
from roboasm.export.urscript_options import DEFAULT_CALLS, ExportError, UrOptions
from roboasm.export.urscript_text import rotation_vector
from roboasm.export.urscript_timing import move_seconds, wait_seconds
from roboasm.export.urscript_writer import Writer
from roboasm.records import RunRecord
from roboasm.workcell.layout import Layout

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


@dataclass(frozen=True)
class UrExport:
    """One URScript program per robot, with estimated times (see :mod:`roboasm.export.urscript_timing`)."""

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
    writer = Writer(record, layout, options or UrOptions())
    for step in steps:
        write_step(writer, step)
    busy = {name: arm.seconds for name, arm in writer.arms.items()}
    wait = wait_seconds(busy)
    programs = {name: writer.program(arm, wait[name]) for name, arm in writer.arms.items()}
    return UrExport(programs, busy, wait)
