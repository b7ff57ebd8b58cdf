"""Slide the lock washer down the shaft onto the flat washer.

Subtask: {"id": "s24", "behavior": "Insert", "description": "Slide the lock washer down the shaft onto the flat washer", "robot": "robot_right", "part": "part_05", "host": "part_02"}

``insert(host, distance)`` pushes only part of the way. Here the lock washer travels down the shaft
in two pushes: to 5 mm short of its seat, then the rest (``distance`` left out: all the remaining
way), which seats it on the flat washer.
"""  # noqa: E501

import math

from roboasm.api import Workcell

ROBOT = "robot_right"
PART = "part_05"  # the lock washer
HOST = "part_02"  # the shaft
LAST = 0.005
"""The last stretch of the insertion, pushed separately (m)."""


def main(workcell: Workcell) -> None:
    """Insert the held lock washer onto the shaft in two pushes."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None or robot.gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to insert it")
    travel = math.dist(workcell.frame(f"approach:{PART}").position, workcell.frame(f"mate:{PART}").position)
    robot.insert(HOST, distance=travel - LAST)
    robot.insert(HOST)
