"""When a subtask fails because of what an earlier script left behind, which earlier one to redo.

The sign is a collision with another robot's arm or tool: that robot was last moved by an earlier
verified subtask, which left it in the way. That subtask is written again, told why.
"""

from __future__ import annotations

import re

from roboasm.agents.prompts import render
from roboasm.pipeline.records import RunRecord
from roboasm.types import Subtask
from roboasm.workcell.sim import Simulation

__all__ = ["blocking_robot", "culprit_of", "rollback_note"]

_BODIES = re.compile(r"collision \([^)]*\) between '([^']+)' and '([^']+)'")


def blocking_robot(feedback: str, robot: str | None, sim: Simulation) -> str | None:
    """The other robot whose arm or mounted tool the failed motion hit, if any."""
    match = _BODIES.search(feedback)
    if match is None:
        return None
    for body in match.groups():
        owner, _, rest = body.partition("/")
        if owner == "tool":
            owner = next((r for r in sim.arms if sim.mounted(r) == rest), "")
        if owner in sim.arms and owner != robot:
            return owner
    return None


def culprit_of(record: RunRecord, position: int, feedback: str, sim: Simulation) -> int | None:
    """The position of the last verified subtask that moved the robot in the way (None: no such)."""
    other = blocking_robot(feedback, record.steps[position].subtask.robot, sim)
    if other is None:
        return None
    earlier = [s for s in record.steps[:position] if s.status == "verified" and s.subtask.robot == other]
    return earlier[-1].position if earlier else None


def rollback_note(culprit: Subtask, blocked: Subtask, feedback: str) -> str:
    """What the culprit's SGA is told when its verified script is written again."""
    return render("sga_rollback.j2", culprit=culprit, blocked=blocked, feedback=feedback)
