"""Postconditions per behavior, checked on the parent's trusted state after a script ran.

A script that returned proves nothing: :func:`verify_subtask` checks that the subtask really
happened -- by what its commands did (:mod:`roboasm.verify.happened`: only its part handled, let
go only in a Release, nothing dropped), and by the end state (the part held, seated at its design
pose on its host by this subtask's insert() or fasten() and still held until its Release, the tool
mounted, the TCP at the target...) -- and that nothing else in the cell moved. A failure is fed
back like an exception, with numbers:
``Kingpin (part_02) is 14.2 mm short of its design pose on Base (part_01)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from roboasm.api.types import LogEntry
from roboasm.constants import REST_GAP
from roboasm.failures import Failure
from roboasm.types import Behavior, Subtask
from roboasm.verify.happened import what_happened
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import CellState

__all__ = ["ANGLE_TOL_DEG", "DETECT_TOL", "POSITION_TOL", "seat_failure", "verify_subtask"]

POSITION_TOL = 1e-3
ANGLE_TOL_DEG = 1.0
DETECT_TOL = 5e-3
_SYMMETRY = 0.16
"""A part is round about its insertion axis if its cross-section extents agree within this ratio."""

Mat = NDArray[np.float64]
Log = Sequence[LogEntry]
Check = Callable[[Subtask, CellState, Simulation, Log], "Failure | None"]


def _fail(subtask: Subtask, message: str, **fields: float | str) -> Failure:
    return Failure("verify", f"{subtask.behavior.value}NotDone", f"{subtask.id}: {message}", fields=fields)


def _name(sim: Simulation, part: str | None) -> str:
    if part is None:
        return "?"
    info = sim.layout.assembly.part(part)
    return f"{info.description or info.name} ({part})"


def _required(subtask: Subtask, *fields: str) -> Failure | None:
    missing = [f for f in fields if getattr(subtask, f) is None]
    return _fail(subtask, f"the subtask names no {', '.join(missing)}") if missing else None


def _angle_deg(r0: Mat, r1: Mat) -> float:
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
    return _fail(subtask, f"{_name(sim, subtask.part)} is {where}", offset_mm=round(offset * 1e3, 2))


def seat_failure(subtask: Subtask, sim: Simulation) -> Failure | None:
    """None if the part sits at its design pose relative to its host (1 mm; 1 deg unless round), or
    the base part (no host) at its clamp pose; judged on the end state alone."""
    if subtask.host is None and subtask.part == sim.layout.assembly.base_part:
        return _at_clamp_pose(subtask, sim)
    if (missing := _required(subtask, "part", "host")) is not None:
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
    if _round_about(sim, subtask.part, axis):
        angle = math.degrees(
            math.acos(max(-1.0, min(1.0, float((got[:3, :3] @ (want[:3, :3].T @ axis_host)) @ axis_host))))
        )
    else:
        angle = _angle_deg(got[:3, :3], want[:3, :3])
    if abs(short) <= POSITION_TOL and lateral <= POSITION_TOL and angle <= ANGLE_TOL_DEG:
        return None
    side = "short of" if short > 0 else "past"
    where = f"{abs(short) * 1e3:.1f} mm {side} its design pose on {_name(sim, subtask.host)}"
    return _fail(
        subtask,
        f"{_name(sim, subtask.part)} is {where}, {lateral * 1e3:.1f} mm off its axis, "
        f"turned {angle:.1f} degrees",
        short_mm=round(short * 1e3, 2),
        lateral_mm=round(lateral * 1e3, 2),
        angle_deg=round(angle, 2),
    )


def _placed(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """At its mate (or fixture) pose, and still held by the subtask's robot (Release lets go)."""
    return seat_failure(subtask, sim) or _still_held(subtask, sim)


