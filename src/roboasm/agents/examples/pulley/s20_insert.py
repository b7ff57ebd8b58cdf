"""Slide the washer down the shaft onto the pulley.

Subtask: {"id": "s20", "behavior": "Insert", "description": "Slide the washer down the shaft onto the pulley", "robot": "robot_right", "part": "part_04", "host": "part_02"}

Before pushing, the script checks that the subtask's host is the washer's host in the design (as
``workcell.parts()`` tells it), so a plan that names the wrong host fails with a clear message
instead of a misaligned insertion.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"
PART = "part_04"  # the washer
HOST = "part_02"  # the shaft


def main(workcell: Workcell) -> None:
    """Insert the held washer onto the shaft."""
    design_host = next(p.host for p in workcell.parts() if p.id == PART)
    if design_host != HOST:
        raise RuntimeError(f"{PART} goes onto {design_host}, not {HOST}")
    robot = workcell.robot(ROBOT)
    if robot.gripper is None or robot.gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to insert it")
    robot.insert(HOST)
