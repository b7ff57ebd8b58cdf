"""Swap robot_right's block gripper for the parallel gripper.

Subtask: {"id": "s13", "behavior": "ChangeTool", "description": "Swap robot_right's block gripper for the parallel gripper", "robot": "robot_right", "tool": "parallel_gripper"}

robot_left used the parallel gripper first and put it back in the rack when it changed tools, so
it is free now. The script checks that in the tool list before it lets go of the block gripper, so
robot_right is never left without a tool because the one it wants is in use.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"
TOOL = "parallel_gripper"


def main(workcell: Workcell) -> None:
    """Check the parallel gripper is in the rack, return the block gripper, fetch it, go home."""
    robot = workcell.robot(ROBOT)
    wanted = next(t for t in workcell.tools() if t.name == TOOL)
    if wanted.mounted_on == ROBOT:
        return  # already mounted
    if wanted.mounted_on is not None:
        raise RuntimeError(f"{TOOL} is mounted on {wanted.mounted_on}, not in the rack")
    if robot.gripper is not None:
        robot.return_tool()
    robot.pick_tool(TOOL)
    robot.home()
