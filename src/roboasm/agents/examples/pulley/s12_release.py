"""Let go of the shaft, back away and go home.

Subtask: {"id": "s12", "behavior": "Release", "description": "Let go of the shaft, back away and go home", "robot": "robot_left", "part": "part_02"}

The seated shaft stays in the block when the jaws open. The tool axis points down the shaft, so
backing away along it lifts the open jaws straight up past the shaft's end; only then is a joint
move home safe. The script checks that the shaft was really let go before it moves.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
PART = "part_02"  # the shaft
BACK_OFF = 0.1
"""Retreat along the tool axis (m): more than the 13 mm of shaft above the grasp."""


def main(workcell: Workcell) -> None:
    """Release the shaft, retreat along the tool axis, go home."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None:
        raise RuntimeError(f"{ROBOT} has no tool, so it holds nothing to release")
    gripper.release()
    if gripper.holding is not None:
        raise RuntimeError(f"{gripper.name} still holds {gripper.holding} after release()")
    robot.move_linear(robot.tcp_pose().compose(Pose(position=(0.0, 0.0, -BACK_OFF))))
    robot.home()
