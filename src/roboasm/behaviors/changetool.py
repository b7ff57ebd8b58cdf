"""ChangeTool: return the mounted tool to the rack and mount another."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboasm.behaviors.spec import BehaviorSpec, Planned, planned
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import fail

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def plan(step: Planned) -> Subtask:
    """The tool the next part needs, or a free one that leaves another robot's tool to it."""
    assert step.tool is not None
    freeing = f", freeing {step.freeing.title}" if step.freeing is not None else ""
    return planned(
        Behavior.CHANGE_TOOL,
        f"{step.robot} mounts {step.tool.title}{freeing}",
        robot=step.robot,
        tool=step.tool.name,
    )


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """The robot has the subtask's tool mounted."""
    assert subtask.robot is not None
    mounted = sim.mounted(subtask.robot)
    if mounted == subtask.tool:
        return None
    return fail(subtask, f"{subtask.robot} has {mounted or 'no tool'} mounted, not {subtask.tool}")


SPEC = BehaviorSpec(
    Behavior.CHANGE_TOOL,
    summary='return the mounted tool to the rack and mount another ("robot", "tool")',
    needs=("robot", "tool"),
    check=check,
    template="changetool.py.j2",
    plan=plan,
)
