"""What every postcondition shares: failures with numbers, part names, who holds what, the seat.

The behaviors' own postconditions (:mod:`roboasm.behaviors`) are built from these; the seat check
is also the final assembly check (:mod:`roboasm.verify.assembly`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from roboasm.failures import Failure
from roboasm.types import Subtask

if TYPE_CHECKING:
    from roboasm.api.types import LogEntry
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = [
    "ANGLE_TOL_DEG",
    "DETECT_TOL",
    "POSITION_TOL",
    "Log",
    "fail",
    "held_by",
    "in_hand",
    "name_of",
    "positions",
    "required",
    "seat_failure",
]

POSITION_TOL = 1e-3
"""A part or TCP within 1 mm of where it should be is there: the repeatability of a UR10e is
0.05 mm, a press fit's lead-in about 1 mm."""
ANGLE_TOL_DEG = 1.0
"""A part within 1 degree of its design orientation is there (well inside a 2 degree lead-in)."""
DETECT_TOL = 5e-3
"""A detection within 5 mm of the part's true position is good: the wrist camera's stated noise
with margin."""
_SYMMETRY = 0.16
"""A part is round about its insertion axis if its cross-section extents agree within this ratio."""

Mat = NDArray[np.float64]
Log = Sequence["LogEntry"]
"""The motion log of one subtask's commands."""


def fail(subtask: Subtask, message: str, **fields: float | str) -> Failure:
    """The failure ``<Behavior>NotDone`` of ``subtask`` with ``message`` and its numbers."""
    return Failure("verify", f"{subtask.behavior.value}NotDone", f"{subtask.id}: {message}", fields=fields)


def name_of(sim: Simulation, part: str | None) -> str:
    """``Hanger (part_03)``: a part as people read it."""
    if part is None:
        return "?"
    info = sim.layout.assembly.part(part)
    return f"{info.description or info.name} ({part})"


def required(subtask: Subtask, *fields: str) -> Failure | None:
    """A failure naming the fields (of ``fields``) the subtask leaves out, or None."""
    missing = [f for f in fields if getattr(subtask, f) is None]
    return fail(subtask, f"the subtask names no {', '.join(missing)}") if missing else None


def in_hand(sim: Simulation, robot: str | None) -> str | None:
    """The part the robot's fingers are closed on: carried, or mated to its host and still gripped."""
    tool = sim.mounted(robot) if robot else None
    return None if tool is None else sim.handler.holding(tool) or sim.cell.state.gripping.get(tool)


def held_by(sim: Simulation, robot: str | None) -> str | None:
    """The part the robot carries (attached to its tool), or None."""
    tool = sim.mounted(robot) if robot else None
    return sim.handler.holding(tool) if tool else None


def positions(
    sim: Simulation, state: CellState, parts: Sequence[str] | None = None
) -> dict[str, NDArray[np.float64]]:
    """The world position of every part (or of ``parts``) in ``state`` (the simulation is left as it was)."""
    return {part: pose[:3, 3].copy() for part, pose in sim.cell.poses_in(state, parts).items()}


def _angle_deg(r0: Mat, r1: Mat) -> float:
    # the clamp to 1.0 only absorbs rounding (mutation-equivalent unless the trace rounds past 3)
    return math.degrees(math.acos(max(-1.0, min(1.0, (float(np.trace(r0.T @ r1)) - 1.0) / 2.0))))


def _round_about(sim: Simulation, part: str, axis: NDArray[np.float64]) -> bool:
    """True if the part looks the same turned about ``axis`` (its local cross-section is round-ish)."""
    lo, hi = sim.handler.local_box[part]
    size = hi - lo
    local_axis = np.abs(sim.layout.assembly.part(part).pose.inverse().rotate(tuple(axis)))
    cross = [float(s) for k, s in enumerate(size) if k != int(np.argmax(local_axis))]
    has_fit = any(
        part in (j.a, j.b) and j.axis is not None and abs(float(np.dot(j.axis, axis))) > 0.999
        for j in sim.layout.assembly.joints
    )
    return has_fit and max(cross) <= min(cross) * (1 + _SYMMETRY)


def _at_clamp_pose(subtask: Subtask, sim: Simulation) -> Failure | None:
    """The base part (no host) rests at the fixture's clamp pose."""
    assert subtask.part is not None
    want, got = sim.layout.part_mate[subtask.part].matrix(), sim.cell.part_pose(subtask.part)
    offset = float(np.linalg.norm(got[:3, 3] - want[:3, 3]))
    angle = _angle_deg(got[:3, :3], want[:3, :3])
    if offset <= POSITION_TOL and angle <= ANGLE_TOL_DEG:
        return None
    where = f"{offset * 1e3:.1f} mm and {angle:.1f} degrees from its place in the fixture"
    return fail(subtask, f"{name_of(sim, subtask.part)} is {where}", offset_mm=round(offset * 1e3, 2))


def seat_failure(subtask: Subtask, sim: Simulation) -> Failure | None:
    """None if the part sits at its design pose relative to its host (1 mm; 1 deg unless round), or
    the base part (no host) at its clamp pose; judged on the end state alone."""
    if subtask.host is None and subtask.part == sim.layout.assembly.base_part:
        return _at_clamp_pose(subtask, sim)
    if (missing := required(subtask, "part", "host")) is not None:
        return missing
    assert subtask.part is not None and subtask.host is not None
    a = sim.layout.assembly
    want = np.linalg.inv(a.part(subtask.host).pose.matrix()) @ a.part(subtask.part).pose.matrix()
    got = np.linalg.inv(sim.cell.part_pose(subtask.host)) @ sim.cell.part_pose(subtask.part)
    step = sim.handler.step.get(subtask.part)
    axis = np.asarray(step.direction if step and step.direction else (0.0, 0.0, -1.0), dtype=float)
    axis_host = np.linalg.inv(a.part(subtask.host).pose.matrix())[:3, :3] @ axis
    offset = got[:3, 3] - want[:3, 3]
    short = -float(offset @ axis_host)
    lateral = float(np.linalg.norm(offset + short * axis_host))
    if _round_about(sim, subtask.part, axis):  # the clamps absorb rounding only, as in _angle_deg
        angle = math.degrees(
            math.acos(max(-1.0, min(1.0, float((got[:3, :3] @ (want[:3, :3].T @ axis_host)) @ axis_host))))
        )
    else:
        angle = _angle_deg(got[:3, :3], want[:3, :3])
    if abs(short) <= POSITION_TOL and lateral <= POSITION_TOL and angle <= ANGLE_TOL_DEG:
        return None
    side = "short of" if short > 0 else "past"
    where = f"{abs(short) * 1e3:.1f} mm {side} its design pose on {name_of(sim, subtask.host)}"
    return fail(
        subtask,
        f"{name_of(sim, subtask.part)} is {where}, {lateral * 1e3:.1f} mm off its axis, "
        f"turned {angle:.1f} degrees",
        short_mm=round(short * 1e3, 2),
        lateral_mm=round(lateral * 1e3, 2),
        angle_deg=round(angle, 2),
    )
