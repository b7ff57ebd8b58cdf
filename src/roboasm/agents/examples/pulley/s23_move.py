"""Carry the lock washer to its approach pose above the shaft.

Subtask: {"id": "s23", "behavior": "Move", "description": "Carry the lock washer to its approach pose above the shaft", "robot": "robot_right", "part": "part_05", "target": "approach:part_05"}

A single joint move to the approach pose composed with the grasp pose. The approach frame already
clears the shaft's end, and the TCP comes from above the tray, so no extra waypoint is needed.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"
PART = "part_05"  # the lock washer


def main(workcell: Workcell) -> None:
    """Bring the held lock washer to its approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    grasp = workcell.grasp_pose(PART, gripper.name)
    robot.move_to(workcell.frame(f"approach:{PART}").compose(grasp))
