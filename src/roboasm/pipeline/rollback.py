"""When a subtask fails because of what an earlier script left behind, which earlier one to redo.

The sign is a collision with another robot's arm or tool, at the target or on a straight motion,
or a planned move that found no way past it: that robot was last moved by an earlier verified
subtask, which left it in the way. That subtask is written again, told why.
"""

from __future__ import annotations

from roboasm.agents.prompts import render
from roboasm.failures import Failure
from roboasm.records import RunRecord
from roboasm.types import Subtask
from roboasm.workcell.sim import Simulation

__all__ = ["blocking_robot", "culprit_of", "rollback_note"]


def blocking_robot(failure: Failure, robot: str | None, sim: Simulation) -> str | None:
    """The other robot whose arm or mounted tool the failed motion hit, if any."""
    if failure.kind not in ("CollisionError", "PlanningError"):
        return None
    for body in (failure.fields.get("body_a"), failure.fields.get("body_b")):
        owner, _, rest = str(body).partition("/")
        if owner == "tool":
            owner = next((r for r in sim.arms if sim.mounted(r) == rest), "")
        if owner in sim.arms and owner != robot:
            return owner
    return None


def culprit_of(record: RunRecord, position: int, failure: Failure, sim: Simulation) -> int | None:
    """The position of the last verified subtask that moved the robot in the way (None: no such)."""
    other = blocking_robot(failure, record.steps[position].subtask.robot, sim)
    if other is None:
        return None
    earlier = [s for s in record.steps[:position] if s.status == "verified" and s.subtask.robot == other]
    return earlier[-1].position if earlier else None


def rollback_note(culprit: Subtask, blocked: Subtask, failure: Failure) -> str:
    """What the culprit's SGA is told when its verified script is written again."""
    return render("sga_rollback.j2", culprit=culprit, blocked=blocked, failure=failure)
