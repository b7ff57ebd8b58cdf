"""Postconditions per behavior: the subtask really happened, and nothing else moved."""

from __future__ import annotations

import numpy as np
import pytest

from roboasm.constants import APPROACH
from roboasm.types import Behavior, Pose, Subtask
from roboasm.verify.postconditions import verify_subtask
from roboasm.workcell.sim import Simulation

from .programs import truck_reference as ref


def _id(sim: Simulation, name: str) -> str:
    return next(p.id for p in sim.workcell.parts() if p.name == name)


def _task(behavior: Behavior, **fields: str) -> Subtask:
    return Subtask(id="s01", behavior=behavior, description="test", **fields)  # type: ignore[arg-type]


def test_pick_of_the_right_part_passes_and_of_the_wrong_one_fails(sim: Simulation) -> None:
    hanger, axle = _id(sim, "Hanger"), _id(sim, "Axle")
    before, mark = sim.snapshot(), len(sim.log)
    ref.pick(sim.workcell, "robot_left", "all_purpose_gripper", hanger)
    step = sim.log[mark:]
    assert verify_subtask(_task(Behavior.PICK, robot="robot_left", part=hanger), before, sim, step) is None
    touched = verify_subtask(_task(Behavior.PICK, robot="robot_left", part=axle), before, sim, step)
    assert touched is not None and touched.kind == "OtherPartTouched" and touched.fields["part"] == hanger
    assert f"robot_left grasped Hanger ({hanger}) during this Pick" in touched.message
    after = sim.snapshot()  # a Pick of the axle that does nothing: the robot still holds the hanger
    failure = verify_subtask(_task(Behavior.PICK, robot="robot_left", part=axle), after, sim, [])
    assert failure is not None and failure.kind == "PickNotDone"
    assert f"robot_left holds Hanger ({hanger}), not Axle ({axle})" in failure.feedback()


def test_insert_checks_the_pose_on_the_named_host_with_numbers(sim: Simulation) -> None:
    wc = sim.workcell
    kingpin, plate, hanger = _id(sim, "Kingpin"), _id(sim, "Base"), _id(sim, "Hanger")
    ref.place_base(wc, "robot_left", "kingpin_gripper", kingpin)
    grasp = ref.pick(wc, "robot_right", "baseplate_gripper", plate)
    before, mark = sim.snapshot(), len(sim.log)
    ref.mount(wc, "robot_right", plate, grasp, backoff=0.09, let_go=False)
    ok = _task(Behavior.INSERT, robot="robot_right", part=plate, host=kingpin)
    assert verify_subtask(ok, before, sim, sim.log[mark:]) is None
    wrong_host = verify_subtask(
        _task(Behavior.INSERT, robot="robot_right", part=plate, host=hanger), before, sim, sim.log[mark:]
    )
    assert wrong_host is not None and "its design pose on Hanger" in wrong_host.message
    assert wrong_host.fields["lateral_mm"] > 10


def test_a_subtask_that_moves_another_part_fails(sim: Simulation) -> None:
    wc = sim.workcell
    hanger, axle = _id(sim, "Hanger"), _id(sim, "Axle")
    before, mark = sim.snapshot(), len(sim.log)
    ref.pick(wc, "robot_left", "all_purpose_gripper", axle)  # the wrong part is lifted...
    left = wc.robot("robot_left")
    left.move_linear(
        Pose(
            position=np.add(left.tcp_pose().position, (0, -0.05, 0)).tolist(),
            quaternion=left.tcp_pose().quaternion,
        )
    )
    assert left.gripper is not None
    left.gripper.release()  # ...carried 5 cm and dropped into the tray
    failure = verify_subtask(
        _task(Behavior.RELEASE, robot="robot_left", part=hanger), before, sim, sim.log[mark:]
    )
    assert failure is not None and failure.kind == "OtherPartTouched" and failure.fields["part"] == axle
    assert f"robot_left grasped Axle ({axle}) during this Release" in failure.message


def test_tool_clamp_home_and_move_checks(sim: Simulation) -> None:
    wc = sim.workcell
    kingpin = _id(sim, "Kingpin")
    before, mark = sim.snapshot(), len(sim.log)
    wc.robot("robot_right").pick_tool("ratcheting_gripper")
    assert (
        verify_subtask(
            _task(Behavior.CHANGE_TOOL, robot="robot_right", tool="ratcheting_gripper"),
            before,
            sim,
            sim.log[mark:],
        )
        is None
    )
    wrong = verify_subtask(
        _task(Behavior.CHANGE_TOOL, robot="robot_right", tool="baseplate_gripper"),
        before,
        sim,
        sim.log[mark:],
    )
    assert wrong is not None and "ratcheting_gripper mounted, not baseplate_gripper" in wrong.message
    assert verify_subtask(_task(Behavior.HOME, robot="robot_left"), before, sim, sim.log[mark:]) is None
    clamp = verify_subtask(_task(Behavior.CLAMP), before, sim, sim.log[mark:])
    assert clamp is not None and "the vise holds nothing" in clamp.message
    before, mark = sim.snapshot(), len(sim.log)
    target = f"approach:{kingpin}"
    wc.robot("robot_right").move_to(
        Pose.from_matrix(wc.frame(target).matrix() @ np.diag([1.0, -1.0, -1.0, 1.0]))
    )
    assert (
        verify_subtask(_task(Behavior.MOVE, robot="robot_right", target=target), before, sim, sim.log[mark:])
        is None
    )
    far = verify_subtask(
        _task(Behavior.MOVE, robot="robot_right", target=f"mate:{kingpin}"), before, sim, sim.log[mark:]
    )
    assert far is not None and far.fields["distance_mm"] == pytest.approx(APPROACH * 1e3, abs=1)


def test_detect_needs_a_fresh_detection_near_the_truth(sim: Simulation) -> None:
    wc = sim.workcell
    plate = _id(sim, "Base")
    tray = sim.layout.tray_top
    assert tray is not None
    wc.robot("robot_left").move_to(
        Pose(position=np.add(tray.position, (0, 0, 0.35)).tolist(), quaternion=(0, 1, 0, 0))
    )
    before, mark = sim.snapshot(), len(sim.log)
    task = _task(Behavior.DETECT, robot="robot_left", part=plate)
    missing = verify_subtask(task, before, sim, sim.log[mark:])
    assert missing is not None and "was not detected" in missing.message
    wc.camera("robot_left_wrist").detect(plate)
    assert verify_subtask(task, before, sim, sim.log[mark:]) is None
