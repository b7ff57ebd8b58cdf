"""The reachability report: can the cell's robots reach every place the job needs, before any planning?

:mod:`~roboasm.planning.reach.targets` lists the places (tray slots, lift points, mate poses,
approach frames, rack slots) and the cell at each; :mod:`~roboasm.planning.reach.checks` tests
every inverse-kinematics branch of each robot there for collisions, one configuration at a time;
:mod:`~roboasm.planning.reach.suggestions` turns each target no robot reaches into a suggestion
with numbers; :mod:`~roboasm.planning.reach.report` holds the answers as text and JSON.
"""

from __future__ import annotations

import time

from roboasm.planning.reach.checks import Checker
from roboasm.planning.reach.report import Collision, Kind, ReachReport, ReachRow, RobotReach
from roboasm.planning.reach.suggestions import MARGIN, Suggester
from roboasm.planning.reach.targets import CLEARANCE, OPEN_MARGIN, Targets
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

__all__ = [
    "CLEARANCE",
    "MARGIN",
    "OPEN_MARGIN",
    "Collision",
    "Kind",
    "ReachReport",
    "ReachRow",
    "RobotReach",
    "reachability",
]


def reachability(layout: Layout) -> ReachReport:
    """Which robot reaches each slot, lift point, mate pose, approach frame and rack slot of ``layout``."""
    start = time.perf_counter()
    targets = Targets(layout, Simulation(layout))
    checker = Checker(targets)
    needed, notes = targets.collect()
    rows = tuple(checker.row(t) for t in needed)
    suggestions = Suggester(targets, checker).suggestions(needed, rows)
    return ReachReport(rows, tuple(suggestions), tuple(notes), time.perf_counter() - start)
