"""Detect: locate a part with a camera; the built-in planner looks only when a part is not seen."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from roboasm.behaviors.spec import BehaviorSpec
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import DETECT_TOL, fail, name_of

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["SPEC"]


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """This script detected the part, within DETECT_TOL of where it is."""
    assert subtask.part is not None
    seen = sim.cell.state.detections.get(subtask.part)
    if seen is None or before.detections.get(subtask.part) == seen:
        return fail(subtask, f"{name_of(sim, subtask.part)} was not detected by this script")
    error = float(np.linalg.norm(np.subtract(seen.pose.position, sim.cell.part_pose(subtask.part)[:3, 3])))
    if error <= DETECT_TOL:
        return None
    return fail(subtask, f"the detection of {name_of(sim, subtask.part)} is {error * 1e3:.1f} mm off")


SPEC = BehaviorSpec(
    Behavior.DETECT,
    summary='locate a part with a camera (needs "part"; "robot" whose wrist camera looks); needed only '
    "where parts lie loose in a bin (assorted mode): in a kit tray they lie exactly at their slots",
    needs=("part",),
    check=check,
    template="detect.py.j2",
)
