"""Push the shaft down into the block's bore until its collar sits on the block.

Subtask: {"id": "s11", "behavior": "Insert", "description": "Push the shaft down into the block's bore until its collar sits on the block", "robot": "robot_left", "part": "part_02", "host": "part_01"}

The shaft is at its approach pose, on the bore's axis. ``insert(host)`` pushes the held part along
the joint axis the whole remaining way to its mate pose; the fingers keep hold of the seated part
until the Release step.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_left"
PART = "part_02"  # the shaft
HOST = "part_01"  # the block


def main(workcell: Workcell) -> None:
    """Insert the held shaft into the block."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None or robot.gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to insert it")
    robot.insert(HOST)
