"""Swap robot_left's shaft gripper for the nut runner.

Subtask: {"id": "s26", "behavior": "ChangeTool", "description": "Swap robot_left's shaft gripper for the nut runner", "robot": "robot_left", "tool": "nut_runner"}

The nut runner is the ratcheting tool: only it can run a nut down a thread. Before changing, the
script checks in the tool list that the new tool holds nuts, then returns the shaft gripper to its
slot, fetches the nut runner and goes home.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_left"
TOOL = "nut_runner"


def main(workcell: Workcell) -> None:
    """Return the shaft gripper, fetch the nut runner, go home."""
    tool = next(t for t in workcell.tools() if t.name == TOOL)
    if "nut" not in tool.holds:
        raise RuntimeError(f"{TOOL} holds {', '.join(tool.holds)}, not nuts")
    robot = workcell.robot(ROBOT)
    if robot.gripper is not None and robot.gripper.name == TOOL:
        return  # already mounted
    if robot.gripper is not None:
        robot.return_tool()
    robot.pick_tool(TOOL)
    robot.home()
