"""Where each robot stands when a subtask starts, read from the plan's earlier subtasks.

A Script Generation Agent writes one subtask's script, often before the earlier ones have run (with
``--parallel`` every reply is requested ahead), so what it is told comes from the plan, not from the
simulation: the tool each robot has mounted (its last ChangeTool, else the tool it starts with), the
part it holds (picked and not yet released, nor pushed home by its Insert), and the last subtask it
did (where that subtask left it). Every earlier subtask is verified before the script runs, so the
plan's account is the truth.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from roboasm.behaviors import behavior
from roboasm.facts import CellFacts
from roboasm.types import Behavior, Subtask

__all__ = ["RobotSituation", "situation"]


@dataclass(frozen=True)
class RobotSituation:
    """One robot when the subtask starts."""

    robot: str
    tool: str | None
    holding: str | None
    """The part it holds, as people read it: ``Base (part_01)``."""
    last: Subtask | None
    """The last earlier subtask this robot did; None if it has not moved since the start (home)."""


def situation(facts: CellFacts, before: Sequence[Subtask]) -> list[RobotSituation]:
    """Every robot after the subtasks ``before`` (in plan order) all ran as planned."""
    pushed = frozenset(p.id for p in facts.parts if p.push is not None)
    pairs = ((r.name, r.mounted) for r in facts.robots)
    out = [_robot(name, mounted, before, pushed) for name, mounted in pairs]
    return [r if r.holding is None else replace(r, holding=_named(facts, r.holding)) for r in out]


def _named(facts: CellFacts, part: str) -> str:
    known = {p.id: p.description for p in facts.parts}
    return f"{known[part]} ({part})" if known.get(part) else part


def _robot(name: str, tool: str | None, before: Sequence[Subtask], pushed: frozenset[str]) -> RobotSituation:
    """``name`` after ``before``: its last ChangeTool's tool, the part its last Pick took unless a
    Release (or, for a part ``pushed`` home, its Insert) let go of it since, its last subtask."""
    holding: str | None = None
    last: Subtask | None = None
    for step in (s for s in before if s.robot == name):
        last = step
        if step.behavior is Behavior.CHANGE_TOOL:
            tool = step.tool
        elif behavior(step.behavior).grasps:
            holding = step.part
        elif behavior(step.behavior).lets_go or (step.behavior is Behavior.INSERT and step.part in pushed):
            holding = None
    return RobotSituation(name, tool, holding, last)
