"""A straight line the arm cannot follow on its IK branch, followed on another (insert's motion).

On the real truck cell: robot_left's TCP, pointing down, goes straight down 23 cm towards the
table. From some joint configurations at the start the arm's elbow or wrist meets the table on
the way, from others at the same TCP pose it does not; which ones is searched for, not assumed.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from roboasm.api.errors import CollisionError, MotionError
from roboasm.types import Behavior, Pose, Subtask
from roboasm.workcell import motion
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

from .urscript_parse import exported

ROBOT = "robot_left"
DOWN = (0.0, 1.0, 0.0, 0.0)
"""TCP z axis pointing down."""


def _line_hits(sim: Simulation, q: np.ndarray, start: Pose, end: Pose) -> bool:
    try:
        points = motion.linear_waypoints(
            sim.arms[ROBOT], sim.world(start), sim.world(end), sim.flange_to_tcp(ROBOT), q.tolist()
        )
    except MotionError:
        return True
    with sim.cell.probe(ROBOT) as check:
        return any(check(p) is not None for p in points)


def _blocked_branch(sim: Simulation) -> tuple[Pose, Pose]:
    """Put the arm at a start pose on a branch whose line down collides while another branch's is
    free; the start and end poses."""
    for x, y in itertools.product((0.4, 0.5, 0.6), (-0.2, -0.3, -0.4, -0.5)):
        start, end = (Pose(position=(x, y, z), quaternion=DOWN) for z in (0.25, 0.02))
        here = sim.cell.state.joints[ROBOT]
        options = motion.candidates(sim.arms[ROBOT], sim.world(start), sim.flange_to_tcp(ROBOT), here)
        free = [q for q in options if sim._free_at(ROBOT, q)]
        hits = [_line_hits(sim, q, start, end) for q in free]
        if all(hits) or not any(hits):
            continue
        for q in (q for q, hit in zip(free, hits, strict=True) if hit):
            try:
                sim.workcell.robot(ROBOT).move_joints(q.tolist())
                return start, end
            except MotionError:
                continue
    raise AssertionError("no start pose with a blocked and a free branch on this cell")


def _tcp(sim: Simulation) -> np.ndarray:
    return sim.cell.flange(ROBOT) @ sim.flange_to_tcp(ROBOT)


def test_a_line_blocked_on_the_arms_branch_is_followed_on_another(layout: Layout) -> None:
    """move_linear stays on its branch and fails with the colliding pair; the insert's motion
    changes branch at the same TCP pose by a planned move, then follows the line to its end."""
    sim = Simulation(layout)
    _, end = _blocked_branch(sim)
    at_start = np.array(sim.cell.state.joints[ROBOT])
    with pytest.raises(CollisionError):
        sim.workcell.robot(ROBOT).move_linear(end)
    assert np.allclose(sim.cell.state.joints[ROBOT], at_start)  # nothing moved
    with sim.command(ROBOT, "insert") as path:
        sim.move_linear_any_branch(ROBOT, end, path)
    assert np.allclose(_tcp(sim), sim.world(end), atol=1e-6)
    again = Simulation(layout)  # the whole path, replayed, touches nothing
    again.cell.check_motion(ROBOT, [at_start.tolist(), *path])


def test_a_line_no_branch_can_follow_fails_as_on_the_first_and_moves_nothing(layout: Layout) -> None:
    """Into the table top no configuration goes: the first branch's CollisionError, the cell as it
    was."""
    sim = Simulation(layout)
    start, _ = _blocked_branch(sim)
    at_start = np.array(sim.cell.state.joints[ROBOT])
    into = Pose(position=(start.position[0], start.position[1], -0.05), quaternion=DOWN)
    with pytest.raises(CollisionError) as plain:
        sim.workcell.robot(ROBOT).move_linear(into)
    with pytest.raises(CollisionError) as caught, sim.command(ROBOT, "insert") as path:
        sim.move_linear_any_branch(ROBOT, into, path)
    pair = (caught.value.body_a, caught.value.body_b)
    assert pair == (plain.value.body_a, plain.value.body_b) and caught.value.fraction == plain.value.fraction
    assert np.allclose(sim.cell.state.joints[ROBOT], at_start)


def test_the_urscript_of_a_branch_change_goes_to_the_lines_start_then_along_it(layout: Layout) -> None:
    """The real robot must change configuration too: ``movej`` through the planned via points to
    the line's start (the last via point), then the ``movel``."""
    sim = Simulation(layout)
    _, end = _blocked_branch(sim)
    initial = sim.snapshot()
    with sim.command(ROBOT, "insert") as path:
        sim.move_linear_any_branch(ROBOT, end, path)
    entry = sim.log[-1]
    assert entry.via and entry.via[-1].blend == 0.0
    step = Subtask(id="s01", behavior=Behavior("Insert"), description="down", robot=ROBOT)
    program = exported(layout, initial, step, entry)
    moves = [s for s in program.of("movej") if s.log == entry.index]
    assert [s.values for s in moves] == [pytest.approx(v.joints, abs=1e-7) for v in entry.via]
    assert [s for s in program.of("movel") if s.log == entry.index]
