"""Carry the pulley to its approach pose above the shaft through a safe via-point.

Subtask: {"id": "s94", "behavior": "Move", "description": "Carry the pulley to its approach pose above the shaft through a safe via-point", "robot": "robot_right", "part": "part_03", "target": "approach:part_03"}
After: s14

A joint move straight from the tray to the assembly might sweep the pulley low across other parts.
This Move goes in three legs: straight up to a travel height, across to a via-point above the
approach pose, and straight down onto it, the pulley level all the way.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_03"  # the pulley
TRAVEL_HEIGHT = 0.4
"""World height of the TCP for the leg across the cell (m)."""


def at_height(pose: Pose, z: float) -> Pose:
    """``pose`` with its world height set to ``z``, same x, y and orientation."""
    x, y, _ = pose.position
    return Pose(position=(x, y, z), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Up, across and down to the pulley's approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    target = workcell.frame(f"approach:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    robot.move_linear(at_height(robot.tcp_pose(), TRAVEL_HEIGHT))
    robot.move_to(at_height(target, TRAVEL_HEIGHT))
    robot.move_linear(target)
