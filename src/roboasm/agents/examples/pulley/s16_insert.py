"""Slide the pulley down the shaft onto the collar.

Subtask: {"id": "s16", "behavior": "Insert", "description": "Slide the pulley down the shaft onto the collar", "robot": "robot_right", "part": "part_03", "host": "part_02"}

``insert()`` fails if the part is more than 1 mm or 2 degrees off the joint axis, so the script
first checks that the TCP really is where the Move step left it (the approach frame composed with
the grasp pose) and slides there if it is not. Then it pushes the pulley home along the shaft.
"""  # noqa: E501

import math

from roboasm.api import Workcell

ROBOT = "robot_right"
PART = "part_03"  # the pulley
HOST = "part_02"  # the shaft
TOLERANCE = 0.0005
"""How far the TCP may be from the approach pose before it is corrected (m)."""


def main(workcell: Workcell) -> None:
    """Make sure the pulley is on the shaft's axis, then insert it."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to insert it")
    start = workcell.frame(f"approach:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    if math.dist(robot.tcp_pose().position, start.position) > TOLERANCE:
        robot.move_linear(start)
    robot.insert(HOST)
