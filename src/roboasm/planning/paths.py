"""Collision-free joint paths for one arm: OMPL's RRTConnect, then shortcut and simplified.

The search runs in *scaled* joint space: joint ``i`` is multiplied by ``scale[i]``, the largest
distance (m) a point of the arm moves per radian of that joint, so OMPL's distances, its edge
checking resolution and its shortcuts are in metres of arm motion rather than radians. Knows no
robot and no simulator: validity is a callable on a joint vector.

Runs are deterministic: OMPL's seed is set before every problem (its random generators are
created per problem, so the same problem gives the same path whatever ran before), and the
budget is a number of validity checks, not seconds, so a loaded machine finds the same path.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["PathSettings", "Search", "search_path"]

Vec = NDArray[np.float64]
Valid = Callable[[Vec], bool]

_LOCK = threading.Lock()
"""OMPL's seed and log level are process-wide: one search at a time."""


@dataclass(frozen=True)
class PathSettings:
    """How hard to look: ``budget`` validity checks, edges checked every ``resolution`` m, ``seed``."""

    budget: int
    resolution: float
    seed: int


@dataclass(frozen=True)
class Search:
    """A search's outcome: the path's vertices (start to goal), or None; the states it checked."""

    path: Vec | None
    states: int


def search_path(
    start: Vec, goal: Vec, *, valid: Valid, bounds: tuple[Vec, Vec], scale: Vec, settings: PathSettings
) -> Search:
    """Vertices (k, 6) of a collision-free joint path from ``start`` to ``goal`` found by RRTConnect.

    ``valid(q)`` says whether joints ``q`` are free; ``bounds`` are the joint limits. The path is
    simplified (shortcuts, vertex reduction) within the same budget. ``path`` is None when no path
    was found within ``settings.budget`` checks; the caller checks the final path's every segment.
    """
    with _LOCK:
        return _Problem(start, goal, valid=valid, bounds=bounds, scale=scale, s=settings).solve()


class _Problem:
    """One OMPL SimpleSetup over the scaled joint space, counting validity checks."""

    def __init__(
        self, start: Vec, goal: Vec, *, valid: Valid, bounds: tuple[Vec, Vec], scale: Vec, s: PathSettings
    ) -> None:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_NONE)  # OMPL logs to stdout; failures are ours to report
        ou.RNG.setSeed(s.seed)
        self._ob, self._og, self._valid, self._scale, self.settings = ob, og, valid, scale, s
        self.checks = 0
        self.space = ob.RealVectorStateSpace(len(scale))
        limits = ob.RealVectorBounds(len(scale))
        for i, (lo, hi) in enumerate(zip(bounds[0] * scale, bounds[1] * scale, strict=True)):
            limits.setLow(i, float(lo))
            limits.setHigh(i, float(hi))
        self.space.setBounds(limits)
        self.setup = og.SimpleSetup(self.space)
        self.setup.setStateValidityChecker(self._check)
        si = self.setup.getSpaceInformation()
        si.setStateValidityCheckingResolution(s.resolution / self.space.getMaximumExtent())
        self.setup.setPlanner(og.RRTConnect(si))
        self.setup.setStartAndGoalStates(self._state(start), self._state(goal))

    def solve(self) -> Search:
        status = self.setup.solve(self._ob.PlannerTerminationCondition(self._spent))
        if status.getStatus() != self._ob.PlannerStatus.EXACT_SOLUTION:
            return Search(None, self.checks)
        path = self.setup.getSolutionPath()
        simplifier = self._og.PathSimplifier(self.setup.getSpaceInformation())
        simplifier.reduceVertices(path)
        simplifier.ropeShortcutPath(path)
        simplifier.collapseCloseVertices(path)
        return Search(self._vertices(path), self.checks)

    def _spent(self) -> bool:
        return self.checks >= self.settings.budget

    def _check(self, state: Any) -> bool:
        self.checks += 1
        return self._valid(self._joints(state))

    def _joints(self, state: Any) -> Vec:
        return np.array([state[i] for i in range(len(self._scale))], dtype=float) / self._scale

    def _state(self, q: Vec) -> Any:
        state = self.space.allocState()
        for i, value in enumerate(np.asarray(q, dtype=float) * self._scale):
            state[i] = float(value)
        return state

    def _vertices(self, path: Any) -> Vec:
        return np.array([self._joints(path.getState(k)) for k in range(path.getStateCount())])
