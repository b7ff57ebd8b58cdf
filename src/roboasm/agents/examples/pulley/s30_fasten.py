"""Start the nut on the shaft's thread and run it down onto the lock washer.

Subtask: {"id": "s30", "behavior": "Fasten", "description": "Start the nut on the shaft's thread and run it down onto the lock washer", "robot": "robot_left", "part": "part_06", "host": "part_02"}

Fastening takes two commands. ``insert(host, distance)`` pushes the nut straight along the axis
onto the end of the thread, stopping short of its seat (a thread counts as started within 20 mm);
``fasten()`` then lets the ratcheting nut runner run it down the thread to its seat.
"""  # noqa: E501

import math

from roboasm.api import Workcell

ROBOT = "robot_left"
PART = "part_06"  # the nut
HOST = "part_02"  # the shaft
SHORT_OF_SEAT = 0.01
"""Where the push stops: this far before the nut's seat, on the thread (m)."""


def main(workcell: Workcell) -> None:
    """Push the held nut onto the thread, then run it down."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None or robot.gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to fasten it")
    travel = math.dist(workcell.frame(f"approach:{PART}").position, workcell.frame(f"mate:{PART}").position)
    robot.insert(HOST, distance=travel - SHORT_OF_SEAT)
    robot.fasten()
