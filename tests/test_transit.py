"""Planned joint moves on the real truck cell: around the other robot's tool, honest when they cannot.

The scene: robot_left parks its all-purpose gripper in front of the vise; robot_right then moves
to a target beside it whose straight joint move sweeps its wrist through that gripper.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from roboasm.api.errors import CollisionError, PlanningError
from roboasm.types import Behavior, Pose, Subtask
from roboasm.workcell import kinematics, motion
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

from .urscript_parse import exported

DOWN = (0.0, 1.0, 0.0, 0.0)
"""TCP z axis pointing down."""
PARKED = Pose(position=(0.026, -0.264, 0.382), quaternion=DOWN)
"""Where robot_left leaves its gripper (in front of the vise)."""
BESIDE = Pose(position=(-0.19, -0.421, 0.242), quaternion=DOWN)
"""robot_right's target: free, but the straight joint move to it hits the parked gripper."""
TOUCHING = (
    Pose(position=(-0.115, -0.456, 0.223), quaternion=DOWN),
    Pose(position=(-0.12, -0.496, 0.216), quaternion=DOWN),
)
"""robot_left parked at the first pose, robot_right's target at the second: inside the gripper."""


@pytest.fixture
def parked(layout: Layout) -> Simulation:
    sim = Simulation(layout)
    sim.workcell.robot("robot_left").move_to(PARKED)
    return sim


def _straight_goal(sim: Simulation, robot: str, pose: Pose) -> np.ndarray:
    here = sim.cell.state.joints[robot]
    options = motion.candidates(sim.arms[robot], sim.world(pose), sim.flange_to_tcp(robot), here)
    return next(q for q in options if sim._free_at(robot, q))


def test_the_straight_joint_move_hits_the_parked_tool(parked: Simulation) -> None:
    goal = _straight_goal(parked, "robot_right", BESIDE)
    with pytest.raises(CollisionError) as caught:
        parked.workcell.robot("robot_right").move_joints(goal.tolist())
    assert "tool/all_purpose_gripper" in (caught.value.body_a, caught.value.body_b)


def test_move_to_goes_around_the_parked_tool(parked: Simulation) -> None:
    start = parked.cell.state.joints["robot_right"]
    parked.workcell.robot("robot_right").move_to(BESIDE)
    entry = parked.log[-1]
    assert entry.result == "ok" and entry.via
    assert np.allclose(entry.joint_path[0], start)
    reached = parked.workcell.robot("robot_right").tcp_pose()
    assert np.allclose(reached.position, BESIDE.position, atol=1e-6)
    for via in entry.via:
        assert min(np.max(np.abs(np.array(q) - via.joints)) for q in entry.joint_path) < 1e-9


def _assert_beside_is_reached_on_a_free_path(sim: Simulation) -> None:
    """robot_right's move_to(BESIDE), re-checked from where it started at 1 mm (4x finer than run)."""
    start = sim.snapshot()
    sim.workcell.robot("robot_right").move_to(BESIDE)
    path = np.array(sim.log[-1].joint_path)
    sim.restore(start)
    reach = kinematics.joint_reaches(tool_length=sim.tool_length("robot_right"))
    with sim.cell.probe("robot_right") as check:
        for a, b in itertools.pairwise(path):
            for q in kinematics.joint_path(a, b, motion.STEP / 4, reach):
                assert check(q) is None, q


def test_the_planned_path_is_free_at_four_times_finer_resolution(parked: Simulation) -> None:
    _assert_beside_is_reached_on_a_free_path(parked)


def test_a_search_that_steps_over_the_obstacle_is_checked_and_searched_again(layout: Layout) -> None:
    """Edges checked only every 5 m while searching (their ends only) step over the gripper; the
    final check at 4 mm finds that, the search is repeated finer, and the path run is free at 1 mm."""
    coarse = layout.config.motion.model_copy(update={"resolution": 5.0})
    sim = Simulation(dataclasses.replace(layout, config=layout.config.model_copy(update={"motion": coarse})))
    sim.workcell.robot("robot_left").move_to(PARKED)
    _assert_beside_is_reached_on_a_free_path(sim)


