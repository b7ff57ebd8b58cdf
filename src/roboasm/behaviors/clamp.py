"""Clamp: close the vise on the base part."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboasm.behaviors.spec import BehaviorSpec, Planned, planned, what
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import fail, name_of

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def plan(step: Planned) -> Subtask:
    """After the base part is released in the vise."""
    return planned(
        Behavior.CLAMP, f"the vise clamps {what(step.part)}", part=step.part.id if step.part else None
    )


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """The vise holds the base part."""
    base = sim.layout.assembly.base_part
    clamped = sim.cell.state.vise_clamped
    if clamped == base:
        return None
    return fail(
        subtask, f"the vise holds {name_of(sim, clamped) if clamped else 'nothing'}, not {name_of(sim, base)}"
    )


SPEC = BehaviorSpec(
    Behavior.CLAMP,
    summary='close the vise on the base part ("part")',
    needs=(),
    check=check,
    template="clamp.py.j2",
    plan=plan,
)
