"""Place: set the held part down at its place, e.g. the base part into the vise; held until Release."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboasm.behaviors.spec import BehaviorSpec, Planned, part_step
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import fail, in_hand, name_of, seat_failure

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC", "still_held"]


def plan(step: Planned) -> Subtask:
    """The base part into the vise."""
    return part_step(Behavior.PLACE, step, "{robot} places {what} in the vise", target="vise")


def still_held(subtask: Subtask, sim: Simulation) -> Failure | None:
    """None if the subtask's robot still has its fingers on the part (the Release lets go)."""
    if in_hand(sim, subtask.robot) == subtask.part:
        return None
    return fail(
        subtask,
        f"{subtask.robot} no longer holds {name_of(sim, subtask.part)} at the end of this "
        f"{subtask.behavior.value}; keep holding it, the Release subtask lets go",
    )


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """At its mate (or fixture) pose, and still held by the subtask's robot."""
    return seat_failure(subtask, sim) or still_held(subtask, sim)


SPEC = BehaviorSpec(
    Behavior.PLACE,
    summary='set the held part down at a frame, e.g. the base part into the vise ("robot", "part", "target")',
    needs=("robot", "part"),
    check=check,
    template="place.py.j2",
    plan=plan,
    puts=True,
)
