"""Pick: grasp a part in its kit-tray slot with the tool that holds it."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboasm.behaviors.spec import BehaviorSpec, Planned, part_step
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import fail, held_by, name_of

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def plan(step: Planned) -> Subtask:
    """From the part's slot, with the tool chosen for it."""
    assert step.part is not None and step.tool is not None
    return part_step(
        Behavior.PICK,
        step,
        "{robot} picks {what} from its slot",
        tool=step.tool.name,
        target=f"slot:{step.part.id}",
    )


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """The robot carries the part."""
    held = held_by(sim, subtask.robot)
    if held == subtask.part:
        return None
    holds = name_of(sim, held) if held else "nothing"
    return fail(subtask, f"{subtask.robot} holds {holds}, not {name_of(sim, subtask.part)}")


SPEC = BehaviorSpec(
    Behavior.PICK,
    summary='grasp a part from its slot ("robot", "part", "tool", "target": "slot:<part>")',
    needs=("part", "robot"),
    check=check,
    template="pick.py.j2",
    plan=plan,
    grasps=True,
)
