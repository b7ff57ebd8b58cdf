"""Start the nut on the shaft's thread and run it down onto the lock washer.

Subtask: {"id": "s30", "behavior": "Fasten", "description": "Start the nut on the shaft's thread and run it down onto the lock washer", "robot": "robot_left", "part": "part_06", "host": "part_02"}

Fastening takes two commands. ``insert(host)`` pushes the nut straight along the axis onto the end
of the thread: a threaded part stops there by itself, 20 mm before its seat. ``fasten()`` then lets
the ratcheting nut runner run it down the thread to its seat. The nut stays held until its Release.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_left"
PART = "part_06"  # the nut
HOST = "part_02"  # the shaft


def main(workcell: Workcell) -> None:
    """Push the held nut onto the thread, then run it down."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None or robot.gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to fasten it")
    robot.insert(HOST)  # stops where the thread starts
    robot.fasten()
