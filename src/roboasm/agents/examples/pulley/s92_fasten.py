"""Fasten the nut, measuring the push onto the thread from where the TCP really is.

Subtask: {"id": "s92", "behavior": "Fasten", "description": "Start the nut on the shaft's thread, measured from the current TCP, and run it down", "robot": "robot_left", "part": "part_06", "host": "part_02"}
After: s29

Instead of trusting that the Move step ended exactly on the approach frame, the remaining travel
is measured from the current TCP to the TCP pose with the nut seated (the mate frame composed with
the grasp pose). The push stops 5 mm short, well within a started thread (20 mm); ``fasten()``
needs a ratcheting tool, which the script confirms from the tool list first.
"""  # noqa: E501

import math

from roboasm.api import Workcell

ROBOT = "robot_left"
PART = "part_06"  # the nut
HOST = "part_02"  # the shaft
THREAD_LENGTH = 0.02
"""A nut this close to its seat (m) is on the thread (insert() leaves a threaded part there)."""


def main(workcell: Workcell) -> None:
    """Push the held nut onto the thread, then run it down."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to fasten it")
    tool = next(t for t in workcell.tools() if t.name == gripper.name)
    if not tool.ratcheting:
        raise RuntimeError(f"{tool.name} cannot run a nut down a thread; a ratcheting tool is needed")
    seated = workcell.frame(f"mate:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    remaining = math.dist(robot.tcp_pose().position, seated.position)
    if remaining > THREAD_LENGTH:  # not on the thread yet: push it there first
        robot.insert(HOST)
    robot.fasten()
