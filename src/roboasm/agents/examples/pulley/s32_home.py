"""Send robot_left to its home pose.

Subtask: {"id": "s32", "behavior": "Home", "description": "Send robot_left to its home pose", "robot": "robot_left"}

The assembly is complete; the robot goes to its home joints.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_left"


def main(workcell: Workcell) -> None:
    """Move robot_left home."""
    workcell.robot(ROBOT).home()
