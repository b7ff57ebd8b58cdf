"""Fasten: run the held threaded part down its host's thread with a ratcheting tool."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboasm.behaviors.insert import seated_by
from roboasm.behaviors.place import still_held
from roboasm.behaviors.spec import BehaviorSpec, Planned, part_step
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import seat_failure

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def plan(step: Planned) -> Subtask:
    """Onto the host the assembly sequence gives: started by pushing, run down by turning."""
    assert step.part is not None
    return part_step(Behavior.FASTEN, step, "{robot} fastens {what} on {host}", host=step.part.host)


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """Run down its thread by this subtask's fasten(), and still held."""
    return seat_failure(subtask, sim) or still_held(subtask, sim) or seated_by(subtask, sim, log, ("fasten",))


SPEC = BehaviorSpec(
    Behavior.FASTEN,
    summary='run the held threaded part down its host\'s thread ("robot", "part", "host"; ratcheting tool)',
    needs=("robot", "part", "host"),
    check=check,
    template="fasten.py.j2",
    plan=plan,
    puts=True,
    continues=True,
)
