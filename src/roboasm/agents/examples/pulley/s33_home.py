"""Send robot_right to its home pose.

Subtask: {"id": "s33", "behavior": "Home", "description": "Send robot_right to its home pose", "robot": "robot_right"}

A robot should not go home with a part still in its fingers: that part was never released where it
belongs. The script checks the gripper is empty, then moves to the home joints.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"


def main(workcell: Workcell) -> None:
    """Check robot_right holds nothing, then move it home."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is not None and robot.gripper.holding is not None:
        raise RuntimeError(f"{ROBOT} still holds {robot.gripper.holding}; release it first")
    robot.home()
