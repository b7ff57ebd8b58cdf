"""Testing each target for each robot, before any planning.

For each target and each robot, every inverse-kinematics branch within the joint limits is tested
for collisions as one configuration: the robot carries the tool (and the part) among the cell as
it is at that moment of the job (see :mod:`roboasm.planning.reach.targets`). No motion is
planned, so a path between two reachable poses is not proven. A target no robot reaches is a
problem; a robot's answer says why it fails (the IK reason with numbers, or the contacts).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from roboasm.api.errors import CollisionError
from roboasm.planning.reach.report import Collision, ReachRow, RobotReach
from roboasm.planning.reach.targets import Mat, Target, Targets
from roboasm.workcell import kinematics
from roboasm.workcell.state import CellState

__all__ = ["Checker"]


class Checker:
    """Inverse kinematics and single-configuration collision tests of the targets on one cell."""

    def __init__(self, targets: Targets) -> None:
        self.targets = targets
        self.layout = targets.layout
        self.sim = targets.sim

    def solve(self, robot: str, target: Target, shift: Mat | None = None) -> list[kinematics.IKSolution]:
        """Every IK branch within the limits for the target (moved by ``shift``); raises IKError."""
        arm = self.sim.arms[robot]
        tcp = target.tcp.copy()
        if shift is not None:
            tcp[:3, 3] += shift
        flange = arm.flange_target(tcp, self.targets.flange_to_tcp(robot, target))
        return kinematics.solve_all(flange, arm.params, q_ref=np.asarray(self.targets.homes[robot]))

    def row(self, target: Target) -> ReachRow:
        """The target's row: every robot's answer."""
        answers = tuple(self._check(target, r.name) for r in self.layout.config.robots)
        position = (
            round(float(target.tcp[0, 3]), 6),
            round(float(target.tcp[1, 3]), 6),
            round(float(target.tcp[2, 3]), 6),
        )
        fixture = self.targets.fixture(target.kind)
        return ReachRow(target.name, target.kind, target.part, target.tool, fixture, position, answers)

    def _check(self, target: Target, robot: str) -> RobotReach:
        """IK on every branch, then a collision test of each branch's configuration."""
        arm = self.sim.arms[robot]
        f2t = self.targets.flange_to_tcp(robot, target)
        distance = round(arm.shoulder_distance(target.tcp), 4)
        reach = round(arm.params.wrist_reach + float(np.linalg.norm(f2t[:3, 3])) + arm.params.d6, 4)
        try:
            solutions = self.solve(robot, target)
        except kinematics.IKError as exc:
            return RobotReach(
                robot, False, 0, 0, distance, reach, exc.reason, _ik_reason(exc, distance, reach)
            )
        state = self.targets.state(target, robot)
        hits = self._collisions(robot, state, [s.q for s in solutions], target.extra)
        free = len(solutions) - len(hits)
        if free:
            return RobotReach(robot, True, free, len(solutions), distance, reach, "", "")
        pairs = _distinct(hits)
        listed = "; ".join(h.text() for h in pairs[:3])
        branches = f"all {len(hits)} branches" if len(hits) > 1 else "its only branch"
        reason = f"collides on {branches}: {listed}"
        return RobotReach(robot, False, 0, len(solutions), distance, reach, "collision", reason, tuple(pairs))

    def _collisions(
        self, robot: str, state: CellState, qs: Sequence[Mat], extra: Iterable[frozenset[str]]
    ) -> list[Collision]:
        """The deepest forbidden contact of each colliding configuration of ``robot``."""
        self.sim.cell.apply(state)
        hits = []
        for q in qs:
            try:
                self.sim.cell.check_motion(robot, [tuple(float(v) for v in q)], extra)
            except CollisionError as exc:
                hits.append(Collision(exc.body_a, exc.body_b, exc.depth * 1e3))
        return hits


def _ik_reason(exc: kinematics.IKError, distance: float, reach: float) -> str:
    """An IK failure as a short reason with numbers."""
    if exc.reason == "beyond reach":
        if distance > reach:
            return f"{distance:.2f} m from the shoulder, reach {reach:.2f} m"
        return f"{distance:.2f} m from the shoulder, out of reach in this orientation ({exc.detail})"
    if exc.reason == "too close":
        return f"too close to its base ({exc.detail})"
    if exc.reason == "joint limits":
        head, _, rest = exc.detail.partition(": ")
        return f"outside the joint limits ({head}: {'; '.join(rest.split('; ')[:2])})"
    return f"{exc.reason}: {exc.detail}"


def _distinct(hits: list[Collision]) -> list[Collision]:
    """One entry per body pair (its deepest), shallowest first: the nearest miss leads."""
    best: dict[frozenset[str], Collision] = {}
    for h in hits:
        key = frozenset((h.a, h.b))
        if key not in best or h.depth_mm > best[key].depth_mm:
            best[key] = h
    return sorted(best.values(), key=lambda h: h.depth_mm)
