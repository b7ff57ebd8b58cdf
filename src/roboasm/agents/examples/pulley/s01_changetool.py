"""Mount the block gripper on robot_right.

Subtask: {"id": "s01", "behavior": "ChangeTool", "description": "Mount the block gripper on robot_right, which starts without a tool", "robot": "robot_right", "tool": "block_gripper"}

A robot carries one tool at a time. robot_right starts without one, so there is nothing to return
first: fetch the block gripper from its rack slot, then go home, out of the other robot's way.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"
TOOL = "block_gripper"


def main(workcell: Workcell) -> None:
    """Return whatever robot_right carries (nothing yet), fetch the block gripper, go home."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is not None:
        if robot.gripper.name == TOOL:
            return  # already mounted: nothing to change
        robot.return_tool()
    robot.pick_tool(TOOL)
    robot.home()
