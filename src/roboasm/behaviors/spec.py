"""What the system knows about one behavior, as data: :class:`BehaviorSpec`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from roboasm.types import Behavior, Subtask

if TYPE_CHECKING:
    from roboasm.facts import PartFact, ToolFact
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

    Check = Callable[[Subtask, CellState, Simulation, Log], Failure | None]
    """A postcondition: None if the subtask happened (state before, simulation after, its log)."""

__all__ = ["BehaviorSpec", "Planned", "part_step", "planned", "what"]


@dataclass(frozen=True)
class Planned:
    """What the built-in planner has decided when it plans one step of a behavior."""

    robot: str | None = None
    part: PartFact | None = None
    tool: ToolFact | None = None
    freeing: ToolFact | None = None
    """For a ChangeTool that frees a tool another robot needs: that tool."""


@dataclass(frozen=True)
class BehaviorSpec:
    """One behavior: how the Task Decomposition Agent is told of it, which fields it needs, the
    built-in planner's rule and script template for it, its postcondition, and how it may handle
    a part."""

    label: Behavior
    summary: str
    """What it does and its fields, as the Task Decomposition Agent's primitive list shows it."""
    needs: tuple[str, ...]
    """The fields of a subtask its postcondition cannot be judged without."""
    check: Check
    template: str
    """The built-in planner's script template (in ``roboasm/planner/templates``)."""
    plan: Callable[[Planned], Subtask] | None = None
    """The built-in planner's step for it; None if the built-in planner never plans it."""
    grasps: bool = False
    """The one behavior in which a part may be grasped (Pick)."""
    lets_go: bool = False
    """The one behavior in which a part may be let go (Release)."""
    puts: bool = False
    """It puts its part where it belongs in the assembly (at the fixture, or on its host)."""
    continues: bool = False
    """It may follow a put of the same part on the same host without assembling it again (a Fasten
    runs down the thread a pushed part was started on)."""


def planned(behavior: Behavior, description: str, **fields: Any) -> Subtask:
    """A planned subtask, numbered ``s00`` until the plan numbers it (fields None are left out)."""
    return Subtask(id="s00", behavior=behavior, description=description, **fields)


def part_step(label: Behavior, step: Planned, text: str, **fields: Any) -> Subtask:
    """A planned step of ``step.robot`` on ``step.part``: ``text`` with ``{robot}``, ``{what}`` (the
    part as people read it) and ``{host}`` filled in."""
    assert step.part is not None, "a part step is planned with its part"
    description = text.format(robot=step.robot, what=what(step.part), host=step.part.host)
    return planned(label, description, robot=step.robot, part=step.part.id, **fields)


def what(part: PartFact | None) -> str:
    """``the hanger (part_03)``: a part in a planned step's description."""
    assert part is not None, "a part step is planned with its part"
    return f"{part.description} ({part.id})"
