"""Release: open the gripper, let go of the part where it rests, and back away."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from roboasm.behaviors.spec import BehaviorSpec, Planned, part_step
from roboasm.constants import REST_GAP
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import POSITION_TOL, fail, in_hand, name_of, positions

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def plan(step: Planned) -> Subtask:
    """After the part is at its place."""
    return part_step(Behavior.RELEASE, step, "{robot} releases {what} and backs away")


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """The robot holds nothing, and the part stayed where it was let go (it may settle REST_GAP)."""
    held = in_hand(sim, subtask.robot)
    if held is not None:
        return fail(subtask, f"{subtask.robot} still holds {name_of(sim, held)}")
    assert subtask.part is not None, "a Release needs its part"
    shift = float(
        np.linalg.norm(sim.cell.part_pose(subtask.part)[:3, 3] - positions(sim, before)[subtask.part])
    )
    if shift <= REST_GAP + POSITION_TOL:
        return None
    return fail(
        subtask,
        f"{name_of(sim, subtask.part)} moved {shift * 1e3:.1f} mm during its Release; let go where it is",
        moved_mm=round(shift * 1e3, 2),
    )


SPEC = BehaviorSpec(
    Behavior.RELEASE,
    summary='open the gripper, let go of the part and back away ("robot", "part")',
    needs=("robot", "part"),
    check=check,
    template="release.py.j2",
    plan=plan,
    lets_go=True,
)
