"""The simulated cell through its script-facing API, in real MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest

from roboasm.api import (
    CollisionError,
    JointLimitError,
    MotionException,
    NameNotFoundError,
    PlanningError,
    SingularityError,
    ToolError,
    UnreachableError,
)
from roboasm.types import Pose
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import CellState


def _close(a: Pose, b: Pose, tol: float = 1e-6) -> bool:
    d, angle = a.distance_to(b)
    return d < tol and angle < 1e-5


def test_start_state_is_collision_free(sim: Simulation) -> None:
    assert sim.cell.hits() == []
    wc = sim.workcell
    assert wc.robots == ("robot_left", "robot_right")
    assert wc.robot("robot_left").gripper is not None and wc.robot("robot_right").gripper is None


def test_move_to_reaches_the_pose_and_logs_the_path(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_right")
    start = robot.tcp_pose()
    target = Pose(position=np.add(start.position, (0.05, -0.1, -0.15)).tolist(), quaternion=start.quaternion)
    robot.move_to(target)
    assert _close(robot.tcp_pose(), target)
    entry = sim.log[-1]
    assert entry.command == "move_to" and entry.result == "ok" and len(entry.joint_path) > 10
    steps = np.diff(np.array(entry.joint_path), axis=0)
    assert np.abs(steps).max() < 0.02, "waypoints must be fine-grained"


def test_unreachable_target_raises_and_leaves_the_cell_as_it_was(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_right")
    before = robot.joints()
    with pytest.raises(UnreachableError, match="unreachable position") as info:
        robot.move_to(Pose(position=(3.0, 0.0, 0.5)))
    assert info.value.distance > info.value.reach
    assert robot.joints() == before
    assert sim.log[-1].result == "error" and "UnreachableError" in (sim.log[-1].error or "")


def test_driving_the_wrist_into_the_table_is_a_robot_table_collision(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_right")
    before, qpos = robot.joints(), sim.cell.data.qpos.copy()
    down = Pose(
        position=np.add(robot.tcp_pose().position, (0, 0, -0.7)).tolist(),
        quaternion=robot.tcp_pose().quaternion,
    )
    with pytest.raises(CollisionError) as info:
        robot.move_linear(down)
    err = info.value
    assert "table" in (err.body_a, err.body_b) and err.kind in ("robot-table", "table-robot")
    assert 0 < err.fraction < 1 and err.depth > 0
    assert robot.joints() == before and np.allclose(sim.cell.data.qpos, qpos)


def test_the_two_robots_cannot_occupy_one_place(sim: Simulation) -> None:
    left, right = sim.workcell.robot("robot_left"), sim.workcell.robot("robot_right")
    meet = Pose(
        position=np.add(right.tcp_pose().position, (0, 0, 0.0)).tolist(),
        quaternion=left.tcp_pose().quaternion,
    )
    with pytest.raises(CollisionError) as info:
        left.move_to(meet)
    owners = sorted(_owner(sim, n) for n in (info.value.body_a, info.value.body_b))
    assert owners == ["robot_left", "robot_right"], str(info.value)


def _owner(sim: Simulation, body: str) -> str:
    """The robot a body belongs to: its arm, or the tool mounted on it."""
    head, _, rest = body.partition("/")
    if head == "tool":
        return next((r for r in sim.arms if sim.mounted(r) == rest), body)
    return head


def test_joint_limit(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_left")
    q = list(robot.joints())
    q[2] = 4.0
    with pytest.raises(JointLimitError, match="joint 3") as info:
        robot.move_joints(q)
    assert info.value.upper == pytest.approx(np.pi)


def test_the_papers_debugging_scenario_raises_unreachable_for_far_offsets(sim: Simulation) -> None:
    """Move to 100 random poses offset from the current pose: the far ones are unreachable."""
    robot = sim.workcell.robot("robot_right")
    rng = np.random.default_rng(0)
    home = robot.tcp_pose()
    outcomes = {"ok": 0, "unreachable": 0, "collision": 0, "no path": 0}
    for _ in range(100):
        offset = rng.uniform(-1.5, 1.5, size=3)
        target = Pose(position=np.add(home.position, offset).tolist(), quaternion=home.quaternion)
        try:
            robot.move_to(target)
            assert _close(robot.tcp_pose(), target)
            outcomes["ok"] += 1
        except UnreachableError:
            outcomes["unreachable"] += 1
        except CollisionError:
            outcomes["collision"] += 1
        except PlanningError:
            outcomes["no path"] += 1
    assert outcomes["unreachable"] >= 20 and outcomes["ok"] >= 1
    unreachable = [e for e in sim.log if e.error and e.error.startswith("UnreachableError")]
    assert len(unreachable) == outcomes["unreachable"]


def test_reaching_across_the_other_robot_plans_around_it(sim: Simulation) -> None:
    """The kingpin gripper hangs at robot_left's end of the rack: robot_right's straight approach
    would hit robot_left, so its approach is planned (via points are logged only for planned moves)."""
    sim.workcell.robot("robot_right").pick_tool("kingpin_gripper")
    assert sim.log[-1].result == "ok" and sim.log[-1].via
    assert sim.cell.state.tools["kingpin_gripper"].robot == "robot_right"


def test_tool_change_round_trip(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_right")
    gripper = robot.pick_tool("ratcheting_gripper")
    assert gripper.name == "ratcheting_gripper"
    assert sim.cell.state.tools["ratcheting_gripper"].robot == "robot_right"
    with pytest.raises(ToolError, match="return_tool"):
        robot.pick_tool("baseplate_gripper")
    robot.return_tool()
    slot = sim.layout.tool_slots["ratcheting_gripper"]
    place = sim.cell.state.tools["ratcheting_gripper"]
    assert place.robot is None and place.pose is not None and _close(place.pose, slot)
    with pytest.raises(NameNotFoundError, match="valid tools: all_purpose_gripper"):
        robot.pick_tool("hammer")


def test_state_round_trips_through_json_exactly(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_right")
    robot.move_joints([v + 0.1 for v in robot.joints()])
    saved = sim.snapshot().to_json()
    qpos = sim.cell.data.qpos.copy()
    fresh = Simulation(sim.layout)
    assert not np.allclose(fresh.cell.data.qpos, qpos)
    fresh.restore(CellState.model_validate_json(saved))
    assert np.allclose(fresh.cell.data.qpos, qpos, atol=1e-12)
    assert fresh.snapshot().to_json() == saved


def test_a_straight_line_through_the_straight_wrist_is_a_singularity(sim: Simulation) -> None:
    robot = sim.workcell.robot("robot_right")
    qa, qb = np.array(robot.joints()), np.array(robot.joints())
    qa[4], qb[4] = 0.2, -0.2  # wrist 2 on either side of zero
    robot.move_joints(qa)
    before = robot.joints()
    with pytest.raises(SingularityError, match="passes a singularity") as info:
        robot.move_linear(Pose.from_matrix(sim.cell.flange("robot_right", qb)))
    assert info.value.joint in (4, 6) and robot.joints() == before


def test_gripper_move_cartesian_raises_unreachable_position_as_in_the_paper(sim: Simulation) -> None:
    gripper = sim.workcell.robot("robot_left").gripper
    assert gripper is not None
    with pytest.raises(MotionException, match="unreachable position"):
        gripper.move_cartesian(Pose(position=(-0.55, 0.0, 2.0)))


def test_applying_states_back_and_forth_leaves_mujoco_as_a_fresh_cell_would(sim: Simulation) -> None:
    """``Cell.apply`` skips parts it wrote from the very same attachment: after moving a part and
    going back, every body stands exactly where a cell built fresh from each state puts it."""
    from roboasm.workcell.cell import Cell
    from roboasm.workcell.state import Attachment

    cell = sim.cell
    start = cell.state
    part = next(iter(start.parts))
    moved = start.model_copy(
        update={
            "parts": dict(start.parts)
            | {part: Attachment(parent="world", pose=Pose(position=(0.3, 0.2, 0.4)))}
        }
    )
    for state in (moved, start, moved):
        cell.apply(state)
        fresh = Cell(sim.layout, state)
        assert np.array_equal(cell.data.xpos, fresh.data.xpos)
        assert np.array_equal(cell.data.xquat, fresh.data.xquat)