def _inserted(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """Seated by this subtask's own insert() (or fasten()), and still held."""
    return _placed(subtask, before, sim, log) or _seated_by(subtask, sim, log, ("insert", "fasten"))


def _fastened(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """Run down its thread by this subtask's fasten(), and still held."""
    return _placed(subtask, before, sim, log) or _seated_by(subtask, sim, log, ("fasten",))


def _seated_by(subtask: Subtask, sim: Simulation, log: Log, commands: tuple[str, ...]) -> Failure | None:
    if any(e.effects.get("seated") == subtask.part and e.effects.get("by") in commands for e in log):
        return None
    how = "run down its thread by fasten()" if commands == ("fasten",) else "inserted by insert()"
    return _fail(subtask, f"{_name(sim, subtask.part)} is at its seat but was not {how} in this subtask")


def _still_held(subtask: Subtask, sim: Simulation) -> Failure | None:
    held = _in_hand(sim, subtask.robot)
    if held == subtask.part:
        return None
    return _fail(
        subtask,
        f"{subtask.robot} no longer holds {_name(sim, subtask.part)} at the end of this "
        f"{subtask.behavior.value}; keep holding it, the Release subtask lets go",
    )


def _in_hand(sim: Simulation, robot: str | None) -> str | None:
    """The part the robot's fingers are closed on: carried, or mated to its host and still gripped."""
    tool = sim.mounted(robot) if robot else None
    return None if tool is None else sim.handler.holding(tool) or sim.cell.state.gripping.get(tool)


def _held_by(sim: Simulation, robot: str | None) -> str | None:
    tool = sim.mounted(robot) if robot else None
    return sim.handler.holding(tool) if tool else None


def _pick(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    if (missing := _required(subtask, "part", "robot")) is not None:
        return missing
    held = _held_by(sim, subtask.robot)
    if held == subtask.part:
        return None
    return _fail(
        subtask,
        f"{subtask.robot} holds {_name(sim, held) if held else 'nothing'}, not {_name(sim, subtask.part)}",
    )


def _move(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    if (missing := _required(subtask, "robot", "target")) is not None:
        return missing
    assert subtask.robot is not None and subtask.target is not None
    target = sim.frame(subtask.target).matrix()
    held = _held_by(sim, subtask.robot)
    here = (
        sim.cell.part_pose(held)
        if held is not None and held == subtask.part
        else sim.cell.flange(subtask.robot) @ sim.flange_to_tcp(subtask.robot)
    )
    distance = float(np.linalg.norm(here[:3, 3] - target[:3, 3]))
    if distance <= POSITION_TOL:
        return None
    what = _name(sim, held) if held is not None and held == subtask.part else f"the TCP of {subtask.robot}"
    return _fail(
        subtask,
        f"{what} is {distance * 1e3:.1f} mm from {subtask.target}",
        distance_mm=round(distance * 1e3, 2),
    )


def _tool(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    if (missing := _required(subtask, "robot", "tool")) is not None:
        return missing
    assert subtask.robot is not None
    mounted = sim.mounted(subtask.robot)
    return (
        None
        if mounted == subtask.tool
        else _fail(subtask, f"{subtask.robot} has {mounted or 'no tool'} mounted, not {subtask.tool}")
    )


def _clamp(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    base = sim.layout.assembly.base_part
    clamped = sim.cell.state.vise_clamped
    return (
        None
        if clamped == base
        else _fail(
            subtask, f"the vise holds {_name(sim, clamped) if clamped else 'nothing'}, not {_name(sim, base)}"
        )
    )


def _released(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """The robot holds nothing, and the part stayed where it was let go (it may settle REST_GAP)."""
    held = _in_hand(sim, subtask.robot)
    if held is not None:
        return _fail(subtask, f"{subtask.robot} still holds {_name(sim, held)}")
    if subtask.part is None:
        return None
    shift = float(
        np.linalg.norm(sim.cell.part_pose(subtask.part)[:3, 3] - _positions(sim, before)[subtask.part])
    )
    if shift <= REST_GAP + POSITION_TOL:
        return None
    return _fail(
        subtask,
        f"{_name(sim, subtask.part)} moved {shift * 1e3:.1f} mm during its Release; let go where it is",
        moved_mm=round(shift * 1e3, 2),
    )


def _home(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    if (missing := _required(subtask, "robot")) is not None:
        return missing
    assert subtask.robot is not None
    home = next(r.home for r in sim.layout.config.robots if r.name == subtask.robot)
    error = float(np.max(np.abs(np.subtract(sim.cell.state.joints[subtask.robot], home))))
    return (
        None
        if error <= 1e-3
        else _fail(
            subtask, f"{subtask.robot} is {error:.3f} rad from its home joints", joint_rad=round(error, 4)
        )
    )


def _detect(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    if (missing := _required(subtask, "part")) is not None:
        return missing
    assert subtask.part is not None
    seen = sim.cell.state.detections.get(subtask.part)
    if seen is None or before.detections.get(subtask.part) == seen:
        return _fail(subtask, f"{_name(sim, subtask.part)} was not detected by this script")
    error = float(np.linalg.norm(np.subtract(seen.pose.position, sim.cell.part_pose(subtask.part)[:3, 3])))
    return (
        None
        if error <= DETECT_TOL
        else _fail(subtask, f"the detection of {_name(sim, subtask.part)} is {error * 1e3:.1f} mm off")
    )


CHECKS: dict[Behavior, Check] = {
    Behavior.DETECT: _detect,
    Behavior.PICK: _pick,
    Behavior.MOVE: _move,
    Behavior.PLACE: _placed,
    Behavior.INSERT: _inserted,
    Behavior.FASTEN: _fastened,
    Behavior.CHANGE_TOOL: _tool,
    Behavior.CLAMP: _clamp,
    Behavior.RELEASE: _released,
    Behavior.HOME: _home,
}


def _movers(subtask: Subtask, before: CellState, sim: Simulation) -> set[str]:
    """Parts allowed to move: the subtask's part, what the robot holds, and what hangs off those."""
    roots = {p for p in (subtask.part, _held_by(sim, subtask.robot)) if p}
    tool = sim.mounted(subtask.robot) if subtask.robot else None
    roots |= {p for p, a in before.parts.items() if tool and a.parent == f"tcp:{tool}"}
    moved = set(roots)
    for part, att in sim.cell.state.parts.items():
        chain, seen = att.parent, 0
        while chain.startswith("part:") and seen < 64:
            if chain[5:] in roots:
                moved.add(part)
            chain, seen = sim.cell.state.parts[chain[5:]].parent, seen + 1
    return moved


def _positions(sim: Simulation, state: CellState) -> dict[str, NDArray[np.float64]]:
    """Every part's world position in ``state`` (the simulation is left as it was)."""
    now = sim.cell.state
    sim.cell.apply(state.copy_deep())
    positions = {p: sim.cell.part_pose(p)[:3, 3].copy() for p in state.parts}
    sim.cell.apply(now)
    return positions


def _nothing_else_moved(subtask: Subtask, before: CellState, sim: Simulation) -> Failure | None:
    allowed = _movers(subtask, before, sim)
    for part, position in _positions(sim, before).items():
        shift = float(np.linalg.norm(sim.cell.part_pose(part)[:3, 3] - position))
        if part not in allowed and shift > POSITION_TOL:
            return _fail(
                subtask,
                f"{_name(sim, part)} moved {shift * 1e3:.1f} mm, "
                f"but this subtask handles {_name(sim, subtask.part)}",
                moved_mm=round(shift * 1e3, 2),
            )
    return None


def verify_subtask(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """None if ``subtask`` really happened: by what its commands (``log``) did, and between ``before``
    and the simulation's current state."""
    return (
        what_happened(subtask, sim, log)
        or CHECKS[subtask.behavior](subtask, before, sim, log)
        or _nothing_else_moved(subtask, before, sim)
    )
