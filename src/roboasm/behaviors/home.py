"""Home: move a robot to its home joints."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from roboasm.behaviors.spec import BehaviorSpec, Planned, planned
from roboasm.types import Behavior, Subtask
from roboasm.verify.common import fail

if TYPE_CHECKING:
    from roboasm.failures import Failure
    from roboasm.verify.common import Log
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

__all__ = ["HOME_TOL", "SPEC"]

HOME_TOL = 1e-3
"""A robot within 1 mrad of its home joints on every joint is home (0.1 deg; the UR's encoders
resolve far finer)."""


def plan(step: Planned) -> Subtask:
    """At the end, for every robot."""
    return planned(Behavior.HOME, f"{step.robot} returns to its home pose", robot=step.robot)


def check(subtask: Subtask, before: CellState, sim: Simulation, log: Log) -> Failure | None:
    """Every joint of the robot within HOME_TOL of its home."""
    assert subtask.robot is not None
    home = next(r.home for r in sim.layout.config.robots if r.name == subtask.robot)
    error = float(np.max(np.abs(np.subtract(sim.cell.state.joints[subtask.robot], home))))
    if error <= HOME_TOL:
        return None
    return fail(
        subtask, f"{subtask.robot} is {error:.3f} rad from its home joints", joint_rad=round(error, 4)
    )


SPEC = BehaviorSpec(
    Behavior.HOME,
    summary='move a robot to its home pose ("robot")',
    needs=("robot",),
    check=check,
    template="home.py.j2",
    plan=plan,
)
