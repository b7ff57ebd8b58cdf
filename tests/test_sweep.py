"""Checked motions skip the waypoints a clearance proves free, and still find the same first collision.

The reference is the plain check of every waypoint (:meth:`Cell.probe` at each one) on the real
truck cell; the motions are random joint moves of robot_left, which carries its gripper.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from roboasm.api.errors import CollisionError
from roboasm.workcell import motion, sweep
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

ROBOT = "robot_left"


def _first_hit(sim: Simulation, points: np.ndarray) -> int | None:
    """The first waypoint a check of every waypoint finds colliding (None if all are free)."""
    with sim.cell.probe(ROBOT) as check:
        return next((k for k, q in enumerate(points) if check(q) is not None), None)


def _motions(sim: Simulation, count: int) -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    home = np.array(sim.cell.state.joints[ROBOT])
    tool = sim.tool_length(ROBOT)
    return [motion.joint_waypoints(home, home + rng.uniform(-1.2, 1.2, 6), tool) for _ in range(count)]


def test_the_first_collision_is_the_one_every_waypoint_finds(layout: Layout) -> None:
    sim = Simulation(layout)
    start = sim.snapshot()
    outcomes = {"free": 0, "hit": 0}
    for points in _motions(sim, 24):
        expected = _first_hit(sim, points)
        try:
            sim.cell.check_motion(ROBOT, points)
            assert expected is None
            assert np.allclose(sim.cell.state.joints[ROBOT], points[-1])
            outcomes["free"] += 1
        except CollisionError as exc:
            assert expected is not None
            assert exc.fraction == pytest.approx(expected / (len(points) - 1))
            assert np.allclose(exc.joints, points[expected])
            outcomes["hit"] += 1
        sim.restore(start)
    assert min(outcomes.values()) >= 4, outcomes


class _Counting:
    """The mujoco module, counting ``mj_collision`` calls."""

    def __init__(self, real: Any) -> None:
        self.real, self.calls = real, 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.real, name)

    def mj_collision(self, model: Any, data: Any) -> None:
        self.calls += 1
        self.real.mj_collision(model, data)


def test_open_space_is_crossed_with_fewer_checks_than_waypoints(layout: Layout) -> None:
    sim = Simulation(layout)
    home = np.array(sim.cell.state.joints[ROBOT])
    points = motion.joint_waypoints(home, home + np.array([0.0, -0.3, 0.0, 0.0, 0.0, 0.0]), 0.2)
    counting = _Counting(sim.cell._mj)
    sim.cell._mj = counting
    sim.cell.check_motion(ROBOT, points)
    assert 2 <= counting.calls < len(points) / 2


def test_travel_bounds_every_step_by_the_joints_reach() -> None:
    points = np.array([[0.0] * 6, [0.1, 0, 0, 0, 0, 0], [0.1, 0, 0, 0, 0, 0.2]])
    moved = sweep.travel(points, carried_radius=0.0)
    assert moved[0] == 0 and np.all(np.diff(moved) > 0)
    assert moved[2] - moved[1] == pytest.approx(0.2 * sweep.LINK_RADIUS)


def test_the_next_check_is_the_last_waypoint_the_clearance_covers() -> None:
    moved = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    assert sweep.next_check(moved, 0, 0.025) == 2
    assert sweep.next_check(moved, 0, 0.0) == 1
    assert sweep.next_check(moved, 3, 1.0) == 4
