"""Insert: push the held part into or onto its host along the joint axis; held until Release (or let
go short of its seat and pushed home)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboasm.behaviors.place import still_held
from roboasm.behaviors.spec import BehaviorSpec, Planned, part_step
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import fail, name_of, seat_failure

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC", "seated_by"]


def plan(step: Planned) -> Subtask:
    """Onto the host the assembly sequence gives."""
    assert step.part is not None
    return part_step(Behavior.INSERT, step, "{robot} inserts {what} on {host}", host=step.part.host)


def seated_by(subtask: Subtask, sim: Simulation, log: Log, commands: tuple[str, ...]) -> Failure | None:
    """None if one of commands of this subtask's log seated the part."""
    if any(e.effects.get("seated") == subtask.part and e.effects.get("by") in commands for e in log):
        return None
    how = "run down its thread by fasten()" if commands == ("fasten",) else "inserted by insert()"
    return fail(subtask, f"{name_of(sim, subtask.part)} is at its seat but was not {how} in this subtask")


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """Seated on its host by this subtask's own insert() (or fasten()), and still held; or pushed
    home by its own push() (a part held only until it stops short of its seat)."""
    if any(e.effects.get("seated") == subtask.part and e.effects.get("by") == "push" for e in log):
        return seat_failure(subtask, sim)
    return (
        seat_failure(subtask, sim)
        or still_held(subtask, sim)
        or seated_by(subtask, sim, log, ("insert", "fasten"))
    )


SPEC = BehaviorSpec(
    Behavior.INSERT,
    summary='push the held part into or onto its host along the joint axis ("robot", "part", "host")',
    needs=("robot", "part", "host"),
    check=check,
    template="insert.py.j2",
    plan=plan,
    puts=True,
)