def test_planned_moves_are_the_same_every_time(layout: Layout) -> None:
    paths = []
    for _ in range(2):
        sim = Simulation(layout)
        sim.workcell.robot("robot_left").move_to(PARKED)
        sim.workcell.robot("robot_right").move_to(BESIDE)
        paths.append(sim.log[-1].joint_path)
    assert paths[0] == paths[1]


def test_move_joints_never_plans(parked: Simulation) -> None:
    goal = _straight_goal(parked, "robot_right", BESIDE)
    with pytest.raises(CollisionError):
        parked.workcell.robot("robot_right").move_joints(goal.tolist())
    assert parked.log[-1].result == "error" and not parked.log[-1].via


def test_home_plans_its_way_back(parked: Simulation) -> None:
    right = parked.workcell.robot("robot_right")
    right.move_to(BESIDE)
    right.home()
    assert parked.log[-1].via
    assert np.allclose(right.joints(), parked.layout.config.robots[1].home)


def test_a_target_inside_the_tool_fails_there_with_the_pair(layout: Layout) -> None:
    sim = Simulation(layout)
    sim.workcell.robot("robot_left").move_to(TOUCHING[0])
    before = sim.cell.state.joints["robot_right"]
    with pytest.raises(CollisionError) as caught:
        sim.workcell.robot("robot_right").move_to(TOUCHING[1])
    error = caught.value
    assert error.at_target and error.fraction == 1.0
    assert {error.body_a, error.body_b} & {"tool/all_purpose_gripper"}
    assert error.depth > 0.01 and "at the target itself" in str(error)
    assert sim.cell.state.joints["robot_right"] == before


def test_no_path_within_the_budget_is_a_planning_error(layout: Layout) -> None:
    config = layout.config.model_copy(
        update={"motion": layout.config.motion.model_copy(update={"budget": 5})}
    )
    sim = Simulation(dataclasses.replace(layout, config=config))
    sim.workcell.robot("robot_left").move_to(PARKED)
    before = sim.cell.state.joints["robot_right"]
    with pytest.raises(PlanningError) as caught:
        sim.workcell.robot("robot_right").move_to(BESIDE)
    error = caught.value
    assert error.budget == 5 and error.states >= 5
    assert any(b.startswith("robot_right/") for b in (error.body_a, error.body_b)) and error.depth > 0
    assert f"{error.states} of 5 planning states tried" in str(error)
    assert sim.cell.state.joints["robot_right"] == before and sim.log[-1].result == "error"


def test_urscript_of_a_planned_move_replays_its_via_points(parked: Simulation, layout: Layout) -> None:
    initial = parked.snapshot()
    parked.workcell.robot("robot_right").move_to(BESIDE)
    entry = parked.log[-1]
    step = Subtask(id="s01", behavior=Behavior("Move"), description="move beside", robot="robot_right")
    program = exported(layout, initial, step, entry)
    moves = [s for s in program.of("movej") if s.log == entry.index]
    assert [s.values for s in moves[:-1]] == [pytest.approx(v.joints, abs=1e-7) for v in entry.via]
    assert [s.r for s in moves[:-1]] == [pytest.approx(v.blend) for v in entry.via]
    assert moves[-1].values == pytest.approx(entry.joint_path[-1], abs=1e-7)


def test_going_home_to_a_home_the_other_robot_took_fails_there(layout: Layout) -> None:
    sim = Simulation(layout)
    right = sim.workcell.robot("robot_right")
    right.move_to(Pose(position=(0.35, -0.55, 0.3), quaternion=DOWN))
    sim.workcell.robot("robot_left").move_to(Pose(position=(0.25, -0.3, 0.45), quaternion=DOWN))
    before = right.joints()
    with pytest.raises(CollisionError) as caught:
        right.home()
    assert caught.value.at_target and caught.value.kind == "robot-robot"
    assert right.joints() == before and not sim.log[-1].via
