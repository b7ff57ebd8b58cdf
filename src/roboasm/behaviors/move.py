"""Move: bring the held part, or the TCP, to a named frame."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from roboasm.behaviors.spec import BehaviorSpec, Planned, part_step
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import POSITION_TOL, fail, held_by, name_of

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def plan(step: Planned) -> Subtask:
    """The held part to its approach frame, backed off its place on its host."""
    assert step.part is not None
    target = f"approach:{step.part.id}"
    return part_step(Behavior.MOVE, step, "{robot} brings {what} to its approach pose", target=target)


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """The subtask's part (if held), else the TCP, is at the target frame."""
    assert subtask.robot is not None and subtask.target is not None
    target = sim.frame(subtask.target).matrix()
    held = held_by(sim, subtask.robot)
    carried = held if held == subtask.part else None
    here = (
        sim.cell.part_pose(carried)
        if carried is not None
        else sim.cell.flange(subtask.robot) @ sim.flange_to_tcp(subtask.robot)
    )
    distance = float(np.linalg.norm(here[:3, 3] - target[:3, 3]))
    if distance <= POSITION_TOL:
        return None
    who = name_of(sim, carried) if carried is not None else f"the TCP of {subtask.robot}"
    return fail(
        subtask,
        f"{who} is {distance * 1e3:.1f} mm from {subtask.target}",
        distance_mm=round(distance * 1e3, 2),
    )


SPEC = BehaviorSpec(
    Behavior.MOVE,
    summary='bring the held part, or the TCP, to a named frame ("robot", "part", "target")',
    needs=("robot", "target"),
    check=check,
    template="move.py.j2",
    plan=plan,
)
