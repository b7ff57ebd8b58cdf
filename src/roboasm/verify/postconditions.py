"""Did the subtask happen? Each behavior's postcondition (:mod:`roboasm.behaviors`) and the rules
every subtask obeys, checked on the parent's trusted state after a script ran.

A script that returned proves nothing: :func:`verify_subtask` checks that the subtask really
happened -- by what its commands did (:mod:`roboasm.verify.happened`: only its part handled, let
go only in a Release, nothing dropped), and by the end state (the part held, seated at its design
pose on its host by this subtask's insert() or fasten() and still held until its Release, the tool
mounted, the TCP at the target...) -- and that nothing else in the cell moved. A failure is fed
back like an exception, with numbers:
``Kingpin (part_02) is 14.2 mm short of its design pose on Base (part_01)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from roboasm.behaviors import behavior
from roboasm.failures import Failure
from roboasm.types import Subtask
from roboasm.verify.common import (
    ANGLE_TOL_DEG,
    DETECT_TOL,
    POSITION_TOL,
    Log,
    fail,
    held_by,
    name_of,
    positions,
    required,
    seat_failure,
)
from roboasm.verify.happened import what_happened

if TYPE_CHECKING:
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["ANGLE_TOL_DEG", "DETECT_TOL", "POSITION_TOL", "seat_failure", "verify_subtask"]


def _movers(subtask: Subtask, before: CellState, sim: Simulation) -> set[str]:
    """Parts allowed to move: the subtask's part, what the robot holds, and what hangs off those."""
    roots = {p for p in (subtask.part, held_by(sim, subtask.robot)) if p}
    tool = sim.mounted(subtask.robot) if subtask.robot else None
    roots |= {p for p, a in before.parts.items() if tool and a.held_by(tool)}
    moved = set(roots)
    for part, att in sim.cell.state.parts.items():
        link, seen = att, 0
        while link.kind == "part" and seen < 64:  # up the chain of hosts
            host = link.ref or ""
            if host in roots:
                moved.add(part)
            link, seen = sim.cell.state.parts[host], seen + 1
    return moved


def _nothing_else_moved(subtask: Subtask, before: CellState, sim: Simulation) -> Failure | None:
    allowed, after = _movers(subtask, before, sim), sim.cell.state
    watched = [p for p in before.parts if p not in allowed and not _kept(p, before, after)]
    then = positions(sim, before, watched)
    for part in watched:
        shift = float(np.linalg.norm(sim.cell.part_pose(part)[:3, 3] - then[part]))
        if shift > POSITION_TOL:
            return fail(
                subtask,
                f"{name_of(sim, part)} moved {shift * 1e3:.1f} mm, "
                f"but this subtask handles {name_of(sim, subtask.part)}",
                moved_mm=round(shift * 1e3, 2),
            )
    return None


def _kept(part: str, before: CellState, after: CellState) -> bool:
    """True if ``part`` cannot have moved: the same attachment in both states all the way down its
    chain of hosts to the world or the vise (a part in a tool moves with the robot)."""
    for _ in range(len(before.parts) + 1):
        then, now = before.parts.get(part), after.parts.get(part)
        if then is None or then != now or then.kind == "tcp":
            return False
        if then.kind != "part":
            return True
        part = then.ref or ""
    return False  # a cycle of hosts: measure it rather than trust it


def verify_subtask(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """None if ``subtask`` really happened: by what its commands (``log``) did, and between ``before``
    and the simulation's current state (its behavior's postcondition, nothing else moved); a subtask
    without a field its behavior needs cannot be judged and fails first."""
    spec = behavior(subtask.behavior)
    return (
        required(subtask, *spec.needs)
        or what_happened(subtask, sim, log)
        or spec.check(subtask, before, sim, log)
        or _nothing_else_moved(subtask, before, sim)
    )
