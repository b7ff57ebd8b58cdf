"""Swap robot_left's parallel gripper for the shaft gripper.

Subtask: {"id": "s08", "behavior": "ChangeTool", "description": "Swap robot_left's parallel gripper for the shaft gripper", "robot": "robot_left", "tool": "shaft_gripper"}

The parallel gripper goes back into its own rack slot (it must be empty), then robot_left fetches
the shaft gripper and goes home. A tool mounted on the other robot cannot be fetched: that robot
would have to return it first, in a subtask of its own, so the script stops with a clear message.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_left"
TOOL = "shaft_gripper"


def main(workcell: Workcell) -> None:
    """Return the mounted tool, fetch the shaft gripper, go home."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is not None and robot.gripper.name == TOOL:
        return  # already mounted
    where = next(t.mounted_on for t in workcell.tools() if t.name == TOOL)
    if where is not None:
        raise RuntimeError(f"{TOOL} is mounted on {where}; it must be returned to the rack first")
    if robot.gripper is not None:
        if robot.gripper.holding is not None:
            raise RuntimeError(f"{robot.gripper.name} still holds {robot.gripper.holding}")
        robot.return_tool()
    robot.pick_tool(TOOL)
    robot.home()
